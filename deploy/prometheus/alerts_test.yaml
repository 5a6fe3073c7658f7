# Unit tests of alerts.yaml: promtool test rules deploy/prometheus/alerts_test.yaml
rule_files:
  - alerts.yaml
evaluation_interval: 1m
tests:
  - interval: 1m
    input_series:
      # 10 % of edits fail (1 req/s OK, 0.111 req/s UNAVAILABLE)
      - series: 'motionedit_requests_total{job="motionedit", instance="a:9464", status="OK"}'
        values: '0+60x30'
      - series: 'motionedit_requests_total{job="motionedit", instance="a:9464", status="UNAVAILABLE"}'
        values: '0+6.66x30'
      - series: 'motionedit_queued_requests{job="motionedit", instance="a:9464"}'
        values: '0 10 60x20'
      - series: 'up{job="motionedit", instance="a:9464"}'
        values: '1 1 1 0x20'
    alert_rule_test:
      - eval_time: 20m
        alertname: MotionEditHighErrorRate
        exp_alerts:
          - exp_labels:
              severity: warning
              job: motionedit
            exp_annotations:
              summary: "motionedit: 9.991% of edits fail"
              description: >-
                More than 5 % of the edits of motionedit ended with a status
                other than OK over 5 minutes. The dashboard's request-rate panel
                shows which status (RESOURCE_EXHAUSTED: full queues; UNAVAILABLE:
                loading or draining replicas; INTERNAL: engine failures).
      - eval_time: 20m
        alertname: MotionEditQueueSaturated
        exp_alerts:
          - exp_labels:
              severity: warning
              job: motionedit
              instance: "a:9464"
            exp_annotations:
              summary: "motionedit: 60 edits queued on a:9464"
              description: >-
                The queue of a:9464 is over 75 % of max_queue (64)
                for 2 minutes. The HPA should be adding replicas; check that it can
                (maxReplicas, node capacity, the Prometheus adapter).
      - eval_time: 20m
        alertname: MotionEditDown
        exp_alerts:
          - exp_labels:
              severity: critical
              job: motionedit
              instance: "a:9464"
            exp_annotations:
              summary: "motionedit: a:9464 is down"
              description: >-
                Prometheus has not scraped a:9464 for 2 minutes:
                the server exited (a model that fails to load exits 1) or the node
                is gone.
      - eval_time: 20m
        alertname: MotionEditQueueFull
        exp_alerts: []
      - eval_time: 20m
        alertname: MotionEditAbsent
        exp_alerts: []

  - interval: 1m
    input_series:
      # every edit takes 100-120 s (bucket le=120), all OK
      - series: 'motionedit_request_latency_seconds_bucket{job="motionedit", instance="a:9464", le="60"}'
        values: '0x30'
      - series: 'motionedit_request_latency_seconds_bucket{job="motionedit", instance="a:9464", le="120"}'
        values: '0+10x30'
      - series: 'motionedit_request_latency_seconds_bucket{job="motionedit", instance="a:9464", le="+Inf"}'
        values: '0+10x30'
      - series: 'motionedit_requests_total{job="motionedit", instance="a:9464", status="OK"}'
        values: '0+10x30'
      - series: 'up{job="motionedit", instance="a:9464"}'
        values: '1x30'
    alert_rule_test:
      - eval_time: 20m
        alertname: MotionEditHighLatencyP99
        exp_alerts:
          - exp_labels:
              severity: warning
              job: motionedit
            exp_annotations:
              summary: "motionedit: p99 edit latency 1m 59s"
              description: >-
                The 99th percentile of edit latency of motionedit has been
                above 60 s for 10 minutes: replicas are saturated (see the queue
                depth) or edits ask for many steps.
      - eval_time: 20m
        alertname: MotionEditHighErrorRate
        exp_alerts: []
      - eval_time: 20m
        alertname: MotionEditDown
        exp_alerts: []
