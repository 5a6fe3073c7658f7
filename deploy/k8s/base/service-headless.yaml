# One DNS A record per ready pod: gRPC clients resolve
# dns:///motionedit-headless:50051 and spread edits with the round_robin
# load-balancing policy (docs/deploy.md). Not-ready pods (loading, draining)
# are left out.
apiVersion: v1
kind: Service
metadata:
  name: motionedit-headless
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
spec:
  clusterIP: None
  publishNotReadyAddresses: false
  selector:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
