apiVersion: apps/v1
kind: Deployment
metadata:
  name: motionedit
spec:
  template:
    spec:
      nodeSelector:
        nvidia.com/gpu.present: "true"  # the GPU feature discovery label
      tolerations:
        - key: nvidia.com/gpu
          operator: Exists
          effect: NoSchedule
      containers:
        - name: server
          env:
            - name: NVIDIA_DRIVER_CAPABILITIES
              value: compute,utility
          resources:
            requests:
              cpu: "4"
              memory: 16Gi
              nvidia.com/gpu: 1
            limits:
              cpu: "4"
              memory: 16Gi
              nvidia.com/gpu: 1
