# Alerting rules for motionedit-server (a Prometheus rule file: `rule_files:`
# in prometheus.yml, or the `spec:` of a PrometheusRule for the Prometheus
# Operator; docs/deploy.md). Every metric is one server/metrics.cc exports.
# Thresholds assume the defaults of deploy/k8s/base (MOTIONEDIT_MAX_QUEUE=64);
# tests: alerts_test.yaml (`promtool test rules`).
groups:
  - name: motionedit
    rules:
      - alert: MotionEditHighErrorRate
        # The share of finished edits that did not end OK (any gRPC status but
        # OK: client cancellations and invalid requests count too).
        expr: |
          (
            sum by (job) (rate(motionedit_requests_total{status!="OK"}[5m]))
              /
            sum by (job) (rate(motionedit_requests_total[5m]))
          ) > 0.05
          and
          sum by (job) (rate(motionedit_requests_total[5m])) > 0.01
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "motionedit: {{ $value | humanizePercentage }} of edits fail"
          description: >-
            More than 5 % of the edits of {{ $labels.job }} ended with a status
            other than OK over 5 minutes. The dashboard's request-rate panel
            shows which status (RESOURCE_EXHAUSTED: full queues; UNAVAILABLE:
            loading or draining replicas; INTERNAL: engine failures).

      - alert: MotionEditHighLatencyP99
        # Acceptance to final status. 60 s is far above one CPU edit with the
        # default sampler (DDPM, 300 steps: ~9 s for 4 s of motion); tune it to
        # the samplers and step counts your clients use.
        expr: |
          histogram_quantile(0.99,
            sum by (job, le) (rate(motionedit_request_latency_seconds_bucket[5m]))
          ) > 60
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "motionedit: p99 edit latency {{ $value | humanizeDuration }}"
          description: >-
            The 99th percentile of edit latency of {{ $labels.job }} has been
            above 60 s for 10 minutes: replicas are saturated (see the queue
            depth) or edits ask for many steps.

      - alert: MotionEditQueueSaturated
        # 48 = 75 % of MOTIONEDIT_MAX_QUEUE (64): beyond the queue, edits are
        # refused with RESOURCE_EXHAUSTED.
        expr: max by (job, instance) (motionedit_queued_requests) > 48
        for: 2m
        labels:
          severity: warning
        annotations:
          summary: "motionedit: {{ $value }} edits queued on {{ $labels.instance }}"
          description: >-
            The queue of {{ $labels.instance }} is over 75 % of max_queue (64)
            for 2 minutes. The HPA should be adding replicas; check that it can
            (maxReplicas, node capacity, the Prometheus adapter).

      - alert: MotionEditQueueFull
        expr: sum by (job) (rate(motionedit_requests_total{status="RESOURCE_EXHAUSTED"}[5m])) > 0
        for: 5m
        labels:
          severity: critical
        annotations:
          summary: "motionedit: edits refused with RESOURCE_EXHAUSTED"
          description: >-
            {{ $labels.job }} has refused edits (full queue or an out-of-memory
            batch) for 5 minutes.

      - alert: MotionEditDown
        expr: up{job="motionedit"} == 0
        for: 2m
        labels:
          severity: critical
        annotations:
          summary: "motionedit: {{ $labels.instance }} is down"
          description: >-
            Prometheus has not scraped {{ $labels.instance }} for 2 minutes:
            the server exited (a model that fails to load exits 1) or the node
            is gone.

      - alert: MotionEditAbsent
        expr: absent(up{job="motionedit"})
        for: 10m
        labels:
          severity: critical
        annotations:
          summary: "motionedit: no scrape targets"
          description: >-
            No motionedit target has been discovered for 10 minutes (no
            replicas, or the ServiceMonitor / scrape config no longer matches).
