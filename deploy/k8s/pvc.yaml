# The shared model repository: <model>/<version>/model.htm. Every replica reads it and the Train
# RPC and the training Job publish into it, so it must be ReadWriteMany: set storageClassName to
# an RWX class of your cluster (NFS, CephFS, Azure Files, EFS, Filestore, ...).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: headtrack-models
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 5Gi
