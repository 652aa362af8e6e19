# Grafana dashboard provisioning: loads every JSON file under the mounted dashboards directory.
apiVersion: 1
providers:
  - name: headtrack
    folder: headtrack
    type: file
    disableDeletion: true
    allowUiUpdates: false
    options:
      path: /etc/grafana/dashboards
