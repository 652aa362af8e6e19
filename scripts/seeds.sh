#!/usr/bin/env bash
# Runs the paper experiment for several seeds and prints one table of the full method's figures per
# seed, with their mean: a single seed's movies can be kinder or harder than most.
# Usage: scripts/seeds.sh [FIRST [LAST]]   (default seeds 1 to 7)
# Environment: OUT_DIR (default out/seeds), HEADTRACK (default build/bin/headtrack), THREADS
# (default 2), CANDIDATES (default: the tracker's; `headtrack experiment --candidates`). Each
# seed's report stays in OUT_DIR/seedN/. Needs a build (scripts/build.sh).
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
first=${1:-1}
last=${2:-7}
out=${OUT_DIR:-$root/out/seeds}
bin=${HEADTRACK:-$root/build/bin/headtrack}
threads=${THREADS:-2}
extra=()
if [[ -n "${CANDIDATES:-}" ]]; then extra=(--candidates "$CANDIDATES"); fi

if [[ ! -x "$bin" ]]; then
  echo "seeds.sh: $bin not found; build first (bash scripts/build.sh)" >&2
  exit 1
fi
if ! [[ "$first" =~ ^[0-9]+$ && "$last" =~ ^[0-9]+$ ]] || ((first > last)); then
  echo "seeds.sh: give FIRST <= LAST as non-negative integers, got '$first' '$last'" >&2
  exit 2
fi
mkdir -p "$out"

# Run from the project root so that the experiment finds ../shared's head scan when it is there.
cd "$root"
for ((s = first; s <= last; s++)); do
  echo "seed $s of $first..$last" >&2
  if ! "$bin" experiment --preset paper --seed "$s" --threads "$threads" "${extra[@]}" --out "$out/seed$s" >"$out/seed$s.log" 2>&1; then
    echo "seeds.sh: seed $s failed; see $out/seed$s.log" >&2
    exit 1
  fi
done

python3 - "$out" "$first" "$last" <<'PY'
import json, sys

out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
cols = [("seen >=0.7", "seen/full_method", "success_70", 100), ("seen >=0.5", "seen/full_method", "success_50", 100),
        ("unseen >=0.7", "unseen/full_method", "success_70", 100), ("unseen >=0.5", "unseen/full_method", "success_50", 100),
        ("scan >=0.7", "scan_head/full_method", "success_70", 100),
        ("no-head windows seen", "seen/full_method", "false_window_rate", 100),
        ("no-head windows unseen", "unseen/full_method", "false_window_rate", 100),
        ("3D seen mm", "seen/full_method", "error_3d_mm_median", 1), ("3D unseen mm", "unseen/full_method", "error_3d_mm_median", 1),
        ("recovery unseen", "unseen/full_method", "recovery_frames_median", 1)]
# The same frames split by where the head lies: wholly inside the picture, or at its edge.
edge_cols = [("seen inside >=0.7", "seen/full_method", "success_70_inside", 100),
             ("seen edge >=0.7", "seen/full_method", "success_70_edge", 100),
             ("seen edge lost", "seen/full_method", "lost_rate_edge", 100),
             ("unseen inside >=0.7", "unseen/full_method", "success_70_inside", 100),
             ("unseen inside >=0.5", "unseen/full_method", "success_50_inside", 100),
             ("unseen edge >=0.7", "unseen/full_method", "success_70_edge", 100),
             ("unseen edge lost", "unseen/full_method", "lost_rate_edge", 100),
             ("unseen edge frames", "unseen/full_method", "edge_frames", 1)]
fmt = lambda v: "-" if v is None else f"{v:.1f}"

def table(cols):
    rows = []
    for s in range(first, last + 1):
        m = json.load(open(f"{out}/seed{s}/metrics.json"))
        rows.append([m[g][k] * f if g in m and k in m[g] else None for _, g, k, f in cols])
    print("| seed | " + " | ".join(c[0] for c in cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for s, r in zip(range(first, last + 1), rows):
        print(f"| {s} | " + " | ".join(fmt(v) for v in r) + " |")
    means = []
    for i in range(len(cols)):
        vals = [r[i] for r in rows if r[i] is not None]
        means.append(sum(vals) / len(vals) if vals else None)
    print("| mean | " + " | ".join(fmt(v) for v in means) + " |")

table(cols)
print()
table(edge_cols)
PY
