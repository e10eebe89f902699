"""usv-cas bench: the report's keys and the CLI contract (tiny runs; the figures are not asserted)."""
import json

import pytest

from usv_bringup.cli import main
from usv_fcsmpc.bench import LARGE_CONFIG, PAPER_CONFIG, large_worlds, paper_worlds
from usv_fcsmpc.quality import control_set


def test_bench_worlds_match_the_issue():
    w = paper_worlds()[0]
    assert len(w.obstacles) == 30 and len(w.targets) == 3
    assert control_set(0.0, 30.0, PAPER_CONFIG)[0].shape == (99,)
    big = large_worlds()[0]
    assert len(big.obstacles) == 500 and len(big.targets) == 100
    assert control_set(0.0, 30.0, LARGE_CONFIG)[0].shape[0] >= 1000


def test_bench_json_has_the_issue_keys(capsys):
    assert main(["bench", "--json", "--decisions", "2", "--reference-decisions", "1"]) == 0
    out = capsys.readouterr()
    report = json.loads(out.out)
    for key in ("paper_set", "large_set", "reference"):
        assert set(report[key]) >= {"candidates", "median_ms", "p99_ms"}
        assert report[key]["median_ms"] > 0.0
    assert report["paper_set"]["candidates"] == report["reference"]["candidates"] == 99
    assert report["large_set"]["candidates"] >= 1000
    assert report["speedup_vs_reference"] > 1.0
    assert report["reference_agrees"] == 1.0
    assert "paper_set" in out.err  # progress goes to stderr


def test_bench_rejects_zero_decisions(capsys):
    assert main(["bench", "--decisions", "0"]) == 2
    assert "--decisions" in capsys.readouterr().err


def test_bench_without_json_prints_a_table(capsys):
    assert main(["bench", "--decisions", "1", "--reference-decisions", "1"]) == 0
    text = capsys.readouterr().out
    assert "paper_set" in text and "speedup vs reference" in text


@pytest.mark.parametrize("argv", [["bench", "--decisions", "x"]])
def test_bench_bad_argument_exits_2(argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 2
