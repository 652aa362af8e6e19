# Prometheus for headtrackd, as docker-compose runs it (deploy/docker-compose.yml). On Kubernetes
# the Prometheus Operator scrapes through deploy/k8s/servicemonitor.yaml instead and loads the
# same rules from deploy/k8s/prometheusrule.yaml.
global:
  scrape_interval: 15s
  evaluation_interval: 15s

rule_files:
  - alerts.yml

scrape_configs:
  - job_name: headtrackd
    # Frame rates and latencies move quickly; 5 s keeps rate(...[1m]) smooth.
    scrape_interval: 5s
    metrics_path: /metrics
    static_configs:
      # headtrackd's --metrics-address (docker-compose service name and port).
      - targets: ["headtrackd:9464"]
