"""Monte Carlo robustness campaigns: many seeded flights per controller, on Dask.

    scripts/fly sweep SCENARIO --runs N [--algorithms A,B|all] [--vary UNIT.NAME=LOW:HIGH ...]
                     [--set UNIT.NAME=VALUE ...] [--duration S] [--step S] [--seed N]
                     [--onset S] [--coupling gauss-seidel|jacobi|fmpy-jacobi]
                     [--allow-undisturbed] [--workers K | --scheduler ADDRESS]
                     [--out DIR] [--resume]

A *run* is one run index i in 0 .. N-1: one plant seed and one draw of every ``--vary``
parameter, flown by every algorithm (so the algorithms are compared on the same conditions,
paired by run). One (run, algorithm) pair is one *flight*, one task and one row of runs.csv.

Seeds and draws (independent of the number of workers, of their order and of ``--runs``):

* run i's plant ``seed`` is the first 4 bytes (big-endian) of
  SHA-256("quadsim.sweep seed {base} {i}"), masked to 31 bits (the FMU's Integer range), where
  ``base`` is ``--seed`` (default: the scenario's seed);
* each ``--vary UNIT.NAME=LOW:HIGH`` takes u = (the first 8 bytes of
  SHA-256("quadsim.sweep draw {base} {i} UNIT.NAME") >> 11) / 2**53, uniform in [0, 1) -- a
  generator seeded by (base seed, run index, parameter name) -- and draws LOW + (HIGH - LOW) u
  for a Real parameter, LOW + floor((HIGH - LOW + 1) u) for an Integer one (LOW, HIGH whole).

Only parameters of the named FMU (causality ``parameter``, type Real or Integer; not
``controller.algorithm`` nor ``plant.seed``, which the sweep sets itself), with LOW <= HIGH
inside the FMU's declared range, are accepted: anything else is refused before anything runs
(one line, exit status 2). ``--set`` values (the same for every flight) and the scenario's are
checked as ``scripts/fly run`` checks them (name, type, enumeration item, declared range); a
flight that would end at or before the disturbance onset is refused unless
``--allow-undisturbed``. ``plant.m=1.0:1.4`` varies the vehicle while the controller keeps
its nominal model (``controller.m``), which is the point.

Where the flights run: by default a ``LocalCluster`` with one worker process per core
(``--workers K`` to choose), one thread each; ``--scheduler tcp://host:8786`` uses an existing
Dask cluster (its workers need the same Python packages: numpy, fmpy, dask/distributed; not
this repository). The package's code and the FMUs travel to the workers as bytes in one worker
plugin (``quadsim.sweep.ship``), written once per worker into its own local directory keyed by
content hash; each worker process keeps its FMU instances between flights
(``quadsim.sweep.worker``), so a flight costs its flight.

What a sweep writes in DIR (default ``results/sweep-SCENARIO``):

* ``sweep.json`` -- the sweep's definition (format, scenario name and the SHA-256 of the scenario
  file, algorithms, runs, duration, step, seed, onset (and the scenario file's), coupling,
  ``--set`` overrides, varied parameters, the FMUs' SHA-256, every flight's parameters), written
  first; ``--resume`` checks it;
* ``runs.csv`` -- one row per flight, appended and flushed as each finishes (an interrupted sweep
  loses nothing), sorted by run index and algorithm (the FMU's order) at the end. Columns: run,
  seed, one column per varied parameter (``plant.m``: the value set, read back from the FMU after
  the flight), algorithm, status (ok, fmu_error, diverged, worker_error), rmse_x/y/z and
  max_error_x/y/z (m, the true position against the reference over the whole flight, from
  ``quadsim.metrics``), max_error_after_onset_x/y/z (m, from the disturbance onset on; an ok
  flight above ``quadsim.metrics.LOST_THRESHOLD`` there is an excursion: it came back), wall_seconds (the worker's time for the flight: parameters,
  initialisation, the loop, the metrics; not the one-time loading of the FMUs), message.
  Numbers are written with ``repr`` (shortest exact round trip), so the file does not depend
  on where a flight ran -- except wall_seconds, which is a measurement;
* ``summary.json``, ``report.md`` and the figures ``rmse_boxplot.png`` and
  ``eso_rbf_vs_BASELINE.png`` (``quadsim.sweep.report``), written at the end from runs.csv.

``--resume`` flies only the (run, algorithm) pairs missing from DIR/runs.csv (a row with status
worker_error -- a worker that died or a task that raised, not a property of the flight -- counts
as missing); the sweep must be the same (same sweep.json but for ``--runs``, which may grow):
any other difference -- the scenario file's content, duration, step, seed, algorithms, varied
parameters, overrides, onset, coupling, the FMUs -- is refused before anything flies (exit status
2, the message names the field and both values).
The final files are then the same as an uninterrupted sweep's, wall_seconds apart. Without
``--resume``, a DIR that already holds a runs.csv is refused.

Exit status: 0 when the sweep completed (failed flights are results: recorded and counted); 1
when it could not run (FMU build, cluster) or flights failed in the workers (worker_error: run
--resume); 130 / 143 when interrupted by SIGINT / SIGTERM (what was flown is in runs.csv); 2 for
bad arguments (one line on stderr).
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import json
import math
import os
import signal
import sys
import time
import uuid
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import Any, Never

from .. import modeldesc
from .. import scenarios as S
from ..common import (
    UsageError,
    check_algorithms_syntax,
    check_writable,
    count_arg,
    nonnegative_arg,
    parse_algorithms,
    parse_sets,
    positive_arg,
    progress_bar,
    seed_arg,
)
from ..master import COUPLINGS
from ..options import add_params_option, add_vehicle_option, load_scenario, undisturbed_error
from ..scenarios import AXES

STATUSES = ("ok", "fmu_error", "diverged", "worker_error")
RESERVED = {("controller", "algorithm"), ("plant", "seed")}
FORMAT = 2
"""sweep.json's format: 2 added the scenario file's SHA-256, the scenario's own onset, the coupling and the parameter set."""


