"""``scripts/fly tune ALGORITHM|all``: every controller's gains chosen by one optimizer, with one
budget, on training scenarios that no table reports on.

    scripts/fly tune ALGORITHM|all [--train SCENARIO,...] [--seeds N] [--budget N] [--seed N]
                     [--params NAME|FILE] [--workers K | --scheduler ADDRESS] [--out DIR]
                     [--resume] [--allow-test] [--quiet]

**The rule, the same for every controller.** Optuna's TPE sampler (multivariate, ``--seed``,
its default 10 random start-up trials, the constant liar for trials asked together) searches
the controller's gains in their boxes (:func:`load_spaces`: each gain's range and whether it is
searched on a log scale, as where the box spans a decade or more, declared with the gain in the
law's file, ``.tune_log(low, high)``, and read from the controller FMU's modelDescription).
Only the position law's own gains have boxes; the shared inner loop is not tuned. Each box lies
inside the FMU's declared [min, max] (checked by the FMU's build and again against the
modelDescription before anything flies): the declared ranges are what the FMU accepts (up to
10^4 rad/s), far too wide to search with 200 trials, so the boxes are about a decade either side of the published
gains, and every box holds them. Trial 0 of every study is the controller's default gains (its
published ones, or the parameter set's), so the tuned gains are never worse than the defaults on
the training objective. Every algorithm gets ``--budget`` trials; trials are asked in rounds of
:data:`BATCH` per algorithm (a fixed number, not the worker count, so the result does not depend
on where the flights ran) and every algorithm's round is flown together.

**The objective** (lower is better): the mean over the training flights (every ``--train``
scenario x ``--seeds`` runs) of

    c = (RMSE_x + RMSE_y + RMSE_z) / 3  [m, the whole flight]
        + 0.001 s * tilt_rate_rms [rad/s] + 0.0001 m s/N * thrust_rate_rms [N/s]
        + 0.2 m * rotor_saturation_fraction

(``rotor_saturation_fraction``: the share of samples with a rotor request at or beyond its limits,
so a law that lives on the rotors' limits pays for it even where its RMSE does not show it), and
c = 10 for a flight that is lost (RMS error above 2 m over its last tenth, or not finite) or hit
an FMU error. (:data:`OBJECTIVE_TEXT`, written into every output.)

**Training scenarios** are the packaged ``train_*`` ones (``scripts/fly list``): their own
trajectories (the paper's references flown at other speeds, or a hover), their own
disturbances and seeds. A test scenario (any other: the paper's cases, their realistic
variants, ``experiment``) is refused as training unless ``--allow-test``.

**What it writes** in DIR (default ``results/tune``): per algorithm ``ALGORITHM.json`` (the
gains, the objective's value and definition, the budget, the training set and seeds, the
search box, the library and sampler, the FMUs, the command), ``ALGORITHM.ssv`` (the gains as an
SSP parameter set for the controller component) and ``ALGORITHM.trials.csv`` (every trial);
``tune.json`` (the definition, checked by ``--resume``) and ``flights.jsonl`` (every flight,
``quadsim.campaign.flights``). Deterministic: the same arguments give the same files, however
many workers and however often interrupted and resumed.

Exit status: 0 done; 1 when it could not run (FMU build, cluster, worker failures: run again
with ``--resume``); 2 bad arguments (one line); 130/143 interrupted (``--resume`` goes on).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from typing import Any

from .. import modeldesc
from .. import scenarios as S
from ..build import ROOT
from ..common import (
    UsageError,
    check_algorithms_syntax,
    check_writable,
    count_arg,
    parse_algorithms,
    progress_bar,
    seed_arg,
)
from ..options import add_params_option, built_fmus, load_scenario
from ..scenarios import AXES
from . import flights as F

BATCH = 8
"""Trials asked together per algorithm (then flown in parallel)."""

TILT_RATE_WEIGHT = 1e-3
THRUST_RATE_WEIGHT = 1e-4
SATURATION_WEIGHT = 0.2
FAILURE_COST = 10.0
OBJECTIVE_TEXT = (
    "mean over the training flights of c = (RMSE_x + RMSE_y + RMSE_z)/3 [m, whole flight] "
    f"+ {TILT_RATE_WEIGHT:g} s * tilt_rate_rms [rad/s] + {THRUST_RATE_WEIGHT:g} m s/N * thrust_rate_rms [N/s] "
    f"+ {SATURATION_WEIGHT:g} m * rotor_saturation_fraction; "
    f"c = {FAILURE_COST:g} for a lost flight (RMS error > 2 m over its last tenth, or not finite) or an FMU error"
)
FORMAT = 1


@dataclass(frozen=True)
class Gain:
    """One searched parameter: a Real in [low, high] (log scale or not), or an Enumeration item
    among ``choices``."""

    name: str
    low: float = 0.0
    high: float = 0.0
    log: bool = True
    choices: tuple = ()


TUNED_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tuned")
"""The committed tuned gains (``scripts/fly tune all --out scripts/quadsim/tuned ...``)."""


Spaces = dict[str, tuple[Gain, ...]]
"""{algorithm: the gains it is tuned in, in the order of the model description}."""


def load_spaces(controller_fmu: str) -> Spaces:
    """Each controller's searched gains: the tuning boxes the controller FMU declares
    (:func:`quadsim.modeldesc.tuning_boxes`), each in the group of its algorithm. A law whose
    gains have no box is not tuned: ``scripts/fly tune`` says so and flies nothing for it.
    UsageError (one line) for a box of no algorithm."""
    names = modeldesc.algorithm_names(controller_fmu)
    spaces: dict[str, list[Gain]] = {}
    try:
        boxes = modeldesc.tuning_boxes(controller_fmu)
    except modeldesc.ModelDescriptionError as e:
        raise UsageError(str(e)) from None
    for b in boxes:
        if b.group not in names:
            raise UsageError(
                f"{os.path.basename(controller_fmu)}: the tuning box of {b.variable} is in the group {b.group!r}, "
                f"which is none of its algorithms ({', '.join(names)})"
            )
        gain = Gain(b.variable, choices=b.choices) if b.choices else Gain(b.variable, b.low, b.high, log=b.log)
        spaces.setdefault(b.group, []).append(gain)
    return {a: tuple(g) for a, g in spaces.items()}


FIXED: dict[str, dict[str, Any]] = {}
"""Set with every trial of an algorithm (and written with its gains), for a searched gain that
acts only with another parameter set; none today."""


def check_spaces(controller_md, algorithms: list[str], spaces: Spaces) -> None:
    """Every searched gain is a parameter of the controller FMU with its box inside the declared
    range (an Enumeration's choices among its items); UsageError otherwise."""

    variables = {v.name: v for v in controller_md.modelVariables}
    for alg in algorithms:
        if alg not in spaces:
            raise UsageError(no_space_text(alg))
        for g in spaces[alg]:
            v = variables.get(g.name)
            if v is None or v.causality != "parameter":
                raise UsageError(f"{alg}: the controller FMU has no parameter {g.name!r} to tune")
            if g.choices:
                items = {i.name for i in v.declaredType.items} if v.declaredType is not None else set()
                if not set(g.choices) <= items:
                    raise UsageError(f"{alg}: {g.name} has no item(s) {sorted(set(g.choices) - items)}")
                continue
            lo, hi = getattr(v, "min", None), getattr(v, "max", None)
            if (lo is not None and g.low < float(lo)) or (hi is not None and g.high > float(hi)):
                raise UsageError(f"{alg}: the box [{g.low:g}, {g.high:g}] of {g.name} leaves its declared [{lo}, {hi}]")


def no_space_text(alg: str) -> str:
    return (
        f"{alg} has no search space, so it cannot be tuned: declare the box of each of its gains with its "
        f"declaration (.tune_log(low, high), as the other laws' gains, in src/control/{alg}.rs); "
        "until then it flies its defaults"
    )


def flight_cost(row: dict) -> float:
    """c of one flight (see the module docstring)."""
    if row.get("status") != "ok" or row.get("lost"):
        return FAILURE_COST
    rmse = [row["rmse"].get(a) for a in AXES]
    eff = row.get("effort") or {}
    tilt, thrust = eff.get("tilt_rate_rms"), eff.get("thrust_rate_rms")
    sat = eff.get("rotor_saturation_fraction")
    vals = [*rmse, tilt, thrust, sat]
    if any(v is None or not math.isfinite(v) for v in vals):
        return FAILURE_COST
    assert tilt is not None and thrust is not None and sat is not None
    effort = TILT_RATE_WEIGHT * tilt + THRUST_RATE_WEIGHT * thrust + SATURATION_WEIGHT * sat
    return sum(float(v) for v in rmse if v is not None) / 3.0 + effort


def default_gains(sc: S.Scenario, alg: str, controller_md, space: tuple[Gain, ...]) -> dict:
    """The gains ``space`` of a training flight would fly without tuning: the scenario's (with the
    parameter set), else the FMU's start values; Enumerations by item name."""
    cp, _ = sc.parameters(alg)
    out = {}
    for g in space:
        if g.name in cp:
            out[g.name] = cp[g.name]
            continue
        v = next(x for x in controller_md.modelVariables if x.name == g.name)
        if g.choices:
            out[g.name] = next(i.name for i in v.declaredType.items if int(i.value) == int(v.start))
        else:
            out[g.name] = float(v.start)
    return out


def _optuna():
    import warnings

    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def distributions(space: tuple[Gain, ...]) -> dict:
    optuna = _optuna()
    d = {}
    for g in space:
        if g.choices:
            d[g.name] = optuna.distributions.CategoricalDistribution(list(g.choices))
        else:
            d[g.name] = optuna.distributions.FloatDistribution(g.low, g.high, log=g.log)
    return d


def sampler_description(seed: int) -> dict:
    optuna = _optuna()
    return {
        "library": "optuna",
        "version": optuna.__version__,
        "sampler": "TPESampler",
        "seed": seed,
        "multivariate": True,
        "constant_liar": True,
        "n_startup_trials": 10,
        "batch": BATCH,
        "first_trial": "the default gains",
    }


def _study(seed: int):
    optuna = _optuna()
    sampler = optuna.samplers.TPESampler(seed=seed, multivariate=True, constant_liar=True, n_startup_trials=10)
    return optuna.create_study(direction="minimize", sampler=sampler)


def search_space_doc(space: tuple[Gain, ...]) -> list:
    return [
        {"name": g.name, "choices": list(g.choices)}
        if g.choices
        else {"name": g.name, "low": g.low, "high": g.high, "log": g.log}
        for g in space
    ]


@dataclass
class Tuning:
    algorithms: list
    train: list  # Scenario objects
    seeds: int
    budget: int
    seed: int
    parameter_set: str
    controller_fmu: str
    plant_fmu: str
    command: str
    spaces: Spaces

    def definition(self, hashes: tuple) -> dict:
        return {
            "format": FORMAT,
            "algorithms": self.algorithms,
            "training": [sc.name for sc in self.train],
            "training_sha256": {sc.name: sc.sha256 for sc in self.train},
            "seeds": self.seeds,
            "budget": self.budget,
            "seed": self.seed,
            "parameter_set": self.parameter_set or None,
            "objective": OBJECTIVE_TEXT,
            "search_space": {a: search_space_doc(self.spaces[a]) for a in self.algorithms},
            "sampler": sampler_description(self.seed),
            "fmu_sha256": {"controller": hashes[0], "plant": hashes[1]},
        }


def _trial_flights(tuning: Tuning, alg: str, number: int, gains: dict) -> list:
    overrides = tuple(sorted({**FIXED.get(alg, {}), **gains}.items()))
    return [
        F.Flight(sc.name, alg, run, f"trial {number}", overrides) for sc in tuning.train for run in range(tuning.seeds)
    ]


def run_tuning(tuning: Tuning, out: str, fleet: F.Fleet, cache: F.FlightCache, progress: bool = True) -> dict:
    """Runs every algorithm's study to its budget and writes the outputs; returns
    {algorithm: ALGORITHM.json's content}."""
    for sc in tuning.train:
        fleet.scenarios[sc.name] = sc
    md = modeldesc.model_description(tuning.controller_fmu)
    studies = {a: _study(tuning.seed) for a in tuning.algorithms}
    dists = {a: distributions(tuning.spaces[a]) for a in tuning.algorithms}
    defaults = {a: default_gains(tuning.train[0], a, md, tuning.spaces[a]) for a in tuning.algorithms}
    for a, st in studies.items():
        st.enqueue_trial(defaults[a])
    asked = dict.fromkeys(tuning.algorithms, 0)
    records: dict[str, list] = {a: [] for a in tuning.algorithms}
    all_keys: list[str] = []
    per_trial = len(tuning.train) * tuning.seeds
    bar = progress_bar(len(tuning.algorithms) * tuning.budget * per_trial, "tune", progress)
    step = bar.update if bar is not None else None
    try:
        while any(asked[a] < tuning.budget for a in tuning.algorithms):
            batch = []  # (alg, trial, gains, flights)
            for a in tuning.algorithms:
                for _ in range(min(BATCH, tuning.budget - asked[a])):
                    trial = studies[a].ask(dists[a])
                    gains = {g.name: trial.params[g.name] for g in tuning.spaces[a]}
                    batch.append((a, trial, gains, _trial_flights(tuning, a, trial.number, gains)))
                    asked[a] += 1
            flights = [f for *_, fl in batch for f in fl]
            rows, keys = fleet.fly(flights, cache, step)
            all_keys += keys
            k = 0
            for a, trial, gains, fl in batch:
                mine = rows[k : k + len(fl)]
                k += len(fl)
                costs = [flight_cost(r) for r in mine]
                value = sum(costs) / len(costs)
                studies[a].tell(trial, value)
                lost = sum(1 for r in mine if r.get("status") != "ok" or r.get("lost"))
                records[a].append({"number": trial.number, "value": value, "lost": lost, "gains": gains})
    finally:
        if bar is not None:
            bar.close()
    cache.rewrite(all_keys)
    docs = {}
    for a in tuning.algorithms:
        docs[a] = write_algorithm(tuning, out, a, records[a], fleet.hashes)
    return docs


def write_algorithm(tuning: Tuning, out: str, alg: str, trials: list, hashes: tuple) -> dict:
    """ALGORITHM.json, .ssv and .trials.csv of one algorithm."""
    from ..ssp import Models, ssv_xml
    from ..sweep import run_seed

    best = min(trials, key=lambda t: (t["value"], t["number"]))
    default = trials[0]
    gains = {**FIXED.get(alg, {}), **best["gains"]}
    doc = {
        "format": FORMAT,
        "algorithm": alg,
        "gains": gains,
        "objective": {
            "definition": OBJECTIVE_TEXT,
            "value": best["value"],
            "trial": best["number"],
            "lost_flights": best["lost"],
            "default_gains_value": default["value"],
            "default_gains_lost_flights": default["lost"],
        },
        "budget": tuning.budget,
        "training": {
            "scenarios": [sc.name for sc in tuning.train],
            "seeds": tuning.seeds,
            "plant_seeds": {sc.name: [run_seed(sc.seed, i) for i in range(tuning.seeds)] for sc in tuning.train},
            "flights_per_trial": len(tuning.train) * tuning.seeds,
        },
        "parameter_set": tuning.parameter_set or None,
        "search_space": search_space_doc(tuning.spaces[alg]),
        "default_gains": default["gains"],
        "sampler": sampler_description(tuning.seed),
        "fmu_sha256": {"controller": hashes[0], "plant": hashes[1]},
        "command": tuning.command,
    }
    with open(os.path.join(out, f"{alg}.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    models = Models(tuning.controller_fmu, tuning.plant_fmu)
    with open(os.path.join(out, f"{alg}.ssv"), "w") as f:
        f.write(ssv_xml(models, f"tuned-{alg}", [("controller", k, v) for k, v in gains.items()]))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    names = [g.name for g in tuning.spaces[alg]]
    w.writerow(["trial", "objective", "lost_flights", *names])
    for t in trials:
        w.writerow(
            [
                t["number"],
                repr(t["value"]),
                t["lost"],
                *[repr(t["gains"][n]) if isinstance(t["gains"][n], float) else t["gains"][n] for n in names],
            ]
        )
    with open(os.path.join(out, f"{alg}.trials.csv"), "w") as f:
        f.write(buf.getvalue())
    return doc


def load_tuned(directory: str, alg: str) -> dict:
    """ALGORITHM.json of a tuning folder (CampaignError if missing or unreadable)."""
    path = os.path.join(directory, f"{alg}.json")
    try:
        with open(path) as f:
            doc = json.load(f)
    except FileNotFoundError:
        raise F.CampaignError(f"no tuned gains for {alg} in {directory} ({path} is missing)") from None
    except (OSError, json.JSONDecodeError) as e:
        raise F.CampaignError(f"cannot read {path}: {e}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("gains"), dict):
        raise F.CampaignError(f"{path} holds no 'gains'")
    return doc


# --- the command --------------------------------------------------------------------------------


def register(sub) -> None:
    p = sub.add_parser(
        "tune",
        help="tune controllers' gains with Optuna on the train_* scenarios (same rule and budget for all), resumable",
    )
    p.add_argument("algorithm", metavar="ALGORITHM|all", help="one controller, a comma list, or all")
    p.add_argument(
        "--train",
        metavar="SCENARIO,...",
        help="training scenarios (default: every train_* scenario); a test scenario needs --allow-test",
    )
    p.add_argument(
        "--seeds",
        type=count_arg("--seeds"),
        default=2,
        metavar="N",
        help="runs (plant seeds) per training scenario (2)",
    )
    p.add_argument("--budget", type=count_arg("--budget"), default=200, metavar="N", help="trials per algorithm (200)")
    p.add_argument("--seed", type=seed_arg, default=1, metavar="N", help="the sampler's seed (1)")
    add_params_option(p)
    F.add_fleet_options(p)
    p.add_argument("--out", metavar="DIR", help="output folder (default results/tune)")
    p.add_argument("--resume", action="store_true", help="go on from DIR/flights.jsonl (the same definition)")
    p.add_argument(
        "--allow-test",
        action="store_true",
        help="accept a test scenario as training (its tables are then not held out)",
    )


def main(args, argv: list) -> int:
    train_names = [n.strip() for n in (args.train or ",".join(S.train_names())).split(",") if n.strip()]
    if not train_names:
        raise UsageError("--train needs at least one scenario (the packaged ones: " + ", ".join(S.train_names()) + ")")
    train = [load_scenario(n, args.params) for n in train_names]
    for sc in train:
        if not S.is_training(sc.name) and not args.allow_test:
            raise UsageError(
                f"{sc.name} is a test scenario (the comparison reports on it): training on it would not hold it out; "
                "give a train_* scenario, or --allow-test"
            )
    check_algorithms_syntax(args.algorithm)
    fmus = built_fmus()
    if fmus is None:
        return 1
    controller_fmu, plant_fmu = fmus
    algorithms = parse_algorithms(args.algorithm, modeldesc.algorithm_names(controller_fmu))
    spaces = load_spaces(controller_fmu)
    if args.algorithm.strip() == "all":
        # every law that declares a search space; a named law without one is refused below
        for a in [a for a in algorithms if a not in spaces]:
            print(f"quadsim: tune all: left out: {no_space_text(a)}", file=sys.stderr)
            algorithms.remove(a)
        if not algorithms:
            raise UsageError("tune all: no algorithm declares a search space")
    cmd_md = modeldesc.model_description(controller_fmu)
    pmd = modeldesc.model_description(plant_fmu)
    check_spaces(cmd_md, algorithms, spaces)
    from ..runner import check_parameters

    for sc in train:
        try:
            check_parameters(cmd_md, pmd, sc, algorithms, {})
        except ValueError as e:
            raise UsageError(str(e)) from None
    out = os.path.abspath(args.out or os.path.join(ROOT, "results", "tune"))
    check_writable(out)
    tuning = Tuning(
        algorithms,
        train,
        args.seeds,
        args.budget,
        args.seed,
        train[0].parameter_set,
        controller_fmu,
        plant_fmu,
        F.reproducing_command(argv),
        spaces,
    )
    fleet = F.Fleet(controller_fmu, plant_fmu, args.workers, args.scheduler)
    doc = tuning.definition(fleet.hashes)
    F.check_definition(out, "tune.json", doc, args.resume)

    def body() -> int:
        cache = F.FlightCache(os.path.join(out, "flights.jsonl"))
        with open(os.path.join(out, "tune.json"), "w") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")
        t0 = time.perf_counter()
        try:
            docs = run_tuning(tuning, out, fleet, cache, progress=not args.quiet)
        finally:
            cache.close()
            fleet.close()
        elapsed = time.perf_counter() - t0
        print(table_text(docs))
        print(
            f"tuned {len(algorithms)} algorithm(s), {args.budget} trials each, in {elapsed:.1f} s; "
            f"{fleet.flown_text()}; wrote {out}/",
            file=sys.stderr,
        )
        return 0

    return F.run_interruptible(body, out)


def _fmt_gain(v: Any) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def table_text(docs: dict) -> str:
    lines = ["Tuned gains (objective: " + OBJECTIVE_TEXT + ")"]
    lines.append(f"  {'algorithm':<9} {'default':>9} {'tuned':>9} {'trial':>5} {'lost':>4}  gains")
    for a, d in docs.items():
        o = d["objective"]
        gains = ", ".join(f"{k} {_fmt_gain(v)}" for k, v in d["gains"].items())
        lines.append(
            f"  {a:<9} {o['default_gains_value']:9.4f} {o['value']:9.4f} {o['trial']:>5} {o['lost_flights']:>4}  {gains}"
        )
    return "\n".join(lines)
