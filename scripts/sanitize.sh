#!/usr/bin/env bash
# Builds headtrack with clang's sanitizers and runs the tests under them:
#   asan  build-asan/: AddressSanitizer (with LeakSanitizer) + UndefinedBehaviorSanitizer, every
#         ctest test (core, service, fuzz corpus replays, deploy).
#   tsan  build-tsan/: ThreadSanitizer, the server and client tests (tests/service/, the soak
#         test included).
# Any sanitizer report fails its test, so the script exits non-zero unless both runs are clean.
#
# Environment: SANITIZE_STAGES (default "asan tsan"), HEADTRACK_BUILD_LOCK (a file: configure and
# build under `flock` on it, for a shared machine).
set -euo pipefail
cd "$(dirname "$0")/.."

stages="${SANITIZE_STAGES:-asan tsan}"
jobs="$(nproc 2>/dev/null || echo 2)"
root="$(pwd)"

locked() {
  if [ -n "${HEADTRACK_BUILD_LOCK:-}" ]; then flock "$HEADTRACK_BUILD_LOCK" "$@"; else "$@"; fi
}

# configure <dir> <compile flags> [<link flags>] [<debug info flag>]: -O1 keeps the tests fast
# enough while leaving asserts on; line tables are enough for the reports' file:line.
configure() {
  locked env CXX=clang++ cmake -S . -B "$1" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 ${4:--gline-tables-only}" \
    -DCMAKE_CXX_FLAGS="$2" -DCMAKE_EXE_LINKER_FLAGS="${3:-$2}" >/dev/null
}

for stage in $stages; do
  start=$SECONDS
  case "$stage" in
    asan)
      configure build-asan "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
      locked cmake --build build-asan -j"$jobs"
      echo "sanitize: asan build took $((SECONDS - start)) s"
      start=$SECONDS
      # A 16 MB quarantine of freed memory (default 256 MB) still catches use after free, and keeps
      # the soak test's RSS flat enough for its check. FaultsTest.*MemoryBounded is left out: it
      # bounds the server's RSS per stalled stream to a few MB, which ASan's redzones and shadow
      # memory exceed by design (the normal build runs it).
      ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:quarantine_size_mb=16" \
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
        ctest --test-dir build-asan --output-on-failure -j"$jobs" -E 'MemoryBounded$'
      echo "sanitize: asan tests took $((SECONDS - start)) s"
      ;;
    tsan)
      # Debian's Abseil is not instrumented: tests/sanitizers/tsan_absl_sync.cc tells TSan about its
      # locks. It is linked into every executable of this build (so headtrackd and headtrack, run by
      # the tests as subprocesses, have it too), ahead of libabsl, and built with -fsanitize=thread
      # so that ignore_noninstrumented_modules below does not skip it.
      mkdir -p build-tsan
      # It uses absl::Condition itself, so it links libabsl_synchronization (which it also interposes:
      # it comes first on every link line, and finds the real functions with dlsym(RTLD_NEXT)).
      clang++ -std=c++17 -O1 -fsanitize=thread -shared -fPIC -o build-tsan/libtsan_absl_sync.so \
        tests/sanitizers/tsan_absl_sync.cc -labsl_synchronization -ldl
      # Full debug information: inlined gRPC frames then carry their qualified names, which the
      # suppressions match.
      configure build-tsan "-fsanitize=thread -fno-omit-frame-pointer" \
        "-fsanitize=thread $root/build-tsan/libtsan_absl_sync.so" -g
      locked cmake --build build-tsan -j"$jobs" --target service_tests soak_tests
      echo "sanitize: tsan build took $((SECONDS - start)) s"
      start=$SECONDS
      # Only the tests of tests/service/ (ctest in that build subdirectory). ignore_noninstrumented_modules:
      # no reports from the memcpy, free and friends that uninstrumented gRPC, Abseil and Protobuf call
      # on their own data; tests/sanitizers/tsan.supp lists the rest, each with its reason.
      # The soak test runs for 30 s here (HEADTRACK_SOAK_SECONDS; its full two minutes run in the
      # normal build): long enough for every kind of event it injects, several times over.
      # FaultsTest.*MemoryBounded is left out as under ASan: TSan's shadow memory multiplies RSS.
      TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$root/tests/sanitizers/tsan.supp" \
        HEADTRACK_SOAK_SECONDS="${HEADTRACK_SOAK_SECONDS:-30}" \
        ctest --test-dir build-tsan/tests/service --output-on-failure -j"$jobs" -E 'MemoryBounded$'
      echo "sanitize: tsan tests took $((SECONDS - start)) s"
      ;;
    *)
      echo "sanitize: unknown stage '$stage' (asan or tsan)" >&2
      exit 2
      ;;
  esac
done
echo "sanitize: clean: $stages"
