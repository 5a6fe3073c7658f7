apiVersion: apps/v1
kind: Deployment
metadata:
  name: motionedit
  labels:
    app.kubernetes.io/name: motionedit
    app.kubernetes.io/component: server
spec:
  replicas: 2  # the HPA owns this once it runs
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: motionedit
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0  # a new replica is ready (model loaded) before an old one drains
  template:
    metadata:
      labels:
        app.kubernetes.io/name: motionedit
        app.kubernetes.io/component: server
    spec:
      # SIGTERM comes after preStop (5 s); the server then lets in-flight and
      # queued edits finish for MOTIONEDIT_DRAIN_TIMEOUT (30 s), cancels the rest
      # with UNAVAILABLE and gives gRPC 5 s to write the statuses:
      # 5 + 30 + 5 = 40 s < 45 s, so the kubelet never needs SIGKILL.
      terminationGracePeriodSeconds: 45
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001  # the image's motionedit user
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: server
          image: motionedit:cpu
          imagePullPolicy: IfNotPresent
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          envFrom:
            - configMapRef:
                name: motionedit-config
          # Native gRPC probes: grpc.health.v1.Health/Check for service "",
          # NOT_SERVING while the model loads and while draining.
          startupProbe:  # up to 5 minutes to load the model
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 60
          readinessProbe:  # out of the endpoints as soon as the drain starts
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 3
            failureThreshold: 1
            successThreshold: 1
          livenessProbe:
            # The kubelet stops liveness probes of a terminating pod; on older
            # kubelets 6 x 10 s still outlasts the 30 s drain.
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 6
          lifecycle:
            preStop:
              # Let the endpoint removal reach kube-proxy, DNS and the clients'
              # resolvers before SIGTERM starts the drain.
              exec:
                command: ["sleep", "5"]
          resources:
            requests:
              cpu: "2"
              memory: 4Gi
            limits:
              cpu: "2"
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
