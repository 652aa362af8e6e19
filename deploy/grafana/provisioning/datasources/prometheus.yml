# Grafana datasource provisioning: the Prometheus of deploy/docker-compose.yml. The dashboard
# refers to it by uid "prometheus".
apiVersion: 1
datasources:
  - name: Prometheus
    uid: prometheus
    type: prometheus
    access: proxy
    url: http://prometheus:9090
    isDefault: true
    editable: false
