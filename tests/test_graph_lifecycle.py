"""
The launcher's life cycle: Ctrl-C ends every node cleanly and still writes the outputs; a node that dies
makes the launch fail loudly, naming the node; log lines carry the node's name; a node whose teardown hangs
ends itself.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from graph_support import graph_for, next_domain_id, require_private_network, wait_sim_time

from usv_ros.node import TEARDOWN_TIMEOUT_S

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_ctrl_c_ends_every_node_and_writes_the_outputs(tmp_path: Path) -> None:
    require_private_network()
    out = tmp_path / "run"
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id()), PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "usv_bringup.cli", "launch", "coop-head-on", "--out", str(out), "--headless",
           "--no-report"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    assert proc.stdout is not None
    lines = []
    t0 = time.monotonic()
    for line in proc.stdout:
        lines.append(line.rstrip("\n"))
        if line.startswith("[sim]") and "t = 20 s" in line:
            break
        assert time.monotonic() - t0 < 120.0, "\n".join(lines[-20:])
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: the whole process group
    rest, _ = proc.communicate(timeout=60.0)
    lines += rest.splitlines()
    assert proc.returncode == 130, "\n".join(lines[-30:])
    assert all(line.startswith(("[", "usv-cas")) for line in lines if line.strip())
    summary = json.loads((out / ".launch" / "sim_log.json").read_text())
    assert summary["end_reason"] == "interrupted"
    for name in ("trajectory.csv", "metrics.json", "run.mcap", "metadata.yaml"):
        assert (out / name).is_file(), name
    # Every node is gone.
    ps = subprocess.run(["pgrep", "-f", f"__ns:=/usv.*{out}"], capture_output=True, text=True)
    assert ps.stdout.strip() == ""


def test_a_dying_node_fails_the_launch_and_is_named(tmp_path: Path) -> None:
    require_private_network()
    from usv_bringup.launcher import GraphLauncher, LaunchError

    graph = graph_for("coop-head-on", {"sim": {"progress_period_s": 1.0}})
    with open(tmp_path / "log.txt", "w") as log:
        launcher = GraphLauncher(graph, tmp_path, stream=log, env={"ROS_DOMAIN_ID": str(next_domain_id())})

        def crash(launcher: GraphLauncher) -> None:
            wait_sim_time(launcher, 5.0)
            os.kill(launcher.pid("tv/colregs"), signal.SIGKILL)  # not through kill(): unexpected

        with pytest.raises(LaunchError, match=r"node tv/colregs died \(exit status -9\)"):
            launcher.run(timeout_s=120.0, on_started=crash)
    codes = {label: n.process.returncode for label, n in launcher.nodes.items()}
    assert all(code is not None for code in codes.values()), codes
    text = (tmp_path / "log.txt").read_text()
    assert "[usv/fcsmpc] " in text and "[sim] " in text


_HANGING_TEARDOWN = """
import sys, time
import rclpy.task
from rclpy.node import Node
from usv_ros.node import run_node

class Done(Node):
    def __init__(self):
        super().__init__("hangs_in_teardown")
        self.finished = rclpy.task.Future()
        self.finished.set_result(None)

    def summary(self):
        return "work done"

    def destroy_node(self):  # stands in for a DDS teardown that never returns
        time.sleep(120.0)

sys.exit(run_node(Done))
"""


def test_a_teardown_that_hangs_ends_the_node_after_the_timeout_with_its_stacks() -> None:
    require_private_network()
    env = dict(os.environ, ROS_DOMAIN_ID=str(next_domain_id()))
    t0 = time.monotonic()
    result = subprocess.run([sys.executable, "-c", _HANGING_TEARDOWN], env=env, capture_output=True,
                            text=True, timeout=60.0)
    elapsed = time.monotonic() - t0
    assert result.returncode == 1, result.stdout + result.stderr
    assert "work done" in result.stdout  # the summary came first
    assert "Timeout" in result.stderr and "destroy_node" in result.stderr, result.stderr
    assert TEARDOWN_TIMEOUT_S <= elapsed < TEARDOWN_TIMEOUT_S + 20.0
