"""``scripts/fly compare``: every controller on the held-out test scenarios over many seeds, with
the default and the tuned gains, with confidence intervals, paired tests, effort, and a verdict
on each of the paper's claims.

    scripts/fly compare [--gains default|tuned[:DIR][,...]] [--scenarios LIST] [--algorithms A,B|all]
                        [--seeds N] [--params NAME|FILE] [--vehicle NAME|FILE]
                        [--workers K | --scheduler ADDRESS]
                        [--out DIR] [--resume] [--no-figures] [--quiet]

Every scenario is flown with one controller configuration, ``--params`` (default ``default``: the
controller FMU's own start values, whatever configuration a scenario names for its own table).
``--gains``: ``default`` (the gains of that configuration: the FMU's committed tuning with
``--params default``, the published ones with ``--params paper`` or ``realistic``), ``tuned`` (``scripts/quadsim/tuned/ALGORITHM.json``, the
committed output of ``scripts/fly tune``) or ``tuned:DIR`` (another tuning folder); several,
comma-separated (default ``default,tuned``). Tuned gains are refused with another ``--params``
than they were tuned with. ``--vehicle`` flies every scenario with a vehicle's parameters
(:mod:`quadsim.vehicles`: scenario < vehicle < ``--params``); the tuned gains were tuned on the
scenarios' own vehicle, the paper's, and are flown as they are. ``--scenarios``: default every test scenario (a ``train_*`` one is
refused: no table reports on what the gains were tuned on). Run i of a scenario flies plant seed
:func:`quadsim.sweep.run_seed` (scenario seed, i), the same for every controller and gain set,
so every comparison is paired by seed.

**Statistics** (:mod:`quadsim.campaign.stats`), per gain set x scenario x controller x axis:
mean and median of the RMSE (whole run and after the onset) and of the mean |e| after the onset,
with the 95 % percentile-bootstrap interval of the median (10 000 resamples, fixed seed); effort
(median over the flights of ``thrust_rate_rms``, ``tilt_rate_rms``, ``rotor_saturation_fraction``,
``tilt_near_limit_fraction`` and, for eso_rbf, ``g_hat_on_bound_fraction``);
lost flights and excursions (ok at the end, but above 2 m after the onset); and against eso_rbf, on the scenario's table metric (RMSE; mean |e| after the onset
for ``experiment``): the median of the paired differences (controller - eso_rbf), the two-sided
Wilcoxon signed-rank p-value (scipy) and the controller's win rate (share of seeds on which it
has the lower error). A flight without a finite error counts as 1000 m.

**Verdicts.** "eso_rbf has the lowest error on x, y and z in Case N" against the controllers the
paper compares there: ``holds`` when eso_rbf's paired median is lower against every one on every
axis with Holm-adjusted p < 0.05 (the family: controllers x axes), ``does not hold`` when some
controller is lower with adjusted p < 0.05, else ``not significant (p >= 0.05)``. The flight
test's "0.04 / 0.06 / 0.02 m": eso_rbf's mean |e| after onset against those values per axis
(one-sample Wilcoxon, Holm over the three axes), the same three outcomes. The realistic variants
get the same claim as their ideal case, marked as beyond the paper.

**What it writes** in DIR (default ``results/compare``): ``comparison.json`` (below),
``report.md``, ``flights.csv`` (every flight's errors and effort), one box plot per scenario
(``SCENARIO.png``), ``compare.json`` (the definition, checked by ``--resume``) and
``flights.jsonl`` (the flight cache). ``comparison.json``::

    {"format": 1, "seeds": N, "gains": ["default", "tuned"], "gain_sources": {...},
     "parameter_set": ..., "vehicle": ..., "statistics": "...",
     "by_gains": {"default": {"gains": "default", "seeds": N,
                              "scenarios": {SC: {ALG: {"rmse": {AXIS: {"mean", "median", "ci95": [lo, hi]}},
                                                       "rmse_after_onset": {...}, "mean_abs_error_after_onset": {...},
                                                       "effort": {...}, "lost": n, "excursions": n, "metric": "rmse",
                                                       "vs_eso_rbf": {AXIS: {"median_difference", "p_value", "win_rate"}}}},
                              "real_to_ideal": {SC: {"ideal": IDEAL_SC, ALG: {AXIS: ratio}}}}},
                  "tuned": {...}},
     "verdicts": [{"claim", "gains", "scenario", "result", "evidence", "against"}]}

Exit status: 0 done; 1 when it could not run; 2 bad arguments (one line); 130/143 interrupted.
"""

