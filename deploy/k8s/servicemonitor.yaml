# For the Prometheus Operator: scrape every headtrackd pod's metrics port. The labels under
# metadata must match your Prometheus resource's serviceMonitorSelector (kube-prometheus-stack
# uses release: <helm release name>).
apiVersion: monitoring.coreos.com/v1
kind: ServiceMonitor
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
    release: prometheus
spec:
  selector:
    matchLabels:
      app.kubernetes.io/name: headtrackd
  endpoints:
    - port: metrics
      path: /metrics
      interval: 15s
      scrapeTimeout: 10s
