# Headless: DNS returns every ready pod, so clients using dns:///headtrackd.<ns>.svc:50051 with
# round_robin open a connection per replica and spread their streams (a ClusterIP would pin each
# long-lived HTTP/2 connection, and with it every stream, to one pod).
apiVersion: v1
kind: Service
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: headtrackd
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
      appProtocol: http
