"""Golden results: the exact bits of a short flight of every scenario with every algorithm.

``tests/golden/flights.json`` holds, for each scenario of ``scenarios/`` (the ``train_*`` ones
too) and each algorithm the controller FMU's modelDescription lists, what the project's master
records in a short flight. ``scripts/fly golden`` flies them exactly as ``scripts/fly run
SCENARIO --duration 3 --onset 1`` does (:func:`quadsim.runner.run_scenario`: one master reused
across the algorithms of a scenario, the scenario's own parameters and the FMUs' defaults
otherwise), and ``tests/python/test_golden.py`` flies them again and compares bit for bit. The
comparison is exact on every machine: a build or a maths library that rounds one operation
differently fails it, and the report says which flights and columns moved and by how much.

What a flight's entry holds, for the recording's columns (``time`` and every recorded variable,
ordered as the file's ``columns`` list: ``time`` first, the others by name):

* ``sha256``: the SHA-256 of all columns' values as raw little-endian float64 bytes, one column
  after the other in that order;
* ``rows``: the number of recorded rows (communication points t_0 .. t_n);
* ``columns``: per column ``[final value, digest]``: the last row's value as an exact hex float
  (``float.hex``) and the first 12 hex digits of that column's own SHA-256, so a difference
  names its columns and the size of the change at the end of the flight;
* ``error`` (only when there was one): the FMU error that ended the flight early.

The flights are short: :data:`DURATION` s with the disturbance onset moved to :data:`ONSET` s,
and the disturbances timed by the scenario's own parameters moved into the flight too (each an
override as ``--set`` gives it, listed under the scenario's ``set``): random pushes start within
:data:`PUSH_WINDOW` s after the onset, a rotor fault strikes at :data:`FAULT_ONSET` s.

The file is deterministic: keys sorted at every level, one column per line, so a regenerated
file's diff shows which flights and columns changed. ``scripts/fly golden`` checks the file
(exit status 1 when a flight differs); ``scripts/fly golden --write`` rewrites it and prints
what changed. A changed file is committed with a message that says why the numbers changed.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import tempfile
import time
from typing import Any

import numpy as np

from . import modeldesc, runner
from . import scenarios as S
from .build import ROOT
from .master import Result

GOLDEN_PATH = os.path.join(ROOT, "tests", "golden", "flights.json")
DURATION = 3.0
"""s: the length of every golden flight."""
ONSET = 1.0
"""s: the disturbance onset of every golden flight (the scenarios' own is 10-25 s)."""
PUSH_WINDOW = 1.0
"""s: random pushes start uniformly within this long after the onset (``push_window``)."""
FAULT_ONSET = 2.0
"""s: the time of a scenario's rotor fault (``fault_onset``)."""
DIGEST_HEX = 12
"""Hex digits kept of each column's own SHA-256."""


class GoldenError(ValueError):
    """A golden file or flight that cannot be used (one line)."""


# ---- flying ----------------------------------------------------------------------------------


def _starts(md: Any) -> dict[str, Any]:
    return {v.name: v.start for v in md.modelVariables}


def timeline_sets(sc: S.Scenario, plant_md: Any) -> dict:
    """The ``--set`` overrides that move a scenario's own timed disturbances into the golden
    flight: ``plant.push_window`` when it pushes, ``plant.fault_onset`` when a rotor fails."""
    start = _starts(plant_md)

    def value(name: str) -> Any:
        return sc.plant.get(name, start.get(name))

    plant: dict[str, Any] = {}
    if int(value("push_count") or 0) > 0:
        window = min(float(value("push_window")), PUSH_WINDOW)
        push_end = ONSET + window + float(value("push_duration"))
        if push_end > DURATION:
            raise GoldenError(
                f"{sc.name}: a push of {float(value('push_duration')):g} s started {window:g} s after the onset at "
                f"{ONSET:g} s ends at {push_end:g} s, after the golden flight's {DURATION:g} s"
            )
        plant["push_window"] = window
    if int(value("fault_rotor") or 0) != 0:
        plant["fault_onset"] = FAULT_ONSET
    return {"plant": plant} if plant else {}


def column_names(result: Result) -> list[str]:
    """The recording's columns in the golden order: ``time``, then the variables by name."""
    return ["time", *sorted(result.series)]


def _bytes(a: Any) -> bytes:
    return np.ascontiguousarray(a, dtype="<f8").tobytes()


def flight_entry(result: Result, columns: list[str]) -> dict:
    """A flight's entry (see the module docstring) from its recording; ``columns`` is the order."""
    whole = hashlib.sha256()
    cols: dict[str, list[str]] = {}
    for name in columns:
        raw = _bytes(result[name])
        whole.update(raw)
        a = np.asarray(result[name], dtype=np.float64)
        final = float(a[-1]).hex() if len(a) else "none"
        cols[name] = [final, hashlib.sha256(raw).hexdigest()[:DIGEST_HEX]]
    return {"columns": cols, "rows": int(len(result.time)), "sha256": whole.hexdigest()}


def _error_text(err: Any) -> str:
    t = err.time
    when = "t unknown" if t is None or (isinstance(t, float) and math.isnan(t)) else f"t = {float(t)!r} s"
    msg = err.messages[-1] if err.messages else str(err)
    return f"{err.unit}.{err.function} at {when}: {msg}"


def fly_scenario(
    sc: S.Scenario, algorithms: list[str], controller_fmu: str, plant_fmu: str, sets: dict
) -> tuple[dict[str, dict], list[str] | None]:
    """The golden flights of one scenario (its onset already moved): ``{algorithm: entry}`` and
    the recording's column order (None when no flight recorded anything)."""
    flights: dict[str, dict] = {}
    columns: list[str] | None = None

    def record(alg: str, result: Result) -> None:
        nonlocal columns
        mine = column_names(result)
        if columns is None:
            columns = mine
        elif mine != columns:
            raise GoldenError(f"{sc.name}/{alg}: recorded the columns {mine}, the scenario's other flights {columns}")
        flights[alg] = flight_entry(result, columns)

    with tempfile.TemporaryDirectory(prefix="quadsim-golden-") as tmp:
        sr = runner.run_scenario(
            sc,
            algorithms,
            controller_fmu,
            plant_fmu,
            tmp,
            duration=DURATION,
            sets=sets,
            log=lambda m: None,
            on_result=record,
        )
    for alg, run in sr.runs.items():
        if run.error is not None:
            flights.setdefault(alg, {"columns": {}, "rows": 0, "sha256": ""})["error"] = _error_text(run.error)
    return flights, columns


def fly(controller_fmu: str, plant_fmu: str, names: list[str] | None = None, log=None) -> dict:
    """Flies the golden flights of ``names`` (default: every scenario) with every algorithm of
    the controller FMU and returns the golden document."""
    cmd = modeldesc.model_description(controller_fmu)
    pmd = modeldesc.model_description(plant_fmu)
    algorithms = modeldesc.algorithm_names(controller_fmu)
    doc_scenarios: dict[str, dict] = {}
    columns: list[str] | None = None
    for name in names if names is not None else S.names():
        t0 = time.perf_counter()
        sc = S.load(name)
        sc.onset = ONSET
        sets = timeline_sets(sc, pmd)
        runner.check_parameters(cmd, pmd, sc, algorithms, sets)
        flights, mine = fly_scenario(sc, algorithms, controller_fmu, plant_fmu, sets)
        if columns is None:
            columns = mine
        elif mine is not None and mine != columns:
            raise GoldenError(f"{sc.name}: recorded the columns {mine}, the other scenarios {columns}")
        doc_scenarios[sc.name] = {"flights": flights, "seed": sc.seed, "set": sets}
        if log is not None:
            log(f"golden: {sc.name}: {len(flights)} flights in {time.perf_counter() - t0:.2f} s")
    return {
        "about": "Exact results of short flights of every scenario with every algorithm; "
        "written by scripts/fly golden --write, checked by tests/python/test_golden.py (quadsim.golden).",
        "columns": columns or [],
        "duration": DURATION,
        "onset": ONSET,
        "scenarios": doc_scenarios,
    }


# ---- the file --------------------------------------------------------------------------------


def dumps(doc: Any) -> str:
    """The golden document as text: JSON, keys sorted, two-space indentation, lists of up to
    two scalars on one line (a column's ``[final, digest]``), anything else one item a line."""

    def scalar(v: Any) -> bool:
        return not isinstance(v, (dict, list))

    def enc(v: Any, indent: str) -> str:
        inner = indent + "  "
        if isinstance(v, dict):
            if not v:
                return "{}"
            items = [f"{inner}{json.dumps(k)}: {enc(v[k], inner)}" for k in sorted(v)]
            return "{\n" + ",\n".join(items) + "\n" + indent + "}"
        if isinstance(v, list):
            if not v:
                return "[]"
            if len(v) <= 2 and all(scalar(x) for x in v):
                return "[" + ", ".join(json.dumps(x) for x in v) + "]"
            return "[\n" + ",\n".join(inner + enc(x, inner) for x in v) + "\n" + indent + "]"
        if isinstance(v, float) and not math.isfinite(v):
            raise GoldenError(f"a golden document holds finite numbers only, not {v!r}")
        return json.dumps(v)

    return enc(doc, "") + "\n"


def load(path: str = GOLDEN_PATH) -> dict:
    """The golden document at ``path``; GoldenError (one line) when it cannot be read."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except FileNotFoundError:
        raise GoldenError(f"there is no golden file {path}; scripts/fly golden --write writes it") from None
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as e:
        raise GoldenError(f"cannot read the golden file {path}: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("scenarios"), dict):
        raise GoldenError(f"{path} is not a golden file: it has no 'scenarios' object")
    return doc


def write(doc: dict, path: str = GOLDEN_PATH) -> None:
    """Writes the document (replacing ``path`` at once, never half-written)."""
    text = dumps(doc)
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    os.replace(tmp, path)


# ---- comparing -------------------------------------------------------------------------------


def _flights(doc: dict) -> dict[str, dict]:
    return {
        f"{sc}/{alg}": entry
        for sc, body in doc.get("scenarios", {}).items()
        for alg, entry in body.get("flights", {}).items()
    }


def _value(hex_text: str) -> float:
    try:
        return float.fromhex(hex_text)
    except (TypeError, ValueError):
        return math.nan


def flight_difference(old: dict, new: dict, order: list[str]) -> str | None:
    """How flight entry ``new`` differs from ``old`` (one clause), or None when the two are the
    same bits. Names the number of differing columns, the first of them in ``order`` with its
    final values, and the largest difference of final values over all columns."""
    if old == new:
        return None
    parts = []
    if old.get("error") != new.get("error"):
        parts.append(f"error {old.get('error')!r} -> {new.get('error')!r}")
    if old.get("rows") != new.get("rows"):
        parts.append(f"{old.get('rows')} -> {new.get('rows')} rows")
    oc, nc = old.get("columns", {}), new.get("columns", {})
    names = [c for c in order if c in oc or c in nc] + sorted((set(oc) | set(nc)) - set(order))
    changed = [c for c in names if oc.get(c) != nc.get(c)]
    if changed:
        first = changed[0]
        o, n = oc.get(first, ["none", ""]), nc.get(first, ["none", ""])
        text = f"{len(changed)} of {len(names)} columns differ, first {first}: final value {o[0]} -> {n[0]}"
        d = abs(_value(n[0]) - _value(o[0]))
        text += f" (|difference| {d:.3g})" if o[0] != n[0] else " (equal; the series differ before the end)"
        diffs = [(abs(_value(nc[c][0]) - _value(oc[c][0])), c) for c in changed if c in oc and c in nc]
        diffs = [(d, c) for d, c in diffs if not math.isnan(d) and d > 0]
        if diffs:
            dmax, cmax = max(diffs)
            text += f"; largest final-value difference {dmax:.3g} in {cmax}"
        parts.append(text)
    elif old.get("sha256") != new.get("sha256"):
        parts.append(f"sha256 {old.get('sha256')} -> {new.get('sha256')} with every column the same")
    return "; ".join(parts) or "the entries differ"


def differences(old: dict, new: dict) -> list[str]:
    """One line per difference between two golden documents: settings, flights that differ,
    flights only in one of them. Empty when they are the same bits."""
    lines = []
    for key in ("duration", "onset", "columns"):
        if old.get(key) != new.get(key):
            lines.append(f"{key}: {json.dumps(old.get(key))} -> {json.dumps(new.get(key))}")
    for sc in sorted(set(old.get("scenarios", {})) & set(new.get("scenarios", {}))):
        o, n = old["scenarios"][sc], new["scenarios"][sc]
        for key in ("seed", "set"):
            if o.get(key) != n.get(key):
                lines.append(f"{sc}: {key} {json.dumps(o.get(key))} -> {json.dumps(n.get(key))}")
    of, nf = _flights(old), _flights(new)
    order = list(new.get("columns") or old.get("columns") or [])
    for key in sorted(set(of) | set(nf)):
        if key not in nf:
            lines.append(f"{key}: removed (no longer flown)")
        elif key not in of:
            lines.append(f"{key}: new")
        else:
            d = flight_difference(of[key], nf[key], order)
            if d is not None:
                lines.append(f"{key}: {d}")
    return lines


def summary(old: dict | None, new: dict) -> str:
    """What changed from ``old`` (None: no file before) to ``new``: a count line, then one line
    per difference."""
    nf = _flights(new)
    if old is None:
        return f"{len(nf)} flights, no golden file before"
    of = _flights(old)
    lines = differences(old, new)
    changed = sum(1 for k in nf if k in of and of[k] != nf[k])
    same = sum(1 for k in nf if k in of and of[k] == nf[k])
    added = sum(1 for k in nf if k not in of)
    removed = sum(1 for k in of if k not in nf)
    head = f"{len(nf)} flights: {same} the same, {changed} changed, {added} new, {removed} removed"
    return "\n".join([head, *("  " + x for x in lines)])


# ---- command line ----------------------------------------------------------------------------


def register(sub) -> None:
    p = sub.add_parser(
        "golden",
        help="fly the golden flights (every scenario x algorithm, 3 s) and compare them bit for bit with "
        "tests/golden/flights.json; --write rewrites it",
    )
    p.add_argument("--write", action="store_true", help="rewrite the file and print what changed")
    p.add_argument("--file", metavar="PATH", help="the golden file (default tests/golden/flights.json)")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def main(args) -> int:
    """``scripts/fly golden``: 0 when the file holds exactly these flights' bits (or, with
    ``--write``, when it was written); 1 when a flight differs, the file is missing or the FMU
    build failed; 2 for bad arguments (raised as a UsageError)."""
    from .common import UsageError
    from .options import built_fmus

    path = os.path.abspath(args.file) if args.file else GOLDEN_PATH
    if args.write and not os.path.isdir(os.path.dirname(path)):
        raise UsageError(f"--file {args.file}: the folder {os.path.dirname(path)} does not exist")
    if os.path.isdir(path):
        raise UsageError(f"--file {args.file}: {path} is a folder, not a golden file")
    old: dict | None = None
    if os.path.exists(path) or not args.write:
        try:
            old = load(path)
        except GoldenError as e:
            if not args.write:
                print(f"quadsim: {e}", file=sys.stderr)
                return 1
            print(f"quadsim: {e}; writing it afresh", file=sys.stderr)
    fmus = built_fmus()
    if fmus is None:
        return 1
    log = None if args.quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    try:
        new = fly(*fmus, log=log)
    except (GoldenError, S.ScenarioError, ValueError) as e:  # a scenario the golden flights cannot fly
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    if log is not None:
        log(f"golden: {len(_flights(new))} flights in {time.perf_counter() - t0:.1f} s")
    print(summary(old, new))
    if args.write:
        write(new, path)
        print(f"wrote {path}")
        return 0
    lines = differences(old, new) if old is not None else []
    if lines:
        print(
            f"quadsim: {len(lines)} difference(s) from {path}; if the change is intended, rewrite the file with "
            "scripts/fly golden --write and commit it saying why the numbers changed",
            file=sys.stderr,
        )
        return 1
    return 0
