# Alerting and recording rules for headtrackd. Every expression is grouped by instance, so one bad
# replica alerts on its own. Thresholds are starting points: tune them to the camera rate and model.
groups:
  - name: headtrack.recording
    rules:
      # Frames answered per second per replica; the HPA's custom metric reads the same rate
      # through prometheus-adapter (deploy/k8s/prometheus-adapter/values.yaml).
      - record: instance:headtrack_frames_per_second:rate1m
        expr: sum by (instance) (rate(headtrack_frames_total[1m]))

  - name: headtrack.alerts
    rules:
      - alert: HeadtrackNoModelServing
        # The replica is scraped but reports no serving model version (its gRPC health says
        # NOT_SERVING, so Kubernetes takes it out of the Service).
        expr: |
          count by (instance) (up{job="headtrackd"} == 1)
            unless count by (instance) (headtrack_model_version_info == 1)
        for: 2m
        labels:
          severity: critical
        annotations:
          summary: "headtrackd {{ $labels.instance }} serves no model"
          description: "No model version has been serving for 2 minutes. Check the model repository and headtrack_model_loads_total{outcome=\"failed\"}."

      - alert: HeadtrackFrameErrorRatioHigh
        # Frames answered with an in-band error (bad bytes, unknown model, missing configuration).
        expr: |
          sum by (instance) (rate(headtrack_frames_total{status="error"}[5m]))
            / sum by (instance) (rate(headtrack_frames_total[5m]))
            > 0.05
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }}: {{ $value | humanizePercentage }} of frames fail"

      - alert: HeadtrackRpcErrorRatioHigh
        # Finished RPCs with a failing code. CANCELLED is the client's choice and UNAVAILABLE is
        # what a draining replica returns, so neither counts.
        expr: |
          sum by (instance) (rate(headtrack_rpcs_total{code!~"OK|CANCELLED|UNAVAILABLE"}[5m]))
            / sum by (instance) (rate(headtrack_rpcs_total[5m]))
            > 0.05
        for: 5m
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }}: {{ $value | humanizePercentage }} of RPCs fail"

      - alert: HeadtrackFrameLatencyP99High
        # Server-side time of one frame, all stages. A 30 Hz camera has 33 ms per frame.
        expr: |
          histogram_quantile(0.99,
            sum by (instance, le) (rate(headtrack_frame_latency_seconds_bucket{stage="total"}[5m])))
            > 0.025
        for: 10m
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }}: p99 frame latency {{ $value | humanizeDuration }}"

      - alert: HeadtrackLostTrackRatioHigh
        # Of the frames with a person in view, the share where no trustworthy head was found.
        # A rise after a model rollout points at the new version.
        expr: |
          sum by (instance) (rate(headtrack_frames_total{status="lost"}[10m]))
            / sum by (instance) (rate(headtrack_frames_total{status=~"tracking|lost"}[10m]))
            > 0.2
        for: 15m
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }}: {{ $value | humanizePercentage }} of frames lost the head"

      - alert: HeadtrackTrainingFailed
        expr: increase(headtrack_training_runs_total{outcome="failed"}[1h]) > 0
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }}: a training run failed in the last hour"

      - alert: HeadtrackModelLoadFailed
        expr: increase(headtrack_model_loads_total{outcome="failed"}[15m]) > 0
        labels:
          severity: warning
        annotations:
          summary: "headtrackd {{ $labels.instance }} could not load a model version (the previous one keeps serving)"

      - alert: HeadtrackStreamsStalled
        expr: increase(headtrack_stalled_streams_total[15m]) > 0
        labels:
          severity: info
        annotations:
          summary: "headtrackd {{ $labels.instance }} cancelled Track streams whose clients stopped reading responses (a capture machine is stuck or too slow)"
