# headtrackd's settings; the Deployment passes them as flags. Changing them needs a rollout
# (kubectl rollout restart deployment/headtrackd).
apiVersion: v1
kind: ConfigMap
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
data:
  # How often each replica scans the shared repository for new versions.
  POLL_INTERVAL_MS: "1000"
  # Connections are closed after this age (plus DRAIN_TIMEOUT_S of grace for open streams), so
  # clients re-resolve the headless Service and spread over new replicas after a scale-out.
  MAX_CONNECTION_AGE_MS: "300000"
  # Deadline for open streams to finish after SIGTERM; below terminationGracePeriodSeconds.
  DRAIN_TIMEOUT_S: "20"
  # Versions of each model kept loaded.
  MAX_VERSIONS: "3"
  TRAINING_THREADS: "1"
