#!/usr/bin/env bash
# Three headtrackd replicas on loopback sharing one model repository, as Kubernetes runs them
# behind a headless Service. One mode per test:
#   spread  RoundRobinSpreadsThirtyStreamsOverThreeReplicas: 30 streams through the client library
#           given all three targets; each replica serves at least 20 % of the streams and frames.
#   model   AModelTrainedThroughOneReplicaIsServedByAllThree: a Train RPC on one replica publishes
#           a version that every replica serves within the poll interval.
#   drain   DrainingAReplicaMovesItsStreamsAndAnswersEveryFrameOnce: SIGTERM to one replica in the
#           middle of 30 client-library streams; its streams re-open on the others (the library's
#           reconnection) and every frame is answered exactly once. The streams hold before their
#           frame 70 until the SIGTERM has been sent, so every one is open and unfinished then
#           (without the hold, a loaded machine could let them all finish first).
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
MODE="${1:?usage: replicas_test.sh spread|model|drain}"
source "$SRC/tests/deploy/lib.sh"
need_cmd curl

POLL_MS=500
REPO="$WORK/repo"
seed_repository "$REPO"
for r in r1 r2 r3; do
  start_headtrackd "$r" --model-repository "$REPO" --data-root "$WORK/data" --poll-interval-ms "$POLL_MS" \
    --drain-timeout-s 5 --max-connection-age-ms 60000
done
TARGETS="$r1_GRPC,$r2_GRPC,$r3_GRPC"

# per_replica NAME [FILTER]: "r1=N r2=N r3=N" from each replica's scrape.
per_replica() {
  local out="" r addr
  for r in r1 r2 r3; do
    addr="${r}_METRICS"
    scrape "${!addr}" >"$WORK/$r.scrape" 2>/dev/null || { out+="$r=gone "; continue; }
    out+="$r=$(metric_sum "$WORK/$r.scrape" "$1" "${2:-}") "
  done
  echo "${out% }"
}
# at_least_share "r1=N r2=N r3=N" TOTAL PERCENT: every replica has at least PERCENT of TOTAL.
at_least_share() {
  local kv n
  for kv in $1; do
    n="${kv#*=}"
    [ $((n * 100)) -ge $(($2 * $3)) ] || return 1
  done
}