class SweepError(Exception):
    """A sweep that cannot start or go on (one line); exit status 1."""


def _usage(msg: str) -> Exception:
    return UsageError(msg)


# --- the definition of a sweep ---------------------------------------------------------------


@dataclass
class Vary:
    unit: str
    name: str
    low: float
    high: float
    type: str = "Real"

    @property
    def column(self) -> str:
        return f"{self.unit}.{self.name}"


@dataclass
class Sweep:
    scenario: S.Scenario
    algorithms: list
    runs: int
    duration: float
    step: float
    seed: int
    vary: list
    controller_fmu: str
    plant_fmu: str
    fmu_hashes: tuple = ()
    columns: list = field(default_factory=list)
    coupling: str = "gauss-seidel"
    """The master's coupling order for every flight (quadsim.master.COUPLINGS)."""
    sets: dict = field(default_factory=dict)
    """``--set`` overrides for every flight: ``{"controller": {...}, "plant": {...}}``."""

    def __post_init__(self) -> None:
        if not self.fmu_hashes:
            self.fmu_hashes = (sha256_file(self.controller_fmu), sha256_file(self.plant_fmu))
        self.columns = (
            ["run", "seed"]
            + [v.column for v in self.vary]
            + ["algorithm", "status"]
            + [f"rmse_{a}" for a in AXES]
            + [f"max_error_{a}" for a in AXES]
            + [f"max_error_after_onset_{a}" for a in AXES]
            + ["wall_seconds", "message"]
        )


def sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def run_seed(base: int, run: int) -> int:
    """The plant seed of run ``run`` (see the module docstring)."""
    d = hashlib.sha256(f"quadsim.sweep seed {int(base)} {int(run)}".encode()).digest()
    return int.from_bytes(d[:4], "big") & 0x7FFFFFFF


def unit_draw(base: int, run: int, column: str) -> float:
    """u in [0, 1) for (base seed, run index, parameter name): 53 bits of a SHA-256."""
    d = hashlib.sha256(f"quadsim.sweep draw {int(base)} {int(run)} {column}".encode()).digest()
    return (int.from_bytes(d[:8], "big") >> 11) / float(1 << 53)


def draw(base: int, run: int, v: Vary) -> float | int:
    u = unit_draw(base, run, v.column)
    if v.type == "Integer":
        lo, hi = int(v.low), int(v.high)
        return min(hi, lo + int(math.floor((hi - lo + 1) * u)))
    return min(float(v.high), float(v.low) + (float(v.high) - float(v.low)) * u)


def run_values(sw: Sweep, run: int) -> dict:
    """column -> value of run ``run``'s varied parameters."""
    return {v.column: draw(sw.seed, run, v) for v in sw.vary}


def task(sw: Sweep, run: int, algorithm: str) -> dict:
    """What a worker needs to fly one pair (quadsim.sweep.worker.fly_task)."""
    values = run_values(sw, run)
    sets: dict[str, dict[str, Any]] = {u: dict(sw.sets.get(u, {})) for u in ("controller", "plant")}
    for v in sw.vary:
        sets[v.unit][v.name] = values[v.column]
    seed = run_seed(sw.seed, run)
    cp, pp = sw.scenario.parameters(algorithm, seed, sets)
    return {
        "run": run,
        "algorithm": algorithm,
        "seed": seed,
        "duration": sw.duration,
        "step": sw.step,
        "onset": sw.scenario.onset,
        "controller_params": cp,
        "plant_params": pp,
        "fmus": list(sw.fmu_hashes),
        "varied": [[v.unit, v.name, v.type, values[v.column]] for v in sw.vary],
        "coupling": sw.coupling,
    }


def ordered(algorithms, controller_fmu: str | None = None) -> list:
    """Algorithms in the controller FMU's order (that of runs.csv and of the reports)."""
    return modeldesc.ordered(algorithms, controller_fmu)


def pairs(sw: Sweep) -> list:
    """Every (run, algorithm) pair of the sweep, in runs.csv's order."""
    algs = ordered(sw.algorithms, sw.controller_fmu)
    return [(i, a) for i in range(sw.runs) for a in algs]


