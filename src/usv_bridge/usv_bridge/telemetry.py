"""
Autopilot telemetry to the model state and AIS_VESSEL to target reports, with honest time stamps.

Time: every telemetry message carries the autopilot's ``time_boot_ms`` (ArduPilot stamps it when it
sends, ``GCS_MAVLINK::send_global_position_int``). :class:`AutopilotClock` maps that boot time to the
caller's clock (ROS time in the node): with ``TIMESYNC`` (the autopilot answers a request ``tc1 = 0`` with
its boot time in ns, ``GCS_MAVLINK::handle_timesync``) the offset of the exchange with the shortest round
trip in a window wins; without answers, the lower envelope of (receive time - boot time), which bounds the
offset plus the shortest link latency, so that a stamp is never later than the reception. A boot time that
runs backwards by more than a second is a reboot: the clock starts over.

Freshness: a state is made only from a new ``GLOBAL_POSITION_INT`` together with an ``ATTITUDE`` sent within
``max_age_s`` of it, and only while the position itself is younger than ``max_age_s``; it is stamped with
the position's autopilot time. A pose is never stamped twice (:meth:`OwnShipTelemetry.take_state`).

Frames: GLOBAL_POSITION_INT lat/lon [degE7] -> NED through a :class:`GeoOrigin`; vx north, vy east [cm/s];
ATTITUDE yaw [rad, clockwise from north] and yawspeed [rad/s]; body velocities u = vx cos psi + vy sin psi,
v = -vx sin psi + vy cos psi (eq. 2 inverted; over ground). The pod angle and thruster speed come from the
servo outputs (``SERVO_OUTPUT_RAW``) through :class:`OutputReadback` or from ``RPM``.

AIS (MAVLink ``AIS_VESSEL``, ArduPilot ``AP_AIS``): ArduPilot sends an unknown COG or SOG as 0 and says so
only in ``flags`` (``AIS_FLAGS_VALID_COG``/``_VALID_VELOCITY``), dimensions only with
``AIS_FLAGS_VALID_DIMENSIONS``, 511 m / 63 m with the "larger than" flags; ``tslc`` is the age of the
vessel's data, so a report is stamped ``reception - tslc``. :func:`report_from_ais_vessel` honours all of
that and names the reason of a rejection.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from usv_core.errors import GeodesyError
from usv_core.geodesy import GeoOrigin
from usv_core.state import DELTA, DELTA_R, PSI, STATE_SIZE, N, R, U, V, X, Y
from usv_core.types import ReportSource, TargetReport, VesselState

#: Faster than this over ground is not a boat's telemetry but a corrupted message [m/s].
MAX_PLAUSIBLE_SPEED_MPS = 60.0
#: Yaw rates beyond this are not a hull's [rad/s].
MAX_PLAUSIBLE_YAW_RATE = 10.0
#: A TIMESYNC exchange slower than this says nothing about the offset [s].
MAX_TIMESYNC_RTT_S = 1.0
#: Exchanges (and envelope samples) the clock keeps [count], and for how long [s].
CLOCK_WINDOW = 20
CLOCK_WINDOW_S = 60.0
#: A boot time this much earlier than the last one is a reboot [s].
REBOOT_BACKSTEP_S = 1.0

# AIS_FLAGS (MAVLink common.xml)
AIS_FLAGS_VALID_COG = 2
AIS_FLAGS_VALID_VELOCITY = 4
AIS_FLAGS_HIGH_VELOCITY = 8
AIS_FLAGS_VALID_DIMENSIONS = 64
AIS_FLAGS_LARGE_BOW_DIMENSION = 128
AIS_FLAGS_LARGE_STERN_DIMENSION = 256
AIS_FLAGS_LARGE_PORT_DIMENSION = 512
AIS_FLAGS_LARGE_STARBOARD_DIMENSION = 1024
#: MMSIs are nine decimal digits.
MAX_MMSI = 999_999_999


class AutopilotClock:
    """
    The offset from the autopilot's boot time to the local clock (see the module docstring).

    All times in seconds; ``now`` is the local clock of the caller.
    """

    def __init__(self) -> None:
        self._sync: deque[tuple[float, float, float]] = deque(maxlen=CLOCK_WINDOW)   # (now, rtt, offset)
        self._envelope: deque[tuple[float, float]] = deque(maxlen=CLOCK_WINDOW)      # (now, rx - boot)
        self._last_boot = -math.inf
        self.reboots = 0
        self.timesync_replies = 0

    def reset(self) -> None:
        """Forget every sample (autopilot reboot)."""
        self._sync.clear()
        self._envelope.clear()
        self._last_boot = -math.inf

    def on_timesync(self, tc1_ns: int, ts1_s: float, now: float) -> bool:
        """Take a TIMESYNC answer (tc1 = autopilot boot time [ns], ts1 = our request time [s])."""
        rtt = now - ts1_s
        if not (0.0 <= rtt <= MAX_TIMESYNC_RTT_S) or tc1_ns <= 0:
            return False
        self.timesync_replies += 1
        self._sync.append((now, rtt, ts1_s + 0.5 * rtt - tc1_ns * 1e-9))
        return True

    def on_boot_time(self, boot_s: float, now: float) -> bool:
        """Take the boot time of a received message; False when it is older than the last (reordered)."""
        if boot_s < self._last_boot - REBOOT_BACKSTEP_S:
            self.reboots += 1
            self.reset()
        elif boot_s < self._last_boot:
            return False
        self._last_boot = boot_s
        self._envelope.append((now, now - boot_s))
        return True

    def _prune(self, now: float) -> None:
        while self._sync and now - self._sync[0][0] > CLOCK_WINDOW_S:
            self._sync.popleft()
        while self._envelope and now - self._envelope[0][0] > CLOCK_WINDOW_S and len(self._envelope) > 1:
            self._envelope.popleft()

    def offset(self, now: float) -> float | None:
        """local = boot + offset [s]; None before any sample."""
        self._prune(now)
        if self._sync:
            return min(self._sync, key=lambda s: s[1])[2]
        if self._envelope:
            return min(e[1] for e in self._envelope)
        return None

    @property
    def synchronised(self) -> bool:
        """True when TIMESYNC answers (not just the envelope) set the offset."""
        return bool(self._sync)

    def to_local(self, boot_s: float, now: float) -> float | None:
        """The local time of an autopilot boot time, never later than ``now``."""
        off = self.offset(now)
        return None if off is None else min(boot_s + off, now)


class RateMeter:
    """Messages per second over a sliding window."""

    def __init__(self, window_s: float = 5.0):
        self.window_s = window_s
        self._times: deque[float] = deque()
        self.count = 0
        self._first = math.inf

    def tick(self, now: float) -> None:
        """Count one message at ``now``."""
        self.count += 1
        self._first = min(self._first, now)
        self._times.append(now)
        self._trim(now)

    def _trim(self, now: float) -> None:
        while self._times and now - self._times[0] > self.window_s:
            self._times.popleft()

    def rate(self, now: float) -> float:
        """Messages per second over the last window [Hz]; 0 before two messages."""
        self._trim(now)
        if now - self._first >= self.window_s:
            return len(self._times) / self.window_s
        if len(self._times) < 2:
            return 0.0
        span = self._times[-1] - self._times[0]
        return (len(self._times) - 1) / span if span > 0 else 0.0


@dataclass(frozen=True)
class OutputReadback:
    """
    Pod angle and thruster speed from the steering and throttle servo outputs (see usv_bridge.ardupilot).

    Attributes
    ----------
    steering, throttle : ServoOutput
        The outputs whose SERVOn_FUNCTION is GroundSteering and Throttle.
    delta_max_rad : float
        Pod angle at full steering output [rad].
    n_max_rps : float
        Thruster speed at full throttle output [r/s].
    """

    steering: object
    throttle: object
    delta_max_rad: float
    n_max_rps: float

    def delta(self, pwm: int) -> float:
        """Pod angle [rad] of the steering output's PWM."""
        return self.steering.fraction_of(pwm) * self.delta_max_rad

    def n(self, pwm: int) -> float:
        """Thruster speed [r/s] of the throttle output's PWM (forward only)."""
        return max(0.0, self.throttle.fraction_of(pwm)) * self.n_max_rps


