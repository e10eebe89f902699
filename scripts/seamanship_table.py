#!/usr/bin/env python3
"""
Print the behaviour-contract table of docs/decision-modes.md: every generated encounter of
tests/test_seamanship.py (the same runs the tests judge), per vessel that decides, with the measures of
usv_colregs.seamanship and the evaluator's verdicts.

    .venv/bin/python scripts/seamanship_table.py
"""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import test_seamanship as ts

from usv_colregs import seamanship

LABELS = {
    "head-on": "head-on 4 km",
    "crossing-give-way": "crossing from starboard",
    "overtaking": "overtaking 3 m/s",
    "crossing-stand-on-not-acting": "crossing from port, give-way does not act",
    "crossing-two-cas": "crossing, both seamanlike",
    "head-on-two-cas": "head-on, both seamanlike",
    "being-overtaken": "being overtaken (own ship 5 m/s)",
    "in-extremis": "in extremis (TCPA 12 s at first sight)",
}


def _gap(value: float) -> str:
    return "inf" if value == float("inf") else f"{value:.0f}"


def main() -> int:
    print("| case | vessel | situation | first alteration TCPA [s] | course stbd / port [deg] | speed | "
          "CPA clear [m] | bearing at CPA [deg] | span [deg] | back on route [s] | reversal gap δ / n [s] | "
          "verdicts |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, label in LABELS.items():
        for vessel in ts.run(name).decisions:
            v = ts.encounter(name, vessel)
            m, sm = v.manoeuvre, v.seamanship
            t, delta, n = ts.commands(name, vessel)
            first = "none" if m.start_tcpa_s is None else f"{m.start_tcpa_s:.0f}"
            speed = max(m.max_speed_change_frac, m.min_speed_change_frac, key=abs)
            back = "-" if sm["back_on_route_t_s"] is None or sm["past_and_clear_t_s"] is None else \
                f"{sm['back_on_route_t_s'] - sm['past_and_clear_t_s']:.1f}"
            rules = ", ".join(r.rule for r in v.verdicts if r.verdict == "pass")
            fails = ", ".join(r.rule for r in v.verdicts if r.verdict == "fail")
            verdict = (f"{rules} pass" if rules else "") + (f"; {fails} fail" if fails else "")
            role = v.role.name.lower().replace("_", "-")
            gap_d, gap_n = seamanship.min_reversal_gap_s(t, delta), seamanship.min_reversal_gap_s(t, n)
            gaps = f"{_gap(gap_d)} / {_gap(gap_n)}"
            print(f"| {label} | {vessel} | {v.situation.name} {role} | {first} | "
                  f"{m.max_course_change_deg:+.1f} / {-m.min_course_change_deg:.1f} | "
                  f"{100 * speed:+.0f} % | {v.cpa_clearance_m:.0f} | {v.scores['beta_cpa_deg']:.0f} | "
                  f"{sm['heading_span_deg']:.0f} | {back} | {gaps} | {verdict} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