def definition(sw: Sweep) -> dict:
    """The content of sweep.json: everything a flight's outcome depends on, and the rules."""
    sc = sw.scenario
    params = {a: dict(zip(("controller", "plant"), sc.parameters(a, 0, sw.sets))) for a in sw.algorithms}
    for p in params.values():
        p["plant"].pop("seed", None)
    # The vehicle's name only when one is flown, so that a sweep.json without one still resumes
    # (its parameters are in "parameters" either way).
    vehicle = {"vehicle": sc.vehicle} if sc.vehicle else {}
    return {
        "format": FORMAT,
        "scenario": sc.name,
        "scenario_sha256": sc.sha256,
        **vehicle,
        "parameter_set": sc.parameter_set,
        "algorithms": ordered(sw.algorithms, sw.controller_fmu),
        "runs": sw.runs,
        "duration": sw.duration,
        "step": sw.step,
        "seed": sw.seed,
        "onset": sc.onset,
        "scenario_onset": sc.file_onset,
        "coupling": sw.coupling,
        "overrides": {u: dict(v) for u, v in sw.sets.items() if v},
        "vary": [{"name": v.column, "low": v.low, "high": v.high, "type": v.type} for v in sw.vary],
        "fmu_sha256": {"controller": sw.fmu_hashes[0], "plant": sw.fmu_hashes[1]},
        "parameters": params,
        "seed_rule": "plant seed of run i: first 4 bytes (big-endian) of SHA-256('quadsim.sweep seed {seed} {i}') & 0x7fffffff",
        "draw_rule": "u = (first 8 bytes of SHA-256('quadsim.sweep draw {seed} {i} {UNIT.NAME}') >> 11) / 2**53; "
        "Real: LOW + (HIGH - LOW) u; Integer: LOW + floor((HIGH - LOW + 1) u)",
    }


# --- checking the arguments -------------------------------------------------------------------


