#!/usr/bin/env bash
# Installs what the tests need, builds, and runs the whole test suite through CTest; then the same
# tests under ASan+UBSan and the server and client tests under TSan (scripts/sanitize.sh), and every
# fuzz target for FUZZ_SECONDS (scripts/fuzz.sh). Prints how long each stage took.
set -euo pipefail
cd "$(dirname "$0")/.."

stage_start=$SECONDS
stage_done() { echo "test.sh: $1 took $((SECONDS - stage_start)) s"; stage_start=$SECONDS; }

bash scripts/install-deps.sh
stage_done "install-deps"
bash scripts/build.sh
stage_done "build"
jobs="$(nproc 2>/dev/null || echo 2)"
ctest --test-dir build --output-on-failure -j"$jobs"
stage_done "ctest"
SANITIZE_STAGES="${SANITIZE_STAGES:-asan tsan}" bash scripts/sanitize.sh
stage_done "sanitize.sh (${SANITIZE_STAGES:-asan tsan})"
bash scripts/fuzz.sh
stage_done "fuzz.sh"
