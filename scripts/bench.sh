#!/usr/bin/env bash
# Builds the core benchmarks in Release and runs them with repetitions, writing Google Benchmark
# JSON (medians and the other aggregates) and a scaling plot to tests/bench/results/.
# Usage: scripts/bench.sh [extra benchmark flags]
# Environment: BUILD_DIR (default build-bench), OUT_DIR (default tests/bench/results),
# REPETITIONS (default 5), TRAIN_REPETITIONS (default 3), SKIP_TRAIN=1 to leave training out,
# FILTER (regex of the non-training benchmarks, default all of them).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build-bench}
out=${OUT_DIR:-$root/tests/bench/results}
reps=${REPETITIONS:-5}
train_reps=${TRAIN_REPETITIONS:-3}
filter=${FILTER:-BM_(Signature|LinearScan|MatchIndex|AlignPatch|Interpolation|Track|Memory)}
mkdir -p "$out"

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHEADTRACK_BUILD_SERVICE=OFF >/dev/null
cmake --build "$build" -j2 --target headtrack_core_bench
bench="$build/bin/headtrack_core_bench"

# The machine is shared: record the load next to the numbers.
echo "core start: $(uptime)" >"$out/load.txt"
"$bench" --benchmark_filter="$filter" --benchmark_repetitions="$reps" \
  --benchmark_report_aggregates_only=true --benchmark_out="$out/core.json" --benchmark_out_format=json "$@"
echo "core end: $(uptime)" >>"$out/load.txt"
if [[ "${SKIP_TRAIN:-0}" != 1 ]]; then
  echo "train start: $(uptime)" >>"$out/load.txt"
  "$bench" --benchmark_filter='BM_Train' --benchmark_repetitions="$train_reps" \
    --benchmark_report_aggregates_only=true --benchmark_out="$out/train.json" --benchmark_out_format=json "$@"
  echo "train end: $(uptime)" >>"$out/load.txt"
fi

# Keep only the program's name: the JSON is committed, the build path is this machine's.
for f in "$out"/core.json "$out"/train.json; do
  [[ -f "$f" ]] && sed -i -E 's#"executable": "[^"]*/#"executable": "#' "$f"
done

# Scaling plot: median real time against representatives, log-log, standard library only.
python3 - "$out/core.json" "$out/scaling.svg" <<'PY'
import json, math, re, sys

data = json.load(open(sys.argv[1]))["benchmarks"]
series = {"BM_LinearScan": ("linear scan (MatchLinear)", "#c0392b"),
          "BM_MatchIndex": ("MatchIndex, window term", "#2471a3"),
          "BM_MatchIndexNoWindow": ("MatchIndex, no window term", "#7fb3d5"),
          "BM_Track": ("whole Track (linear scan)", "#444444")}
points = {k: [] for k in series}
for b in data:
    if b.get("aggregate_name") != "median":
        continue
    m = re.match(r"(BM_\w+)/reps:(\d+)_median$", b["name"])
    if not m or m.group(1) not in series:
        continue
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    points[m.group(1)].append((int(m.group(2)), b["real_time"] * scale))
W, H, L, R, T, B = 720, 460, 70, 230, 30, 50
xs = [x for p in points.values() for x, _ in p] or [1, 10]
ys = [y for p in points.values() for _, y in p] or [1, 10]
x0, x1 = math.log10(min(xs)) - 0.05, math.log10(max(xs)) + 0.05
y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
px = lambda x: L + (math.log10(x) - x0) / (x1 - x0) * (W - L - R)
py = lambda y: H - B - (math.log10(y) - y0) / (y1 - y0) * (H - T - B)
s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
     f'<rect width="{W}" height="{H}" fill="white"/>',
     f'<text x="{L}" y="18" font-size="14">Median time per call against representatives (log-log)</text>']
for e in range(int(y0), int(y1) + 1):
    y = py(10 ** e)
    s.append(f'<line x1="{L}" y1="{y:.1f}" x2="{W - R}" y2="{y:.1f}" stroke="#ddd"/>')
    s.append(f'<text x="{L - 8}" y="{y + 4:.1f}" text-anchor="end">{10 ** e:g} µs</text>')
for x in sorted(set(xs)):
    s.append(f'<line x1="{px(x):.1f}" y1="{T}" x2="{px(x):.1f}" y2="{H - B}" stroke="#eee"/>')
    s.append(f'<text x="{px(x):.1f}" y="{H - B + 16}" text-anchor="middle">{x:,}</text>')
s.append(f'<text x="{(L + W - R) / 2}" y="{H - 10}" text-anchor="middle">representatives</text>')
for i, (k, (label, colour)) in enumerate(series.items()):
    p = sorted(points[k])
    if p:
        s.append('<polyline fill="none" stroke="%s" stroke-width="2" points="%s"/>' %
                 (colour, " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in p)))
        s += [f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{colour}"/>' for x, y in p]
    ly = T + 20 + 20 * i
    s.append(f'<line x1="{W - R + 15}" y1="{ly}" x2="{W - R + 40}" y2="{ly}" stroke="{colour}" stroke-width="2"/>')
    s.append(f'<text x="{W - R + 45}" y="{ly + 4}">{label}</text>')
s.append("</svg>")
open(sys.argv[2], "w").write("\n".join(s) + "\n")
PY
echo "wrote $out/core.json, $out/scaling.svg"
