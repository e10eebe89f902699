"""
The seamanlike mode's parts against known answers: the two-stage CPA kernel against dense sampling, the
reversal and hold rules, the goal test, the stand-on release, the configuration; and that the paper
mode's own eq. (13) assessment makes its chain independent of the COLREGs layer's wider window.
"""
import math

import numpy as np
import pytest

from usv_colregs.config import ColregsConfig
from usv_colregs.encounter import EncounterTracker
from usv_core.types import Encounter, Role, Situation, VesselState
from usv_fcsmpc.config import FcsMpcConfig
from usv_fcsmpc.controller import FcsMpc
from usv_fcsmpc.errors import ConfigError
from usv_fcsmpc.seamanlike import (
    SeamanlikeMemory,
    release_hold_s,
    static_track_and_goal,
    target_geometry,
    update_memory,
)
from usv_model.dynamics import PoddedUsvModel, initial_state, thruster_speed_for_surge

DEG = math.pi / 180.0
CFG = FcsMpcConfig()


def brute_force_cpa(px, py, ts, course, speed, target, horizon, dt=0.005):
    """Clearance and crossing-ahead distance by sampling every dt seconds (piecewise-linear stage 1)."""
    t1 = ts * (px.shape[0] - 1)
    t = np.arange(0.0, horizon + 1e-9, dt)
    samples = ts * np.arange(px.shape[0])
    x = np.where(t <= t1, np.interp(t, samples, px), px[-1] + speed * math.cos(course) * (t - t1))
    y = np.where(t <= t1, np.interp(t, samples, py), py[-1] + speed * math.sin(course) * (t - t1))
    tx, ty = target[0] + target[2] * t, target[1] + target[3] * t
    d = np.hypot(x - tx, y - ty) - target[4]
    c = math.atan2(target[3], target[2])
    along = (x - tx) * math.cos(c) + (y - ty) * math.sin(c)
    lateral = -(x - tx) * math.sin(c) + (y - ty) * math.cos(c)
    flips = np.flatnonzero(np.sign(lateral[1:]) != np.sign(lateral[:-1]))
    ahead = [along[k] for k in flips if along[k] > 0.0]
    return float(d.min()), float(t[np.argmin(d)]), (min(ahead) if ahead else math.inf)


def test_two_stage_cpa_equals_dense_sampling():
    rng = np.random.default_rng(3)
    c, m, ts = 12, 28, 0.5
    heading = rng.uniform(0.0, 2.0 * math.pi, c)
    turn = rng.uniform(-0.05, 0.05, c)
    tt = ts * np.arange(m + 1)
    px = 8.0 * np.cumsum(np.cos(heading[:, None] + turn[:, None] * tt), axis=1) * ts
    py = 8.0 * np.cumsum(np.sin(heading[:, None] + turn[:, None] * tt), axis=1) * ts
    px -= px[:, :1]
    py -= py[:, :1]
    course = heading + turn * tt[-1]
    speed = np.full(c, 8.0)
    targets = np.array([[600.0, 300.0, -9.0, -4.0, 7.02], [-200.0, 500.0, 3.0, -8.0, 7.02],
                        [50.0, -60.0, 0.0, 0.0, 7.02]])
    geo = target_geometry(px, py, ts, course, speed, targets, 120.0, 15.0, math.inf)
    for i in range(c):
        for k in range(targets.shape[0]):
            d, t_cpa, ahead = brute_force_cpa(px[i], py[i], ts, course[i], speed[i], targets[k], 120.0)
            assert geo.clearance[i, k] == pytest.approx(d, abs=0.05)
            if d < 1e3:
                assert geo.time[i, k] == pytest.approx(t_cpa, abs=0.5)
            if targets[k, 2:4].any():
                both_none = math.isinf(ahead) and math.isinf(geo.ahead[i, k])
                assert both_none or geo.ahead[i, k] == pytest.approx(ahead, abs=0.5)
            else:
                assert math.isinf(geo.ahead[i, k])  # a vessel at rest has no fore-and-aft line


def test_pruned_cpa_is_exact_below_the_cap():
    rng = np.random.default_rng(5)
    px = np.cumsum(rng.uniform(3.0, 5.0, (40, 29)), axis=1)
    py = np.cumsum(rng.uniform(-1.0, 1.0, (40, 29)), axis=1)
    targets = np.column_stack([rng.uniform(-1500, 1500, (30, 2)), rng.uniform(-8, 8, (30, 2)),
                               np.full(30, 7.0)])
    course, speed = np.full(40, 0.1), np.full(40, 9.0)
    exact = target_geometry(px, py, 0.5, course, speed, targets, 120.0, 15.0, math.inf)
    pruned = target_geometry(px, py, 0.5, course, speed, targets, 120.0, 15.0, 300.0)
    below = exact.clearance < 300.0
    assert below.any() and (~below).any()
    np.testing.assert_allclose(pruned.clearance[below], exact.clearance[below], rtol=0, atol=1e-9)
    assert np.all(pruned.clearance[~below] >= 300.0 - 1e-9)


