"""Command line: ``scripts/fly list``, ``scripts/fly run SCENARIO ...``, ``scripts/fly summary``,
``scripts/fly ssp`` (and ``sweep`` when ``quadsim/sweep/`` is present).

Exit status: 0 when every algorithm flew; 1 when at least one algorithm hit an FMU error (the
others are still flown and written, and the error is reported with the FMU's message, the
algorithm and the time) or the FMU build failed; 2 for bad arguments (one line on stderr).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shlex
import sys
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NoReturn

from . import modeldesc
from . import scenarios as S
from .build import ROOT

if TYPE_CHECKING:
    from fmpy.model_description import ModelDescription

ENGINES = ("master", "ssp")


class OneLineParser(argparse.ArgumentParser):
    """argparse with a one-line error message (no usage block) and exit status 2."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(2)


class UsageError(Exception):
    pass


def _positive(kind: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, not {text!r}") from None
        if not math.isfinite(v) or v <= 0:
            raise argparse.ArgumentTypeError(f"{kind} must be positive and finite, not {text}")
        return v

    return parse


def _nonnegative(kind: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, not {text!r}") from None
        if not math.isfinite(v) or v < 0:
            raise argparse.ArgumentTypeError(f"{kind} must be finite and not negative, not {text}")
        return v

    return parse


def _seed(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seed must be an integer, not {text!r}") from None
    if not 0 <= v <= 2**31 - 1:
        raise argparse.ArgumentTypeError(f"--seed must be in 0 .. 2147483647, not {v}")
    return v


def _value(text: str) -> Any:
    """A --set value: JSON (true, 2.5, "name") or a bare enumeration item name."""
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def parse_sets(items) -> dict:
    sets: dict[str, dict[str, Any]] = {"controller": {}, "plant": {}}
    for item in items or []:
        key, eq, value = item.partition("=")
        unit, dot, name = key.partition(".")
        if not eq or not dot or unit not in sets or not name:
            raise UsageError(f"--set takes controller.NAME=VALUE or plant.NAME=VALUE, not {item!r}")
        if (unit, name) in (("controller", "algorithm"), ("plant", "seed"), ("plant", "disturbance_onset")):
            raise UsageError(f"--set {key}: use --algorithms / --seed / --onset instead")
        sets[unit][name] = _value(value)
    return {k: v for k, v in sets.items() if v}


def parse_algorithms(text: str | None, known: list[str]) -> list[str]:
    """The algorithms of ``--algorithms`` (``all`` or none: every one of ``known``, the
    controller FMU's, in its order)."""
    if text is None or text.strip() == "all":
        return list(known)
    algs = [a.strip() for a in text.split(",") if a.strip()]
    if not algs:
        raise UsageError("--algorithms needs at least one algorithm (or 'all')")
    for a in algs:
        if a not in known:
            raise UsageError(f"unknown algorithm {a!r} (known: {', '.join(known)}, or all)")
    return list(dict.fromkeys(algs))


def check_algorithms_syntax(text: str | None) -> None:
    """What of ``--algorithms`` can be checked before the FMUs are there."""
    if text is not None and text.strip() != "all" and not [a for a in text.split(",") if a.strip()]:
        raise UsageError("--algorithms needs at least one algorithm (or 'all')")


def check_writable(path: str) -> None:
    try:
        os.makedirs(path, exist_ok=True)
        probe = os.path.join(path, ".quadsim-write-probe")
        with open(probe, "w") as f:
            f.write("")
        os.remove(probe)
    except OSError as e:
        raise UsageError(f"cannot write to --out {path}: {e.strerror or e}") from None


def build_parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog="quadsim",
        description="Fly the paper's scenarios (Cases 1-3, the flight test) with the controller and "
        "plant FMUs through fmpy, and compare with the paper's tables.",
    )
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    sub.add_parser("list", help="the scenarios and algorithms, one line each")
    r = sub.add_parser("run", help="fly a scenario, print the table, write DIR")
    r.add_argument("scenario", metavar="SCENARIO", help="case1, case2, case3, experiment (or a scenario .json file)")
    r.add_argument("--algorithms", metavar="A,B|all", help="comma-separated algorithms (default: all)")
    r.add_argument(
        "--duration", type=_positive("--duration"), metavar="S", help="flight time, s (default: the scenario's, 60)"
    )
    r.add_argument(
        "--step", type=_positive("--step"), metavar="S", help="communication step, s (default: the scenario's, 0.001)"
    )
    r.add_argument("--out", metavar="DIR", help="output folder (default: results/SCENARIO)")
    r.add_argument(
        "--seed", type=_seed, metavar="N", help="seed of the plant's random processes (default: the scenario's, 1)"
    )
    r.add_argument(
        "--onset",
        type=_nonnegative("--onset"),
        metavar="S",
        help="move the disturbance onset (and the after-onset window), s; for short runs (default: the scenario's)",
    )
    r.add_argument(
        "--engine",
        choices=ENGINES,
        default="master",
        help="master: our Gauss-Seidel fmpy master (default); ssp: build/fmu/QuadrotorSystem.ssp through fmpy.ssp.simulate_ssp (Jacobi, slow)",
    )
    r.add_argument(
        "--coupling",
        choices=("gauss-seidel", "jacobi", "fmpy-jacobi"),
        default="gauss-seidel",
        help="master engine: coupling order (default gauss-seidel; fmpy-jacobi reproduces fmpy.ssp.simulate_ssp exactly)",
    )
    r.add_argument(
        "--set",
        action="append",
        metavar="UNIT.NAME=VALUE",
        dest="sets",
        help="override a parameter for every algorithm, e.g. controller.gamma=100 or plant.measurement_noise=false (repeatable)",
    )
    r.add_argument(
        "--csv-step",
        type=_positive("--csv-step"),
        default=0.01,
        metavar="S",
        help="sample interval of the CSV time series and figures, s (default 0.01; metrics always use every step)",
    )
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures (report.md still written)")
    r.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    s = sub.add_parser(
        "summary",
        help="print the tables of finished runs (DIR/metrics.json); a realistic scenario's RMSE ratio "
        "to its ideal one when both are given",
    )
    s.add_argument("dirs", nargs="+", metavar="DIR")
    w = sub.add_parser("ssp", help="(re)write build/fmu/QuadrotorSystem.ssp")
    w.add_argument("--out", metavar="PATH", help="where to write it (default build/fmu/QuadrotorSystem.ssp)")
    if importlib.util.find_spec(f"{__package__}.sweep") is not None:
        # the sweep subcommand, when quadsim/sweep/ is present (register(subparsers) and
        # main(args)); a sweep module that fails to load must not take list/run down with it
        try:
            from . import sweep

            sweep.register(sub)
        except Exception as e:  # noqa: BLE001
            print(f"quadsim: warning: the sweep subcommand is unavailable: {type(e).__name__}: {e}", file=sys.stderr)
    return p


def cmd_list() -> int:
    from . import build

    try:
        controller_fmu, _ = build.ensure_fmus()
    except build.BuildError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    for name in S.ordered_names():
        sc = S.load(name)
        paper = f"paper values for {', '.join(sc.paper)}" if sc.paper else "no paper values"
        print(f"scenario  {name:<11} {sc.duration:g} s, onset {sc.onset:g} s, {paper} -- {sc.title}")
    for item in modeldesc.algorithms(controller_fmu):
        print(f"algorithm {item.name:<11} {item.description}")
    return 0


def _fmu_models(controller_fmu: str, plant_fmu: str) -> tuple[ModelDescription, ModelDescription]:
    return modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)


def cmd_run(args, parser, argv) -> int:
    try:
        sc = S.load(args.scenario)
    except S.ScenarioError as e:
        raise UsageError(str(e)) from None
    check_algorithms_syntax(args.algorithms)
    if args.onset is not None:
        sc.onset = args.onset
    duration = sc.duration if args.duration is None else args.duration
    step = sc.step if args.step is None else args.step
    n = round(duration / step)
    if n < 1 or abs(n * step - duration) > 1e-9 * max(1.0, duration):
        raise UsageError(f"--duration {duration:g} s must be a whole number (>= 1) of --step {step:g} s")
    sets = parse_sets(args.sets)
    out = args.out or os.path.join(ROOT, "results", sc.name)
    check_writable(out)
    if args.engine == "ssp" and args.coupling != "gauss-seidel":
        raise UsageError("--coupling applies to --engine master (the SSP engine is fmpy's Jacobi master)")
    if args.engine == "ssp" and (sc.path != os.path.join(S.SCENARIO_DIR, sc.name + ".json")):
        raise UsageError("--engine ssp flies the scenarios packaged in the SSP only (case1, case2, case3, experiment)")

    from . import build, report, runner

    try:
        controller_fmu, plant_fmu = build.ensure_fmus()
    except build.BuildError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    # The algorithms are the controller FMU's (built just now if it was stale).
    algorithms = parse_algorithms(args.algorithms, modeldesc.algorithm_names(controller_fmu))
    cmd, pmd = _fmu_models(controller_fmu, plant_fmu)
    try:
        runner.check_parameters(cmd, pmd, sc, algorithms, sets)
    except ValueError as e:
        raise UsageError(str(e)) from None
    ssp_path = None
    if args.engine == "ssp":
        from .ssp import ensure_ssp

        ssp_path = ensure_ssp(controller_fmu, plant_fmu)
    log = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    log(
        f"{sc.name}: {', '.join(algorithms)}; {duration:g} s at {step:g} s, seed {args.seed if args.seed is not None else sc.seed}, engine {args.engine}"
    )
    sr = runner.run_scenario(
        sc,
        algorithms,
        controller_fmu,
        plant_fmu,
        out,
        duration=duration,
        step=step,
        seed=args.seed,
        engine=args.engine,
        sets=sets,
        csv_step=args.csv_step,
        ssp_path=ssp_path,
        log=log,
        coupling=args.coupling,
    )
    figures = [] if args.no_figures else report.make_figures(sr)
    command = "scripts/fly " + " ".join(shlex.quote(a) for a in argv)
    report.write_report(sr, figures, command)
    print(report.table_text(sr.metrics, controller_fmu))
    log(f"wrote {out}/metrics.json, report.md, {len(sr.runs)} CSV file(s), {len(figures)} figure(s)")
    if sr.errors:
        for alg, err in sr.metrics["errors"].items():
            t = "?" if err["time"] is None else f"{err['time']:.6g}"
            print(
                f"quadsim: FMU error: {alg} at t = {t} s in {err['unit']}.{err['function']}: {err['message']}",
                file=sys.stderr,
            )
        return 1
    return 0


def _ideal_of(name: str) -> str:
    """The ``ideal`` of a packaged scenario (for a metrics.json written before it was recorded)."""
    try:
        return S.load(name).ideal if name in S.names() else ""
    except S.ScenarioError:
        return ""


def cmd_summary(args) -> int:
    from . import report

    status = 0
    docs = []
    for d in args.dirs:
        path = os.path.join(d, "metrics.json")
        try:
            with open(path) as f:
                doc = json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            print(f"quadsim: cannot read {path}: {e}", file=sys.stderr)
            status = 1
            continue
        docs.append(doc)
        if doc.get("errors"):
            status = 1
    by_name = {doc["scenario"]: doc for doc in docs}
    for doc in docs:
        print(report.table_text(doc))
        ideal = by_name.get(doc.get("ideal") or _ideal_of(doc["scenario"]))
        if ideal is not None:
            print("\n".join(report.ratio_lines(doc, ideal)))
        print()
    if len(docs) > 1:
        print("\n".join(report.summary_lines(docs)))
    return status


def cmd_ssp(args) -> int:
    from .build import BuildError, ensure_fmus
    from .ssp import ensure_ssp

    try:
        c, p = ensure_fmus()
    except BuildError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return 1
    path = ensure_ssp(c, p, args.out, force=True)
    print(path)
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            return cmd_list()
        if args.command == "run":
            return cmd_run(args, parser, argv)
        if args.command == "summary":
            return cmd_summary(args)
        if args.command == "ssp":
            return cmd_ssp(args)
        if args.command == "sweep":
            from . import sweep

            return sweep.main(args) or 0
    except UsageError as e:
        parser.error(str(e))
    parser.error(f"unknown command {args.command!r}")
    return 2
