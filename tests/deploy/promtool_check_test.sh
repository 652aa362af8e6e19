#!/usr/bin/env bash
# ShippedPrometheusConfigAndRulesPassPromtool: promtool accepts the shipped Prometheus config and
# rule files, and the rules embedded in the Kubernetes PrometheusRule are the same as alerts.yml.
# (The Grafana dashboard is checked against a real scrape by referenced_metrics_test.sh.)
SRC="${HEADTRACK_SOURCE_DIR:?}"
BIN="${HEADTRACK_BIN_DIR:?}"
source "$SRC/tests/deploy/lib.sh"
need_cmd promtool

promtool check config "$SRC/deploy/prometheus/prometheus.yml" || fail "promtool check config"
promtool check rules "$SRC/deploy/prometheus/alerts.yml" || fail "promtool check rules"

# The PrometheusRule's spec is alerts.yml indented under "spec:"; take it back out and compare.
rule="$SRC/deploy/k8s/prometheusrule.yaml"
sed -n '/^spec:$/,$p' "$rule" | tail -n +2 | sed 's/^  //' >"$WORK/from-k8s.yml"
grep -v '^#' "$SRC/deploy/prometheus/alerts.yml" >"$WORK/alerts.yml"
diff -u "$WORK/alerts.yml" "$WORK/from-k8s.yml" ||
  fail "deploy/k8s/prometheusrule.yaml drifted from deploy/prometheus/alerts.yml (regenerate it, see deploy/README.md)"
promtool check rules "$WORK/from-k8s.yml" || fail "promtool check rules on the PrometheusRule's groups"

echo PASS
