"""Closed-loop tests: a short scenario end to end, determinism, outputs and the usv-cas CLI."""
from __future__ import annotations

import csv
import itertools
import json
from pathlib import Path

import pytest

from usv_bringup.cli import main as usv_cas
from usv_sim.loop import run_scenario
from usv_sim.outputs import TRAJECTORY_HEADER, compute_metrics, write_trajectory
from usv_sim.scenario import parse_scenario

SHORT = """\
schema: usv-scenario/1
name: short
description: A short open-water run for the tests (not from the paper, which does not publish maps).
duration_s: 80.0
own_ship:
  id: OV
  position: {east: 0.0, north: 0.0}
  course_deg: 90.0
  speed_mps: 5.0
  goal: {east: 300.0, north: 0.0, radius_m: 20.0}
vessels:
  - {id: DO1, position: {east: 150.0, north: 400.0}, course_deg: 0.0, speed_mps: 6.0}
static_obstacles:
  - {type: circle, id: rock, east: 150.0, north: -300.0, radius_m: 30.0}
target_reports: ais
seed: 4
"""


@pytest.fixture(scope="module")
def short_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("scn") / "short.yaml"
    path.write_text(SHORT)
    return path


def test_short_scenario_reaches_its_goal_without_collision():
    log = run_scenario(parse_scenario(SHORT, "short.yaml"))
    metrics = compute_metrics(log)
    assert log.reached_goal and not metrics["collision"]
    assert 20.0 < metrics["time_to_goal_s"] < 80.0  # 300 m from 5 m/s
    assert metrics["min_clearance_m"]["static"] > 250.0
    assert len(log.decisions["OV"]) == int(log.time_to_goal_s) + 1  # one decision a second from t = 0
    rows = metrics["table"]
    assert rows["speed_mps"]["max"] <= 11.2 and rows["thruster_speed_rpm"]["max"] <= 4000.0
    assert -30.0 <= rows["propulsion_angle_deg"]["min"] <= rows["propulsion_angle_deg"]["max"] <= 30.0
    assert rows["distance_m"]["max"] <= 200.0


ARRIVAL = """\
schema: usv-scenario/1
name: arrival
duration_s: 90.0
own_ship:
  id: OV
  position: {east: 0.0, north: 0.0}
  course_deg: 90.0
  speed_mps: 5.0
  goal: {east: 800.0, north: 0.0, radius_m: 20.0}
vessels:
  - {id: TV, position: {east: 0.0, north: 600.0}, course_deg: 0.0, speed_mps: 8.0, behavior: cas,
     goal: {east: 0.0, north: 800.0, radius_m: 20.0}}
disturbance: paper
seed: 2
"""


def test_a_cooperative_vessel_keeps_station_at_its_goal_under_the_disturbance():
    """Once arrived it is at rest where it arrived (uncontrolled, the eq. 27 yaw moment would circle it)."""
    log = run_scenario(parse_scenario(ARRIVAL, "arrival.yaml"))
    arrived = log.goal_reached_by["TV"]
    assert arrived is not None and arrived < 40.0
    tv = log.vessels["TV"]
    k = round(arrived / 0.1)
    assert (tv.states[k:, 0] == tv.states[k, 0]).all() and (tv.states[k:, 1] == tv.states[k, 1]).all()
    assert (tv.speed[k + 1:] == 0.0).all() and log.t[-1] > arrived + 40.0


def test_ais_reports_reach_the_cas_as_dead_reckoned_tracks():
    log = run_scenario(parse_scenario(SHORT, "short.yaml"))
    reports = [r for _k, batch in log.reports for r in batch if r.id == "DO1"]
    gaps = {round(b.stamp_s - a.stamp_s, 6) for a, b in itertools.pairwise(reports)}
    assert gaps == {10.0}                                  # DO1 at 6 m/s: 11.7 kn, Class A every 10 s
    ages = [tr.age_s for step in log.decisions["OV"] for tr in step.tracks]
    assert ages and max(ages) > 5.0                        # tracks between reports are dead-reckoned
    tracked = [tr.state for step in log.decisions["OV"] for tr in step.tracks]
    truth = {round(float(t), 1): (x, y) for t, x, y in zip(log.t, log.vessels["DO1"].x, log.vessels["DO1"].y,
                                                            strict=True)}
    step = next(s for s in log.decisions["OV"] if s.tracks and s.tracks[0].age_s > 5.0)
    x, y = truth[round(step.t, 1)]
    assert (step.tracks[0].state.x, step.tracks[0].state.y) == pytest.approx((x, y), abs=1e-6)
    assert tracked


