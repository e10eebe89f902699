#!/usr/bin/env bash
# Re-record the replay fixtures in bags/: every cooperative scenario (coop-*) through the node graph
# (lockstep, inside a private network namespace), trimmed to the decision layers' inputs and answers
# (state, targets, encounters, obstacles, goal, pod_cmd, /clock). Run it after an intended change of
# the COLREGs or FCS-MPC decisions; `usv-cas replay bags/NAME` then reports IDENTICAL again.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${USV_CAS_IN_NETNS:-}" ]; then
  exec unshare -n env USV_CAS_IN_NETNS=1 bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
fi
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST MPLBACKEND=Agg
PY=.venv/bin/python
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
names=$("$PY" -c 'from usv_sim.scenario import bundled_scenarios; print(" ".join(n for n in bundled_scenarios() if n.startswith("coop-")))')
for name in $names; do
  echo "[bags] $name"
  "$PY" -m usv_bringup.cli launch "$name" --out "$tmp/$name" --headless --no-report > "$tmp/$name.log" 2>&1 \
    || { tail -n 30 "$tmp/$name.log" >&2; exit 1; }
  rm -rf "bags/$name"
  "$PY" -c 'import sys; from usv_bringup.replay import trim_bag; trim_bag(sys.argv[1], sys.argv[2])' \
    "$tmp/$name" "bags/$name"
  "$PY" -m usv_bringup.cli replay "bags/$name" | tail -n 1
done
du -sh bags/*/
