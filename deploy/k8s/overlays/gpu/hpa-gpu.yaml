# GPUs are scarce: fewer replicas at most, each with more slots.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: motionedit
spec:
  maxReplicas: 4
