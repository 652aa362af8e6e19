#!/usr/bin/env bash
# HealthProbeSaysServingOnlyOnceAModelServes: the container health check (headtrack-probe health)
# fails while headtrackd's repository is empty and passes once a model version is published.
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
source "$SRC/tests/deploy/lib.sh"

mkdir -p "$WORK/repo"
start_headtrackd srv --model-repository "$WORK/repo" --poll-interval-ms 200
if "$BIN/headtrack-probe" health "$srv_GRPC"; then fail "SERVING with an empty repository"; fi
if "$BIN/headtrack-probe" health "$srv_GRPC" --service headtrack.v1.HeadTracker; then
  fail "headtrack.v1.HeadTracker SERVING with an empty repository"
fi
seed_repository "$WORK/repo"
wait_for 30 "SERVING after the model is published" "$BIN/headtrack-probe" health "$srv_GRPC"
"$BIN/headtrack-probe" health "$srv_GRPC" --service headtrack.v1.HeadTracker || fail "the service is not SERVING"
"$BIN/headtrack-probe" models "$srv_GRPC"
kill -TERM "$srv_PID"
wait "$srv_PID" || fail "headtrackd did not exit cleanly on SIGTERM"
if "$BIN/headtrack-probe" health "$srv_GRPC" --timeout-ms 500; then fail "SERVING after shutdown"; fi
echo PASS
