apiVersion: apps/v1
kind: Deployment
metadata:
  name: headtrackd
  labels:
    app.kubernetes.io/name: headtrackd
    app.kubernetes.io/part-of: headtrack
spec:
  # The HPA owns the replica count from here on; this is the count before it acts.
  replicas: 3
  revisionHistoryLimit: 5
  selector:
    matchLabels:
      app.kubernetes.io/name: headtrackd
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: headtrackd
        app.kubernetes.io/part-of: headtrack
    spec:
      # Longer than DRAIN_TIMEOUT_S, so a drain is never cut short by SIGKILL.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: headtrackd
      containers:
        - name: headtrackd
          image: headtrack:0.1.0
          imagePullPolicy: IfNotPresent
          args:
            - --grpc-address=0.0.0.0:50051
            - --metrics-address=0.0.0.0:9464
            - --model-repository=/models
            - --data-root=/data
            - --poll-interval-ms=$(POLL_INTERVAL_MS)
            - --max-connection-age-ms=$(MAX_CONNECTION_AGE_MS)
            - --drain-timeout-s=$(DRAIN_TIMEOUT_S)
            - --max-versions=$(MAX_VERSIONS)
            - --training-threads=$(TRAINING_THREADS)
            # TLS on the gRPC port and bearer tokens, from the Secrets mounted below (create them
            # with deploy/gen-secrets.sh; see deploy/README.md). For mutual TLS add
            # --tls-client-ca=/etc/headtrack/tls/ca.crt (clients then need a certificate it signed).
            - --tls-cert=/etc/headtrack/tls/tls.crt
            - --tls-key=/etc/headtrack/tls/tls.key
            - --admin-token-file=/etc/headtrack/tokens/admin-token
            - --track-token-file=/etc/headtrack/tokens/track-token
            # Plaintext grpc.health.v1 and nothing else, for the kubelet's gRPC probes (which
            # cannot speak TLS). Not part of the Service.
            - --health-address=0.0.0.0:8081
          envFrom:
            - configMapRef:
                name: headtrackd
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
            - name: health
              containerPort: 8081
              protocol: TCP
          # Native gRPC probes (grpc.health.v1) on the plaintext health port, which reports the
          # same statuses as the TLS port: SERVING only while a model version serves, and
          # NOT_SERVING from the moment it starts draining.
          startupProbe:
            grpc:
              port: 8081
            periodSeconds: 5
            # Up to 10 minutes for the repository's first model (see the training Job).
            failureThreshold: 120
          readinessProbe:
            grpc:
              port: 8081
              service: headtrack.v1.HeadTracker
            periodSeconds: 5
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 8081
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 6
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: models
              mountPath: /models
            - name: data
              mountPath: /data
              readOnly: true
            - name: tmp
              mountPath: /tmp
            - name: tls
              mountPath: /etc/headtrack/tls
              readOnly: true
            - name: tokens
              mountPath: /etc/headtrack/tokens
              readOnly: true
      volumes:
        - name: models
          persistentVolumeClaim:
            claimName: headtrack-models
        # Sequences named by Train requests (TrainConfig.data_root_sequences). Empty here: mount
        # your labelled sequences instead, or stream them with `headtrack train --server`.
        - name: data
          emptyDir: {}
        - name: tmp
          emptyDir: {}
        # tls.crt, tls.key, ca.crt; readable by the pod's group (fsGroup 10001) only.
        - name: tls
          secret:
            secretName: headtrackd-tls
            defaultMode: 0440
        # admin-token, track-token.
        - name: tokens
          secret:
            secretName: headtrackd-tokens
            defaultMode: 0440
