#!/usr/bin/env bash
# Creates headtrackd's TLS certificates and bearer tokens with openssl:
#   ca.crt, ca.key          a private CA (ca.key signs; keep it out of every Secret)
#   tls.crt, tls.key        the server certificate, for the names below
#   client.crt, client.key  a client certificate, for mutual TLS (--tls-client-ca ca.crt)
#   admin-token             bearer token of Train, LoadModel, UnloadModel, ListModels, GetModel
#   track-token             bearer token of Track, TrackFrame and Bench.Echo
#
#   deploy/gen-secrets.sh [OUT_DIR] [DNS_NAME...]
#
# OUT_DIR defaults to deploy/secrets (git-ignored), which docker-compose.yml reads. The server
# certificate names the given DNS names, or by default the Kubernetes Service in $NAMESPACE
# (default "default"): headtrackd, headtrackd.$NAMESPACE.svc, headtrackd.$NAMESPACE.svc.cluster.local,
# plus headtrackd (compose), localhost and 127.0.0.1. Refuses to overwrite an existing OUT_DIR/ca.crt.
#
# OUT_DIR is mode 0700; the files in it are 0644 (ca.key 0600) so that the container user (uid
# 10001) can read the ones docker compose bind-mounts. Then it prints the kubectl commands that
# turn the files into the Secrets deploy/k8s/deployment.yaml mounts.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/secrets}"
[ "$#" -gt 0 ] && shift
ns="${NAMESPACE:-default}"
days="${DAYS:-825}"
command -v openssl >/dev/null 2>&1 || { echo "gen-secrets: openssl is not installed (scripts/install-deps.sh)" >&2; exit 1; }
if [ -e "$out/ca.crt" ]; then
  echo "gen-secrets: $out/ca.crt exists; remove $out to start over" >&2
  exit 1
fi

names=("$@")
[ "${#names[@]}" -gt 0 ] || names=(headtrackd "headtrackd.$ns.svc" "headtrackd.$ns.svc.cluster.local" localhost)
san=""
for n in "${names[@]}"; do san="${san:+$san,}DNS:$n"; done
san="$san,IP:127.0.0.1"

mkdir -p "$out"
chmod 0700 "$out"
cat >"$out/openssl.cnf" <<EOF
[req]
distinguished_name = dn
prompt = no
[dn]
CN = headtrack
[ca]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign
subjectKeyIdentifier = hash
[server]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = serverAuth
subjectAltName = $san
[client]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = clientAuth
EOF

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
key "$out/ca.key"
openssl req -config "$out/openssl.cnf" -new -x509 -key "$out/ca.key" -subj "/CN=headtrack CA" \
  -extensions ca -days "$days" -out "$out/ca.crt"
for who in server client; do
  file=tls
  [ "$who" = client ] && file=client
  key "$out/$file.key"
  openssl req -config "$out/openssl.cnf" -new -key "$out/$file.key" -subj "/CN=headtrack $who" -out "$out/$file.csr"
  openssl x509 -req -in "$out/$file.csr" -CA "$out/ca.crt" -CAkey "$out/ca.key" -CAcreateserial \
    -extfile "$out/openssl.cnf" -extensions "$who" -days "$days" -out "$out/$file.crt" 2>/dev/null
  rm -f "$out/$file.csr"
done
rm -f "$out/ca.srl" "$out/openssl.cnf"
openssl rand -hex 32 >"$out/admin-token"
openssl rand -hex 32 >"$out/track-token"
chmod 0644 "$out"/*
chmod 0600 "$out/ca.key"

echo "gen-secrets: wrote $out (server names: ${san//,/ })"
cat <<EOF
Kubernetes (namespace $ns):
  kubectl -n $ns create secret generic headtrackd-tls --type=kubernetes.io/tls \\
    --from-file=tls.crt="$out/tls.crt" --from-file=tls.key="$out/tls.key" --from-file=ca.crt="$out/ca.crt"
  kubectl -n $ns create secret generic headtrackd-tokens \\
    --from-file=admin-token="$out/admin-token" --from-file=track-token="$out/track-token"
Clients get ca.crt (and client.crt/client.key for mutual TLS) and the token they need.
EOF