from __future__ import annotations

import csv
import json
import math
import os
import sys
import time
from typing import Any

from .. import metrics as M
from .. import modeldesc
from .. import scenarios as S
from ..common import UsageError, check_algorithms_syntax, check_writable, count_arg, parse_algorithms, progress_bar
from ..options import add_params_option, add_vehicle_option, built_fmus, load_scenario, undisturbed_error
from ..scenarios import AXES, PAPER_METHOD
from . import flights as F
from . import stats as ST
from .tune import TUNED_DIR, load_tuned

FORMAT = 1
METRICS = ("rmse", "rmse_after_onset", "mean_abs_error_after_onset")
EFFORT = (
    "thrust_rate_rms",
    "tilt_rate_rms",
    "rotor_saturation_fraction",
    "tilt_near_limit_fraction",
    "g_hat_on_bound_fraction",
)
CASE_NAMES = {"case1": "Case 1", "case2": "Case 2", "case3": "Case 3"}
EXPERIMENT = "experiment"
METRIC_WORDS = {
    "rmse": "RMSE",
    "rmse_after_onset": "RMSE after the onset",
    "mean_abs_error_after_onset": "mean |e| after the onset",
}
STATISTICS_TEXT = (
    "per cell: mean and median over the seeds, 95 % percentile-bootstrap interval of the median "
    f"({ST.BOOTSTRAP_RESAMPLES} resamples, PCG64 seed {ST.BOOTSTRAP_SEED}); vs eso_rbf: median of the paired "
    "differences (controller - eso_rbf, same plant seed), two-sided Wilcoxon signed-rank p (scipy.stats.wilcoxon, "
    "zero_method wilcox), win rate = share of seeds with the lower error (ties half); verdicts: Holm-adjusted p < "
    f"0.05 over the claim's comparisons; a flight without a finite error counts as {ST.FAIL_VALUE:g} m"
)


def parse_gains(text: str | None, algorithms: list[str], parameter_set: str) -> list[tuple[str, dict, dict]]:
    """[(label, {algorithm: overrides}, source)] of ``--gains``; UsageError for a bad item."""

    items = [t.strip() for t in (text or "default,tuned").split(",") if t.strip()]
    if not items:
        raise UsageError("--gains needs default, tuned or tuned:DIR")
    out: list[tuple[str, dict, dict]] = []
    for item in items:
        kind, colon, where = item.partition(":")
        if kind == "default" and not colon:
            out.append(("default", {a: {} for a in algorithms}, {"kind": "default"}))
            continue
        if kind != "tuned" or (colon and not where):
            raise UsageError(f"--gains takes default, tuned or tuned:DIR, not {item!r}")
        directory = os.path.abspath(where) if colon else TUNED_DIR
        label = "tuned" if not colon else f"tuned:{where}"
        if not os.path.isdir(directory):
            raise UsageError(f"--gains {item}: {directory} is not a folder of tuned gains")
        gains: dict[str, dict] = {}
        sources: dict[str, dict] = {}
        for a in algorithms:
            if not os.path.exists(os.path.join(directory, f"{a}.json")):
                # a law never tuned (a new one, say): its tuned set is its default gains
                print(
                    f"quadsim: compare: no tuned gains for {a} in {_shown(directory)}: gains {label} fly its defaults",
                    file=sys.stderr,
                )
                gains[a] = {}
                sources[a] = {"file": None, "defaults": "no tuned gains: the configuration's defaults"}
                continue
            try:
                doc = load_tuned(directory, a)
            except F.CampaignError as e:
                raise UsageError(str(e)) from None
            tuned_with = doc.get("parameter_set") or ""
            if tuned_with != (parameter_set or ""):
                raise UsageError(
                    f"the tuned gains of {a} in {directory} were tuned with --params {tuned_with or '(none)'}: compare "
                    f"them with the same --params, not {parameter_set or '(none)'}"
                )
            gains[a] = doc["gains"]
            sources[a] = {"file": os.path.relpath(os.path.join(directory, f"{a}.json"), _root()), **_source(doc)}
        out.append(
            (label, gains, {"kind": "tuned", "directory": os.path.relpath(directory, _root()), "by_algorithm": sources})
        )
    labels = [x[0] for x in out]
    if len(set(labels)) != len(labels):
        raise UsageError("--gains names a gain set twice")
    return out


