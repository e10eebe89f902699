"""
``usv-cas batch``: every case of a suite through the in-process closed loop, on Dask distributed.

Method. The client expands the suite (:mod:`usv_bringup.suite`), writes each case's scenario file to
``DIR/scenarios/<case_id>.yaml`` and submits one task per case not yet in ``DIR/results.sqlite``. A task
(:func:`run_case`, on a worker) parses the scenario text and runs it with :func:`usv_sim.cli.execute`,
the function behind ``usv-cas run``, writing only ``trajectory.csv`` and ``metrics.json`` to
``DIR/cases/<case_id>/`` (no bag, no report.png: the batch report draws its pictures from the
trajectory). It returns the case's row and its encounter rows; a case that raises returns an error row
with the traceback instead, and the batch goes on. The client stores each result as it arrives
(:class:`usv_bringup.results.ResultsDB`, one transaction per case).

Choices:

* Cluster: a ``LocalCluster`` of ``workers`` processes (``processes=True``, one thread each: the loop
  is single-threaded Python + numba), bound to 127.0.0.1, no dashboard; or, with ``scheduler``, any
  running Dask scheduler (``dask scheduler`` + ``dask worker``, dask-jobqueue on Slurm/PBS, Kubernetes):
  its workers need this package and a file system that shares DIR with the client.
* Numba: a worker plugin (``WarmUpPlugin``, :func:`warm_up_kernels`) runs a 3 s case with a target,
  both obstacle shapes and the paper disturbance when a worker starts, so every kernel is compiled (or
  loaded from numba's on-disk cache) and every module imported once per worker process, before its
  first case; no case's wall time contains a compilation.
* Flow: at most ``window`` tasks are in flight (4 per worker); a task whose worker dies is rerun by
  Dask on another worker. A result lost to the cluster (e.g. ``KilledWorker`` after repeated deaths) is
  not stored: ``--resume`` runs it again. A SIGKILL of the client loses the results in flight only; every
  stored case is whole (one transaction), and stored cases are skipped on resume.
"""
from __future__ import annotations

import contextlib
import functools
import logging
import math
import os
import socket
import subprocess
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, TextIO

from .errors import BatchError
from .results import RESULTS_FILE, ResultsDB, encounter_row
from .suite import Case, Suite, write_cases

CASES_DIR = "cases"
SCENARIOS_DIR = "scenarios"
#: Tasks in flight per worker: enough to keep every worker busy while the client stores results.
TASKS_PER_WORKER = 4
#: How long a batch waits for the first worker of a cluster [s].
WORKER_WAIT_S = 120.0
#: Dask settings of the workers of our own LocalCluster (a cluster given by --scheduler keeps its own).
LOCAL_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "2s",
    # Dask's default also sets MALLOC_TRIM_THRESHOLD_=65536, which fixes glibc's trim threshold (and its
    # dynamic mmap threshold) low: the loop's many small numpy arrays then cost some 5 % more
    "distributed.nanny.pre-spawn-environ": {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1,
                                            "OPENBLAS_NUM_THREADS": 1},
}
#: The warm-up scenario of :class:`WarmUpPlugin`: own ship, one target, a circle and a polygon, 3 s.
WARM_UP_SCENARIO: dict[str, Any] = {
    "schema": "usv-scenario/1", "name": "warm-up", "duration_s": 3.0,
    "own_ship": {"position": {"east": 0.0, "north": 0.0}, "course_deg": 0.0, "speed_mps": 8.0,
                 "goal": {"east": 0.0, "north": 1000.0, "radius_m": 20.0}},
    "vessels": [{"id": "TV1", "position": {"east": 0.0, "north": 300.0}, "course_deg": 180.0,
                 "speed_mps": 8.0}],
    "static_obstacles": [{"type": "circle", "east": 80.0, "north": 150.0, "radius_m": 20.0},
                         {"type": "polygon", "points": [[-150.0, 100.0], [-90.0, 100.0], [-120.0, 160.0]]}],
    "disturbance": "paper",
}


