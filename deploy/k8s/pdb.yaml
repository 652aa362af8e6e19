# Voluntary disruptions (node drains, upgrades) take one replica at a time; its streams drain to
# the others.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: headtrackd