def _shown(path: str) -> str:
    """``path`` relative to the checkout when it is inside it."""
    rel = os.path.relpath(path, _root())
    return path if rel.startswith(os.pardir) else rel


def _root() -> str:
    from ..build import ROOT

    return ROOT


def _source(doc: dict) -> dict:
    return {
        "objective": doc.get("objective", {}).get("value"),
        "budget": doc.get("budget"),
        "training": doc.get("training", {}).get("scenarios"),
        "command": doc.get("command"),
    }


def flights_of(scenarios: list, algorithms: list, seeds: int, gain_sets: list) -> list:
    return [
        F.Flight(sc.name, a, run, label, tuple(sorted(gains[a].items())))
        for label, gains, _ in gain_sets
        for sc in scenarios
        for run in range(seeds)
        for a in algorithms
    ]


def _axis_values(rows: list, metric: str, axis: str) -> list:
    return [None if r.get("status") != "ok" or r.get(metric) is None else r[metric].get(axis) for r in rows]


def _effort(rows: list) -> dict:
    import numpy as np

    out = {}
    for k in EFFORT:
        vals = [r["effort"][k] for r in rows if r.get("status") == "ok" and (r.get("effort") or {}).get(k) is not None]
        out[k] = {"median": float(np.median(vals)), "mean": float(np.mean(vals))} if vals else None
    return out


def _lost(row: dict) -> bool:
    return row.get("status") != "ok" or bool(row.get("lost"))


def _excursion(row: dict) -> bool:
    """The flight is ok at the end but its error passed the lost threshold after the onset."""
    return not _lost(row) and bool(row.get("excursion"))


def cell(rows: list, reference: list | None, metric: str) -> dict:
    """The statistics of one (gain set, scenario, controller): ``rows`` by run; ``reference``
    eso_rbf's rows of the same runs (None for eso_rbf itself)."""
    doc: dict[str, Any] = {m: {a: ST.summary(_axis_values(rows, m, a)) for a in AXES} for m in METRICS}
    doc["effort"] = _effort(rows)
    doc["lost"] = sum(_lost(r) for r in rows)
    doc["excursions"] = sum(_excursion(r) for r in rows)
    doc["metric"] = metric
    if reference is not None:
        doc["vs_eso_rbf"] = {
            a: ST.paired(_axis_values(rows, metric, a), _axis_values(reference, metric, a)) for a in AXES
        }
    return doc


def statistics(scenarios: list, algorithms: list, seeds: int, gain_sets: list, rows_by: dict) -> dict:
    by_gains = {}
    for label, _, _ in gain_sets:
        scs = {}
        for sc in scenarios:
            algs = {}
            ref = rows_by[(label, sc.name, PAPER_METHOD)] if PAPER_METHOD in algorithms else None
            for a in algorithms:
                algs[a] = cell(rows_by[(label, sc.name, a)], None if a == PAPER_METHOD else ref, sc.metric)
            scs[sc.name] = algs
        by_gains[label] = {
            "gains": label,
            "seeds": seeds,
            "scenarios": scs,
            "real_to_ideal": real_to_ideal(scenarios, scs),
        }
    return by_gains


