# Scales on the edits waiting for a slot (motionedit_queued_requests, a gauge
# per pod), served to the HPA by the Prometheus adapter as a Pods metric (the
# adapter rule: deploy/prometheus/adapter-values.yaml, docs/deploy.md). A queue
# means every slot (MOTIONEDIT_MAX_ACTIVE) is busy.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: motionedit
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: motionedit
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Pods
      pods:
        metric:
          name: motionedit_queued_requests
        target:
          type: AverageValue
          averageValue: "4"
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 30
      policies:
        - type: Pods
          value: 2
          periodSeconds: 60
    scaleDown:
      # Edits last seconds; a replica removed drains for up to 30 s.
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120
