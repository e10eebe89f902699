#!/usr/bin/env bash
# `make demo`, the README's main job: the paper-dynamic scenario through the ROS 2 node graph (one process
# per node, lockstep sim time), headless, inside a private network namespace (DESIGN.md, network hygiene).
# Writes run.mcap (the recorder node's bag; the directory is the bag, with metadata.yaml), report.png,
# metrics.json and trajectory.csv into DIR (default runs/demo).
#
# Usage: bash scripts/demo.sh [DIR] [SCENARIO]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
OUT=${1:-runs/demo}
SCENARIO=${2:-paper-dynamic}
if [ -z "${USV_CAS_IN_NETNS:-}" ]; then
  if unshare -n true 2>/dev/null; then
    exec unshare -n env USV_CAS_IN_NETNS=1 bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$OUT" "$SCENARIO"
  fi
  echo "[demo] cannot create a private network namespace (unshare -n); refusing to start DDS" >&2
  exit 1
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST MPLBACKEND=Agg
# A previous demo's outputs are replaced (only a directory that looks like one, never anything else).
if [ -e "$OUT" ]; then
  if [ -d "$OUT" ] && { [ -f "$OUT/metrics.json" ] || [ -d "$OUT/.launch" ] || [ -z "$(ls -A "$OUT")" ]; }; then
    rm -rf "$OUT"
  else
    echo "[demo] $OUT exists and is not a previous run's output; choose another directory" >&2
    exit 2
  fi
fi
echo "[demo] $SCENARIO through the node graph -> $OUT"
.venv/bin/python -m usv_bringup.cli launch "$SCENARIO" --out "$OUT" --headless
.venv/bin/python - "$OUT" <<'PY'
import json, sys
from pathlib import Path
out = Path(sys.argv[1])
m = json.loads((out / "metrics.json").read_text())
g = m.get("graph", {})
print(f"[demo] collision {m['collision']}, reached goal {m['reached_goal']} ({m['time_to_goal_s']} s), "
      f"min clearance {m['min_clearance_m']['all']} m, compute median {m['compute_time_ms']['median']} ms; "
      f"graph {g.get('speed_ratio', 0):.1f}x real time")
for f in ("run.mcap", "metadata.yaml", "report.png", "metrics.json", "trajectory.csv"):
    print(f"[demo]   {out / f}  {(out / f).stat().st_size} bytes")
PY