def real_to_ideal(scenarios: list, scs: dict) -> dict:
    """For every scenario whose ``ideal`` is in the comparison too (case1_realistic -> case1): per
    controller and axis, its median whole-run RMSE there over its median on the ideal scenario,
    the same gain set and seeds (at most 2.5: real rotors cost the law at most 2.5 times its ideal error)."""
    out = {}
    for sc in scenarios:
        if not sc.ideal or sc.ideal not in scs:
            continue
        real, ideal = scs[sc.name], scs[sc.ideal]
        ratios: dict[str, Any] = {"ideal": sc.ideal}
        for a, c in real.items():
            r = {}
            for ax in AXES:
                num, den = c["rmse"][ax]["median"], ideal[a]["rmse"][ax]["median"]
                r[ax] = None if num is None or not den else num / den
            ratios[a] = r
        out[sc.name] = ratios
    return out


def _p(p: float) -> str:
    return f"{p:.2g}" if p >= 0.001 else f"{p:.1e}"


def ranking_claim(
    sc: S.Scenario, label: str, scs: dict, algorithms: list, state_of_the_art: list | None = None
) -> dict | None:
    """The verdict on "eso_rbf has the lowest error on x, y and z" in ``sc``: against the
    scenario's paper baselines, or (``state_of_the_art``, the algorithms of that family) against
    the laws practitioners fly today, whether the paper compared with them or not."""
    pool = sc.paper_algorithms if state_of_the_art is None else state_of_the_art
    rivals = [a for a in pool if a != PAPER_METHOD and a in algorithms]
    if PAPER_METHOD not in algorithms or not rivals:
        return None
    tests = [(a, ax, scs[a]["vs_eso_rbf"][ax]) for a in rivals for ax in AXES]
    adjusted = ST.holm([t[2]["p_value"] for t in tests])
    worse = [(a, ax, t, q) for (a, ax, t), q in zip(tests, adjusted) if t["median_difference"] < 0 and q < ST.ALPHA]
    better = [(a, ax, t, q) for (a, ax, t), q in zip(tests, adjusted) if t["median_difference"] > 0 and q < ST.ALPHA]
    if worse:
        result = "does not hold"
    elif len(better) == len(tests):
        result = "holds"
    else:
        result = "not significant (p ≥ 0.05)"
    parts = []
    for ax in AXES:
        # the strongest rival on the axis: the lowest paired median difference
        (a, _, t), q = min(
            ((x, q) for x, q in zip(tests, adjusted) if x[1] == ax), key=lambda xq: xq[0][2]["median_difference"]
        )
        parts.append(
            f"{ax}: best rival {a} {t['median_difference']:+.4f} m (median of {a} - eso_rbf), Holm p {_p(q)}, "
            f"{a} wins {t['win_rate']:.0%} of seeds"
        )
    beyond = "" if sc.name in CASE_NAMES else " (beyond the paper)"
    where = CASE_NAMES.get(sc.name, sc.name)
    against = "" if state_of_the_art is None else f" against the state of the art ({', '.join(rivals)})"
    return {
        "claim": f"eso_rbf has the lowest {METRIC_WORDS[sc.metric]} on x, y and z{against} in {where}{beyond}",
        "gains": label,
        "scenario": sc.name,
        "result": result,
        "evidence": "; ".join(parts),
        "against": "paper" if state_of_the_art is None else "state_of_the_art",
    }


def experiment_claim(sc: S.Scenario, label: str, rows: list) -> dict | None:
    target = sc.paper.get(PAPER_METHOD)
    if not target:
        return None
    metric = sc.metric
    tests = [(ax, ST.one_sample(_axis_values(rows, metric, ax), target[ax])) for ax in AXES]
    adjusted = ST.holm([t["p_value"] for _, t in tests])
    above = [ax for (ax, t), q in zip(tests, adjusted) if t["median_difference"] > 0 and q < ST.ALPHA]
    below = [ax for (ax, t), q in zip(tests, adjusted) if t["median_difference"] < 0 and q < ST.ALPHA]
    result = "does not hold" if above else ("holds" if len(below) == len(AXES) else "not significant (p ≥ 0.05)")
    evidence = "; ".join(
        f"{ax}: median {t['median_difference'] + target[ax]:.4f} m against {target[ax]:g} (Holm p {_p(q)}, "
        f"{t['below_rate']:.0%} of seeds below)"
        for (ax, t), q in zip(tests, adjusted)
    )
    return {
        "claim": "the flight test reaches "
        + " / ".join(f"{target[a]:g}" for a in AXES)
        + " m (eso_rbf's mean |e| after onset)",
        "gains": label,
        "scenario": sc.name,
        "result": result,
        "evidence": evidence,
    }