class TelemetryRejected(ValueError):
    """A telemetry message is out of range; ``reason`` names the check (counted by the caller)."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}{': ' + detail if detail else ''}")
        self.reason = reason


@dataclass
class _Sample:
    boot_s: float
    stamp: float


@dataclass(frozen=True)
class StateSample:
    """A fresh own-ship state: the model state (NED) and its stamp (local clock) [s]."""

    state: np.ndarray
    stamp: float
    age_s: float


class OwnShipTelemetry:
    """
    The latest own-ship telemetry, assembled message by message (see the module docstring).

    Parameters
    ----------
    origin : GeoOrigin
    clock : AutopilotClock
    max_age_s : float
        Oldest position (and largest position-attitude gap) a state is made from [s].
    """

    def __init__(self, origin: GeoOrigin, clock: AutopilotClock, max_age_s: float):
        self.origin = origin
        self.clock = clock
        self.max_age_s = max_age_s
        self.x = self.y = math.nan
        self.vx = self.vy = 0.0
        self.psi = math.nan
        self.r = 0.0
        self.delta = 0.0
        self.n = 0.0
        self.rpm_seen = False
        self.readback: OutputReadback | None = None
        self._pos: _Sample | None = None
        self._att: _Sample | None = None
        self._pos_new = False

    def _stamp(self, boot_ms: int, now: float, kind: str) -> _Sample:
        boot_s = boot_ms * 1e-3
        if not self.clock.on_boot_time(boot_s, now):
            raise TelemetryRejected(f"{kind}: older than the last message", f"time_boot_ms {boot_ms}")
        stamp = self.clock.to_local(boot_s, now)
        assert stamp is not None  # on_boot_time gave the clock a sample
        return _Sample(boot_s, stamp)

    def on_global_position_int(self, boot_ms: int, lat_e7: int, lon_e7: int, vx_cms: int, vy_cms: int,
                               now: float) -> None:
        """Take ``GLOBAL_POSITION_INT``; TelemetryRejected when out of range."""
        lat, lon = lat_e7 * 1e-7, lon_e7 * 1e-7
        if (lat_e7 == 0 and lon_e7 == 0) or not (abs(lat) <= 90.0 and abs(lon) <= 180.0):
            raise TelemetryRejected("GLOBAL_POSITION_INT: no fix", f"lat {lat}, lon {lon}")
        if math.hypot(vx_cms, vy_cms) * 0.01 > MAX_PLAUSIBLE_SPEED_MPS:
            raise TelemetryRejected("GLOBAL_POSITION_INT: implausible speed",
                                    f"vx {vx_cms}, vy {vy_cms} cm/s")
        try:
            x, y = self.origin.to_ned(lat, lon)
        except GeodesyError as exc:
            raise TelemetryRejected("GLOBAL_POSITION_INT: position outside the chart", str(exc)) from exc
        if not (math.isfinite(x) and math.isfinite(y)):
            raise TelemetryRejected("GLOBAL_POSITION_INT: position outside the chart",
                                    f"lat {lat}, lon {lon}")
        self._pos = self._stamp(boot_ms, now, "GLOBAL_POSITION_INT")
        self.x, self.y = x, y
        self.vx, self.vy = vx_cms * 0.01, vy_cms * 0.01
        self._pos_new = True

    def on_attitude(self, boot_ms: int, yaw: float, yawspeed: float, now: float) -> None:
        """Take ``ATTITUDE`` yaw [rad, NED] and yawspeed [rad/s]."""
        if not (math.isfinite(yaw) and math.isfinite(yawspeed)):
            raise TelemetryRejected("ATTITUDE: not finite", f"yaw {yaw}, yawspeed {yawspeed}")
        if abs(yaw) > 2.0 * math.pi + 1e-3 or abs(yawspeed) > MAX_PLAUSIBLE_YAW_RATE:
            raise TelemetryRejected("ATTITUDE: out of range", f"yaw {yaw}, yawspeed {yawspeed}")
        self._att = self._stamp(boot_ms, now, "ATTITUDE")
        self.psi = yaw % (2.0 * math.pi)
        self.r = yawspeed

    def on_servo_output(self, servo_raw: list[int]) -> None:
        """Take ``SERVO_OUTPUT_RAW`` servo1..16_raw [us] (0 = output not driven)."""
        rb = self.readback
        if rb is None:
            return
        steer = servo_raw[rb.steering.output - 1]
        throttle = servo_raw[rb.throttle.output - 1]
        for pwm in (steer, throttle):
            if pwm and not 800 <= pwm <= 2200:
                raise TelemetryRejected("SERVO_OUTPUT_RAW: PWM out of range", f"{pwm} us")
        if steer:
            self.delta = rb.delta(steer)
        if throttle and not self.rpm_seen:
            self.n = rb.n(throttle)

    def on_rpm(self, rpm: float) -> None:
        """Take ``RPM.rpm1`` [r/min] as the thruster speed (ArduPilot sends -1 without a sensor)."""
        if not math.isfinite(rpm) or rpm > 1e6:
            raise TelemetryRejected("RPM: out of range", f"{rpm}")
        if rpm >= 0.0:
            self.rpm_seen = True
            self.n = rpm / 60.0

    def position_age(self, now: float) -> float:
        """Age of the newest position [s] (inf before one)."""
        return math.inf if self._pos is None else now - self._pos.stamp

    def attitude_age(self, now: float) -> float:
        """Age of the newest attitude [s] (inf before one)."""
        return math.inf if self._att is None else now - self._att.stamp

    def take_state(self, now: float) -> StateSample | None:
        """
        The state of a position not yet used, when it and its attitude are fresh; else None.

        A position is used once: the next state needs the next GLOBAL_POSITION_INT.
        """
        if not self._pos_new or self._pos is None:
            return None
        pos, att = self._pos, self._att
        if att is None or abs(att.boot_s - pos.boot_s) > self.max_age_s:
            return None
        age = now - pos.stamp
        if age > self.max_age_s:
            self._pos_new = False
            return None
        self._pos_new = False
        s = np.zeros(STATE_SIZE)
        c, sn = math.cos(self.psi), math.sin(self.psi)
        s[X], s[Y], s[PSI] = self.x, self.y, self.psi
        s[U] = self.vx * c + self.vy * sn
        s[V] = -self.vx * sn + self.vy * c
        s[R] = self.r
        s[DELTA] = s[DELTA_R] = self.delta
        s[N] = self.n
        return StateSample(s, pos.stamp, max(0.0, age))


@dataclass(frozen=True)
class AisFilter:
    """
    Settings of :func:`report_from_ais_vessel`.

    Attributes
    ----------
    default_radius_m : float
        Radius of a target without valid dimensions [m].
    max_age_s : float
        Reports whose data is older (``tslc``) are rejected [s].
    own_mmsi : int
        The own ship's MMSI, never a target (0 = none).
    """

    default_radius_m: float = 10.0
    max_age_s: float = 180.0
    own_mmsi: int = 0


def report_from_ais_vessel(origin: GeoOrigin, msg: object, now: float, settings: AisFilter = AisFilter()
                           ) -> TargetReport:
    """
    A target report of an ``AIS_VESSEL`` message (fields as pymavlink names them); TelemetryRejected with
    the reason when the message cannot give an honest report.

    Course: COG when ``AIS_FLAGS_VALID_COG`` (and < 360 deg), else the true heading when valid (< 360 deg),
    as the NMEA path does; speed only with ``AIS_FLAGS_VALID_VELOCITY`` and without
    ``AIS_FLAGS_HIGH_VELOCITY`` (">= 102.2 kn, by how much unknown"); radius half of bow + stern only with
    ``AIS_FLAGS_VALID_DIMENSIONS`` and neither "larger than" flag, else ``default_radius_m``.
    """
    mmsi = int(msg.MMSI)
    flags = int(msg.flags)
    if not 1 <= mmsi <= MAX_MMSI:
        raise TelemetryRejected("AIS_VESSEL: bad MMSI", str(mmsi))
    if settings.own_mmsi and mmsi == settings.own_mmsi:
        raise TelemetryRejected("AIS_VESSEL: own ship")
    lat_e7, lon_e7 = int(msg.lat), int(msg.lon)
    if (lat_e7 == 0 and lon_e7 == 0) or abs(lat_e7) > 900_000_000 or abs(lon_e7) > 1_800_000_000:
        raise TelemetryRejected("AIS_VESSEL: position not available", f"lat {lat_e7}, lon {lon_e7}")
    tslc = int(msg.tslc)
    if tslc > settings.max_age_s:
        raise TelemetryRejected("AIS_VESSEL: data too old", f"tslc {tslc} s")
    if flags & AIS_FLAGS_VALID_COG and int(msg.COG) < 36000:
        course_cdeg = int(msg.COG)
    elif int(msg.heading) < 36000:
        course_cdeg = int(msg.heading)
    else:
        raise TelemetryRejected("AIS_VESSEL: course not available", f"COG {msg.COG}, heading {msg.heading}, "
                                f"flags {flags:#x}")
    if not flags & AIS_FLAGS_VALID_VELOCITY or int(msg.velocity) >= 65535:
        raise TelemetryRejected("AIS_VESSEL: speed not available", f"flags {flags:#x}")
    if flags & AIS_FLAGS_HIGH_VELOCITY:
        raise TelemetryRejected("AIS_VESSEL: speed not available", "at least 102.2 kn")
    speed = int(msg.velocity) * 0.01
    if speed > MAX_PLAUSIBLE_SPEED_MPS:
        raise TelemetryRejected("AIS_VESSEL: implausible speed", f"{speed} m/s")
    try:
        x, y = origin.to_ned(lat_e7 * 1e-7, lon_e7 * 1e-7)
    except GeodesyError as exc:
        raise TelemetryRejected("AIS_VESSEL: position outside the chart", str(exc)) from exc
    length = int(msg.dimension_bow) + int(msg.dimension_stern)
    large = flags & (AIS_FLAGS_LARGE_BOW_DIMENSION | AIS_FLAGS_LARGE_STERN_DIMENSION)
    if flags & AIS_FLAGS_VALID_DIMENSIONS and not large and length > 0:
        radius = 0.5 * length
    else:
        radius = settings.default_radius_m
    state = VesselState(x=x, y=y, course=math.radians(course_cdeg / 100.0) % (2.0 * math.pi), speed=speed,
                        radius=radius, id=str(mmsi))
    return TargetReport(state=state, stamp_s=max(0.0, now - tslc), source=ReportSource.MAVLINK)
