#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang, ASan and UBSan into build-fuzz/, then runs
# each for FUZZ_SECONDS (default 30) over a scratch copy of its committed corpus, so that a run never
# grows tests/fuzz/corpus/. Prints the executions of every target (libFuzzer's final
# stat::number_of_executed_units). Exits non-zero on any crash, sanitizer report, leak, timeout or
# out-of-memory; the input that caused it is kept under FUZZ_ARTIFACTS (default
# build-fuzz/fuzz-artifacts/<target>/) and its path printed. Once the bug is fixed, copy that input
# into tests/fuzz/corpus/<target>/ so that the normal test suite replays it.
#
# Environment: FUZZ_SECONDS (per target), FUZZ_TARGETS (names to run, default all: png_decoder biwi
# sequence_json labels_csv results_csv model frame_decoder track_session train_upload), FUZZ_ARTIFACTS,
# HEADTRACK_BUILD_LOCK (a file: configure and build under `flock` on it, for a shared machine).
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${FUZZ_SECONDS:-30}"
targets="${FUZZ_TARGETS:-png_decoder biwi sequence_json labels_csv results_csv model frame_decoder track_session train_upload}"
build_dir="build-fuzz"
artifacts="${FUZZ_ARTIFACTS:-$build_dir/fuzz-artifacts}"
jobs="$(nproc 2>/dev/null || echo 2)"

locked() {
  if [ -n "${HEADTRACK_BUILD_LOCK:-}" ]; then flock "$HEADTRACK_BUILD_LOCK" "$@"; else "$@"; fi
}

# -O1 keeps the targets fast while leaving asserts (and Eigen's bounds checks) on.
start=$SECONDS
locked env CXX=clang++ cmake -S . -B "$build_dir" -DHEADTRACK_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" >/dev/null
locked cmake --build "$build_dir" -j"$jobs" --target headtrack_fuzzers
echo "fuzz: built the targets in $((SECONDS - start)) s"

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
failed=()
for name in $targets; do
  binary="$build_dir/bin/fuzz_$name"
  corpus="tests/fuzz/corpus/$name"
  if [ ! -x "$binary" ] || [ ! -d "$corpus" ]; then
    echo "fuzz: no target or corpus named $name" >&2
    failed+=("$name")
    continue
  fi
  work="$scratch/$name"
  mkdir -p "$work/corpus" "$artifacts/$name"
  rm -f "$artifacts/$name"/*
  cp "$corpus"/* "$work/corpus/"
  log="$work/fuzz.log"
  rc=0
  # -timeout: one input taking longer than 10 s is a failure; -rss_limit_mb: so is 2 GB of memory.
  # The target's own scratch files go under the run's temporary directory.
  TMPDIR="$work" "$binary" "$work/corpus" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix="$artifacts/$name/" >"$log" 2>&1 || rc=$?
  execs="$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "$log" | tail -n 1)"
  found="$(find "$artifacts/$name" -type f | head -n 1)"
  if [ "$rc" -ne 0 ] || [ -n "$found" ]; then
    echo "fuzz: $name FAILED (exit $rc) after ${execs:-?} executions; the end of its log:" >&2
    tail -n 40 "$log" >&2
    if [ -n "$found" ]; then
      echo "fuzz: $name: the failing input is saved as $found" >&2
    fi
    failed+=("$name")
  else
    printf 'fuzz: %-14s %10s executions in %s s, no failure\n' "$name" "${execs:-?}" "$seconds"
  fi
done

if [ "${#failed[@]}" -ne 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: every target ran ${seconds} s without a failure"