def test_a_reversal_is_allowed_once_per_hold():
    from usv_fcsmpc.seamanlike_kernels import reversal_allowed, reverses

    values = (-1.0, 0.0, 1.0)
    assert [reverses(v, 0.0, 1) for v in values] == [True, False, False]
    assert [reversal_allowed(v, 0.0, 1, 95.0, 100.0, 10.0) for v in values] == [False, True, True]
    assert all(reversal_allowed(v, 0.0, 1, 90.0, 100.0, 10.0) for v in values)
    assert not any(reverses(v, 0.0, 0) for v in values)  # no direction yet: nothing reverses


def test_stage_1_holds_a_harder_command_until_its_release_may_reverse():
    memory = SeamanlikeMemory(delta_dir=1, delta_reversal_t=95.0)
    delta = np.radians([2.0, 3.0, 4.0])  # present command 3 deg, last moved up, reversed at 95 s
    hold = release_hold_s(delta, 3.0 * DEG, memory, 100.0, CFG)
    # 2 deg: on the way back to 0, but moving down now reverses -> its release is a step down, same way
    # 3 deg: the present one: its release (down) reverses the last move (up): not before 105 s
    # 4 deg: farther from 0: hold_s, and its release reverses: not before 105 s either
    assert hold.tolist() == pytest.approx([CFG.control_interval_s, 5.0, max(CFG.hold_s, 5.0)])


def test_goal_on_the_track_is_seen_on_stage_2():
    px = np.array([[0.0, 5.0, 10.0], [0.0, 5.0, 10.0]])
    py = np.zeros((2, 3))
    _, _, on = static_track_and_goal(px, py, np.array([0.0, 0.2]), np.array([10.0, 10.0]), 0.0, 100.0,
                                     (500.0, 10.0), 20.0)
    assert on.tolist() == [True, False]
    _, _, on = static_track_and_goal(px, py, np.zeros(2), np.ones(2), 0.0, 10.0, (5000.0, 0.0), 20.0)
    assert not on.any()
    _, _, on = static_track_and_goal(px, py, np.zeros(2), np.zeros(2), 0.0, 10.0, (6.0, 15.0), 15.5)
    assert on.tolist() == [True, True]  # on stage 1: 15 m abeam of the sample at 5 m


def test_static_track_is_one_length_for_every_candidate():
    # stage 1 of 10 m (straight) and of 20 m (a dog-leg); the track is 50 m long in all
    px = np.array([[0.0, 5.0, 10.0], [0.0, 10.0, 10.0]])
    py = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 10.0]])
    ray_x, ray_y, _ = static_track_and_goal(px, py, np.array([0.0, math.pi / 2.0]), np.ones(2), 50.0, 0.0,
                                            (1e4, 0.0), 1.0)
    assert ray_x.tolist() == pytest.approx([50.0, 10.0])
    assert ray_y.tolist() == pytest.approx([0.0, 40.0])
    ray_x, _, _ = static_track_and_goal(px, py, np.zeros(2), np.ones(2), 5.0, 0.0, (1e4, 0.0), 1.0)
    assert ray_x.tolist() == pytest.approx([10.0, 10.0])  # stage 1 is longer: no ray


def test_stand_on_is_released_at_the_documented_tcpa_when_the_give_way_does_not_act():
    memory = SeamanlikeMemory()
    own = VesselState(0.0, 0.0, 0.0, 10.0, 3.51, "OV")
    tv = VesselState(300.0, -300.0, 90.0 * DEG, 10.0, 3.51, "TV")
    enc = Encounter("TV", Situation.LCS, Role.STAND_ON, True, 0.0, 60.0, 424.0, 315.0 * DEG)
    update_memory(memory, 0.0, own, [tv], [enc], (3000.0, 0.0), CFG)
    assert not memory.targets["TV"].released
    late = Encounter("TV", Situation.LCS, Role.STAND_ON, True, 0.0, CFG.stand_on_act_tcpa_s - 1.0, 300.0,
                     315.0 * DEG)
    update_memory(memory, 1.0, own, [tv], [late], (3000.0, 0.0), CFG)
    assert memory.targets["TV"].released and not memory.targets["TV"].extremis
    passed = Encounter("TV", Situation.SF, Role.NONE, False, 400.0, -5.0, 400.0, 200.0 * DEG)
    update_memory(memory, 2.0, own, [tv], [passed], (3000.0, 0.0), CFG)
    assert "TV" not in memory.targets  # past and clear: forgotten


