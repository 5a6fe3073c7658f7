# A virtual IP: for L7 proxies (Envoy, an ingress controller with gRPC support)
# and for occasional clients. kube-proxy balances connections, not calls: one
# gRPC channel stays on one pod. Also the ServiceMonitor's scrape target.
apiVersion: v1
kind: Service
metadata:
  name: motionedit
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
    motionedit.dev/scrape: "true"
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
      appProtocol: http
