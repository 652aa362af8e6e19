# Shared helpers of the deployment tests (sourced, not run). Every wait is a bounded poll on a
# condition; every process started here is stopped by its pid when the test exits.
#
# The caller sets SRC (source root) and BIN (the build's bin directory) before sourcing.

set -euo pipefail

WORK="$(mktemp -d "${TMPDIR:-/tmp}/headtrack-deploy-test.XXXXXX")"
STARTED_PIDS=()

cleanup() {
  local pid
  for pid in "${STARTED_PIDS[@]:-}"; do
    [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  done
  for pid in "${STARTED_PIDS[@]:-}"; do
    [ -n "$pid" ] && wait "$pid" 2>/dev/null || true
  done
  if [ "${KEEP_WORK:-0}" = 1 ]; then echo "work dir kept: $WORK"; else rm -rf "$WORK"; fi
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

# need_cmd CMD...: installs the project's dependencies (scripts/install-deps.sh) when a command
# is missing, then fails if it is still missing. Never skips.
need_cmd() {
  local missing=()
  local c
  for c in "$@"; do command -v "$c" >/dev/null 2>&1 || missing+=("$c"); done
  [ "${#missing[@]}" -eq 0 ] && return 0
  echo "missing ${missing[*]}: running scripts/install-deps.sh"
  bash "$SRC/scripts/install-deps.sh" || fail "scripts/install-deps.sh failed while installing ${missing[*]}"
  for c in "${missing[@]}"; do
    command -v "$c" >/dev/null 2>&1 || fail "$c is still missing after scripts/install-deps.sh"
  done
}

# wait_for SECONDS DESCRIPTION CMD...: polls CMD every 50 ms until it succeeds; fails at the deadline.
wait_for() {
  local seconds="$1" what="$2"
  shift 2
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    [ "$SECONDS" -ge "$deadline" ] && fail "timed out after ${seconds}s waiting for: $what"
    sleep 0.05
  done
}

# start_headtrackd NAME FLAGS...: starts headtrackd on loopback port 0 and waits for its ready line;
# then sets <NAME>_PID, <NAME>_GRPC and <NAME>_METRICS.
start_headtrackd() {
  local name="$1"
  shift
  local out="$WORK/$name.out"
  "$BIN/headtrackd" --grpc-address 127.0.0.1:0 --metrics-address 127.0.0.1:0 "$@" >"$out" 2>"$WORK/$name.err" &
  local pid=$!
  STARTED_PIDS+=("$pid")
  local deadline=$((SECONDS + 120))
  until grep -q '^headtrackd ready ' "$out"; do
    kill -0 "$pid" 2>/dev/null || { cat "$WORK/$name.err" >&2; fail "headtrackd $name exited before it was ready"; }
    [ "$SECONDS" -ge "$deadline" ] && fail "headtrackd $name was not ready within 120s"
    sleep 0.05
  done
  local line
  line="$(grep -m1 '^headtrackd ready ' "$out")"
  echo "$name: $line"
  local grpc metrics
  grpc="$(sed -n 's/.* grpc=\([^ ]*\).*/\1/p' <<<"$line")"
  metrics="$(sed -n 's/.* metrics=\([^ ]*\).*/\1/p' <<<"$line")"
  [ -n "$grpc" ] && [ -n "$metrics" ] || fail "cannot parse the ready line: $line"
  printf -v "${name}_PID" '%s' "$pid"
  printf -v "${name}_GRPC" '%s' "$grpc"
  printf -v "${name}_METRICS" '%s' "$metrics"
}

# scrape ADDR: the metrics text of one headtrackd.
scrape() {
  curl -fsS --max-time 5 "http://$1/metrics"
}

# metric_sum TEXT_FILE NAME [LABEL_FILTER]: sum of the samples of NAME (optionally only lines that
# contain LABEL_FILTER) in an exposition file.
metric_sum() {
  local file="$1" name="$2" filter="${3:-}"
  awk -v n="$name" -v f="$filter" '
    $0 !~ /^#/ {
      split($1, parts, "{");
      if (parts[1] == n && (f == "" || index($0, f) > 0)) s += $NF
    }
    END { printf "%d\n", s }' "$file"
}

# seed_repository DIR: simulates a few short sequences into $WORK/data and trains model "default"
# version 1 into DIR with the local CLI (a replica is only healthy once its repository holds a model).
seed_repository() {
  local repo="$1"
  mkdir -p "$WORK/data" "$repo/default/.seed-tmp"
  "$BIN/headtrack" simulate --out "$WORK/data" --preset quick --seed 7 >"$WORK/simulate.log" 2>&1 ||
    { cat "$WORK/simulate.log" >&2; fail "headtrack simulate failed"; }
  local seqs=()
  local d
  for d in "$WORK/data"/*/; do seqs+=("${d%/}"); done
  [ "${#seqs[@]}" -gt 0 ] || fail "headtrack simulate wrote no sequences"
  # Written to a hidden directory and renamed, so a polling server never reads half a file.
  "$BIN/headtrack" train --out "$repo/default/.seed-tmp/model.htm" --threads 2 "${seqs[@]}" >"$WORK/train.log" 2>&1 ||
    { cat "$WORK/train.log" >&2; fail "headtrack train failed"; }
  mv "$repo/default/.seed-tmp" "$repo/default/1"
}
