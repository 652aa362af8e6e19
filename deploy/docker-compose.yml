# headtrackd with Prometheus and Grafana on one machine. From the repository root:
#   deploy/gen-secrets.sh        # once: deploy/secrets/ with the CA, certificates and tokens
#   docker compose -f deploy/docker-compose.yml up --build
# gRPC with TLS and bearer tokens on localhost:50051, metrics (plaintext) on localhost:9464,
# Prometheus on localhost:9090, Grafana on localhost:3000 (dashboard "headtrack", anonymous viewer).
#   build/bin/headtrack models --server localhost:50051 --tls-ca deploy/secrets/ca.crt \
#     --token-file deploy/secrets/admin-token
name: headtrack

services:
  headtrackd:
    build:
      context: ..
      dockerfile: deploy/docker/Dockerfile
    image: headtrack:0.1.0
    # No repository: the built-in "default" model is trained at startup. To serve a repository,
    # mount one on /models and add: --model-repository /models
    command: ["--grpc-address", "0.0.0.0:50051", "--metrics-address", "0.0.0.0:9464",
              "--drain-timeout-s", "20", "--max-connection-age-ms", "300000",
              "--tls-cert", "/run/secrets/tls_crt", "--tls-key", "/run/secrets/tls_key",
              "--admin-token-file", "/run/secrets/admin_token", "--track-token-file", "/run/secrets/track_token",
              "--health-address", "127.0.0.1:8081"]
    # Mounted read-only under /run/secrets/.
    secrets: [tls_crt, tls_key, admin_token, track_token]
    ports:
      - "50051:50051"
      - "9464:9464"
    # The image's HEALTHCHECK probes the gRPC port in plaintext; with TLS there, probe the
    # container-local plaintext health port instead.
    healthcheck:
      test: ["CMD", "headtrack-probe", "health", "127.0.0.1:8081", "--timeout-ms", "2000"]
      interval: 10s
      timeout: 3s
      start_period: 60s
      retries: 3
    stop_grace_period: 30s
    restart: unless-stopped

  prometheus:
    image: prom/prometheus:v2.53.0
    command:
      - --config.file=/etc/prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=7d
    volumes:
      - ./prometheus/prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - ./prometheus/alerts.yml:/etc/prometheus/alerts.yml:ro
      - prometheus-data:/prometheus
    ports:
      - "9090:9090"
    depends_on:
      - headtrackd
    restart: unless-stopped

  grafana:
    image: grafana/grafana:10.4.2
    environment:
      GF_AUTH_ANONYMOUS_ENABLED: "true"
      GF_AUTH_ANONYMOUS_ORG_ROLE: Viewer
      GF_DASHBOARDS_DEFAULT_HOME_DASHBOARD_PATH: /etc/grafana/dashboards/headtrack.json
    volumes:
      - ./grafana/provisioning/datasources:/etc/grafana/provisioning/datasources:ro
      - ./grafana/provisioning/dashboards:/etc/grafana/provisioning/dashboards:ro
      - ./grafana/dashboards:/etc/grafana/dashboards:ro
      - grafana-data:/var/lib/grafana
    ports:
      - "3000:3000"
    depends_on:
      - prometheus
    restart: unless-stopped

# Files made by deploy/gen-secrets.sh (deploy/secrets/ is git-ignored).
secrets:
  tls_crt:
    file: ./secrets/tls.crt
  tls_key:
    file: ./secrets/tls.key
  admin_token:
    file: ./secrets/admin-token
  track_token:
    file: ./secrets/track-token

volumes:
  prometheus-data:
  grafana-data:
