#!/usr/bin/env bash
# The node graph's figures (lockstep speed, state->pod_cmd latency) in a private network namespace.
# Usage: bash scripts/bench_graph.sh [SCENARIO] [--runs N]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${USV_CAS_IN_NETNS:-}" ]; then
  exec unshare -n env USV_CAS_IN_NETNS=1 bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST MPLBACKEND=Agg
exec .venv/bin/python scripts/bench_graph.py "$@"