def verdicts(
    scenarios: list,
    algorithms: list,
    gain_sets: list,
    by_gains: dict,
    rows_by: dict,
    state_of_the_art: list | None = None,
) -> list:
    """The paper's claims per gain set and scenario, then (``state_of_the_art``: the algorithms
    of that family, ``modeldesc.state_of_the_art``) eso_rbf against the state of the art on every
    scenario, the flight experiment included."""
    out = []
    for label, _, _ in gain_sets:
        scs = by_gains[label]["scenarios"]
        for sc in scenarios:
            if sc.name == EXPERIMENT:
                v = (
                    experiment_claim(sc, label, rows_by[(label, sc.name, PAPER_METHOD)])
                    if PAPER_METHOD in algorithms
                    else None
                )
            else:
                v = ranking_claim(sc, label, scs[sc.name], algorithms)
            if v is not None:
                out.append(v)
        for sc in scenarios if state_of_the_art else []:
            v = ranking_claim(sc, label, scs[sc.name], algorithms, state_of_the_art)
            if v is not None:
                out.append(v)
    return out


# --- outputs ------------------------------------------------------------------------------------


def _f(v: float | None, digits: int = 4) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    return f"{v:.{digits}f}"


def scenario_table(sc: S.Scenario, label: str, cells: dict, seeds: int) -> list[str]:
    m = sc.metric
    lines = [
        f"**{sc.name}**, gains `{label}`, {seeds} seeds: {METRIC_WORDS[m]} (m), median [95 % CI] per axis; "
        "effort medians; vs eso_rbf: paired median difference / Wilcoxon p / win rate",
        "",
        "| controller | lost | excursions | x | y | z | thrust rate N/s | tilt rate rad/s | rotors at limit "
        "| tilt near limit | Ĝ on a bound | vs eso_rbf x | y | z |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for a, c in cells.items():
        axes = [f"{_f(c[m][ax]['median'])} [{_f(c[m][ax]['ci95'][0])}, {_f(c[m][ax]['ci95'][1])}]" for ax in AXES]
        e = c["effort"]
        eff = [
            _f(e["thrust_rate_rms"]["median"], 1) if e["thrust_rate_rms"] else "-",
            _f(e["tilt_rate_rms"]["median"], 3) if e["tilt_rate_rms"] else "-",
            *(
                f"{100 * e[k]['median']:.1f} %" if e.get(k) else "-"
                for k in ("rotor_saturation_fraction", "tilt_near_limit_fraction", "g_hat_on_bound_fraction")
            ),
        ]
        vs = (
            [
                f"{c['vs_eso_rbf'][ax]['median_difference']:+.4f} / {_p(c['vs_eso_rbf'][ax]['p_value'])} / "
                f"{c['vs_eso_rbf'][ax]['win_rate']:.0%}"
                for ax in AXES
            ]
            if "vs_eso_rbf" in c
            else ["-", "-", "-"]
        )
        lines.append(f"| {a} | {c['lost']} | {c['excursions']} | " + " | ".join(axes + eff + vs) + " |")
    return lines


def ratio_table(label: str, ratios: dict) -> list[str]:
    if not ratios:
        return []
    lines = [
        f"**Real rotors against the ideal plant**, gains `{label}`: median whole-run RMSE on the scenario over the "
        "same controller's median on its ideal scenario, x / y / z (at most 2.5: real rotors cost the law at most 2.5 times its ideal error)",
        "",
        "| scenario (ideal) | " + " | ".join(a for a in next(iter(ratios.values())) if a != "ideal") + " |",
        "|---|" + "---|" * (len(next(iter(ratios.values()))) - 1),
    ]
    for name, r in ratios.items():
        cells = [
            " / ".join("-" if v[ax] is None else f"{v[ax]:.2f}" for ax in AXES) for a, v in r.items() if a != "ideal"
        ]
        lines.append(f"| {name} ({r['ideal']}) | " + " | ".join(cells) + " |")
    return lines


def verdict_table(vs: list) -> list[str]:
    lines = ["| claim | gains | result | evidence |", "|---|---|---|---|"]
    for v in vs:
        lines.append(f"| {v['claim']} | {v['gains']} | **{v['result']}** | {v['evidence']} |")
    return lines


def summary_text(doc: dict) -> str:
    """The terminal summary: medians per scenario and controller, then the verdicts."""
    lines = [
        f"Comparison over {doc['seeds']} seeds per scenario ({', '.join(doc['gains'])} gains"
        + (f", --vehicle {doc['vehicle']}" if doc.get("vehicle") else "")
        + (f", --params {doc['parameter_set']}" if doc.get("parameter_set") else "")
        + ")"
    ]
    for label, g in doc["by_gains"].items():
        for name, cells in g["scenarios"].items():
            first = next(iter(cells.values()))
            lines.append(f"  {name} [{label}] {METRIC_WORDS[first['metric']]} median x / y / z, lost, excursions:")
            for a, c in cells.items():
                m = c["metric"]
                lines.append(
                    f"    {a:<9} "
                    + " / ".join(f"{c[m][ax]['median']:.4f}" for ax in AXES)
                    + f"  lost {c['lost']}, excursions {c['excursions']}"
                )
    lines.append("Verdicts:")
    if doc["seeds"] < ST.MIN_SEEDS_FOR_A_VERDICT:
        lines.append(f"  ({too_few_seeds(doc['seeds'])})")
    for v in doc["verdicts"]:
        lines.append(f"  [{v['gains']}] {v['claim']}: {v['result']}")
    return "\n".join(lines)


def too_few_seeds(seeds: int) -> str:
    """:func:`stats.too_few_seeds` with the remedy, for the console and the report."""
    return f"{ST.too_few_seeds(seeds)}; use --seeds 30"


def write_report(out: str, doc: dict, scenarios: list, figures: list) -> None:
    lines = [
        "# Comparison",
        "",
        f"{doc['seeds']} seeds per scenario, gains: {', '.join(doc['gains'])}"
        + (f", vehicle `{doc['vehicle']}`" if doc.get("vehicle") else "")
        + f", configuration `{doc.get('parameter_set') or 'default'}`"
        + ".",
        "",
        f"Statistics: {doc['statistics']}.",
        "",
        "## Verdicts",
        "",
        *(
            [f'**Every verdict below is "not significant" by construction:** {too_few_seeds(doc["seeds"])}.', ""]
            if doc["seeds"] < ST.MIN_SEEDS_FOR_A_VERDICT
            else []
        ),
        *verdict_table(doc["verdicts"]),
        "",
    ]
    for label, g in doc["by_gains"].items():
        lines += [f"## Gains `{label}`", ""]
        for sc in scenarios:
            lines += scenario_table(sc, label, g["scenarios"][sc.name], doc["seeds"]) + [""]
        if g.get("real_to_ideal"):
            lines += ratio_table(label, g["real_to_ideal"]) + [""]
    if figures:
        lines += ["## Figures", ""] + [f"![{os.path.basename(p)}]({os.path.basename(p)})" for p in figures] + [""]
    lines += ["Command: `" + doc["command"] + "`", ""]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(lines))


