# Values for the prometheus-adapter Helm chart (prometheus-community/prometheus-adapter): serves
# headtrack_frames_per_second as a custom Pods metric for deploy/k8s/hpa.yaml.
#   helm install prometheus-adapter prometheus-community/prometheus-adapter \
#     -n monitoring -f deploy/k8s/prometheus-adapter/values.yaml
#   kubectl get --raw "/apis/custom.metrics.k8s.io/v1beta1/namespaces/default/pods/*/headtrack_frames_per_second"
prometheus:
  # The Prometheus that the ServiceMonitor feeds.
  url: http://prometheus-operated.monitoring.svc
  port: 9090
rules:
  default: false
  custom:
    - seriesQuery: 'headtrack_frames_total{namespace!="",pod!=""}'
      resources:
        overrides:
          namespace: {resource: namespace}
          pod: {resource: pod}
      name:
        matches: "^headtrack_frames_total$"
        as: "headtrack_frames_per_second"
      metricsQuery: 'sum(rate(<<.Series>>{<<.LabelMatchers>>}[1m])) by (<<.GroupBy>>)'
