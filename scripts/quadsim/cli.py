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
import os
import shlex
import shutil
import sys
import tempfile
from typing import TYPE_CHECKING, NoReturn

from . import modeldesc
from . import scenarios as S
from .build import ROOT
from .common import (
    UsageError,
    check_algorithms_syntax,
    check_writable,
    nonnegative_arg,
    parse_algorithms,
    parse_sets,
    positive_arg,
    seed_arg,
)
from .options import add_params_option, add_vehicle_option, built_fmus, load_scenario, undisturbed_error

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
        "--duration", type=positive_arg("--duration"), metavar="S", help="flight time, s (default: the scenario's, 60)"
    )
    r.add_argument(
        "--step",
        type=positive_arg("--step"),
        metavar="S",
        help="communication step, s (default: the scenario's, 0.001)",
    )
    r.add_argument(
        "--out",
        metavar="DIR",
        help="output folder (default: results/SCENARIO); replaced only when every algorithm flew: the run writes "
        "into DIR.incomplete-XXXXXXXX beside it, which a failed run leaves there with its run.log",
    )
    r.add_argument(
        "--seed", type=seed_arg, metavar="N", help="seed of the plant's random processes (default: the scenario's, 1)"
    )
    r.add_argument(
        "--onset",
        type=nonnegative_arg("--onset"),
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
        "--fmi",
        type=int,
        choices=(2, 3),
        default=2,
        help="master engine: fly the FMI 2.0 archives build/fmu/*.fmu (default) or the FMI 3.0 ones "
        "build/fmu/fmi3/*.fmu (the same models: the same flights bit for bit)",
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
        type=positive_arg("--csv-step"),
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

    if args.engine == "ssp" and args.fmi != 2:
        raise UsageError("--fmi 3 applies to --engine master (the SSP packages the FMI 2.0 archives)")

    from . import report, runner

    fmus = built_fmus(args.fmi)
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


def command() -> NoReturn:
    """The ``quadsim`` command: ``scripts/fly``, ``python -m quadsim`` and the console script of
    ``pip install -e .`` (pyproject.toml) all run this."""
    try:
        sys.exit(main())
    except BrokenPipeError:  # e.g. `scripts/fly list | head -1`
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        sys.exit(1)
