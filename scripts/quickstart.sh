#!/usr/bin/env bash
# The main job on the embedded default, from a fresh Debian 12 machine: install the packages,
# build, run the paper's experiment on simulated time-of-flight movies and print its table, then
# start headtrackd with its embedded default model, stream a simulated movie through the client
# library, print throughput, latency and accuracy, and stop the server cleanly.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out="${HEADTRACK_OUT:-out}"
mkdir -p "$out"
echo
echo "== the paper's experiment (simulated), report in $out/experiment/report.md"
build/bin/headtrack experiment --preset paper --out "$out/experiment"
if [ -x build/bin/headtrackd ] && [ -f scripts/service-demo.sh ]; then
  echo
  echo "== the service: headtrackd with its embedded default model, streamed through the client library"
  bash scripts/service-demo.sh "$out/service"
fi