case "$MODE" in
  spread)
    STREAMS=30 FRAMES=40
    "$BIN/deploy_client_streams" "$TARGETS" --streams $STREAMS --frames $FRAMES >"$WORK/stream.out" ||
      { cat "$WORK/stream.out"; fail "not every frame was answered exactly once"; }
    cat "$WORK/stream.out"
    streams="$(per_replica headtrack_rpcs_total 'method="Track"')"
    frames="$(per_replica headtrack_frames_total)"
    echo "Track streams per replica: $streams (of $STREAMS)"
    echo "frames per replica:        $frames (of $((STREAMS * FRAMES)))"
    at_least_share "$streams" $STREAMS 20 || fail "a replica served fewer than 20 % of the streams: $streams"
    at_least_share "$frames" $((STREAMS * FRAMES)) 20 || fail "a replica served fewer than 20 % of the frames: $frames"
    echo "PASS"
    ;;

  model)
    seq_name="$(basename "$(ls -d "$WORK/data"/*/ | head -1)")"
    start_ms=$(($(date +%s%N) / 1000000))
    "$BIN/headtrack-probe" train "$r1_GRPC" --model-name fresh --sequence "$seq_name" >"$WORK/train.out" ||
      { cat "$WORK/train.out"; fail "training through r1 failed"; }
    trained_ms=$(($(date +%s%N) / 1000000))
    cat "$WORK/train.out"
    version="$(sed -n 's/.* version=\([0-9]*\).*/\1/p' "$WORK/train.out")"
    [ "$version" = 1 ] || fail "the first version of a new model should be 1, got '$version'"
    [ -f "$REPO/fresh/1/model.htm" ] || fail "r1 did not publish $REPO/fresh/1/model.htm"
    ls -a "$REPO/fresh" | grep -q '^\.tmp' && fail "a temporary publish directory was left behind"
    echo "training through r1 took $((trained_ms - start_ms)) ms"
    serves_fresh() { "$BIN/headtrack-probe" models "$1" | grep -q "^fresh latest=1 "; }
    # Poll all three together; a replica must pick the version up within one poll interval plus
    # 1 s for loading it and for these checks themselves.
    declare -A seen_after_ms=()
    deadline_ms=$((trained_ms + POLL_MS + 1000))
    while [ "${#seen_after_ms[@]}" -lt 3 ]; do
      for r in r1 r2 r3; do
        [ -n "${seen_after_ms[$r]:-}" ] && continue
        addr="${r}_GRPC"
        if serves_fresh "${!addr}"; then seen_after_ms[$r]=$(($(date +%s%N) / 1000000 - trained_ms)); fi
      done
      if [ "${#seen_after_ms[@]}" -lt 3 ] && [ $(($(date +%s%N) / 1000000)) -ge $deadline_ms ]; then
        fail "not every replica serves fresh:1 within ${POLL_MS} ms + 1 s: ${!seen_after_ms[*]} do"
      fi
    done
    for r in r1 r2 r3; do
      echo "$r serves fresh:1 ${seen_after_ms[$r]} ms after training finished (poll interval $POLL_MS ms)"
      addr="${r}_GRPC"
      # And really tracks with it.
      "$BIN/headtrack-probe" stream "${!addr}" --model-name fresh --frames 5 >/dev/null || fail "$r cannot track with fresh"
      metrics="${r}_METRICS"
      scrape "${!metrics}" >"$WORK/$r.scrape"
      grep -qE '^headtrack_model_version_info\{model="fresh",version="1"\} 1$' "$WORK/$r.scrape" ||
        fail "$r's headtrack_model_version_info has no fresh version 1"
    done
    echo "version info gauges: $(per_replica headtrack_model_version_info 'model="fresh"') (1 = serving)"
    echo "PASS"
    ;;

  drain)
    STREAMS=30 FRAMES=200
    expected=$((STREAMS * FRAMES))
    "$BIN/deploy_client_streams" "$TARGETS" --streams $STREAMS --frames $FRAMES --interval-ms 10 \
      --pause-after 70 >"$WORK/stream.out" 2>"$WORK/stream.err" &
    probe=$!
    STARTED_PIDS+=("$probe")
    wait_for 120 "every stream holding before its frame 70" grep -q '^midway' "$WORK/stream.out"
    before_active="$(per_replica headtrack_active_streams)"
    before_frames="$(per_replica headtrack_frames_total)"
    echo "at SIGTERM: active streams $before_active; frames so far $before_frames"
    r2_active="$(sed -n 's/.*r2=\([0-9]*\).*/\1/p' <<<"$before_active")"
    [ "${r2_active:-0}" -ge 1 ] || fail "r2 had no open stream to drain"
    kill -TERM "$r2_PID"
    kill -USR1 "$probe"  # the streams go on while r2 drains
    deadline=$((SECONDS + 30))
    while kill -0 "$r2_PID" 2>/dev/null; do
      [ "$SECONDS" -ge "$deadline" ] && fail "r2 did not stop within 30 s of SIGTERM"
      sleep 0.05
    done
    wait "$r2_PID" || fail "r2 exited with a failure status after SIGTERM"
    echo "r2 stopped: $(tail -2 "$WORK/r2.err" | tr '\n' ' ')"
    probe_status=0
    wait "$probe" || probe_status=$?
    cat "$WORK/stream.out"
    cat "$WORK/stream.err" >&2
    after_frames="$(per_replica headtrack_frames_total)"
    echo "after the run: frames per replica $after_frames (r2's last scrape before SIGTERM: $before_frames)"
    summary="$(grep '^streams=' "$WORK/stream.out")"
    field() { sed -n "s/.* $1=\([0-9]*\).*/\1/p" <<<" $summary"; }
    [ "$probe_status" -eq 0 ] || fail "the probe saw lost, duplicate or failed frames"
    [ "$(field answered_once)" = "$expected" ] || fail "answered exactly once: $(field answered_once) of $expected"
    [ "$(field duplicates)" = 0 ] || fail "duplicates: $(field duplicates)"
    [ "$(field missing)" = 0 ] || fail "missing: $(field missing)"
    [ "$(field streams_reconnected)" -ge "$r2_active" ] ||
      fail "only $(field streams_reconnected) streams re-opened, r2 had $r2_active open"
    survivors=$(( $(sed -n 's/.*r1=\([0-9]*\).*/\1/p' <<<"$after_frames") + $(sed -n 's/.*r3=\([0-9]*\).*/\1/p' <<<"$after_frames") ))
    echo "frames answered: r1+r3=$survivors, so r2 answered $((expected - survivors)) before it stopped"
    echo "PASS: $expected frames, each answered once; $(field streams_reconnected) streams moved off r2 ($r2_active were open on it)"
    ;;
  *)
    fail "unknown mode $MODE"
    ;;
esac
