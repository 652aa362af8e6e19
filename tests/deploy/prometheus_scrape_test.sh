#!/usr/bin/env bash
# PrometheusScrapesTheFrameCounterIncreaseExactly: a real Prometheus, configured from the shipped
# deploy/prometheus/prometheus.yml, scrapes a real headtrackd every second. After a known number of
# frames, its HTTP API must show the target up, the frame counter grown by exactly that number,
# and a p99 from the latency histogram.
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
source "$SRC/tests/deploy/lib.sh"
need_cmd prometheus promtool curl

FRAMES=240

start_headtrackd srv

# The shipped config with the target replaced and a 1 s scrape and evaluation interval.
mkdir -p "$WORK/prom"
cp "$SRC/deploy/prometheus/alerts.yml" "$WORK/prom/alerts.yml"
sed -e "s/headtrackd:9464/$srv_METRICS/" -e 's/scrape_interval: .*/scrape_interval: 1s/' \
    -e 's/evaluation_interval: .*/evaluation_interval: 1s/' \
    "$SRC/deploy/prometheus/prometheus.yml" >"$WORK/prom/prometheus.yml"
grep -q "$srv_METRICS" "$WORK/prom/prometheus.yml" || fail "the shipped prometheus.yml has no headtrackd:9464 target to replace"
promtool check config "$WORK/prom/prometheus.yml" >/dev/null || fail "the derived config does not pass promtool"

# Prometheus cannot report a port it picked, so try free-looking ports until one binds.
PROM=""
for attempt in 1 2 3 4 5 6 7 8; do
  port=$((20000 + RANDOM % 40000))
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then continue; fi  # something listens
  prometheus --config.file="$WORK/prom/prometheus.yml" --storage.tsdb.path="$WORK/prom/data" \
    --web.listen-address="127.0.0.1:$port" >"$WORK/prom/log" 2>&1 &
  ppid=$!
  STARTED_PIDS+=("$ppid")
  deadline=$((SECONDS + 30))
  while kill -0 "$ppid" 2>/dev/null && [ "$SECONDS" -lt "$deadline" ]; do
    if curl -fsS --max-time 2 "http://127.0.0.1:$port/-/ready" >/dev/null 2>&1; then PROM="127.0.0.1:$port"; break; fi
    sleep 0.05
  done
  [ -n "$PROM" ] && break
  kill "$ppid" 2>/dev/null || true
done
[ -n "$PROM" ] || { tail -20 "$WORK/prom/log" >&2; fail "prometheus did not start"; }
echo "prometheus at $PROM scraping headtrackd metrics at $srv_METRICS"

# query EXPR [TIME]: the raw JSON answer of an instant query.
query() {
  local args=(--data-urlencode "query=$1")
  [ -n "${2:-}" ] && args+=(--data-urlencode "time=$2")
  curl -fsS --max-time 5 "${args[@]}" "http://$PROM/api/v1/query"
}
# scalar_of JSON: the value of the first sample ("" when the result is empty).
scalar_of() {
  sed -n 's/.*"value":\[[0-9.]*,"\([^"]*\)"\].*/\1/p' <<<"$1" | head -1
}
value_is() {  # value_is EXPR WANT
  [ "$(scalar_of "$(query "$1")")" = "$2" ]
}

wait_for 30 "target up" value_is 'up{job="headtrackd"}' 1
UP="$(query 'up{job="headtrackd"}')"

# The baseline: a scrape that Prometheus holds, taken before any frame is sent.
BASE_EXPR='sum(headtrack_frames_total)'
wait_for 30 "a first scrape of the frame counter" value_is "$BASE_EXPR" 0
T0="$(date +%s.%N)"

"$BIN/headtrack-probe" stream "$srv_GRPC" --streams 2 --frames $((FRAMES / 2)) >"$WORK/stream.out" ||
  { cat "$WORK/stream.out"; fail "the probe's frames were not all answered exactly once"; }
cat "$WORK/stream.out"
direct="$(scrape "$srv_METRICS" >"$WORK/direct.txt" && metric_sum "$WORK/direct.txt" headtrack_frames_total)"
echo "headtrackd itself counts $direct frames"
[ "$direct" = "$FRAMES" ] || fail "headtrackd counted $direct frames, $FRAMES were sent"

INCREASE_EXPR="sum(headtrack_frames_total) - sum(headtrack_frames_total @ $T0)"
deadline=$((SECONDS + 30))
while :; do
  got="$(scalar_of "$(query "$INCREASE_EXPR")")"
  [ "$got" = "$FRAMES" ] && break
  [ "$SECONDS" -ge "$deadline" ] && fail "Prometheus shows an increase of '$got' frames, want $FRAMES"
  sleep 0.1
done
P99_EXPR='histogram_quantile(0.99, sum by (le) (rate(headtrack_frame_latency_seconds_bucket{stage="total"}[1m])))'
P99_STAGES_EXPR='histogram_quantile(0.99, sum by (le, stage) (rate(headtrack_frame_latency_seconds_bucket[1m])))'
RATE_EXPR='sum by (status) (increase(headtrack_frames_total[1m]))'
p99_json="$(query "$P99_EXPR")"
p99="$(scalar_of "$p99_json")"

echo "--- Prometheus HTTP API answers"
echo "query: up{job=\"headtrackd\"}"; echo "  $UP"
echo "query: $INCREASE_EXPR"; echo "  $(query "$INCREASE_EXPR")"
echo "query: $P99_EXPR"; echo "  $p99_json"
echo "query: $P99_STAGES_EXPR"; echo "  $(query "$P99_STAGES_EXPR")"
echo "query (extrapolated, for comparison): $RATE_EXPR"; echo "  $(query "$RATE_EXPR")"
echo "---"

[[ "$p99" =~ ^[0-9]+(\.[0-9]+)?(e[-+]?[0-9]+)?$ ]] || fail "p99 is not a number: '$p99'"
awk -v p="$p99" 'BEGIN { exit !(p > 0 && p <= 0.1) }' || fail "p99 $p99 s is outside the histogram's (0, 0.1] s"
echo "PASS: up=1, increase=$FRAMES frames (sent $FRAMES), p99(total)=$p99 s"