def _number(text: str, what: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise _usage(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(v):
        raise _usage(f"{what}: {text} is not finite")
    return v


def parse_vary(items) -> list:
    out, seen = [], set()
    for item in items or []:
        key, eq, rng = item.partition("=")
        unit, dot, name = key.partition(".")
        lo_text, colon, hi_text = rng.partition(":")
        if not eq or not dot or not name or unit not in ("controller", "plant") or not colon:
            raise _usage(f"--vary takes plant.NAME=LOW:HIGH or controller.NAME=LOW:HIGH, not {item!r}")
        lo, hi = _number(lo_text, f"--vary {key}"), _number(hi_text, f"--vary {key}")
        if lo > hi:
            raise _usage(f"--vary {key}: LOW {lo_text} is above HIGH {hi_text}")
        if key in seen:
            raise _usage(f"--vary {key} is given twice")
        seen.add(key)
        out.append(Vary(unit, name, lo, hi))
    return out


def check_vary(vary: list, controller_md, plant_md) -> None:
    """Fills in each parameter's type; UsageError for a name the FMU does not have as a settable
    Real or Integer parameter, or a range outside the FMU's declared one."""
    mds = {"controller": controller_md, "plant": plant_md}
    for v in vary:
        key = v.column
        if (v.unit, v.name) in RESERVED:
            raise _usage(f"--vary {key}: the sweep sets it ({'--algorithms' if v.name == 'algorithm' else '--seed'})")
        var = {x.name: x for x in mds[v.unit].modelVariables}.get(v.name)
        if var is None:
            raise _usage(f"--vary {key}: the {v.unit} FMU has no variable {v.name!r}")
        if var.causality != "parameter" or var.variability not in ("fixed", "tunable"):
            raise _usage(
                f"--vary {key}: not a parameter of the {v.unit} FMU (causality {var.causality}, variability {var.variability})"
            )
        if var.type not in ("Real", "Integer"):
            raise _usage(f"--vary {key}: a {var.type} parameter cannot be drawn from a range (Real or Integer only)")
        if var.type == "Integer" and (v.low != int(v.low) or v.high != int(v.high)):
            raise _usage(f"--vary {key}: an Integer parameter takes whole LOW:HIGH")
        lo_decl = getattr(var, "min", None)
        hi_decl = getattr(var, "max", None)
        if lo_decl is not None and v.low < float(lo_decl):
            raise _usage(f"--vary {key}: LOW {v.low:g} is below the FMU's minimum {lo_decl}")
        if hi_decl is not None and v.high > float(hi_decl):
            raise _usage(f"--vary {key}: HIGH {v.high:g} is above the FMU's maximum {hi_decl}")
        v.type = var.type
        if v.type == "Integer":
            v.low, v.high = int(v.low), int(v.high)


def register(sub) -> None:
    """The ``sweep`` subcommand of ``quadsim.cli``."""
    p = sub.add_parser("sweep", help="Monte Carlo campaign: many seeded flights per algorithm on Dask, resumable")
    p.add_argument("scenario", metavar="SCENARIO", help="case1, case2, case3, experiment (or a scenario .json file)")
    p.add_argument(
        "--runs",
        type=count_arg("--runs"),
        required=True,
        metavar="N",
        help="number of runs (seeds); each is flown by every algorithm",
    )
    p.add_argument("--algorithms", metavar="A,B|all", help="comma-separated algorithms (default: all)")
    p.add_argument(
        "--vary",
        action="append",
        metavar="UNIT.NAME=LOW:HIGH",
        help="draw this FMU parameter uniformly in [LOW, HIGH] per run, e.g. plant.m=1.0:1.4 (repeatable)",
    )
    p.add_argument(
        "--duration", type=positive_arg("--duration"), metavar="S", help="flight time, s (default: the scenario's)"
    )
    p.add_argument(
        "--step", type=positive_arg("--step"), metavar="S", help="communication step, s (default: the scenario's)"
    )
    p.add_argument(
        "--seed",
        type=seed_arg,
        metavar="N",
        help="base seed; run i's seed is derived from it and i (default: the scenario's)",
    )
    p.add_argument(
        "--onset",
        type=nonnegative_arg("--onset"),
        metavar="S",
        help="move the disturbance onset (and the after-onset window), s (default: the scenario's)",
    )
    p.add_argument(
        "--coupling",
        choices=COUPLINGS,
        default="gauss-seidel",
        help="coupling order of the master for every flight (default gauss-seidel; see scripts/fly run --help)",
    )
    p.add_argument(
        "--allow-undisturbed",
        action="store_true",
        help="fly even when the flights end at or before the disturbance onset (refused otherwise)",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="UNIT.NAME=VALUE",
        dest="sets",
        help="override a parameter for every flight, e.g. controller.gamma=0 (repeatable; see scripts/fly run --help)",
    )
    add_params_option(p)
    add_vehicle_option(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=count_arg("--workers"),
        metavar="K",
        help="LocalCluster worker processes (default: one per core)",
    )
    where.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--out", metavar="DIR", help="output folder (default: results/sweep-SCENARIO)")
    p.add_argument(
        "--resume", action="store_true", help="fly only the (run, algorithm) pairs missing from DIR/runs.csv"
    )


def build_sweep(args, controller_fmu=None, plant_fmu=None) -> Sweep:
    """A checked Sweep from parsed arguments (UsageError for anything wrong); builds the FMUs
    when they are missing or stale, unless their paths are given."""
    sc = load_scenario(args.scenario, getattr(args, "params", None), getattr(args, "vehicle", None))
    check_algorithms_syntax(args.algorithms)
    if getattr(args, "onset", None) is not None:
        sc.onset = args.onset
    duration = sc.duration if args.duration is None else args.duration
    step = sc.step if args.step is None else args.step
    n = round(duration / step)
    if n < 1 or abs(n * step - duration) > 1e-9 * max(1.0, duration):
        raise _usage(f"--duration {duration:g} s must be a whole number (>= 1) of --step {step:g} s")
    vary = parse_vary(args.vary)
    sets = parse_sets(getattr(args, "sets", None))
    for v in vary:
        if v.name in sets.get(v.unit, {}):
            raise _usage(f"--vary {v.column} and --set {v.column} both set it: give one")
    if args.scheduler is not None and not args.scheduler.strip():
        raise _usage("--scheduler needs an address, e.g. tcp://host:8786")
    if controller_fmu is None:
        from ..build import BuildError, ensure_fmus

        try:
            controller_fmu, plant_fmu = ensure_fmus()
        except BuildError as e:
            raise SweepError(str(e)) from None
    # The algorithms are the controller FMU's (built just now if it was stale).
    algorithms = parse_algorithms(args.algorithms, modeldesc.algorithm_names(controller_fmu))
    cmd, pmd = modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)
    check_vary(vary, cmd, pmd)
    from .. import runner

    try:
        runner.check_parameters(cmd, pmd, sc, algorithms, sets, args.seed)
    except ValueError as e:
        raise _usage(str(e)) from None
    if sc.undisturbed(duration) and not getattr(args, "allow_undisturbed", False):
        raise _usage(undisturbed_error(sc, duration))
    seed = sc.seed if args.seed is None else args.seed
    return Sweep(
        sc,
        algorithms,
        args.runs,
        float(duration),
        float(step),
        int(seed),
        vary,
        controller_fmu,
        plant_fmu,
        coupling=getattr(args, "coupling", None) or "gauss-seidel",
        sets=sets,
    )


# --- runs.csv -----------------------------------------------------------------------------------


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    return str(v)


def format_row(sw: Sweep, row: dict) -> list:
    """runs.csv fields of a flight's result (quadsim.sweep.worker.fly_task's dict)."""
    run = int(row["run"])
    values = run_values(sw, run)
    return (
        [str(run), str(run_seed(sw.seed, run))]
        + [_fmt(values[v.column]) for v in sw.vary]
        + [row["algorithm"], row["status"]]
        + [_fmt(None if row["rmse"].get(a) is None else float(row["rmse"][a])) for a in AXES]
        + [_fmt(None if row["max_error"].get(a) is None else float(row["max_error"][a])) for a in AXES]
        + [
            _fmt(
                None
                if (row.get("max_error_after_onset") or {}).get(a) is None
                else float(row["max_error_after_onset"][a])
            )
            for a in AXES
        ]
        + [_fmt(float(row.get("wall_seconds") or 0.0)), " ".join(str(row.get("message", "")).split())]
    )


class RunsFile:
    """DIR/runs.csv opened for appending; every row is flushed as it is written."""

    def __init__(self, path: str, columns: list) -> None:
        self.path = path
        new = not os.path.exists(path) or os.path.getsize(path) == 0
        self.f = open(path, "a", newline="")
        self.w = csv.writer(self.f, lineterminator="\n")
        if new:
            self.w.writerow(columns)
            self.f.flush()

    def write(self, fields: list) -> None:
        self.w.writerow(fields)
        self.f.flush()

    def close(self) -> None:
        self.f.close()


def read_runs(path: str, columns: list) -> list:
    """The complete rows of an existing runs.csv (lists of strings). A last line cut short (a
    sweep killed while writing it) is removed from the file."""
    if not os.path.exists(path):
        return []
    with open(path, "rb") as f:
        data = f.read()
    if data and not data.endswith(b"\n"):
        cut = data.rfind(b"\n") + 1
        with open(path, "r+b") as f:
            f.truncate(cut)
        data = data[:cut]
    lines = data.decode().splitlines(keepends=True)
    if not lines:
        return []
    rows = list(csv.reader(lines))
    if rows[0] != columns:
        raise SweepError(f"{path}: its columns are not this sweep's ({','.join(rows[0][:6])}...)")
    return [r for r in rows[1:] if len(r) == len(columns)]


def sort_key(fields: list, columns: list, order: dict[str, int]) -> tuple[int, int, str]:
    """runs.csv's order: by run, then by algorithm in ``order`` (name -> rank)."""
    alg = fields[columns.index("algorithm")]
    return (int(fields[0]), order.get(alg, len(order)), alg)


def write_sorted(path: str, columns: list, rows: list, controller_fmu: str | None = None) -> None:
    order = {a: k for k, a in enumerate(modeldesc.algorithm_names(controller_fmu))}
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for r in sorted(rows, key=lambda r: sort_key(r, columns, order)):
            w.writerow(r)
    os.replace(tmp, path)


# --- running --------------------------------------------------------------------------------------


def package_files() -> tuple[str, dict]:
    """(SHA-256, {relative path: bytes}) of the quadsim package's Python files, subpackages
    (``quadsim/sweep/``) included."""
    package = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # quadsim/, with its subpackages
    files = {}
    for dirpath, dirnames, names in os.walk(package):
        dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
        for name in sorted(names):
            if name.endswith(".py"):
                path = os.path.join(dirpath, name)
                rel = os.path.relpath(path, os.path.dirname(package)).replace(os.sep, "/")
                with open(path, "rb") as f:
                    files[rel] = f.read()
    h = hashlib.sha256()
    for rel, data in files.items():
        h.update(rel.encode() + b"\0" + hashlib.sha256(data).digest())
    return h.hexdigest(), files


def ship(client, sw: Sweep) -> None:
    """Sends the code and the FMUs to every worker of ``client``'s cluster (and to workers that
    join later) as one worker plugin; see quadsim.sweep.ship."""
    ship_fmus(client, (sw.controller_fmu, sw.plant_fmu), sw.fmu_hashes)


def ship_fmus(client, paths: tuple, hashes: tuple) -> None:
    """:func:`ship` for any pair of FMU files (``paths``) of content ``hashes`` (SHA-256)."""
    import cloudpickle

    from . import ship as sweep_ship

    cloudpickle.register_pickle_by_value(sweep_ship)
    code_hash, files = package_files()
    fmus = {}
    for path, h in zip(paths, hashes):
        with open(path, "rb") as f:
            data = f.read()
        if hashlib.sha256(data).hexdigest() != h:
            raise SweepError(f"{path} changed while the sweep was starting")
        fmus[h] = data
    from .. import master

    native = None
    if master.native_loop() is not None and master.NATIVE_LOOP_PATH:
        with open(master.NATIVE_LOOP_PATH, "rb") as f:
            native = f.read()
    client.register_plugin(sweep_ship.SweepShipment(code_hash, files, fmus, native), name=sweep_ship.PLUGIN_NAME)


def sweep_results_serial(sw: Sweep, todo: list) -> Generator[dict, None, None]:
    yield from results_serial(
        todo, lambda p: task(sw, *p), {sw.fmu_hashes[0]: sw.controller_fmu, sw.fmu_hashes[1]: sw.plant_fmu}
    )


def results_serial(items: list, make_task: Callable[[Any], dict], fmus: dict) -> Generator[dict, None, None]:
    """The result dicts of ``make_task(item)`` for every item, flown one by one in this process
    (``fmus``: content hash -> FMU path); a flight that raises gives a worker_error row."""
    from . import worker as sweep_worker

    sweep_worker.install(fmus)
    try:
        for item in items:
            t = make_task(item)
            try:
                yield sweep_worker.fly_task(t)
            except Exception as e:
                yield _worker_error(t["run"], t["algorithm"], e)
    finally:
        sweep_worker.close_all()


def _worker_error(run, alg, e) -> dict:
    return {
        "run": run,
        "algorithm": alg,
        "status": "worker_error",
        "message": f"{type(e).__name__}: {e}",
        "rmse": {},
        "max_error": {},
        "max_error_after_onset": {},
        "wall_seconds": 0.0,
    }


CHUNK_MAX = 8
"""Most flights in one Dask task (see :func:`chunk_sizes`)."""


def chunk_sizes(flights: int, threads: int) -> list[int]:
    """Flights per Dask task, in submission order: guided, as OpenMP's ``schedule(guided)`` --
    each task takes half of the remaining flights per worker thread, at most :data:`CHUNK_MAX`,
    at least one -- so the batch starts in large tasks and ends in single flights.

    Each task costs a hand-over in the worker (its event loop wakes up, reports the result to
    the scheduler, starts the next task): measured 2-6 ms per task on the loaded 2-core machine,
    against none in a process pool, whose processes take the next call from a pipe already filled.
    Several flights per task amortise that (measured: the median gap between two flights in a
    worker went from 4.8 ms to 0.01 ms). The batch's end costs too: while the last task runs the
    other workers idle, up to a whole task. Equal tasks of 7 flights for 120 flights on 2 workers
    (eight tasks per thread, at most 8 flights each) left up to 0.4 s of a 3.5 s
    batch to one worker; guided tasks end in single flights. The flights, and so the rows, are the
    same whatever the chunking."""
    out = []
    left = int(flights)
    per = 2 * max(1, threads)
    while left > 0:
        size = max(1, min(CHUNK_MAX, left // per))
        out.append(size)
        left -= size
    return out


def sweep_results_dask(sw: Sweep, todo: list, client: Any, ship_first: bool = True) -> Generator[dict, None, None]:
    """The flights' result dicts in completion order of their tasks (:func:`chunk_sizes` flights
    each), at most a few tasks per worker thread in flight."""
    if ship_first:
        ship(client, sw)
    yield from results_dask(todo, lambda p: task(sw, *p), client)


def results_dask(items: list, make_task: Callable[[Any], dict], client: Any) -> Generator[dict, None, None]:
    """The result dicts of ``make_task(item)`` for every item, flown on ``client``'s workers
    (which must have been sent the FMUs: :func:`ship_fmus`) in tasks of :func:`chunk_sizes`
    flights, in completion order; a task that raises gives worker_error rows."""
    from distributed import as_completed

    from . import ship as sweep_ship

    threads = max(1, sum(client.nthreads().values()))
    window = max(8, 2 * threads)
    chunks, start = [], 0
    for size in chunk_sizes(len(items), threads):
        chunks.append(items[start : start + size])
        start += size
    token = uuid.uuid4().hex[:8]
    pending = iter(chunks)
    which = {}
    numbers = iter(range(len(chunks)))
    ac = as_completed(loop=client.loop)

    def submit_next() -> None:
        nxt = next(pending, None)
        if nxt is None:
            return
        tasks = [make_task(item) for item in nxt]
        # the chunk's number keeps keys unique when run indices repeat (several scenarios)
        key = f"quadsim-sweep-{token}-{next(numbers)}-{tasks[0]['run']}-{tasks[0]['algorithm']}-{len(nxt)}"
        fut = client.submit(sweep_ship.fly_many, tasks, key=key, pure=False)
        which[fut.key] = tasks
        ac.add(fut)

    for _ in range(window):
        submit_next()
    try:
        for fut in ac:
            tasks = which.pop(fut.key)
            try:
                rows = fut.result()
            except Exception as e:  # the task raised, or its worker died (KilledWorker)
                rows = [_worker_error(t["run"], t["algorithm"], e) for t in tasks]
            fut.release()
            submit_next()
            yield from rows
    finally:
        for fut in list(ac.futures):
            fut.cancel()


FIELD_NAMES = {
    "scenario": "scenario name",
    "scenario_sha256": "scenario file content (SHA-256)",
    "scenario_onset": "onset in the scenario file",
    "vehicle": "vehicle (--vehicle)",
    "parameter_set": "configuration (--params)",
    "algorithms": "algorithms (--algorithms)",
    "duration": "duration (--duration)",
    "step": "step (--step)",
    "seed": "base seed (--seed)",
    "onset": "disturbance onset (--onset)",
    "coupling": "coupling (--coupling)",
    "overrides": "overrides (--set)",
    "vary": "varied parameters (--vary)",
    "fmu_sha256": "FMUs (SHA-256; rebuilt since?)",
    "parameters": "flight parameters",
    "seed_rule": "seed rule",
    "draw_rule": "draw rule",
}
"""sweep.json's keys as the --resume refusal names them ("different ...")."""


def _first_difference(a: Any, b: Any, path: str = "") -> tuple[str, Any, Any]:
    """(path, a's value, b's value) of the first place where two JSON values differ."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            if a.get(k) != b.get(k):
                return _first_difference(a.get(k), b.get(k), f"{path}.{k}" if path else str(k))
    return path, a, b


def _short(v: Any) -> str:
    if isinstance(v, str) and len(v) == 64:
        return v[:12] + "..."  # a SHA-256
    text = json.dumps(v) if not isinstance(v, str) else v
    return text if len(text) <= 60 else text[:57] + "..."


def difference(key: str, old: Any, new: Any) -> str:
    """'different duration (--duration): 20.0 in sweep.json, 10.0 now' (one clause)."""
    where, a, b = _first_difference(old, new)
    label = FIELD_NAMES.get(key, repr(key))
    at = f", at {where}" if where and isinstance(old, dict) else ""
    return f"different {label}{at}: {_short(a) if a is not None else 'absent'} in sweep.json, {_short(b)} now"


def prepare(sw: Sweep, out: str, resume: bool = False) -> dict:
    """Checks DIR against the sweep before anything flies; returns the (run, algorithm) pairs
    already in DIR/runs.csv (with ``resume``), their rows as lists of strings. UsageError for a
    DIR that holds another sweep, or a runs.csv without ``resume``."""
    runs_path = os.path.join(out, "runs.csv")
    def_path = os.path.join(out, "sweep.json")
    doc = definition(sw)
    done: dict[tuple[int, str], list[str]] = {}
    if not (os.path.exists(runs_path) and os.path.getsize(runs_path) > 0):
        return done
    if not resume:
        raise _usage(f"{runs_path} exists: add --resume to complete that sweep, or choose another --out")
    try:
        with open(def_path) as f:
            old = json.load(f)
    except (OSError, json.JSONDecodeError):
        raise _usage(f"{out} has a runs.csv but no readable sweep.json: not a sweep this command can resume") from None
    if old.get("format") != doc["format"]:
        raise _usage(
            f"--resume: {out}/sweep.json has format {old.get('format')!r}, not {doc['format']} (written by another "
            "version, which did not record everything a flight depends on): it cannot be resumed; use another --out"
        )
    diff = [k for k in doc if k != "runs" and old.get(k) != doc[k]]
    if diff:
        raise _usage(
            f"--resume: {out} holds another sweep: {difference(diff[0], old.get(diff[0]), doc[diff[0]])}; "
            "use the same arguments or another --out"
        )
    if doc["runs"] < old.get("runs", 0):
        raise _usage(f"--resume: {out} has {old['runs']} runs; --runs cannot shrink")
    cols = sw.columns
    for r in read_runs(runs_path, cols):
        run, alg = int(r[0]), r[cols.index("algorithm")]
        if r[cols.index("status")] == "worker_error" or (run, alg) in done:
            continue
        expect = [str(run), str(run_seed(sw.seed, run))] + [_fmt(x) for x in run_values(sw, run).values()]
        if r[: len(expect)] != expect:
            raise SweepError(f"{runs_path}: run {run}'s seed or drawn values are not this sweep's")
        done[(run, alg)] = r
    return done


def run_sweep(
    sw: Sweep, out: str, client=None, resume: bool = False, progress: bool = True, log=None, done: dict | None = None
) -> dict:
    """Flies the missing pairs of ``sw`` (all of them unless ``resume``), on ``client``'s Dask
    cluster or, when ``client`` is None, one by one in this process; writes DIR's files and
    returns the summary (quadsim.sweep.report.summarize). ``done``: :func:`prepare`'s answer,
    when the caller already has it."""
    from . import report as sweep_report

    log = log or (lambda m: print(m, file=sys.stderr, flush=True))
    os.makedirs(out, exist_ok=True)
    if done is None:
        done = prepare(sw, out, resume)
    runs_path = os.path.join(out, "runs.csv")
    doc = definition(sw)
    if done or os.path.exists(runs_path):
        # Rewrite without the rows that will be flown again (worker_error, duplicates, a cut line).
        write_sorted(runs_path, sw.columns, list(done.values()), sw.controller_fmu)
    with open(os.path.join(out, "sweep.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    todo = [p for p in pairs(sw) if p not in done]
    total = len(pairs(sw))
    where = "in this process" if client is None else f"on {len(client.nthreads())} Dask worker(s)"
    log(
        f"sweep {sw.scenario.name}: {sw.runs} runs x {len(sw.algorithms)} algorithm(s) = {total} flights of "
        f"{sw.duration:g} s at {sw.step:g} s"
        + (f"; {len(done)} already in {runs_path}" if done else "")
        + f"; {len(todo)} to fly {where}"
    )
    rf = RunsFile(runs_path, sw.columns)
    bar = progress_bar(len(todo), f"{sw.scenario.name}", progress)
    t0 = time.perf_counter()
    failed = 0
    results = None
    try:
        results = sweep_results_serial(sw, todo) if client is None else sweep_results_dask(sw, todo, client)
        for row in results:
            rf.write(format_row(sw, row))
            failed += row["status"] != "ok"
            if bar is not None:
                bar.update(1)
                if failed:
                    bar.set_postfix_str(f"{failed} failed", refresh=False)
    finally:
        if results is not None:
            results.close()
        if bar is not None:
            bar.close()
        rf.close()
    elapsed = time.perf_counter() - t0
    if todo and elapsed > 0:
        log(
            f"flew {len(todo)} flights in {elapsed:.1f} s ({len(todo) / elapsed:.2f} flights/s)"
            + (f"; {failed} failed" if failed else "")
        )
    rows = read_runs(runs_path, sw.columns)
    write_sorted(runs_path, sw.columns, rows, sw.controller_fmu)
    rows = read_runs(runs_path, sw.columns)
    summary = sweep_report.summarize(doc, sw.columns, rows)
    sweep_report.write(out, doc, sw.columns, rows, summary)
    return summary


# --- the cluster ---------------------------------------------------------------------------------


def cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


WORKER_ENVIRON = {"OMP_NUM_THREADS": 1, "MKL_NUM_THREADS": 1, "OPENBLAS_NUM_THREADS": 1}
"""What a LocalCluster's nannies put into their workers' environment: Dask's own
``distributed.nanny.pre-spawn-environ`` without its ``MALLOC_TRIM_THRESHOLD_=65536``. That
setting makes glibc return freed memory to the system at once and turns off malloc's adaptive
mmap threshold, so every flight's recorded series (arrays of 60 000 samples, above the 128 kB
mmap threshold) were mapped, page-faulted and unmapped afresh: 54.3 ms per 20 s Case 2 flight in
a worker against 50.4 ms without it (1 worker, 3 batches of 60 flights each), and a process
pool started after the cluster inherited it from the nanny's process. ``QUADSIM_DASK_MALLOC_TRIM``
puts a value back for an experiment."""

QUIET_CLUSTER = {
    "distributed.admin.tick.interval": os.environ.get("QUADSIM_DASK_TICK", "1s"),
    "distributed.admin.system-monitor.interval": os.environ.get("QUADSIM_DASK_SYSTEM_MONITOR", "5s"),
    "distributed.worker.memory.monitor-interval": os.environ.get("QUADSIM_DASK_MEMORY_MONITOR", "1s"),
    "distributed.nanny.pre-spawn-environ": dict(
        WORKER_ENVIRON,
        **(
            {"MALLOC_TRIM_THRESHOLD_": os.environ["QUADSIM_DASK_MALLOC_TRIM"]}
            if "QUADSIM_DASK_MALLOC_TRIM" in os.environ
            else {}
        ),
    ),
}
"""The LocalCluster's configuration: its workers' environment (:data:`WORKER_ENVIRON`) and its
housekeeping intervals (Dask's defaults: 20 ms, 500 ms, 100 ms). Its scheduler and client live
in the sweep's own process and take CPU from the workers on a machine whose cores they fill: on
2 cores with 2 idle workers that process used 0.029 cores with the defaults and 0.012 with
these, 0.060 against 0.047 while flying (``tick``: the event-loop watchdog; ``system-monitor``:
the dashboard's CPU/memory samples; the memory monitor: the workers' RSS against their limit,
which flights never approach). Nothing of a flight's result depends on them; the environment
variables override them for an experiment. An external scheduler (``--scheduler``) keeps its
own configuration."""


def local_cluster(workers: int) -> Any:
    """A LocalCluster of ``workers`` processes with one thread each, on 127.0.0.1, no dashboard
    (its HTTP endpoint on a free port), its logs limited to errors, with the housekeeping
    intervals of :data:`QUIET_CLUSTER` (the nannies pass them on to their workers)."""
    import logging

    import dask
    from distributed import LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)
    with dask.config.set(QUIET_CLUSTER):
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
            silence_logs=logging.ERROR,
        )


def connect(scheduler: str, timeout: float = 10.0) -> Any:
    from distributed import Client

    try:
        return Client(scheduler, timeout=f"{timeout}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError) as e:
        raise SweepError(
            f"cannot reach the Dask scheduler at {scheduler}: {' '.join(str(e).split()) or type(e).__name__}"
        ) from None


class Interrupted(BaseException):
    """SIGINT or SIGTERM while :func:`interrupts` is active (``signum``: which)."""

    def __init__(self, signum) -> None:
        self.signum = signum


@contextlib.contextmanager
def interrupts() -> Generator[None, None, None]:
    """Within the block, SIGINT and SIGTERM raise :class:`Interrupted` (so the ``finally``
    clauses of the code they stop still run and what was flown stays written); the previous
    handlers are back when it ends. The sweep's and the campaigns' main functions use it."""

    def on_signal(signum, frame) -> Never:
        raise Interrupted(signum)

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def main(args) -> int:
    from ..build import ROOT

    try:
        sw = build_sweep(args)
    except SweepError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    ps = (f"-{sw.scenario.vehicle}" if sw.scenario.vehicle else "") + (
        f"-{sw.scenario.parameter_set}" if sw.scenario.parameter_set else ""
    )
    out = args.out or os.path.join(ROOT, "results", f"sweep-{sw.scenario.name}{ps}")
    check_writable(out)
    try:
        done = prepare(sw, out, args.resume)
    except SweepError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1

    cluster = client = None
    try:
        with interrupts():
            if not [p for p in pairs(sw) if p not in done]:
                pass  # nothing to fly: no cluster, the final files are rewritten from runs.csv
            elif args.scheduler:
                client = connect(args.scheduler)
            else:
                from distributed import Client

                cluster = local_cluster(args.workers or cores())
                client = Client(cluster, set_as_default=False)
            summary = run_sweep(sw, out, client=client, resume=args.resume, done=done)
    except Interrupted as e:
        rows = max(0, _line_count(os.path.join(out, "runs.csv")) - 1)
        print(
            f"quadsim: interrupted; {rows} flight(s) are in {out}/runs.csv: the same command with --resume "
            "flies the rest",
            file=sys.stderr,
        )
        return 128 + e.signum
    except SweepError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    finally:
        for thing in (client, cluster):
            if thing is not None:
                try:
                    thing.close()
                except BaseException:
                    pass
    from . import report as sweep_report

    print(sweep_report.table_text(summary))
    print(f"wrote {out}/runs.csv, summary.json, report.md", file=sys.stderr)
    lost = sum(f["worker_error"] for f in summary["failed"].values())
    if lost:
        print(
            f"quadsim: {lost} flight(s) failed in the Dask workers, not in the FMUs (status worker_error, "
            "message in runs.csv): the same command with --resume flies them again",
            file=sys.stderr,
        )
        return 1
    return 0


def _line_count(path: str) -> int:
    try:
        with open(path, "rb") as f:
            return sum(1 for _ in f)
    except OSError:
        return 0