@functools.cache
def code_version() -> str:
    """``git describe --always --dirty`` of this checkout, else the package version."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "describe", "--always", "--dirty", "--tags"],
                             capture_output=True, text=True, timeout=10.0, check=False)
    except (OSError, subprocess.SubprocessError):
        out = None
    if out is not None and out.returncode == 0 and out.stdout.strip():
        return out.stdout.strip()
    from .cli import __version__

    return __version__


def warm_up_kernels() -> float:
    """
    Run :data:`WARM_UP_SCENARIO` once as a case runs (loop, trajectory.csv, metrics.json with the
    evaluator's verdicts, into a temporary directory): every numba kernel is compiled or loaded and every
    module a case needs is imported. Return its wall time [s].
    """
    import tempfile

    from usv_sim.cli import execute
    from usv_sim.scenario import scenario_from_mapping

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="usv-cas-warm-up-") as tmp:
        execute(scenario_from_mapping(WARM_UP_SCENARIO, "<warm-up>"), Path(tmp), bag=False, report=False)
    return time.perf_counter() - t0


def _worker_plugin_class() -> type:
    from distributed.diagnostics.plugin import WorkerPlugin

    class WarmUpPlugin(WorkerPlugin):
        """Compile the numba kernels once when a worker starts (module docstring)."""

        name = "usv-cas-warm-up"

        def setup(self, worker: Any) -> None:
            worker.usv_cas_warm_up_s = warm_up_kernels()

    return WarmUpPlugin


def _relative_bearing_deg(log: Any, own_id: str, target_id: str, t: float | None) -> float | None:
    """Bearing of ``target_id`` from the own bow (course over ground) at time ``t`` [deg], from the log."""
    if t is None or target_id not in log.vessels:
        return None
    k = min(max(round(t / 0.1), 0), len(log.t) - 1)
    own, tgt = log.vessels[own_id], log.vessels[target_id]
    b = math.atan2(tgt.y[k] - own.y[k], tgt.x[k] - own.x[k]) - own.course[k]
    return round(math.degrees(b) % 360.0, 2)


def run_case(task: dict[str, Any]) -> dict[str, Any]:
    """
    Run one case on a worker: parse its scenario text, run it as ``usv-cas run`` does, return its rows.

    Parameters
    ----------
    task : dict
        ``case_id``, ``yaml`` (the scenario text), ``source`` (its file, for messages), ``run_dir``
        (absolute; trajectory.csv and metrics.json go there) and the case's identifying columns
        (``suite``, ``kind``, ``seed``, ``param_hash``, ``params``, ``scenario_file``, ``run_dir_rel``).

    Returns
    -------
    dict
        ``case`` (the ``cases`` row) and ``encounters`` (its ``encounters`` rows). Never raises for a
        failing case: the row then has ``status`` "error" and the traceback.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {k: task[k] for k in ("case_id", "suite", "kind", "seed", "param_hash", "params",
                                                "scenario_file")}
    row.update(run_dir=task["run_dir_rel"], code_version=code_version(),
               worker=f"{socket.gethostname()}:{os.getpid()}")
    encounters: list[dict[str, Any]] = []
    try:
        from usv_sim.cli import execute
        from usv_sim.scenario import parse_scenario

        scenario = parse_scenario(task["yaml"], source=task["source"])
        result = execute(scenario, Path(task["run_dir"]), bag=False, report=False)
        m = result["metrics"]
        clear = m["min_clearance_m"]
        own_id = scenario.own.id
        for seq, record in enumerate(m.get("encounters", [])):
            bearing = _relative_bearing_deg(result["log"], own_id, record.get("target_id", ""),
                                            record.get("onset_t_s"))
            encounters.append(encounter_row(task["case_id"], seq, own_id, record, bearing))
        row.update(
            status="ok", collision=int(bool(m["collision"])), reached_goal=int(bool(m["reached_goal"])),
            min_clearance_static_m=clear["static"], min_clearance_vessels_m=clear["vessels"],
            min_clearance_m=clear["all"], time_to_goal_s=m["time_to_goal_s"],
            path_length_m=m["path_length_m"], avg_speed_mps=m["table"]["speed_mps"]["average"],
            compute_ms_median=m["compute_time_ms"]["median"], compute_ms_p99=m["compute_time_ms"]["p99"],
            sim_time_s=m["run"]["sim_time_s"], encounter_count=len(encounters),
            rules_failed=sum(1 for e in encounters for r in ("8", "13", "14", "15", "16", "17")
                             if e[f"rule_{r}"] == "fail"),
            error=None)
    except Exception:
        encounters = []
        row.update(status="error", error=traceback.format_exc(), encounter_count=0, rules_failed=None)
    row["wall_time_s"] = round(time.perf_counter() - t0, 4)
    return {"case": row, "encounters": encounters}


class BatchProgress:
    """
    The progress bar of a batch on a text stream: cases done, cases/min, ETA, failures so far.

    On a terminal the line is redrawn in place at most 5 times a second; into a file or pipe a line is
    written every 10 % of the cases (and at the end).
    """

    def __init__(self, stream: TextIO | None, total: int, skipped: int = 0, label: str = "batch"):
        self.stream = stream
        self.total = total
        self.skipped = skipped
        self.label = label
        self.done = 0
        self.errors = 0
        self.lost = 0
        self._t0 = time.perf_counter()
        self._last = 0.0
        self._next_line = 0.1
        self._live = bool(stream is not None and getattr(stream, "isatty", lambda: False)())

    def start(self) -> None:
        """Start the clock (when the cluster is up and the first cases are submitted)."""
        self._t0 = time.perf_counter()

    def line(self) -> str:
        """The current progress text."""
        elapsed = time.perf_counter() - self._t0
        rate = 60.0 * self.done / elapsed if elapsed > 0 and self.done else 0.0
        left = self.total - self.done - self.lost
        eta = "-" if rate <= 0 else _duration(60.0 * left / rate)
        width = 24
        filled = int(width * (self.done + self.lost) / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        fail = f", {self.errors} failed" + (f", {self.lost} lost" if self.lost else "")
        return (f"[{self.label}] [{bar}] {self.done}/{self.total} cases{fail}, {rate:.1f} cases/min, "
                f"ETA {eta}" + (f" ({self.skipped} done before)" if self.skipped else ""))

    def update(self, *, error: bool = False, lost: bool = False) -> None:
        """Count one finished (or lost) case and redraw."""
        if lost:
            self.lost += 1
        else:
            self.done += 1
            self.errors += int(error)
        if self.stream is None:
            return
        frac = (self.done + self.lost) / self.total if self.total else 1.0
        now = time.perf_counter()
        if self._live:
            if now - self._last >= 0.2 or frac >= 1.0:
                self._last = now
                self.stream.write("\r" + self.line())
                self.stream.flush()
        elif frac >= self._next_line or frac >= 1.0:
            while self._next_line <= frac:
                self._next_line += 0.1
            self.stream.write(self.line() + "\n")
            self.stream.flush()

    def finish(self) -> None:
        """End the in-place line."""
        if self.stream is not None and self._live:
            self.stream.write("\r" + self.line() + "\n")
            self.stream.flush()


def _duration(seconds: float) -> str:
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds}s"
    if seconds < 3600:
        return f"{seconds // 60}m{seconds % 60:02d}s"
    return f"{seconds // 3600}h{(seconds % 3600) // 60:02d}m"


@dataclass
class BatchSummary:
    """What a batch did: cases of the suite, run now, stored before, failed, lost, wall time."""

    total: int
    ran: int
    skipped: int
    errors: int
    lost: list[str] = field(default_factory=list)
    wall_time_s: float = 0.0
    workers: int = 0

    @property
    def complete(self) -> bool:
        """Every case of the suite is stored."""
        return not self.lost and self.ran + self.skipped == self.total


def task_of(case: Case, out: Path) -> dict[str, Any]:
    """The task of one case (see :func:`run_case`); ``out`` is the batch directory (absolute)."""
    import json

    scenario_rel = f"{SCENARIOS_DIR}/{case.case_id}.yaml"
    run_rel = f"{CASES_DIR}/{case.case_id}"
    return {"case_id": case.case_id, "suite": case.suite, "kind": case.kind, "seed": case.seed,
            "param_hash": case.param_hash, "params": json.dumps(case.params, sort_keys=True),
            "yaml": case.yaml_text(), "source": str(out / scenario_rel), "scenario_file": scenario_rel,
            "run_dir": str(out / run_rel), "run_dir_rel": run_rel}


@contextlib.contextmanager
def dask_client(workers: int, scheduler: str | None) -> Any:
    """A distributed Client: of a new LocalCluster of ``workers`` processes, or of ``scheduler``."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise BatchError(f"--scheduler {scheduler}: cannot connect: {exc}") from exc
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    # a worker's statistical profiler samples the running task's stack every 10 ms and its memory
    # monitor polls every 100 ms: CPU (and the GIL) taken from the cases, for nothing a batch reads
    with dask.config.set(LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None, silence_logs=logging.ERROR)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def run_batch(suite: Suite, cases: Sequence[Case], out: str | Path, *, workers: int = 2,
              scheduler: str | None = None, resume: bool = False, progress: TextIO | None = None,
              on_stored: Callable[[dict[str, Any]], None] | None = None) -> BatchSummary:
    """
    Run ``cases`` of ``suite`` on Dask and store their results in ``out/results.sqlite``.

    Parameters
    ----------
    suite : Suite
        The suite the cases came from (its name and text tie the results database to it).
    cases : sequence of Case
        Usually ``expand_suite(suite).cases``.
    out : path
        The batch directory (created).
    workers : int
        Worker processes of the LocalCluster (ignored with ``scheduler``).
    scheduler : str, optional
        Address of a running scheduler (``tcp://host:8786``).
    resume : bool
        Skip the cases already stored; without it a directory holding results is refused.
    progress : text stream, optional
        Where to draw the progress bar (e.g. ``sys.stderr``).
    on_stored : callable, optional
        Called with each stored ``cases`` row.

    Returns
    -------
    BatchSummary

    Raises
    ------
    BatchError
        Results of another suite in ``out``, results without ``resume``, a case whose scenario changed
        since it was stored, or no scheduler at ``scheduler``.
    """
    import hashlib

    from distributed import as_completed

    out = Path(out).resolve()
    if workers < 1:
        raise BatchError(f"--workers must be >= 1, got {workers}")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise BatchError(f"{out}: cannot create the batch directory: {exc.strerror or exc}") from exc
    t_start = time.perf_counter()
    db = ResultsDB(out / RESULTS_FILE)
    try:
        db.claim(suite.name, hashlib.sha256(suite.text.encode()).hexdigest(), resume=resume)
        stored = db.finished()
        changed = [c.case_id for c in cases if c.case_id in stored and stored[c.case_id] != c.param_hash]
        if changed:
            raise BatchError(f"{out / RESULTS_FILE}: case {changed[0]} (and {len(changed) - 1} more) was "
                             "stored with another scenario (the suite or --set changed); use another --out")
        write_cases(cases, out / SCENARIOS_DIR, suite.source)
        todo = [c for c in cases if c.case_id not in stored]
        summary = BatchSummary(total=len(cases), ran=0, skipped=len(cases) - len(todo), errors=0)
        bar = BatchProgress(progress, len(todo), summary.skipped)
        if not todo:
            summary.wall_time_s = time.perf_counter() - t_start
            return summary
        with dask_client(workers, scheduler) as client:
            try:
                client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except TimeoutError as exc:
                raise BatchError(f"{scheduler or 'the local cluster'}: no worker joined within "
                                 f"{WORKER_WAIT_S:g} s") from exc
            client.register_plugin(_worker_plugin_class()())
            summary.workers = len(client.scheduler_info(n_workers=-1).get("workers", {}))
            window = TASKS_PER_WORKER * max(1, summary.workers)
            queue = iter(todo)
            ids: dict[Any, str] = {}

            def submit() -> Any:
                case = next(queue, None)
                if case is None:
                    return None
                future = client.submit(run_case, task_of(case, out), key=f"usv-case-{case.case_id}",
                                       pure=False, retries=0)
                ids[future.key] = case.case_id
                return future

            bar.start()
            first = [f for f in (submit() for _ in range(window)) if f is not None]
            pending = as_completed(first)
            for future in pending:
                case_id = ids.pop(future.key)
                try:
                    result = future.result()
                except Exception as exc:  # lost to the cluster (KilledWorker, ...): not stored, resumable
                    summary.lost.append(f"{case_id}: {type(exc).__name__}: {exc}")
                    bar.update(lost=True)
                else:
                    row = result["case"]
                    row["finished_at"] = datetime.now(timezone.utc).isoformat(timespec="seconds")
                    if db.store(row, result["encounters"]):
                        summary.ran += 1
                        summary.errors += int(row["status"] != "ok")
                        if on_stored is not None:
                            on_stored(row)
                    bar.update(error=row["status"] != "ok")
                future.release()
                nxt = submit()
                if nxt is not None:
                    pending.add(nxt)
        bar.finish()
    finally:
        db.close()
    summary.wall_time_s = time.perf_counter() - t_start
    return summary


def rerun_command(batch_dir: str | Path, case_id: str) -> str:
    """The command that re-runs one case of a batch alone (with the bag and report.png)."""
    return f"usv-cas run {Path(batch_dir) / SCENARIOS_DIR / (case_id + '.yaml')} --out runs/{case_id}"

