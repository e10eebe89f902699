"""
Field dictionaries of ``usv_msgs/Encounter(Array)`` (topic ``encounters``) and their parsing back.

Pure (no rclpy). Encounters carry no positions, so no frame conversion: ranges [m], times [s], bearings
relative to the own bow, clockwise [rad], as in the core.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

from usv_model.frames import course_over_ground
from usv_model.msgfields import header_fields, state_from_own_ship

from .types import Encounter, Role, Situation, VesselState


def encounter_fields(enc: Encounter) -> dict[str, Any]:
    """``usv_msgs/Encounter`` fields of a core :class:`Encounter`."""
    return {
        "target_id": str(enc.target_id),
        "situation": int(enc.situation),
        "role": int(enc.role),
        "risk": bool(enc.risk),
        "dcpa_m": float(enc.dcpa),
        "tcpa_s": float(enc.tcpa),
        "range_m": float(enc.range),
        "bearing_rad": float(enc.bearing),
    }


def encounter_array_fields(encounters: Iterable[Encounter], t: float) -> dict[str, Any]:
    """``usv_msgs/EncounterArray`` of the encounters assessed at ``t`` [s]."""
    return {"header": header_fields(t), "encounters": [encounter_fields(e) for e in encounters]}


def encounter_from_msg(msg: Any) -> Encounter:
    """Core :class:`Encounter` of an Encounter message."""
    return Encounter(str(msg.target_id), Situation(int(msg.situation)), Role(int(msg.role)), bool(msg.risk),
                     float(msg.dcpa_m), float(msg.tcpa_s), float(msg.range_m), float(msg.bearing_rad))


def encounters_from_array(msg: Any) -> list[Encounter]:
    """Core encounters of an EncounterArray message."""
    return [encounter_from_msg(e) for e in msg.encounters]


def encounter_array_problems(msg: Any) -> list[str]:
    """Reasons an EncounterArray cannot be used (non-finite numbers, unknown enums); empty when fine."""
    problems = []
    for e in msg.encounters:
        for name in ("dcpa_m", "tcpa_s", "range_m", "bearing_rad"):
            value = getattr(e, name)
            if not math.isfinite(value):
                problems.append(f"encounter {e.target_id!r}: {name} is not finite ({value})")
        if e.situation not in {int(s) for s in Situation}:
            problems.append(f"encounter {e.target_id!r}: unknown situation {e.situation}")
        if e.role not in {int(r) for r in Role}:
            problems.append(f"encounter {e.target_id!r}: unknown role {e.role}")
        if math.isfinite(e.range_m) and e.range_m < 0.0:
            problems.append(f"encounter {e.target_id!r}: negative range {e.range_m}")
    return problems


def own_vessel_state(msg: Any) -> VesselState:
    """Own position, course and speed over ground (eq. 3) of a ``usv_msgs/OwnShipState`` (NED)."""
    s, _t = state_from_own_ship(msg)
    course, speed = course_over_ground(float(s[2]), float(s[3]), float(s[4]))
    return VesselState(float(s[0]), float(s[1]), course, speed, float(msg.radius_m), str(msg.id))
