#!/usr/bin/env bash
# Validates the Kubernetes manifests offline against the Kubernetes and Prometheus Operator
# schemas, rejecting unknown fields (deploy/k8s-validate/validate.mjs says how).
#   scripts/validate-k8s.sh [MANIFEST_DIR...]      (default: deploy/k8s)
# Installs the pinned validator packages with `npm ci` (deploy/k8s-validate/package-lock.json)
# into HEADTRACK_K8S_VALIDATE_DIR, or a temporary directory that is removed afterwards.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
dirs=("$@")
[ "${#dirs[@]}" -gt 0 ] || dirs=("$src/deploy/k8s")
for c in node npm; do
  command -v "$c" >/dev/null 2>&1 || { echo "validate-k8s: $c is not installed" >&2; exit 1; }
done

work="${HEADTRACK_K8S_VALIDATE_DIR:-}"
if [ -z "$work" ]; then
  work="$(mktemp -d "${TMPDIR:-/tmp}/headtrack-k8s-validate.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
cp "$src/deploy/k8s-validate/package.json" "$src/deploy/k8s-validate/package-lock.json" \
   "$src/deploy/k8s-validate/validate.mjs" "$work/"
(cd "$work" && npm ci --no-audit --no-fund --loglevel=error)
node "$work/validate.mjs" "${dirs[@]}"
