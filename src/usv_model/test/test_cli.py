"""The model's sub-commands through ``usv_bringup.cli.main``: JSON keys, outputs, one-line errors."""
from __future__ import annotations

import json
import math

import pytest

from usv_bringup.cli import main
from usv_model.params import ModelParams
from usv_model.trial import TRIAL_COLUMNS, read_csv


def _json(capsys) -> dict:
    out = capsys.readouterr().out
    return json.loads(out)


def _one_line_error(capsys, *words: str) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    for word in words:
        assert word in lines[0]
    return lines[0]


def test_maneuver_turning_json_has_exactly_the_table1_keys(capsys, tmp_path):
    png = tmp_path / "turning.png"
    argv = ["maneuver", "turning", "--delta-deg", "10", "--rpm", "2860", "--json", "--plot", str(png)]
    assert main(argv) == 0
    data = _json(capsys)
    assert list(data) == ["turning_diameter_m", "surge_mps", "sway_mps", "yaw_rate_deg_s"]
    assert data["surge_mps"] == pytest.approx(5.485, abs=1e-3)
    assert data["turning_diameter_m"] == pytest.approx(78.03, rel=0.08)
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_maneuver_zigzag_json_out_and_plot(capsys, tmp_path):
    csv, png = tmp_path / "zz.csv", tmp_path / "zz.png"
    argv = ["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "200", "--json",
            "--out", str(csv), "--plot", str(png)]
    assert main(argv) == 0
    data = _json(capsys)
    assert list(data) == ["first_overshoot_deg", "second_overshoot_deg", "period_s"]
    assert all(math.isfinite(v) and v > 0 for v in data.values())
    trial = read_csv(csv)
    assert csv.read_text().splitlines()[0] == ",".join(TRIAL_COLUMNS)
    assert len(trial) == 2001 and trial.u[0] == 0.0
    assert png.exists()


def test_maneuver_noise_is_seeded(capsys, tmp_path):
    paths = [tmp_path / f"n{i}.csv" for i in range(3)]
    for path, seed in zip(paths, ("1", "1", "2"), strict=True):
        argv = ["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "30", "--noise",
                "--seed", seed, "--out", str(path)]
        assert main(argv) == 0
    capsys.readouterr()
    texts = [p.read_text() for p in paths]
    assert texts[0] == texts[1] != texts[2]


def test_identify_json_has_the_nine_parameters_and_nrmse(capsys, tmp_path):
    csv, yaml_out, png = tmp_path / "zz.csv", tmp_path / "params.yaml", tmp_path / "fit.png"
    assert main(["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "200",
                 "--out", str(csv)]) == 0
    capsys.readouterr()
    assert main(["identify", str(csv), "--json", "--out", str(yaml_out), "--plot", str(png)]) == 0
    data = _json(capsys)
    assert list(data) == ["m11", "d11", "m22", "d22", "m33", "d33", "omega_n", "zeta", "K", "nrmse"]
    assert list(data["nrmse"]) == ["u", "v", "r", "delta"]
    truth = ModelParams()
    for key, name in (("m11", "m11"), ("d22", "d22"), ("m33", "m33"), ("K", "gain_k")):
        assert data[key] == pytest.approx(getattr(truth, name), rel=5e-3)
    assert ModelParams.load(yaml_out).d33 == pytest.approx(data["d33"])
    assert png.exists()
    # RLS only and a forgetting factor are accepted; the human-readable form names the method
    assert main(["identify", str(csv), "--no-refine", "--forgetting", "0.999"]) == 0
    assert "RLS only" in capsys.readouterr().out


def test_identify_missing_file_is_one_line_exit_2(capsys, tmp_path):
    assert main(["identify", str(tmp_path / "nope.csv")]) == 2
    _one_line_error(capsys, "usv-cas identify: error:", "nope.csv", "no such file")


def test_identify_bad_trial_names_file_column_and_line(capsys, tmp_path):
    bad = tmp_path / "bad.csv"
    rows = [",".join(TRIAL_COLUMNS)] + [",".join(["0.1"] * 10) for _ in range(30)]
    rows[1] = "0.0," + ",".join(["1.0"] * 9)
    bad.write_text("\n".join(rows) + "\n")
    assert main(["identify", str(bad)]) == 2
    _one_line_error(capsys, "bad.csv", "'t_s'", "not strictly increasing")


def test_identify_unexciting_trial_is_one_line_exit_2(capsys, tmp_path):
    csv = tmp_path / "turn.csv"
    assert main(["maneuver", "turning", "--delta-deg", "10", "--rpm", "2860", "--out", str(csv)]) == 0
    capsys.readouterr()
    assert main(["identify", str(csv)]) == 2
    _one_line_error(capsys, "unexciting", "delta_cmd_rad")


@pytest.mark.parametrize("argv", [
    ["maneuver", "turning", "--delta-deg", "45", "--rpm", "2860"],
    ["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "9000"],
    ["maneuver", "turning", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "30"],
])
def test_bad_maneuver_input_is_one_line_exit_2(capsys, argv):
    assert main(argv) == 2
    _one_line_error(capsys, "usv-cas maneuver")


def test_bad_params_file_is_one_line_exit_2(capsys, tmp_path):
    bad = tmp_path / "p.yaml"
    bad.write_text("model:\n  m11: -3.0\n")
    assert main(["maneuver", "turning", "--delta-deg", "10", "--rpm", "2860", "--params", str(bad)]) == 2
    _one_line_error(capsys, "p.yaml", "m11")


def test_maneuver_turning_at_the_table1_surge_picks_the_thruster_speed(capsys):
    argv = ["maneuver", "turning", "--delta-deg", "10", "--surge-mps", "5.48", "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["surge_mps"] == pytest.approx(5.48, abs=1e-6)
    assert "r/min" in captured.err


def test_identify_a_1_hz_trial_explains_that_it_is_too_coarse(capsys, tmp_path):
    csv = tmp_path / "slow.csv"
    argv = ["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "120",
            "--sample-hz", "1", "--out", str(csv)]
    assert main(argv) == 0
    capsys.readouterr()
    assert main(["identify", str(csv)]) == 2
    _one_line_error(capsys, "slow.csv", "sampled every 1 s, too coarse")


def test_validate_model_reports_table1_for_a_turn_and_cycle_errors_for_a_zigzag(capsys, tmp_path):
    turn, zz, png = tmp_path / "turn.csv", tmp_path / "zz.csv", tmp_path / "val.png"
    assert main(["maneuver", "turning", "--delta-deg", "10", "--rpm", "2860", "--out", str(turn)]) == 0
    assert main(["maneuver", "zigzag", "--delta-deg", "10", "--rpm", "2860", "--duration-s", "120",
                 "--out", str(zz)]) == 0
    capsys.readouterr()
    assert main(["validate-model", str(turn), "--json"]) == 0
    data = _json(capsys)
    assert data["turning"]["simulation"]["turning_diameter_m"] == pytest.approx(
        data["turning"]["trial"]["turning_diameter_m"], rel=1e-4)
    assert main(["validate-model", str(zz), "--json", "--plot", str(png)]) == 0
    data = _json(capsys)
    assert data["max_peak_time_error_s"] < 0.01 and data["heading_max_error_deg"] < 0.01
    assert png.exists()
    assert main(["validate-model", str(tmp_path / "none.csv")]) == 2
    _one_line_error(capsys, "usv-cas validate-model: error:", "none.csv")
