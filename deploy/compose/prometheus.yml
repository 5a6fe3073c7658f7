# Prometheus for the compose stack: scrapes motionedit-server's /metrics and
# evaluates deploy/prometheus/alerts.yaml (mounted beside this file).
global:
  scrape_interval: 5s
  evaluation_interval: 15s
rule_files:
  - alerts.yaml
scrape_configs:
  # job="motionedit", as the Prometheus Operator names the job after the
  # Service: the alerts and the dashboard work the same in both.
  - job_name: motionedit
    metrics_path: /metrics
    static_configs:
      - targets: ["motionedit:9464"]
