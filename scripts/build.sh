#!/usr/bin/env bash
# Configures and builds headtrack (Release) into build/. Binaries land in build/bin/.
# HEADTRACK_BUILD_LOCK (optional, a file): configure and build under `flock` on it, for a machine
# shared by several people building in the same tree.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc 2>/dev/null || echo 2)"
locked() {
  if [ -n "${HEADTRACK_BUILD_LOCK:-}" ]; then flock "$HEADTRACK_BUILD_LOCK" "$@"; else "$@"; fi
}
locked cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
locked cmake --build build -j"$jobs"