def test_a_duty_to_give_way_releases_a_stand_on_obligation_to_another_target():
    """In company: keeping out of the way of TV2 (from starboard) comes before standing on for TV1."""
    memory = SeamanlikeMemory()
    own = VesselState(0.0, 0.0, 0.0, 10.0, 3.51, "OV")
    tv1 = VesselState(1000.0, -1000.0, 90.0 * DEG, 10.0, 3.51, "TV1")  # from port, stand on
    tv2 = VesselState(1000.0, 1000.0, 270.0 * DEG, 10.0, 3.51, "TV2")  # from starboard, give way
    stand = Encounter("TV1", Situation.LCS, Role.STAND_ON, True, 0.0, 100.0, 1414.0, 315.0 * DEG)
    update_memory(memory, 0.0, own, [tv1, tv2], [stand], (3000.0, 0.0), CFG)
    assert not memory.targets["TV1"].released  # alone: stand on
    give = Encounter("TV2", Situation.RCS, Role.GIVE_WAY, True, 0.0, 100.0, 1414.0, 45.0 * DEG)
    update_memory(memory, 1.0, own, [tv1, tv2], [stand, give], (3000.0, 0.0), CFG)
    assert memory.targets["TV2"].must_act
    assert memory.targets["TV1"].released and not memory.targets["TV1"].extremis


def test_the_give_way_vessel_must_act_for_any_pass_inside_dcpa_max():
    """A 212 m pass is a risk of collision by eq. (13) (DCPA_max 300 m): a readily apparent alteration is due,
    although the CPA cost alone (nothing beyond 150 m) would let it be."""
    memory = SeamanlikeMemory()
    own = VesselState(0.0, 0.0, 0.0, 10.0, 3.51, "OV")
    tv = VesselState(1000.0, 1300.0, 270.0 * DEG, 10.0, 3.51, "TV")  # CPA 212 m (centres) at t = 115 s
    enc = Encounter("TV", Situation.RCS, Role.GIVE_WAY, True, 212.0, 115.0, 1640.0, 52.4 * DEG)
    update_memory(memory, 0.0, own, [tv], [enc], (3000.0, 0.0), CFG)
    assert memory.targets["TV"].must_act
    far = VesselState(1000.0, 1500.0, 270.0 * DEG, 10.0, 3.51, "TV")  # CPA 354 m: no risk, no duty
    memory = SeamanlikeMemory()
    update_memory(memory, 0.0, own, [far], [enc], (3000.0, 0.0), CFG)
    assert not memory.targets["TV"].must_act


def test_mode_is_checked_and_paper_is_a_scenario_key():
    assert FcsMpcConfig().mode == "seamanlike"
    assert FcsMpcConfig.from_mapping({"mode": "paper"}).mode == "paper"
    with pytest.raises(ConfigError, match="'mode' must be one of seamanlike, paper"):
        FcsMpcConfig.from_mapping({"mode": "literal"}, "s.yaml")


def test_paper_mode_chain_decides_the_same_with_the_wide_or_the_table_2_colregs_window():
    """The paper mode judges eq. (13) itself: the COLREGs layer's wider default window changes nothing."""
    model = PoddedUsvModel()
    wide, narrow = EncounterTracker(ColregsConfig()), EncounterTracker(ColregsConfig.paper())
    a, b = FcsMpc(FcsMpcConfig(mode="paper")), FcsMpc(FcsMpcConfig(mode="paper"))
    s = initial_state(psi=90.0 * DEG, u=10.0, n=thruster_speed_for_surge(10.0))
    turned, wide_first = False, None
    for k in range(90):
        t = float(k)
        tv = VesselState(20.0, 1500.0 - 10.0 * t, 270.0 * DEG, 10.0, 3.51, "TV")  # head-on, 1.5 km
        cog = s[2] + math.atan2(s[4], s[3])
        own = VesselState(s[0], s[1], cog % (2 * math.pi), math.hypot(s[3], s[4]), 3.51, "OV")
        enc_wide, enc_narrow = wide.assess(own, [tv], t), narrow.assess(own, [tv], t)
        if wide_first is None and any(e.risk for e in enc_wide):
            wide_first = t
            assert not any(e.risk for e in enc_narrow)  # the inputs do differ
        da = a.decide(s, t, [tv], [], (0.0, 3000.0), enc_wide)
        db = b.decide(s, t, [tv], [], (0.0, 3000.0), enc_narrow)
        assert (da.delta_cmd, da.n_cmd) == (db.delta_cmd, db.n_cmd), t
        turned = turned or da.delta_cmd > 0.0
        for _ in range(10):
            s = model.step(s, da.delta_cmd, da.n_cmd, t, 0.1)
    assert wide_first is not None and turned  # eq. (20) made both turn to starboard, at the same instants


