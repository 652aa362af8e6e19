#!/usr/bin/env bash
# EveryMetricInAlertsAndDashboardsExistsInARealScrape: every metric named in the alert rules, the
# Grafana dashboard, the prometheus-adapter rules and the HPA is present in a scrape of a real
# headtrackd that has tracked frames and run a (failing) training, so dashboards cannot rot.
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
source "$SRC/tests/deploy/lib.sh"
need_cmd curl node

mkdir -p "$WORK/data-root"
start_headtrackd srv --data-root "$WORK/data-root"
"$BIN/headtrack-probe" stream "$srv_GRPC" --streams 1 --frames 20 >/dev/null || fail "streaming frames failed"
# A training run on a sequence that does not exist: it fails, which fills the training metrics.
if "$BIN/headtrack-probe" train "$srv_GRPC" --model-name broken --sequence no-such-sequence >/dev/null 2>&1; then
  fail "training on a missing sequence succeeded"
fi
wait_for 10 "the failed training run to be counted" \
  bash -c "curl -fsS 'http://$srv_METRICS/metrics' | grep -q '^headtrack_training_runs_total{outcome=\"failed\"}'"
scrape "$srv_METRICS" >"$WORK/scrape.txt"
# Sample names present in the scrape.
grep -v '^#' "$WORK/scrape.txt" | sed 's/[{ ].*//' | sort -u >"$WORK/present.txt"

# Metric names in PromQL: identifiers that start with headtrack_ (recorded series excepted), plus
# the names produced by the recording rules, which must exist in the rules instead.
files=("$SRC/deploy/prometheus/alerts.yml" "$SRC/deploy/grafana/dashboards/headtrack.json"
       "$SRC/deploy/k8s/prometheus-adapter/values.yaml")
grep -ohE '\bheadtrack_[a-z_]+\b' "${files[@]}" | sort -u >"$WORK/referenced.txt"
[ -s "$WORK/referenced.txt" ] || fail "no metric names found in ${files[*]}"

missing=0
while read -r name; do
  # The HPA's metric name is produced by prometheus-adapter, not by headtrackd.
  [ "$name" = headtrack_frames_per_second ] && continue
  if grep -qx "$name" "$WORK/present.txt"; then
    echo "ok       $name"
  else
    echo "MISSING  $name"
    missing=$((missing + 1))
  fi
done <"$WORK/referenced.txt"
# The dashboard must parse as JSON (Grafana rejects it otherwise) and each panel must query something.
node -e '
  const d = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  if (!Array.isArray(d.panels) || d.panels.length === 0) { console.log("dashboard has no panels"); process.exitCode = 1; }
  for (const p of d.panels) {
    if (p.type === "row") continue;
    const exprs = (p.targets || []).map(t => t.expr).filter(Boolean);
    if (exprs.length === 0) { console.log("panel without a query: " + p.title); process.exitCode = 1; }
  }' "$SRC/deploy/grafana/dashboards/headtrack.json" || missing=$((missing + 1))
[ "$missing" -eq 0 ] || fail "$missing referenced metric(s) are not in a real scrape"
echo "PASS: $(wc -l <"$WORK/referenced.txt") referenced metric names, all present"
