#!/usr/bin/env bash
# The service end to end: start headtrackd with its embedded default model, stream a simulated
# movie through the client library, print throughput, latency and accuracy, stop the server.
# Usage: scripts/service-demo.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/service}"
bin=build/bin
rm -rf "$out"
mkdir -p "$out"

"$bin/headtrackd" --grpc-address 127.0.0.1:0 --metrics-address 127.0.0.1:0 >"$out/headtrackd.log" 2>&1 &
pid=$!
trap 'kill -TERM "$pid" 2>/dev/null || true' EXIT
ready=""
for _ in $(seq 1 600); do  # at most 60 s for the embedded model to train
  if ready=$(grep -m1 '^headtrackd ready' "$out/headtrackd.log" 2>/dev/null); then break; fi
  if ! kill -0 "$pid" 2>/dev/null; then cat "$out/headtrackd.log"; echo "headtrackd exited early" >&2; exit 1; fi
  sleep 0.1
done
[ -n "$ready" ] || { echo "headtrackd did not become ready" >&2; exit 1; }
echo "$ready"
grpc=$(sed -n 's/.*grpc=\([^ ]*\).*/\1/p' <<<"$ready")
metrics=$(sed -n 's/.*metrics=\([^ ]*\).*/\1/p' <<<"$ready")

# A movie of a person the default model never saw, written as a headtrack-sequence.
"$bin/headtrack" simulate --preset paper --sequences 7 --out "$out/sim" >/dev/null
seq_dir=$(ls -d "$out"/sim/*_s07 | head -1)
echo
echo "== streaming $(basename "$seq_dir") through the client library"
"$bin/headtrack" track --server "$grpc" --out "$out/results.csv" "$seq_dir"
"$bin/headtrack" eval --results "$out/results.csv" --truth "$seq_dir"
echo
echo "== load: 4 streams, unpaced, against the Echo baseline in the same server"
"$bin/headtrack" bench --server "$grpc" --streams 4 --seconds 3 --server-pid "$pid"
echo
echo "== metrics (a few lines of http://$metrics/metrics)"
curl -s "http://$metrics/metrics" | grep -E '^headtrack_(frames_total|active_streams|model_version_info)' | head -8 || true
echo
kill -TERM "$pid"
trap - EXIT
if wait "$pid"; then echo "headtrackd stopped cleanly"; else echo "headtrackd exited with $?" >&2; exit 1; fi
