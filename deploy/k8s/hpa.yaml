# Scales on CPU and on frames per second per pod. headtrack_frames_per_second is a custom Pods
# metric served by prometheus-adapter from rate(headtrack_frames_total[1m]) (rules in
# prometheus-adapter/values.yaml); without the adapter the HPA scales on CPU alone and reports
# the custom metric as unavailable. New replicas only receive streams once clients re-resolve,
# which --max-connection-age-ms forces.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: headtrackd
  minReplicas: 3
  maxReplicas: 12
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
    - type: Pods
      pods:
        metric:
          name: headtrack_frames_per_second
        target:
          type: AverageValue
          # Frames per second one replica should carry; measure yours with the dashboard.
          averageValue: "600"
  behavior:
    scaleUp:
      stabilizationWindowSeconds: 30
      policies:
        - type: Pods
          value: 2
          periodSeconds: 60
    scaleDown:
      # Streams are long-lived: shrink slowly, one pod at a time.
      stabilizationWindowSeconds: 300
      policies:
        - type: Pods
          value: 1
          periodSeconds: 120
