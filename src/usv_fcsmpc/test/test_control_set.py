"""Control set, eq. (14)-(16): count, clipping to eq. (15), current values included."""
import math

import numpy as np
import pytest

from usv_fcsmpc.config import FcsMpcConfig
from usv_fcsmpc.quality import control_set

CFG = FcsMpcConfig()
DEG = math.pi / 180.0


def test_paper_set_has_11_by_9_candidates_around_the_current_values():
    delta, n = control_set(2.0 * DEG, 30.0, CFG)
    assert delta.shape == n.shape == (99,)
    np.testing.assert_allclose(np.unique(delta), (2.0 + np.arange(-5, 6)) * DEG, atol=1e-12)
    offsets = np.array([-6.7, -5.1, -3.4, -1.7, 0.0, 1.7, 3.4, 5.1, 6.7])
    np.testing.assert_allclose(np.unique(n), 30.0 + offsets, atol=1e-12)
    assert np.any((np.abs(delta - 2.0 * DEG) < 1e-15) & (np.abs(n - 30.0) < 1e-15))


def test_set_is_clipped_to_eq15_and_deduplicated():
    delta, n = control_set(28.0 * DEG, 1.0, CFG)
    assert delta.max() == pytest.approx(30.0 * DEG)
    assert n.min() == 0.0
    # delta: 23..30 deg (8 values); n: 0 (from -0.7 .. -5.7, merged), 1, 2.7, 4.4, 6.1, 7.7
    assert len(np.unique(delta)) == 8
    np.testing.assert_allclose(np.unique(n), [0.0, 1.0, 2.7, 4.4, 6.1, 7.7], atol=1e-12)
    assert delta.shape == (8 * 6,)
    pairs = set(zip(np.round(delta, 12), np.round(n, 12), strict=True))
    assert len(pairs) == delta.shape[0]


def test_top_of_the_range():
    delta, n = control_set(-30.0 * DEG, CFG.n_max_rps, CFG)
    assert delta.min() == pytest.approx(-30.0 * DEG) and n.max() == pytest.approx(CFG.n_max_rps)
    assert delta.shape == (6 * 5,)


def test_out_of_range_current_values_are_clipped_first():
    delta, n = control_set(40.0 * DEG, -3.0, CFG)
    assert delta.max() == pytest.approx(30.0 * DEG) and n.min() == 0.0


def test_step_that_divides_the_reach_exactly_gives_no_extra_extremes():
    cfg = FcsMpcConfig(delta_step_rad=2.5 * DEG, n_step_rps=6.7)
    delta, n = control_set(0.0, 30.0, cfg)
    assert len(np.unique(delta)) == 5 and len(np.unique(n)) == 3
