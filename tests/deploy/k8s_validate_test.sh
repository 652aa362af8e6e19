#!/usr/bin/env bash
# KubernetesManifestsValidateStrictlyAgainstTheirSchemas: deploy/k8s validates against the pinned
# Kubernetes and Prometheus Operator schemas (npm ci from package-lock.json), and the validator
# rejects a copy with one misspelt field and a copy with a wrongly typed one.
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
source "$SRC/tests/deploy/lib.sh"
need_cmd node npm

export HEADTRACK_K8S_VALIDATE_DIR="$WORK/validator"
bash "$SRC/scripts/validate-k8s.sh" "$SRC/deploy/k8s" || fail "deploy/k8s does not validate"

mkdir -p "$WORK/misspelt" "$WORK/mistyped"
cp "$SRC"/deploy/k8s/*.yaml "$WORK/misspelt/"
cp "$SRC"/deploy/k8s/*.yaml "$WORK/mistyped/"
sed -i 's/^\( *\)appProtocol: grpc$/\1appProtcol: grpc/' "$WORK/misspelt/service.yaml"
grep -q appProtcol "$WORK/misspelt/service.yaml" || fail "could not plant the misspelt field"
sed -i 's/^\( *\)terminationGracePeriodSeconds: 30$/\1terminationGracePeriodSeconds: thirty/' "$WORK/mistyped/deployment.yaml"
grep -q 'terminationGracePeriodSeconds: thirty' "$WORK/mistyped/deployment.yaml" || fail "could not plant the mistyped field"

if node "$WORK/validator/validate.mjs" "$WORK/misspelt" >"$WORK/misspelt.out"; then
  cat "$WORK/misspelt.out"; fail "a misspelt field (appProtcol) was accepted"
fi
grep 'INVALID' "$WORK/misspelt.out"
grep -q 'unknown field spec.ports\[0\].appProtcol' "$WORK/misspelt.out" || fail "the misspelt field was not named"
if node "$WORK/validator/validate.mjs" "$WORK/mistyped" >"$WORK/mistyped.out"; then
  cat "$WORK/mistyped.out"; fail "a string terminationGracePeriodSeconds was accepted"
fi
grep 'INVALID' "$WORK/mistyped.out"
echo PASS