def test_same_scenario_and_seed_give_an_identical_trajectory(tmp_path: Path):
    a = write_trajectory(run_scenario(parse_scenario(SHORT, "s")), tmp_path / "a.csv")
    b = write_trajectory(run_scenario(parse_scenario(SHORT, "s")), tmp_path / "b.csv")
    assert a.read_bytes() == b.read_bytes()
    with a.open() as f:
        rows = list(csv.DictReader(f))
    assert ",".join(rows[0].keys()) == TRAJECTORY_HEADER
    do1 = [r for r in rows if r["vessel"] == "DO1"]
    ov = [r for r in rows if r["vessel"] == "OV"]
    assert do1[0]["delta_deg"] == "" and do1[0]["n_rpm"] == ""      # no pod
    assert ov[0]["n_rpm"] != "" and float(ov[0]["speed_mps"]) == pytest.approx(5.0)
    assert float(ov[1]["t_s"]) - float(ov[0]["t_s"]) == pytest.approx(0.1)


def test_cli_run_writes_every_output_and_checks(short_file: Path, tmp_path: Path, capsys):
    out = tmp_path / "run"
    assert usv_cas(["run", str(short_file), "--out", str(out), "--check"]) == 0
    text = capsys.readouterr().out
    assert "real time" in text and "collision no" in text
    for name in ("trajectory.csv", "metrics.json", "run.mcap", "report.png", "metadata.yaml"):
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    for key in ("scenario", "collision", "reached_goal", "time_to_goal_s", "path_length_m", "min_clearance_m",
                "compute_time_ms", "table", "encounters"):
        assert key in metrics
    assert set(metrics["min_clearance_m"]) == {"static", "vessels", "all"}
    assert set(metrics["compute_time_ms"]) == {"median", "p99", "max"}
    from usv_core.bags import read_messages, topic_types

    topics = topic_types(out / "run.mcap")
    for topic in ("/clock", "/usv/state", "/usv/odom", "/usv/ais/reports", "/usv/targets",
                  "/usv/obstacles", "/usv/goal", "/usv/encounters", "/usv/pod_cmd", "/usv/cas/status",
                  "/usv/cas/predicted_path"):
        assert topic in topics, topic
    cmds = [m for _t, _ty, _ns, m in read_messages(out / "run.mcap", ["/usv/pod_cmd"])]
    assert len(cmds) == metrics["run"]["decisions"]


def test_cli_run_mode_flag_sets_the_decision_mode_of_every_pod_vessel(short_file: Path, tmp_path: Path,
                                                                       capsys):
    for mode in ("paper", "seamanlike"):
        out = tmp_path / mode
        assert usv_cas(["run", str(short_file), "--out", str(out), "--no-bag", "--no-report", "-q",
                        "--mode", mode]) == 0
        metrics = json.loads((out / "metrics.json").read_text())
        assert metrics["run"]["cas_mode"] == {"OV": mode}
    capsys.readouterr()
    assert json.loads((tmp_path / "paper" / "metrics.json").read_text())["time_to_goal_s"] != json.loads(
        (tmp_path / "seamanlike" / "metrics.json").read_text())["time_to_goal_s"]


def test_check_fails_when_the_goal_is_missed(tmp_path: Path, capsys):
    path = tmp_path / "late.yaml"
    path.write_text(SHORT.replace("duration_s: 80.0", "duration_s: 10.0"))
    assert usv_cas(["run", str(path), "--out", str(tmp_path / "o"), "--check", "--no-bag", "--no-report",
                    "-q"]) == 1
    assert "goal not reached" in capsys.readouterr().err


def test_bad_scenario_is_one_line_naming_file_and_key_exit_2(tmp_path: Path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(SHORT.replace("speed_mps: 6.0", "speed_mps: fast"))
    assert usv_cas(["run", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{path}: vessels[0].speed_mps: expected a finite number" in err


def test_scenarios_lists_the_bundled_ones(capsys):
    assert usv_cas(["scenarios"]) == 0
    assert "paper-static" in capsys.readouterr().out