def _numpy_cost(inp, t, goal, target_ids, geometry, memory, cfg, cruise_n, m11, d11):
    """The seamanlike cost as numpy array expressions (how it was written before the compiled kernel)."""
    from usv_fcsmpc.quality import wrap_pi
    from usv_fcsmpc.seamanlike import (
        APPARENT_MARGIN_FRAC,
        APPARENT_MARGIN_RAD,
        PORT_TOLERANCE_RAD,
        ROUTE_DEADBAND_RAD,
        SIDE_DEADBAND_M,
    )
    c = inp.end_x.shape[0]
    nav = np.arctan2(goal[1] - inp.end_y, goal[0] - inp.end_x)
    theta = wrap_pi(inp.end_course - nav)
    off = np.where(inp.goal_on_track, 0.0, np.maximum(np.abs(theta) - ROUTE_DEADBAND_RAD, 0.0))
    route = (cfg.route_weight * (off / (0.5 * math.pi)) ** 2
             * np.where(theta < 0.0, cfg.port_offset_factor, 1.0))
    ratio = inp.n / cruise_n
    speed = cfg.speed_weight * (np.maximum(0.0, 1.0 - ratio) + np.maximum(0.0, ratio - 1.0))
    track = np.minimum(inp.static_clearance, inp.ray_clearance)
    safety = cfg.static_weight * np.maximum(0.0, 1.0 - track / cfg.static_clearance_m) ** 2
    colregs = np.zeros(c)
    d_p = cfg.passing_distance_m
    d_c = d_p + cfg.cpa_margin_m
    clear = geometry.clearance
    cpa_costs = cfg.cpa_weight * np.maximum(0.0, 1.0 - clear / d_c) + cfg.close_weight * np.maximum(
        0.0, 1.0 - clear / (d_p + cfg.passing_buffer_m))
    remembered = np.array([tid in memory.targets for tid in target_ids], dtype=bool)
    if cpa_costs.size:
        safety = safety + cpa_costs[:, ~remembered].sum(axis=1)
    for k in np.flatnonzero(remembered).tolist():
        m = memory.targets[target_ids[k]]
        d = clear[:, k]
        dchi = wrap_pi(inp.end_course - m.course0)
        dv = inp.end_speed - m.speed0
        if m.role == Role.STAND_ON and not m.released:
            colregs = colregs + cfg.stand_on_weight * ((dchi / cfg.stand_on_course_rad) ** 2 + (
                dv / (cfg.stand_on_speed_frac * max(m.speed0, 0.5))) ** 2)
            continue
        safety = safety + cpa_costs[:, k]
        if m.extremis:
            continue
        port = np.zeros(c) if m.port_ref is None else np.clip(
            (-wrap_pi(inp.end_course - m.port_ref) - PORT_TOLERANCE_RAD) / cfg.readily_apparent_course_rad,
            0.0, 1.0)
        if m.situation == Situation.HO:
            starboard_pass = np.clip(0.5 + geometry.lateral[:, k] / d_p, 0.0, 1.0) * np.clip(2.0 - d / d_c,
                                                                                           0.0, 1.0)
            colregs = colregs + cfg.colregs_weight * (starboard_pass + port)
        elif m.situation == Situation.RCS:
            ahead = np.clip(1.0 - geometry.ahead[:, k] / (2.0 * d_c), 0.0, 1.0)
            colregs = colregs + cfg.colregs_weight * (ahead + port)
        elif m.situation == Situation.LCS:
            colregs = colregs + cfg.colregs_weight * port
        if m.must_act and not m.apparent_done:
            course_end = cfg.readily_apparent_course_rad + APPARENT_MARGIN_RAD
            na_course = np.maximum(0.0, 1.0 - (dchi / course_end) ** 2)
            slowed = np.maximum(0.0, -dv) / max(m.speed0, 0.5)
            slowing_end = cfg.readily_apparent_speed_frac + APPARENT_MARGIN_FRAC
            na_speed = np.maximum(0.0, 1.0 - (slowed / slowing_end) ** 2)
            na = na_course if m.situation == Situation.HO else np.minimum(na_course, na_speed)
            colregs = colregs + cfg.apparent_weight * na
        if m.side != 0:
            lateral = geometry.lateral[:, k]
            side = np.where(np.abs(lateral) > SIDE_DEADBAND_M, np.sign(lateral), 0.0)
            colregs = colregs + cfg.transition_weight * ((side != 0.0) & (side != m.side) & (d < d_c))
    dt = cfg.control_interval_s
    actuator = (cfg.change_weight * np.abs(inp.delta - inp.delta0) / (cfg.delta_rate_radps * dt)
                + cfg.n_change_weight * np.abs(inp.n - inp.n0) / (cfg.n_rate_rps2 * dt))
    cost = route + speed + safety + colregs + actuator
    d_stop = m11 * inp.end_speed / (2.0 * d11)
    eliminated = (d_stop > inp.stage1_clearance) | (inp.stage1_clearance <= 0.0)
    if not memory.emergency:
        actuators = ((inp.delta, inp.delta0, memory.delta_dir, memory.delta_reversal_t),
                     (inp.n, inp.n0, memory.n_dir, memory.n_reversal_t))
        for values, value0, last_dir, last_t in actuators:
            step = np.sign(values - value0)
            reverses = (step != 0.0) & (last_dir != 0) & (step != last_dir)
            eliminated = eliminated | ~(~reverses | (t - last_t >= cfg.reversal_hold_s))
    quality = np.where(eliminated, 0.0, 1.0 / (1.0 + cost))
    return route, safety, colregs, actuator, speed, d_stop, eliminated, quality, cost


