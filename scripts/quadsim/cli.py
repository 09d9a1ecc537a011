"""Command line: ``scripts/fly list``, ``scripts/fly run SCENARIO ...``, ``scripts/fly summary``,
``scripts/fly ssp``, ``scripts/fly tune`` and ``scripts/fly compare`` (``quadsim.campaign``),
``scripts/fly golden`` (``quadsim.golden``), and ``sweep`` when ``quadsim/sweep/`` is present.

``run`` checks everything it can before flying (one line on stderr, exit status 2): the
arguments, every parameter value -- the scenario's and ``--set``'s -- against the FMUs' model
descriptions (name, type, enumeration items, declared min/max), that ``--out`` can be replaced,
and that the flight reaches the disturbance onset (``--allow-undisturbed`` to fly anyway; such
a flight is not compared with the paper). It then writes everything (metrics.json, report.md,
the CSVs, the figures and run.log, the progress lines) into a fresh folder beside ``--out``,
``DIR.incomplete-XXXXXXXX``, and replaces ``--out`` with it only when every algorithm flew: a
failed or interrupted run leaves the previous results as they were and says where its own
files are.

Exit status: 0 when every algorithm flew (``--out`` replaced); 1 when at least one algorithm hit
an FMU error (the others are still flown, and every file is written, in the ``.incomplete-``
folder named on stderr, with the FMU's message, the algorithm and the time) or the FMU build
failed; 2 for bad arguments (one line on stderr); 130 when interrupted.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import shlex
import shutil
import sys
import tempfile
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
        # One line per problem (a vehicle file may have several), each with the prefix.
        for line in message.splitlines() or [""]:
            print(f"{self.prog}: error: {line}", file=sys.stderr)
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


RUN_FILES = ("metrics.json", "report.md", "run.log")
RUN_SUFFIXES = (".csv", ".png")
"""What ``run`` writes into its folder: the only entries an existing ``--out`` may hold, since a
successful run replaces the whole folder."""


def check_run_out(out: str) -> str:
    """Checks ``--out`` of ``run`` before anything flies and returns its absolute path: its
    parent can be created and written (the run writes into a sibling temporary folder, renamed
    to ``out`` on success), and an existing ``out`` is a folder that holds only what a run writes
    (so replacing it loses nothing else). UsageError (one line) otherwise."""
    out = os.path.abspath(out)
    parent = os.path.dirname(out)
    if out == parent:
        raise UsageError(f"--out {out}: a run replaces its folder, so it cannot be the root folder")
    try:
        check_writable(parent)
    except UsageError as e:
        why = str(e).split(": ", 1)[-1]
        raise UsageError(f"cannot write the run's folders beside --out {out} (in {parent}): {why}") from None
    if os.path.lexists(out):
        if os.path.islink(out) or not os.path.isdir(out):
            raise UsageError(f"--out {out} exists and is not a folder (a run writes a folder there)")
        try:
            entries = sorted(os.listdir(out))
        except OSError as e:
            raise UsageError(f"cannot read --out {out}: {e.strerror or e}") from None
        for name in entries:
            full = os.path.join(out, name)
            if not os.path.isfile(full) or not (name in RUN_FILES or name.endswith(RUN_SUFFIXES)):
                raise UsageError(
                    f"--out {out} holds {name!r}, which scripts/fly run does not write: a successful run replaces "
                    "the whole folder, so give a new folder, an empty one, or one an earlier run wrote"
                )
    return out


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def new_run_dir(out: str) -> str:
    """A fresh temporary folder beside ``out`` (same file system, so the final rename is one
    system call), named ``<out>.incomplete-XXXXXXXX``, with the permissions of an ordinary
    new folder."""
    parent, base = os.path.split(out)
    tmp = tempfile.mkdtemp(prefix=f"{base}.incomplete-", dir=parent)
    os.chmod(tmp, 0o777 & ~_umask())
    return tmp


def replace_dir(tmp: str, out: str) -> None:
    """Puts the finished run ``tmp`` at ``out``: the previous ``out`` (if any) is moved aside,
    ``tmp`` renamed to ``out``, then the previous one removed; if the rename fails the previous
    ``out`` is put back."""
    old = None
    if os.path.lexists(out):
        old = tempfile.mkdtemp(prefix=f"{os.path.basename(out)}.previous-", dir=os.path.dirname(out))
        os.rmdir(old)
        os.rename(out, old)
    try:
        os.rename(tmp, out)
    except OSError:
        if old is not None:
            os.rename(old, out)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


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
    r.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default: results/SCENARIO); replaced only when every algorithm flew: the run writes "
        "into DIR.incomplete-XXXXXXXX beside it, which a failed run leaves there with its run.log",
    )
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
        help="master engine: coupling order (default gauss-seidel; jacobi: both FMUs step on the previous "
        "point's values; fmpy-jacobi: fmpy.ssp.simulate_ssp's order, with every connection 0 before the first "
        "step: the same time series and metrics as --engine ssp, bit for bit)",
    )
    r.add_argument(
        "--allow-undisturbed",
        action="store_true",
        help="fly even when the flight ends at or before the disturbance onset (refused otherwise); "
        "the flight is then not compared with the paper",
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
    add_params_option(r)
    add_vehicle_option(r)
    r.add_argument("--no-figures", action="store_true", help="skip the PNG figures (report.md still written)")
    r.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    s = sub.add_parser(
        "summary",
        help="print the tables of finished runs (DIR/metrics.json), sweeps (DIR/summary.json) and comparisons "
        "(DIR/comparison.json); a realistic "
        "scenario's RMSE ratio to its ideal one when both are given",
    )
    s.add_argument("dirs", nargs="+", metavar="DIR")
    w = sub.add_parser("ssp", help="(re)write build/fmu/QuadrotorSystem.ssp")
    w.add_argument("--out", metavar="PATH", help="where to write it (default build/fmu/QuadrotorSystem.ssp)")
    from .campaign import compare as campaign_compare
    from .campaign import tune as campaign_tune

    campaign_tune.register(sub)
    campaign_compare.register(sub)
    from . import golden

    golden.register(sub)
    from . import results_pages

    results_pages.register(sub)
    if importlib.util.find_spec(f"{__package__}.sweep") is not None:
        # the sweep subcommand, when quadsim/sweep/ is present (register(subparsers) and
        # main(args)); a sweep module that fails to load must not take list/run down with it
        try:
            from . import sweep

            sweep.register(sub)
        except Exception as e:  # noqa: BLE001
            print(f"quadsim: warning: the sweep subcommand is unavailable: {type(e).__name__}: {e}", file=sys.stderr)
    return p


def built_fmus() -> tuple[str, str] | None:
    """The controller and plant FMUs, built first when missing or older than the sources
    (:func:`quadsim.build.ensure_fmus`); on a build failure its message goes to stderr as
    ``quadsim: ...`` and the result is None (the command then exits with status 1)."""
    from . import build

    try:
        return build.ensure_fmus()
    except build.BuildError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return None


def cmd_list() -> int:
    fmus = built_fmus()
    if fmus is None:
        return 1
    controller_fmu = fmus[0]
    for name in S.ordered_names():
        sc = S.load(name)
        paper = f"paper values for {', '.join(sc.paper)}" if sc.paper else "no paper values"
        print(f"scenario  {name:<11} {sc.duration:g} s, onset {sc.onset:g} s, {paper} -- {sc.title}")
    for item in modeldesc.algorithms(controller_fmu):
        print(f"algorithm {item.name:<11} {item.description}")
    return 0


def _fmu_models(controller_fmu: str, plant_fmu: str) -> tuple[ModelDescription, ModelDescription]:
    return modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)


def undisturbed_error(sc: S.Scenario, duration: float, option: str = "--allow-undisturbed") -> str:
    return (
        f"{sc.name}: the flight ends at {duration:g} s, at or before the disturbance onset at {sc.onset:g} s, so no "
        f"disturbance would act (and nothing after the onset could be measured or compared with the paper); "
        f"give a --duration above {sc.onset:g}, an --onset below {duration:g}, or {option}"
    )


def load_scenario(name: str, params: str | None, vehicle: str | None = None) -> S.Scenario:
    """The scenario with the vehicle ``--vehicle`` and then the controller configuration: the
    parameter set ``--params`` (or ``default``, the FMU's own start values) or, without it, the
    one the scenario names (quadsim.vehicles: the precedence); UsageError if any is bad."""
    from . import parameter_sets as PS
    from . import vehicles as V

    try:
        sc = S.load_file(name)
        if vehicle:
            sc = V.apply(sc, V.load(vehicle))
        return PS.configure(sc, params)
    except S.ScenarioError as e:
        raise UsageError(str(e)) from None


def add_params_option(p) -> None:
    from . import parameter_sets as PS

    p.add_argument(
        "--params",
        metavar="NAME|FILE|default",
        help="the controller configuration instead of the one the scenario names (case1-3: paper; the others: "
        f"default): a parameter set ({', '.join(PS.names())}, or a .json file of the same shape, "
        "scripts/quadsim/parameter_sets/) on top of the scenario's parameters (before --set), or default for the "
        "FMU's own start values",
    )


def add_vehicle_option(p) -> None:
    from . import vehicles as V

    p.add_argument(
        "--vehicle",
        metavar="NAME|FILE",
        help="fly a vehicle: its mass, arm, inertias, frame, rotor limits, motor lag, yaw coefficient and "
        "drag replace the scenario's values of those parameters; --params and --set still apply on top "
        f"(scenario < vehicle < --params < --set): {', '.join(V.names())}, or a .json file (vehicles/, "
        "schema quadrotor-vehicle/1; the controller's limits and gains stay as they are)",
    )


def cmd_run(args, parser, argv) -> int:
    sc = load_scenario(args.scenario, args.params, args.vehicle)
    check_algorithms_syntax(args.algorithms)
    if args.onset is not None:
        sc.onset = args.onset
    duration = sc.duration if args.duration is None else args.duration
    step = sc.step if args.step is None else args.step
    n = round(duration / step)
    if n < 1 or abs(n * step - duration) > 1e-9 * max(1.0, duration):
        raise UsageError(f"--duration {duration:g} s must be a whole number (>= 1) of --step {step:g} s")
    sets = parse_sets(args.sets)
    default_out = sc.name + (f"-{sc.vehicle}" if sc.vehicle else "") + (f"-{args.params}" if args.params else "")
    out = check_run_out(args.out or os.path.join(ROOT, "results", default_out))
    if args.engine == "ssp" and args.coupling != "gauss-seidel":
        raise UsageError("--coupling applies to --engine master (the SSP engine is fmpy's Jacobi master)")
    if args.engine == "ssp" and (sc.path != os.path.join(S.SCENARIO_DIR, sc.name + ".json")):
        raise UsageError(f"--engine ssp flies the scenarios packaged in the SSP only ({', '.join(S.ordered_names())})")

    from . import report, runner

    fmus = built_fmus()
    if fmus is None:
        return 1
    controller_fmu, plant_fmu = fmus
    # The algorithms are the controller FMU's (built just now if it was stale).
    algorithms = parse_algorithms(args.algorithms, modeldesc.algorithm_names(controller_fmu))
    cmd, pmd = _fmu_models(controller_fmu, plant_fmu)
    try:
        runner.check_parameters(cmd, pmd, sc, algorithms, sets, args.seed)
    except ValueError as e:
        raise UsageError(str(e)) from None
    undisturbed = sc.undisturbed(duration)
    if undisturbed and not args.allow_undisturbed:
        raise UsageError(undisturbed_error(sc, duration))
    ssp_path = None
    if args.engine == "ssp":
        from .ssp import ensure_ssp

        ssp_path = ensure_ssp(controller_fmu, plant_fmu)
    coupling = "fmpy-jacobi (fmpy.ssp.simulate_ssp)" if args.engine == "ssp" else args.coupling
    seed = args.seed if args.seed is not None else sc.seed

    # Everything goes into a fresh folder beside --out; --out is replaced by it only when every
    # algorithm flew, so a failed or interrupted run never mixes with (or clobbers) the last good one.
    tmp = new_run_dir(out)
    log_file = open(os.path.join(tmp, "run.log"), "w")

    def log(msg: str) -> None:
        log_file.write(msg + "\n")
        log_file.flush()
        if not args.quiet:
            print(msg, file=sys.stderr, flush=True)

    def left_in_tmp(why: str) -> None:
        print(
            f"quadsim: {why}; {out} is left as it was; this run's files and its log are in {tmp} (run.log)",
            file=sys.stderr,
        )

    command = "scripts/fly " + " ".join(shlex.quote(a) for a in argv)
    try:
        log_file.write(f"$ {command}\n")
        log(
            f"{sc.name}: {', '.join(algorithms)}; {report.run_settings_text(duration, step, seed, sc, args.engine, coupling, sets)}"
            + (" -- undisturbed (--allow-undisturbed): no comparison with the paper" if undisturbed else "")
        )
        sr = runner.run_scenario(
            sc,
            algorithms,
            controller_fmu,
            plant_fmu,
            tmp,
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
        report.write_report(sr, figures, command)
        table = report.table_text(sr.metrics, controller_fmu)
        log_file.write(table + "\n")
        errors = []
        for alg, err in sr.metrics["errors"].items():
            t = "?" if err["time"] is None else f"{err['time']:.6g}"
            errors.append(
                f"quadsim: FMU error: {alg} at t = {t} s in {err['unit']}.{err['function']}: {err['message']}"
            )
            log_file.write(errors[-1] + "\n")
    except BaseException as e:
        log_file.write(f"stopped: {type(e).__name__}: {e}\n")
        log_file.close()
        left_in_tmp("interrupted" if isinstance(e, KeyboardInterrupt) else f"the run stopped ({type(e).__name__}: {e})")
        raise
    log_file.close()
    print(table)
    for msg in errors:
        print(msg, file=sys.stderr)
    if sr.errors:
        left_in_tmp(f"{len(sr.errors)} of {len(algorithms)} algorithm(s) hit an FMU error")
        return 1
    replace_dir(tmp, out)
    if not args.quiet:
        print(
            f"wrote {out}/: metrics.json, report.md, run.log, {len(sr.runs)} CSV file(s), {len(figures)} figure(s)",
            file=sys.stderr,
        )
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
    sweeps = []
    for d in args.dirs:
        if os.path.exists(os.path.join(d, "comparison.json")) and not os.path.exists(os.path.join(d, "metrics.json")):
            from .campaign.compare import summary_text

            try:
                with open(os.path.join(d, "comparison.json")) as f:
                    print(summary_text(json.load(f)) + "\n")
            except (OSError, json.JSONDecodeError, KeyError) as e:
                print(f"quadsim: cannot read {d}/comparison.json: {e}", file=sys.stderr)
                status = 1
            continue
        # a run's folder has metrics.json, a sweep's summary.json (and sweep.json, runs.csv)
        is_sweep = not os.path.exists(os.path.join(d, "metrics.json")) and (
            os.path.exists(os.path.join(d, "summary.json")) or os.path.exists(os.path.join(d, "sweep.json"))
        )
        path = os.path.join(d, "summary.json" if is_sweep else "metrics.json")
        try:
            with open(path) as f:
                doc = json.load(f)
        except FileNotFoundError:
            what = "a sweep folder without summary.json (interrupted before its end? --resume completes it)"
            print(
                f"quadsim: cannot read {path}: "
                + (what if is_sweep else "no such file (neither a run's folder nor a sweep's: no summary.json either)"),
                file=sys.stderr,
            )
            status = 1
            continue
        except (OSError, json.JSONDecodeError) as e:
            print(f"quadsim: cannot read {path}: {e}", file=sys.stderr)
            status = 1
            continue
        if is_sweep:
            sweeps.append(doc)
            # as the sweep's own exit status: failed flights are results, missing ones are not
            lost = sum(f.get("worker_error", 0) for f in (doc.get("failed") or {}).values())
            if doc.get("flights_missing") or lost:
                status = 1
            continue
        docs.append(doc)
        if doc.get("errors"):
            status = 1
    if sweeps:
        from .sweep import report as sweep_report

        for summary in sweeps:
            print(sweep_report.table_text(summary))
            print()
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
    from .ssp import ensure_ssp

    fmus = built_fmus()
    if fmus is None:
        return 1
    c, p = fmus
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
        if args.command in ("tune", "compare"):
            from .campaign import compare as campaign_compare
            from .campaign import tune as campaign_tune

            return (campaign_tune if args.command == "tune" else campaign_compare).main(args, argv)
        if args.command == "golden":
            from . import golden

            return golden.main(args)
        if args.command == "results":
            from . import results_pages

            return results_pages.main(args)
        if args.command == "sweep":
            from . import sweep

            return sweep.main(args) or 0
    except UsageError as e:
        parser.error(str(e))
    except KeyboardInterrupt:
        return 130
    parser.error(f"unknown command {args.command!r}")
    return 2
