# Values for the prometheus-adapter Helm chart (prometheus-community): serves
# motionedit_queued_requests as a custom Pods metric to the HPA of
# deploy/k8s/base/hpa.yaml (docs/deploy.md):
#   helm install prometheus-adapter prometheus-community/prometheus-adapter \
#     -n monitoring -f deploy/prometheus/adapter-values.yaml
# Without Helm, the `rules:` list below goes under `rules:` of the adapter's
# config.yaml.
prometheus:
  url: http://prometheus-operated.monitoring.svc
  port: 9090
rules:
  default: false
  custom:
    - seriesQuery: 'motionedit_queued_requests{namespace!="",pod!=""}'
      resources:
        overrides:
          namespace:
            resource: namespace
          pod:
            resource: pod
      name:
        matches: "^motionedit_queued_requests$"
        as: "motionedit_queued_requests"
      # The highest queue depth of the last minute per pod: a queue that
      # builds and empties between two HPA syncs still counts.
      metricsQuery: 'max by (<<.GroupBy>>) (max_over_time(<<.Series>>{<<.LabelMatchers>>}[1m]))'
