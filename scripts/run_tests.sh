#!/usr/bin/env bash
# Run every test: pytest over src/*/test and tests/, inside a private network namespace so that no DDS
# traffic can leave the machine (DESIGN.md, network hygiene). pytest's "no tests collected" (exit 5) is
# a failure here, never a pass.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-42}
export PYTHONDONTWRITEBYTECODE=1
export MPLBACKEND=Agg
if [ -z "${USV_CAS_IN_NETNS:-}" ]; then
  if unshare -n true 2>/dev/null; then
    exec unshare -n env USV_CAS_IN_NETNS=1 bash -c 'ip link set lo up && exec "$0" "$@"' "$0" "$@"
  fi
  echo "[test] cannot create a private network namespace (unshare -n); refusing to run DDS tests" >&2
  exit 1
fi
set +e
.venv/bin/python -m pytest "$@"
status=$?
set -e
if [ "$status" -eq 5 ]; then
  echo "[test] pytest collected no tests: failing" >&2
  exit 1
fi
exit "$status"
