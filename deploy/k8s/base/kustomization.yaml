# motionedit-server on Kubernetes, CPU: `kubectl apply -k deploy/k8s/base`
# (docs/deploy.md). Written for kustomize 2.0.3 (kubectl 1.20, Debian 12's
# kubernetes-client) and later.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service-headless.yaml
  - service.yaml
  - pdb.yaml
  - hpa.yaml
  - servicemonitor.yaml
# The server reads every flag from MOTIONEDIT_<FLAG> (docs/api.md). A change
# gives the ConfigMap a new name (hash suffix) and so rolls the Deployment.
configMapGenerator:
  - name: motionedit-config
    literals:
      - MOTIONEDIT_LISTEN=0.0.0.0:50051
      # Plaintext inside the cluster network (a mesh's mTLS, or none): an
      # explicit choice. For TLS mount a Secret and set MOTIONEDIT_TLS_CERT /
      # MOTIONEDIT_TLS_KEY instead (docs/deploy.md, "TLS and tokens").
      - MOTIONEDIT_ALLOW_INSECURE=true
      - MOTIONEDIT_METRICS_LISTEN=0.0.0.0:9464
      - MOTIONEDIT_MODEL=/opt/motionedit/share/motionedit/models/default
      - MOTIONEDIT_DEVICE=cpu
      - MOTIONEDIT_BATCHING=continuous
      - MOTIONEDIT_MAX_ACTIVE=16
      # alerts.yaml's queue-saturation threshold assumes this value
      - MOTIONEDIT_MAX_QUEUE=64
      # terminationGracePeriodSeconds (45) > preStop (5) + this + gRPC shutdown (5)
      - MOTIONEDIT_DRAIN_TIMEOUT=30s