def write_flights_csv(out: str, flights: list, rows: list, seeds_of: dict) -> None:
    cols = ["scenario", "gains", "algorithm", "run", "seed", "status", "lost", "excursion"]
    cols += [f"{m}_{a}" for m in METRICS for a in AXES] + list(EFFORT)
    with open(os.path.join(out, "flights.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for fl, r in zip(flights, rows):
            vals = [
                fl.scenario,
                fl.label,
                fl.algorithm,
                fl.run,
                seeds_of[(fl.scenario, fl.run)],
                r["status"],
                str(bool(r.get("lost"))).lower(),
                str(bool(r.get("excursion"))).lower(),
            ]
            for m in METRICS:
                vals += ["" if (r.get(m) or {}).get(a) is None else repr(r[m][a]) for a in AXES]
            vals += ["" if (r.get("effort") or {}).get(k) is None else repr(r["effort"][k]) for k in EFFORT]
            w.writerow(vals)


def boxplots(out: str, scenarios: list, algorithms: list, gain_sets: list, rows_by: dict) -> list:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    labels = [g[0] for g in gain_sets]
    with plt.style.context("default"):
        for sc in scenarios:
            m = sc.metric
            fig, axes = plt.subplots(1, 3, figsize=(4.6 * 3, 4.4), constrained_layout=True)
            width = 0.8 / len(labels)
            for ax, axis in zip(axes, AXES):
                for k, label in enumerate(labels):
                    data = [
                        [min(v, ST.FAIL_VALUE) for v in ST.values(_axis_values(rows_by[(label, sc.name, a)], m, axis))]
                        for a in algorithms
                    ]
                    pos = [i - 0.4 + width * (k + 0.5) for i in range(len(algorithms))]
                    bp = ax.boxplot(
                        data,
                        positions=pos,
                        widths=width * 0.9,
                        patch_artist=True,
                        medianprops={"color": "black"},
                        flierprops={"markersize": 2},
                    )
                    for patch, a in zip(bp["boxes"], algorithms):
                        patch.set_facecolor(modeldesc.color(a))
                        patch.set_alpha(0.35 + 0.5 * k / max(1, len(labels) - 1))
                        patch.set_hatch("" if k == 0 else "//")
                ax.set_xticks(range(len(algorithms)))
                ax.set_xticklabels(algorithms, rotation=30)
                ax.set_yscale("log")
                ax.set_title(f"{axis}")
                ax.set_ylabel(f"{METRIC_WORDS[m]}, m")
                ax.grid(True, axis="y", alpha=0.3)
            fig.suptitle(
                f"{sc.name}: {METRIC_WORDS[m]} over the seeds; boxes left to right per controller: "
                + ", ".join(labels)
                + (" (hatched)" if len(labels) > 1 else "")
            )
            path = os.path.join(out, f"{sc.name}.png")
            fig.savefig(path, dpi=90)
            plt.close(fig)
            paths.append(path)
    return paths


# --- the command --------------------------------------------------------------------------------


def register(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="every controller on the test scenarios over many seeds, default and tuned gains: CIs, paired tests, "
        "effort, verdicts on the paper's claims; resumable",
    )
    p.add_argument(
        "--gains",
        metavar="default|tuned[:DIR],...",
        help="gain sets to compare (default: default,tuned; tuned = scripts/quadsim/tuned/)",
    )
    p.add_argument("--scenarios", metavar="LIST", help="comma-separated test scenarios (default: every test scenario)")
    p.add_argument("--algorithms", metavar="A,B|all", help="comma-separated algorithms (default: all)")
    p.add_argument(
        "--seeds", type=count_arg("--seeds"), default=30, metavar="N", help="runs (plant seeds) per scenario (30)"
    )
    add_params_option(p)
    add_vehicle_option(p)
    F.add_fleet_options(p)
    p.add_argument("--out", metavar="DIR", help="output folder (default results/compare)")
    p.add_argument("--resume", action="store_true", help="go on from DIR/flights.jsonl (the same definition)")
    p.add_argument("--no-figures", action="store_true", help="skip the box plots")


def main(args, argv: list) -> int:
    from ..build import ROOT
    from ..sweep import run_seed

    names = [n.strip() for n in (args.scenarios or ",".join(S.test_names())).split(",") if n.strip()]
    if not names:
        raise UsageError("--scenarios needs at least one scenario")
    # One configuration for every scenario, so that "default" gains mean the same everywhere.
    configuration = args.params or S.DEFAULT_CONFIGURATION
    scenarios = [load_scenario(n, configuration, getattr(args, "vehicle", None)) for n in names]
    for sc in scenarios:
        if S.is_training(sc.name):
            raise UsageError(f"{sc.name} is a training scenario (scripts/fly tune): no comparison reports on it")
    if len({sc.name for sc in scenarios}) != len(scenarios):
        raise UsageError("--scenarios names a scenario twice")
    check_algorithms_syntax(args.algorithms)
    fmus = built_fmus()
    if fmus is None:
        return 1
    controller_fmu, plant_fmu = fmus
    algorithms = parse_algorithms(args.algorithms, modeldesc.algorithm_names(controller_fmu))
    parameter_set = scenarios[0].parameter_set
    vehicle = scenarios[0].vehicle
    gain_sets = parse_gains(args.gains, algorithms, parameter_set)
    cmd_md, pmd = modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)
    from ..runner import check_parameters

    for sc in scenarios:
        if sc.undisturbed(sc.duration):
            raise UsageError(undisturbed_error(sc, sc.duration, "another scenario"))
        for label, gains, _ in gain_sets:
            for a in algorithms:
                try:
                    check_parameters(cmd_md, pmd, sc, [a], {"controller": gains[a]})
                except ValueError as e:
                    raise UsageError(f"gains {label}: {e}") from None
    out = os.path.abspath(args.out or os.path.join(ROOT, "results", "compare"))
    check_writable(out)
    fleet = F.Fleet(controller_fmu, plant_fmu, args.workers, args.scheduler)
    for sc in scenarios:
        fleet.scenarios[sc.name] = sc
    command = F.reproducing_command(argv)
    definition = {
        "format": FORMAT,
        "scenarios": {sc.name: sc.sha256 for sc in scenarios},
        "algorithms": algorithms,
        "seeds": args.seeds,
        "parameter_set": parameter_set or None,
        # only when one is flown, so that a definition without one still resumes
        **({"vehicle": vehicle} if vehicle else {}),
        "gains": {label: gains for label, gains, _ in gain_sets},
        "fmu_sha256": {"controller": fleet.hashes[0], "plant": fleet.hashes[1]},
    }
    F.check_definition(out, "compare.json", definition, args.resume)
    flights = flights_of(scenarios, algorithms, args.seeds, gain_sets)

    def body() -> int:
        cache = F.FlightCache(os.path.join(out, "flights.jsonl"))
        with open(os.path.join(out, "compare.json"), "w") as f:
            json.dump(definition, f, indent=2)
            f.write("\n")
        bar = progress_bar(len(flights), "compare", not args.quiet)
        t0 = time.perf_counter()
        try:
            rows, keys = fleet.fly(flights, cache, bar.update if bar is not None else None)
            cache.rewrite(keys)
        finally:
            if bar is not None:
                bar.close()
            fleet.close()
            cache.close()
        elapsed = time.perf_counter() - t0
        rows_by: dict[tuple, list] = {}
        for fl, r in zip(flights, rows):
            rows_by.setdefault((fl.label, fl.scenario, fl.algorithm), []).append(r)
        by_gains = statistics(scenarios, algorithms, args.seeds, gain_sets, rows_by)
        doc = {
            "format": FORMAT,
            "seeds": args.seeds,
            "gains": [g[0] for g in gain_sets],
            "gain_sources": {label: src for label, _, src in gain_sets},
            "parameter_set": parameter_set or None,
            "vehicle": vehicle or None,
            "algorithms": algorithms,
            "plant_seeds": {sc.name: [run_seed(sc.seed, i) for i in range(args.seeds)] for sc in scenarios},
            "statistics": STATISTICS_TEXT,
            "by_gains": by_gains,
            "verdicts": verdicts(
                scenarios, algorithms, gain_sets, by_gains, rows_by, modeldesc.state_of_the_art(controller_fmu)
            ),
            "command": command,
        }
        with open(os.path.join(out, "comparison.json"), "w") as f:
            json.dump(M.json_ready(doc), f, indent=2)
            f.write("\n")
        seeds_of = {(sc.name, i): run_seed(sc.seed, i) for sc in scenarios for i in range(args.seeds)}
        write_flights_csv(out, flights, rows, seeds_of)
        figures = [] if args.no_figures else boxplots(out, scenarios, algorithms, gain_sets, rows_by)
        write_report(out, doc, scenarios, figures)
        print(summary_text(doc))
        print(
            f"compared {len(algorithms)} controller(s) x {len(scenarios)} scenario(s) x {args.seeds} seeds x "
            f"{len(gain_sets)} gain set(s) = {len(flights)} flights in {elapsed:.1f} s; {fleet.flown_text()}; "
            f"wrote {out}/",
            file=sys.stderr,
        )
        return 0

    return F.run_interruptible(body, out)
