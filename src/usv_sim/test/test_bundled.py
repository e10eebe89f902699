"""Slow tests: the bundled scenarios end to end (loop speed, --check figures)."""
from __future__ import annotations

import pytest

from usv_sim.loop import run_scenario
from usv_sim.outputs import check_passed, compute_metrics
from usv_sim.scenario import bundled_scenarios, load_scenario


@pytest.mark.slow
def test_paper_dynamic_runs_at_least_100_times_faster_than_real_time():
    log = run_scenario(load_scenario("paper-dynamic"))
    print(f"paper-dynamic: {log.sim_time_s:.1f} s simulated in {log.wall_time_s:.3f} s: "
          f"{log.speed_ratio:.0f}x real time")
    assert log.speed_ratio >= 100.0


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(bundled_scenarios()))
def test_bundled_scenario_passes_its_check(name: str):
    metrics = compute_metrics(run_scenario(load_scenario(name)))
    passed, problems = check_passed(metrics)
    assert passed, f"{name}: {'; '.join(problems)}"