@pytest.mark.parametrize("seed", range(6))
def test_compiled_cost_is_bitwise_the_numpy_formulation(seed):
    """Every term, every memory state (none, stood on, released, extremis, each situation, sides)."""
    from usv_fcsmpc.seamanlike import SeamanlikeInputs, TargetGeometry, TargetMemory, score_seamanlike

    rng = np.random.default_rng(seed)
    c, nt = 99, 12
    u = rng.uniform
    inp = SeamanlikeInputs(u(-500, 500, c), u(-500, 500, c), u(-4, 4, c), u(0, 11, c), u(-0.5, 0.5, c),
                           u(0, 60, c), u(0.1, 0.3), u(0, 60), u(-20, 200, c), u(-20, 200, c), u(-5, 150, c),
                           rng.random(c) < 0.2)
    ahead = u(-50, 700, (c, nt))
    ahead[rng.random((c, nt)) < 0.3] = math.inf
    geo = TargetGeometry(u(-10, 400, (c, nt)), u(0, 120, (c, nt)), u(-250, 250, (c, nt)), ahead,
                         u(-10, 400, (c, nt)))
    ids = [f"t{k}" for k in range(nt)]
    memory = SeamanlikeMemory(delta_dir=int(rng.integers(-1, 2)), delta_reversal_t=float(u(-20, 10)),
                              n_dir=int(rng.integers(-1, 2)), n_reversal_t=float(u(-20, 10)),
                              emergency=bool(seed % 3 == 2))
    situations = [Situation.HO, Situation.RCS, Situation.LCS, Situation.OT, Situation.SF]
    for k in range(nt):
        if k % 4 == 3:
            continue  # not remembered
        memory.targets[ids[k]] = TargetMemory(
            situation=situations[int(rng.integers(0, 5))], role=Role(int(rng.integers(0, 3))), onset_t=0.0,
            course0=float(u(-4, 4)), speed0=float(u(0, 12)),
            port_ref=None if rng.random() < 0.3 else float(u(-4, 4)),
            must_act=bool(rng.random() < 0.6), apparent_done=bool(rng.random() < 0.3),
            released=bool(rng.random() < 0.4), extremis=bool(rng.random() < 0.2),
            side=int(rng.integers(-1, 2)))
    goal, t, cruise_n = (float(u(-900, 900)), float(u(-900, 900))), 5.0, 40.0
    scores, cost = score_seamanlike(inp, t, goal, ids, geo, memory, CFG, cruise_n, 120.0, 30.0)
    want = _numpy_cost(inp, t, goal, ids, geo, memory, CFG, cruise_n, 120.0, 30.0)
    got = (scores.attainability, scores.safety, scores.compliance, scores.stability, scores.rapidity,
           scores.stop_distance, scores.eliminated, scores.quality, cost)
    names = ("route", "safety", "colregs", "actuator", "speed", "d_stop", "eliminated", "quality", "cost")
    for name, a, b in zip(names, got, want, strict=True):
        np.testing.assert_array_equal(a, b, err_msg=name)
    assert scores.compliance.max() > 0.0 and scores.eliminated.any() and not scores.eliminated.all()
