# Prometheus Operator: scrape /metrics on the `metrics` port of every pod
# behind the ClusterIP Service (it adds the namespace and pod labels the
# adapter rule and the alerts use).
apiVersion: monitoring.coreos.com/v1
kind: ServiceMonitor
metadata:
  name: motionedit
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
spec:
  selector:
    matchLabels:
      app.kubernetes.io/name: motionedit
      motionedit.dev/scrape: "true"
  endpoints:
    - port: metrics
      path: /metrics
      interval: 15s
      scrapeTimeout: 10s
