"""
Parameters of the COLREGs assessment (Sun et al. 2018, Sect. IV, Table 2) and of the compliance evaluator.

Distances in metres, times in seconds, angles in degrees (converted to radians by the properties that the
maths uses). Every field is validated when the dataclass is built; a bad value raises
:class:`~usv_colregs.errors.ColregsInputError` naming the field.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from .errors import ColregsInputError

#: Half-length of the Lanxin USV, L/2 = 7.02 m / 2 (Table 2): the own ship's safety radius.
OWN_RADIUS_M = 3.51


@dataclass(frozen=True)
class ColregsConfig:
    """
    Thresholds of the risk test, eq. (13), the encounter regions (Sect. IV-A) and the evaluator.

    Attributes
    ----------
    dcpa_max_m : float
        DCPA_max of eq. (13) [m]: risk only while |DCPA| < DCPA_max (Table 2: 300 m).
    tcpa_min_s : float
        TCPA_min of eq. (13) [s]: risk only while 0 < TCPA < TCPA_min (Table 2: 30 s).
    detection_range_m : float
        Radius of the detection area [m]; targets farther away are not assessed (Table 2: 500 m).
    head_sector_deg : float
        Half-width of the head sector R1, |beta| <= head_sector (paper: 22.5 deg, Rule 14(c) enlarged).
    abaft_beam_deg : float
        Rule 13(b): "more than 22.5 deg abaft her beam"; the astern sector R3 is
        90 + abaft_beam <= beta <= 270 - abaft_beam (paper: 22.5 deg, R3 = [112.5, 247.5] deg).
    head_on_course_tol_deg : float
        Rule 14(a) "reciprocal or nearly reciprocal courses": |relative course - 180 deg| <= this.
    risk_release_hold_s : float
        EncounterTracker: a target at risk again within this time [s] of its last risky assessment
        keeps its remembered situation and role (0.0, the default, is the paper's and the issue's
        "until the risk clears" exactly).
    own_radius_m : float
        Own-ship radius for clearances [m] (L/2 = 3.51 m).
    near_miss_m : float
        Evaluator: clearance below this (and > 0) is a near miss [m]. Default 7.0 m = one hull length
        of the 7.02 m USV, about 0.35 s at a 20 m/s head-on closing speed.
    min_acceptable_m : float
        Evaluator: clearance below this is below the minimum acceptable [m]. Default 30.0 m: about 4 hull
        lengths, 1.5 s of a 20 m/s head-on closing, and 3 s at 10 m/s, the margin in which a 10 m/s
        USV with a 5 deg/s steering rate can still change its heading noticeably.
    action_course_deg : float
        Rule 8(b): a course change that is "readily apparent" is at least this [deg] (30).
    action_speed_frac : float
        Rule 8(b): a speed change that is "readily apparent" is at least this fraction (0.5).
    action_onset_course_deg : float
        A manoeuvre is taken to have started once the course departs from the course at risk onset by
        more than this [deg] (5; a podded USV's course holds to within ~1 deg on a straight leg).
    action_onset_speed_frac : float
        ... or once the speed departs by more than this fraction of the onset speed (0.1).
    early_action_lead_s : float
        Rules 8(a), 16: action is early when it starts at least this long before the CPA [s]
        (15 s = half of TCPA_min) ...
    max_action_delay_s : float
        ... or within this time of the risk onset [s] (5 s: five FCS-MPC control intervals), so that a
        target first seen late is not held against the own ship.
    encounter_merge_gap_s : float
        Evaluator: successive risk episodes of one target separated by less than this [s] are one
        encounter even if the vessels opened in between (5 s: a course wobble of two nearly parallel
        vessels makes TCPA flicker through 0).
    stand_on_course_tol_deg : float
        Rule 17(a)(i): the stand-on vessel keeps her course within this [deg] (10).
    stand_on_speed_tol_frac : float
        Rule 17(a)(i): ... and her speed within this fraction of the onset speed (0.2).
    in_extremis_range_m : float
        Rule 17(b): in extremis once the centre distance is below this [m] (100 m, 5 s at 20 m/s) ...
    in_extremis_tcpa_s : float
        ... or once 0 < TCPA <= this [s] (10) with |DCPA| < in_extremis_range_m (a close pass is still
        predicted).
    """

    dcpa_max_m: float = 300.0
    tcpa_min_s: float = 30.0
    detection_range_m: float = 500.0
    head_sector_deg: float = 22.5
    abaft_beam_deg: float = 22.5
    head_on_course_tol_deg: float = 22.5
    risk_release_hold_s: float = 0.0
    own_radius_m: float = OWN_RADIUS_M
    near_miss_m: float = 7.0
    min_acceptable_m: float = 30.0
    action_course_deg: float = 30.0
    action_speed_frac: float = 0.5
    action_onset_course_deg: float = 5.0
    action_onset_speed_frac: float = 0.1
    early_action_lead_s: float = 15.0
    max_action_delay_s: float = 5.0
    encounter_merge_gap_s: float = 5.0
    stand_on_course_tol_deg: float = 10.0
    stand_on_speed_tol_frac: float = 0.2
    in_extremis_range_m: float = 100.0
    in_extremis_tcpa_s: float = 10.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ColregsInputError(f"ColregsConfig.{f.name}: expected a number, got {value!r}")
            if not math.isfinite(value):
                raise ColregsInputError(f"ColregsConfig.{f.name}: must be finite, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        positive = ("dcpa_max_m", "tcpa_min_s", "detection_range_m", "action_course_deg",
                    "action_speed_frac", "early_action_lead_s")
        non_negative = ("own_radius_m", "near_miss_m", "min_acceptable_m", "action_onset_course_deg",
                        "action_onset_speed_frac", "stand_on_course_tol_deg", "stand_on_speed_tol_frac",
                        "in_extremis_range_m", "in_extremis_tcpa_s", "head_on_course_tol_deg",
                        "max_action_delay_s", "encounter_merge_gap_s", "risk_release_hold_s")
        for name in positive:
            if getattr(self, name) <= 0.0:
                raise ColregsInputError(f"ColregsConfig.{name}: must be > 0, got {getattr(self, name)!r}")
        for name in non_negative:
            if getattr(self, name) < 0.0:
                raise ColregsInputError(f"ColregsConfig.{name}: must be >= 0, got {getattr(self, name)!r}")
        if not 0.0 < self.head_sector_deg < 90.0:
            raise ColregsInputError(
                f"ColregsConfig.head_sector_deg: must be in (0, 90), got {self.head_sector_deg!r}")
        if not 0.0 <= self.abaft_beam_deg < 90.0:
            raise ColregsInputError(
                f"ColregsConfig.abaft_beam_deg: must be in [0, 90), got {self.abaft_beam_deg!r}")
        if self.head_on_course_tol_deg > 90.0:
            raise ColregsInputError("ColregsConfig.head_on_course_tol_deg: must be <= 90, got "
                                    f"{self.head_on_course_tol_deg!r}")
        if self.near_miss_m > self.min_acceptable_m:
            raise ColregsInputError(
                f"ColregsConfig.near_miss_m ({self.near_miss_m}) must not exceed min_acceptable_m "
                f"({self.min_acceptable_m})")

    @property
    def head_sector_rad(self) -> float:
        """Half-width of R1 [rad]."""
        return math.radians(self.head_sector_deg)

    @property
    def astern_sector_start_rad(self) -> float:
        """Start of R3, 90 deg + abaft_beam, measured clockwise from the bow [rad]."""
        return math.radians(90.0 + self.abaft_beam_deg)

    @property
    def head_on_course_tol_rad(self) -> float:
        """Tolerance on reciprocal courses for HO [rad]."""
        return math.radians(self.head_on_course_tol_deg)

    @classmethod
    def from_mapping(cls, values: dict[str, Any], where: str = "config") -> ColregsConfig:
        """
        Build from a mapping (e.g. a YAML ``cas:`` block); unknown keys are errors naming ``where``.
        """
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ColregsInputError(f"{where}: unknown ColregsConfig key(s) {', '.join(unknown)}")
        return cls(**values)

    def to_dict(self) -> dict[str, float]:
        """Plain mapping of every field."""
        return dataclasses.asdict(self)
