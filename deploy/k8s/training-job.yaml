# An example training run that publishes a model into the shared repository. It renders labelled
# sequences with the simulator, trains on them, and publishes the result as the next version of
# MODEL_NAME the same way headtrackd does: written to a hidden directory on the same volume,
# fsynced, then renamed to <repo>/<model>/<version>/, so a polling replica never reads half a
# model. Every replica serves the new version within POLL_INTERVAL_MS of the rename.
# Run it before the first rollout (the replicas are not ready until the repository has a model):
#   kubectl apply -f deploy/k8s/training-job.yaml && kubectl wait --for=condition=complete job/headtrack-train-example
# For real data, replace the simulate step with your sequences, or use the Train RPC instead:
#   headtrack train --server <replica>:50051 --model-name NAME SEQ_DIR...
apiVersion: batch/v1
kind: Job
metadata:
  name: headtrack-train-example
  labels:
    app.kubernetes.io/name: headtrack-train
    app.kubernetes.io/part-of: headtrack
spec:
  backoffLimit: 2
  ttlSecondsAfterFinished: 86400
  template:
    metadata:
      labels:
        app.kubernetes.io/name: headtrack-train
        app.kubernetes.io/part-of: headtrack
    spec:
      restartPolicy: Never
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      containers:
        - name: train
          image: headtrack:0.1.0
          imagePullPolicy: IfNotPresent
          env:
            - name: MODEL_NAME
              value: default
            - name: SIM_PRESET
              value: paper
            - name: SEED
              value: "1"
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -eu
              dir="/models/$MODEL_NAME"
              mkdir -p "$dir" /scratch/data
              headtrack simulate --out /scratch/data --preset "$SIM_PRESET" --seed "$SEED"
              set --
              for s in /scratch/data/*/; do set -- "$@" "${s%/}"; done
              tmp="$dir/.tmp-job-$POD_NAME"
              rm -rf "$tmp"
              mkdir "$tmp"
              headtrack train --out "$tmp/model.htm" --threads 2 "$@"
              sync "$tmp/model.htm" "$tmp"
              # Claim the next free version. rename(2) onto an existing, non-empty version
              # directory fails, so a concurrent publisher (a Train RPC) makes us take the next.
              attempt=0
              while [ "$attempt" -lt 20 ]; do
                last=$(ls "$dir" | grep -E '^[0-9]+$' | sort -n | tail -n 1 || true)
                next=$(( ${last:-0} + 1 ))
                if mv -T "$tmp" "$dir/$next"; then
                  sync "$dir"
                  echo "published $MODEL_NAME version $next"
                  exit 0
                fi
                attempt=$((attempt + 1))
              done
              echo "could not claim a version of $MODEL_NAME" >&2
              exit 1
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              memory: 4Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: models
              mountPath: /models
            - name: work
              mountPath: /scratch
      volumes:
        - name: models
          persistentVolumeClaim:
            claimName: headtrack-models
        - name: work
          emptyDir: {}
