# motionedit-server with Prometheus and Grafana on one machine (docs/deploy.md):
#   docker compose -f deploy/compose/docker-compose.yaml up --build
# gRPC on localhost:50051, metrics on :9464, Prometheus on :9090, Grafana on
# :3000 (the motionedit dashboard; anonymous viewer, admin/admin to edit).
name: motionedit
services:
  motionedit:
    build:
      context: ../..
      dockerfile: Dockerfile
      args:
        VARIANT: cpu
    image: motionedit:cpu
    # Flags as MOTIONEDIT_<FLAG> (docs/api.md); the image sets LISTEN,
    # METRICS_LISTEN and MODEL.
    environment:
      # Plaintext inside compose's network, published on this machine's
      # loopback only (ports below). For other machines serve TLS with tokens:
      # mount certs and set MOTIONEDIT_TLS_CERT, MOTIONEDIT_TLS_KEY and
      # MOTIONEDIT_TOKEN_FILE instead, and drop this line (docs/deploy.md).
      MOTIONEDIT_ALLOW_INSECURE: "true"
      MOTIONEDIT_BATCHING: continuous
      MOTIONEDIT_MAX_ACTIVE: "16"
      MOTIONEDIT_MAX_QUEUE: "64"
      MOTIONEDIT_DRAIN_TIMEOUT: 30s
      # A model of your own: uncomment the volume and this line.
      # MOTIONEDIT_MODEL: /models
    # volumes:
    #   - ../../runs/small/checkpoint:/models:ro
    ports:
      - "127.0.0.1:50051:50051"
      - "127.0.0.1:9464:9464"
    # SIGTERM drains for up to MOTIONEDIT_DRAIN_TIMEOUT (30 s) before exiting.
    stop_grace_period: 45s
    read_only: true
    tmpfs:
      - /tmp
    restart: unless-stopped

  prometheus:
    image: prom/prometheus:v2.53.0
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=7d
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - ../prometheus/alerts.yaml:/etc/prometheus/alerts.yaml:ro
      - prometheus-data:/prometheus
    ports:
      - "9090:9090"
    depends_on:
      - motionedit
    restart: unless-stopped

  grafana:
    image: grafana/grafana:10.4.2
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /var/lib/grafana/dashboards/motionedit.json
    volumes:
      - ./grafana/provisioning:/etc/grafana/provisioning:ro
      - ./grafana/dashboards:/var/lib/grafana/dashboards:ro
      - grafana-data:/var/lib/grafana
    ports:
      - "3000:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

volumes:
  prometheus-data:
  grafana-data:
