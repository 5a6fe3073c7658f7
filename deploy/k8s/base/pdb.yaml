# Voluntary disruptions (node drains, upgrades) keep one replica serving.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: motionedit
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: motionedit
      app.kubernetes.io/component: server
