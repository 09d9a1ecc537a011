"""A sweep's DIR/summary.json, DIR/report.md and figures, computed from DIR/runs.csv alone (so a
resumed sweep's are the same as an uninterrupted one's: nothing here depends on wall time).

Statistics (per algorithm and axis, and of the sum of the three axes' RMSE) are over the
flights with status ``ok``: mean, sample standard deviation (ddof = 1; null for one flight),
median, 95th percentile (numpy's default linear interpolation) and the worst (largest) RMSE.
Failed flights (fmu_error, diverged, worker_error) are counted per algorithm and status, never
dropped from runs.csv.

Pairwise comparison, paired by run (same seed, same drawn parameters): algorithm A *beats* B on
run i when A's flight is ok and either B's is not, or A's sum of the x, y and z RMSE is strictly
smaller than B's. ``beats[A][B]`` counts those runs; ``paired_runs`` is the number of runs both
flew. The paper's method is eso_rbf; the *best baseline* is the other algorithm with the
smallest median summed RMSE (ties by the FMU's order).
"""

from __future__ import annotations

import json
import os
import shlex

import numpy as np

from .. import metrics as M
from .. import modeldesc
from .. import scenarios as S
from ..scenarios import AXES, PAPER_METHOD

CRITERION = (
    "A beats B on a run when A's flight is ok and B's is not, or both are ok and A's "
    "rmse_x + rmse_y + rmse_z is strictly smaller than B's (paired by run index: same seed, "
    "same drawn parameters)"
)


def _float(text: str | None) -> float | None:
    if text == "" or text is None:
        return None
    return float(text)


def parse(columns: list, rows: list) -> list:
    """runs.csv rows (lists of strings) as dicts."""
    ix = {c: k for k, c in enumerate(columns)}
    out = []
    for r in rows:
        rmse = {a: _float(r[ix[f"rmse_{a}"]]) for a in AXES}
        out.append(
            {
                "run": int(r[ix["run"]]),
                "algorithm": r[ix["algorithm"]],
                "status": r[ix["status"]],
                "rmse": rmse,
                "excursion": "max_error_after_onset_x" in ix
                and any(
                    (v := _float(r[ix[f"max_error_after_onset_{a}"]])) is not None and v > M.LOST_THRESHOLD
                    for a in AXES
                ),
                "sum": None if any(v is None for v in rmse.values()) else sum(rmse[a] or 0.0 for a in AXES),
                "message": r[ix["message"]],
            }
        )
    return out


def stats(values: list) -> dict:
    a = np.asarray(values, dtype=np.float64)
    if a.size == 0:
        return {"n": 0, "mean": None, "std": None, "median": None, "p95": None, "worst": None}
    return {
        "n": int(a.size),
        "mean": float(np.mean(a)),
        "std": float(np.std(a, ddof=1)) if a.size > 1 else None,
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "worst": float(np.max(a)),
    }


def summarize(doc: dict, columns: list, rows: list) -> dict:
    flights = parse(columns, rows)
    algs = list(doc["algorithms"])  # sweep.json lists them in the controller FMU's order
    by = {a: [f for f in flights if f["algorithm"] == a] for a in algs}
    ok = {a: [f for f in by[a] if f["status"] == "ok"] for a in algs}
    rmse = {}
    for a in algs:
        rmse[a] = {ax: stats([f["rmse"][ax] for f in ok[a]]) for ax in AXES}
        rmse[a]["sum"] = stats([f["sum"] for f in ok[a]])
    failed = {}
    for a in algs:
        counts = {s: sum(1 for f in by[a] if f["status"] == s) for s in ("fmu_error", "diverged", "worker_error")}
        failed[a] = {"total": sum(counts.values()), **counts}
        failed[a]["excursions"] = sum(1 for f in ok[a] if f["excursion"])
    per_run = {a: {f["run"]: f for f in by[a]} for a in algs}
    beats: dict[str, dict[str, int]] = {}
    paired: dict[str, dict[str, int]] = {}
    for a in algs:
        beats[a], paired[a] = {}, {}
        for b in algs:
            if a == b:
                continue
            runs = sorted(set(per_run[a]) & set(per_run[b]))
            wins = 0
            for i in runs:
                fa, fb = per_run[a][i], per_run[b][i]
                if fa["status"] != "ok":
                    continue
                if fb["status"] != "ok" or fa["sum"] < fb["sum"]:
                    wins += 1
            beats[a][b] = wins
            paired[a][b] = len(runs)
    baselines = [a for a in algs if a != PAPER_METHOD and rmse[a]["sum"]["n"]]
    best = min(baselines, key=lambda a: (rmse[a]["sum"]["median"], algs.index(a))) if baselines else None
    expected = doc["runs"] * len(algs)
    summary = {
        "scenario": doc["scenario"],
        "runs": doc["runs"],
        "algorithms": algs,
        "duration": doc["duration"],
        "step": doc["step"],
        "seed": doc["seed"],
        "onset": doc.get("onset"),
        "scenario_onset": doc.get("scenario_onset"),
        "coupling": doc.get("coupling", "gauss-seidel"),
        "vehicle": doc.get("vehicle", ""),
        "parameter_set": doc.get("parameter_set", ""),
        "overrides": doc.get("overrides", {}),
        "undisturbed": doc.get("onset") is not None and doc["duration"] <= doc["onset"] + S.ONSET_TOL,
        "vary": doc["vary"],
        "flights": len(flights),
        "flights_missing": expected - len(flights),
        "statistics": "RMSE (m) of the true position against the reference over the whole flight, over the flights "
        "with status ok: mean, sample std (ddof 1), median, 95th percentile (linear interpolation), "
        "worst; 'sum' is rmse_x + rmse_y + rmse_z",
        "rmse": rmse,
        "failed": failed,
        "failed_total": sum(f["total"] for f in failed.values()),
        "beats": {"criterion": CRITERION, "counts": beats, "paired_runs": paired},
        "paper_method": PAPER_METHOD if PAPER_METHOD in algs else None,
        "best_baseline": best,
    }
    return M.json_ready(summary)


def _f(v: float | None, width: int = 8) -> str:
    if v is None:
        return "-".rjust(width)
    return f"{v:{width}.4f}"


def settings_text(summary: dict) -> str:
    """The sweep's settings in one line (as the header of the table and of report.md)."""
    from ..report import configuration_text, onset_text

    onset = "" if summary.get("onset") is None else onset_text(summary["onset"], summary.get("scenario_onset")) + ", "
    return (
        f"{summary['duration']:g} s at {summary['step']:g} s, base seed {summary['seed']}, {onset}"
        + configuration_text(
            summary.get("coupling", "gauss-seidel"),
            summary.get("parameter_set"),
            summary.get("overrides"),
            summary.get("vehicle"),
        )
        + "; varied (--vary): "
        + (
            ", ".join(f"{v['name']} in [{v['low']:g}, {v['high']:g}]" for v in summary["vary"])
            if summary["vary"]
            else "none"
        )
        + (
            "; undisturbed (the flights end at or before the onset; --allow-undisturbed)"
            if summary.get("undisturbed")
            else ""
        )
    )


def table_text(summary: dict) -> str:
    """The terminal table: per algorithm, ok / failed, and median, mean, p95, worst RMSE per axis."""
    lines = [
        f"{summary['scenario']} sweep: {summary['runs']} runs x {len(summary['algorithms'])} algorithm(s)",
        f"  {settings_text(summary)}",
        "  RMSE, m, over the ok flights: median / mean / p95 / worst",
        f"  {'algorithm':<10} {'ok':>4} {'fail':>4} | " + " | ".join(f"{'axis ' + a:^35}" for a in AXES),
    ]
    lines.append("  " + "-" * (len(lines[-1]) - 2))
    for a in summary["algorithms"]:
        r = summary["rmse"][a]
        cells = []
        for ax in AXES:
            s = r[ax]
            cells.append(" ".join(_f(s[k]) for k in ("median", "mean", "p95", "worst")))
        lines.append(f"  {a:<10} {r['x']['n']:>4} {summary['failed'][a]['total']:>4} | " + " | ".join(cells))
    pm, best = summary["paper_method"], summary["best_baseline"]
    counts = summary["beats"]["counts"]
    if pm and len(summary["algorithms"]) > 1:
        lines.append(
            f"  {pm} beats, on the sum of the axes' RMSE, paired by run: "
            + ", ".join(
                f"{b} on {counts[pm][b]}/{summary['beats']['paired_runs'][pm][b]}"
                for b in summary["algorithms"]
                if b != pm
            )
        )
        if best:
            lines.append(
                f"  best baseline (median summed RMSE): {best}; it beats {pm} on "
                f"{counts[best][pm]}/{summary['beats']['paired_runs'][best][pm]} runs"
            )
    if summary["failed_total"]:
        lines.append(
            f"  failed flights: {summary['failed_total']} ("
            + ", ".join(f"{a}: {f['total']}" for a, f in summary["failed"].items() if f["total"])
            + ") -- see runs.csv"
        )
    if summary["flights_missing"]:
        lines.append(f"  {summary['flights_missing']} flight(s) missing: --resume flies them")
    return "\n".join(lines)


# --- figures and report.md ---------------------------------------------------------------------


def _colors(algs: list[str]) -> dict[str, str]:
    """algorithm -> colour: the palette of the scenario figures (quadsim.modeldesc.color)."""
    return {a: modeldesc.color(a) for a in algs}


def boxplot(path: str, summary: dict, flights: list) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    algs = summary["algorithms"]
    colors = _colors(algs)
    with plt.style.context("default"):  # the same figure whatever the caller's rcParams
        _boxplot(plt, path, summary, flights, algs, colors)


def _boxplot(plt, path, summary, flights, algs, colors) -> None:
    fig, axes = plt.subplots(1, 3, figsize=(4.2 * 3, 4.2), constrained_layout=True)
    for ax, axis in zip(axes, AXES):
        data = [[f["rmse"][axis] for f in flights if f["algorithm"] == a and f["status"] == "ok"] for a in algs]
        pos = [k for k, d in enumerate(data) if d]
        if pos:
            bp = ax.boxplot(
                [data[k] for k in pos],
                positions=pos,
                widths=0.6,
                patch_artist=True,
                medianprops={"color": "black"},
                flierprops={"markersize": 3},
            )
            for patch, k in zip(bp["boxes"], pos):
                patch.set_facecolor(colors.get(algs[k], "#888888"))
                patch.set_alpha(0.6)
        ax.set_xticks(range(len(algs)))
        ax.set_xticklabels(algs, rotation=30)
        ax.set_xlim(-0.6, len(algs) - 0.4)
        ax.set_title(f"RMSE {axis}")
        ax.set_ylabel("m")
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"{summary['scenario']}: RMSE per axis over {summary['runs']} runs (ok flights)")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def histogram(path: str, summary: dict, flights: list, a: str, b: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with plt.style.context("default"):
        _histogram(plt, path, summary, flights, a, b)


def _histogram(plt, path, summary, flights, a, b) -> None:
    colors = _colors([a, b])
    sa = {f["run"]: f["sum"] for f in flights if f["algorithm"] == a and f["status"] == "ok"}
    sb = {f["run"]: f["sum"] for f in flights if f["algorithm"] == b and f["status"] == "ok"}
    fig, (h1, h2) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    both = list(sa.values()) + list(sb.values())
    bins = np.linspace(min(both), max(both), 31) if both and max(both) > min(both) else 30
    for alg, vals in ((a, sa), (b, sb)):
        h1.hist(
            list(vals.values()),
            bins=bins,
            alpha=0.55,
            color=colors.get(alg, "#888888"),
            label=f"{alg} (median {np.median(list(vals.values())):.4f} m)" if vals else alg,
        )
    h1.set_xlabel("rmse_x + rmse_y + rmse_z, m")
    h1.set_ylabel("runs")
    h1.legend()
    h1.set_title(f"{a} against {b}")
    common = sorted(set(sa) & set(sb))
    diff = [sb[i] - sa[i] for i in common]
    if diff:
        h2.hist(diff, bins=30, color="#555555", alpha=0.8)
    h2.axvline(0.0, color="black", linewidth=1)
    h2.set_xlabel(f"{b} minus {a}, summed RMSE, m (> 0: {a} better)")
    h2.set_ylabel("runs")
    h2.set_title(f"paired by run ({len(common)} runs both ok)")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _md_stats(summary: dict, key: str) -> list:
    lines = ["| algorithm | ok | mean | std | median | p95 | worst |", "|---|---:|---:|---:|---:|---:|---:|"]
    for a in summary["algorithms"]:
        s = summary["rmse"][a][key]
        cells = " | ".join("-" if s[k] is None else f"{s[k]:.4f}" for k in ("mean", "std", "median", "p95", "worst"))
        lines.append(f"| {a} | {s['n']} | {cells} |")
    return lines


def command(doc: dict) -> str:
    parts = [
        "scripts/fly sweep",
        doc["scenario"],
        f"--runs {doc['runs']}",
        "--algorithms " + ",".join(doc["algorithms"]),
    ]
    parts += [f"--vary {v['name']}={v['low']!r}:{v['high']!r}" for v in doc["vary"]]
    parts += [f"--duration {doc['duration']!r}", f"--step {doc['step']!r}", f"--seed {doc['seed']}"]
    if doc.get("scenario_onset") is not None and doc.get("onset") != doc["scenario_onset"]:
        parts.append(f"--onset {doc['onset']!r}")
    if doc.get("coupling", "gauss-seidel") != "gauss-seidel":
        parts.append(f"--coupling {doc['coupling']}")
    if doc.get("vehicle"):
        parts.append(f"--vehicle {shlex.quote(doc['vehicle'])}")
    if doc.get("parameter_set"):
        parts.append(f"--params {shlex.quote(doc['parameter_set'])}")
    for unit, values in (doc.get("overrides") or {}).items():
        parts += [f"--set {unit}.{k}={shlex.quote(json.dumps(v))}" for k, v in values.items()]
    if doc.get("onset") is not None and doc["duration"] <= doc["onset"] + S.ONSET_TOL:
        parts.append("--allow-undisturbed")
    return " ".join(parts)


def write(out: str, doc: dict, columns: list, rows: list, summary: dict) -> None:
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    flights = parse(columns, rows)
    figures = []
    if any(f["status"] == "ok" for f in flights):
        boxplot(os.path.join(out, "rmse_boxplot.png"), summary, flights)
        figures.append(("RMSE per axis per algorithm (ok flights)", "rmse_boxplot.png"))
    pm, best = summary["paper_method"], summary["best_baseline"]
    hist_note = None
    if pm and best and summary["rmse"][pm]["sum"]["n"]:
        name = f"{pm}_vs_{best}.png"
        histogram(os.path.join(out, name), summary, flights, pm, best)
        figures.append((f"{pm} (the paper's method) against the best baseline, {best}", name))
    else:
        hist_note = (
            "No histogram of the paper's method against the best baseline: the sweep needs eso_rbf and at "
            "least one other algorithm with ok flights."
        )
    L = [f"# Monte Carlo sweep: {summary['scenario']}", ""]
    L.append(f"`{command(doc)}`")
    L.append("")
    L.append(
        f"{summary['runs']} runs x {len(summary['algorithms'])} algorithm(s) ({', '.join(summary['algorithms'])}) = "
        f"{summary['runs'] * len(summary['algorithms'])} flights; {settings_text(summary)}. Run i's plant seed and "
        "drawn parameters are derived from the base seed and i (sweep.json: seed_rule, draw_rule)."
    )
    if summary["vary"]:
        L.append("")
        L.append(
            "Varied per run (uniform): "
            + ", ".join(f"`{v['name']}` in [{v['low']:g}, {v['high']:g}]" for v in summary["vary"])
            + "."
        )
    L.append("")
    L.append(
        f"Flights in runs.csv: {summary['flights']}"
        + (f", {summary['flights_missing']} missing (interrupted: `--resume`)" if summary["flights_missing"] else "")
        + "."
    )
    L += ["", "## RMSE, m", "", summary["statistics"] + ".", ""]
    for key in list(AXES) + ["sum"]:
        L.append(f"**{'sum of the axes' if key == 'sum' else 'axis ' + key}**")
        L.append("")
        L += _md_stats(summary, key)
        L.append("")
    L += ["## Failed flights", ""]
    L.append(
        f"diverged = lost (RMS error above {M.LOST_THRESHOLD:g} m over the last tenth, or not finite); "
        f"excursions = flights ok at the end whose error passed {M.LOST_THRESHOLD:g} m after the onset."
    )
    L.append("")
    L.append("| algorithm | failed | fmu_error | diverged | worker_error | excursions (ok) |")
    L.append("|---|---:|---:|---:|---:|---:|")
    for a in summary["algorithms"]:
        f = summary["failed"][a]
        L.append(
            f"| {a} | {f['total']} | {f['fmu_error']} | {f['diverged']} | {f['worker_error']} | {f['excursions']} |"
        )
    bad = [f for f in flights if f["status"] != "ok"]
    if bad:
        L.append("")
        L.append("First failed flights (all are in runs.csv):")
        L.append("")
        for f in bad[:20]:
            L.append(f"- run {f['run']}, {f['algorithm']}: {f['status']}: {f['message']}")
    if len(summary["algorithms"]) > 1:
        L += [
            "",
            "## Who beats whom",
            "",
            summary["beats"]["criterion"] + ".",
            "",
            "Row beats column on this many runs (of the runs both flew):",
            "",
        ]
        algs = summary["algorithms"]
        L.append("| | " + " | ".join(algs) + " |")
        L.append("|---|" + "---:|" * len(algs))
        for a in algs:
            cells = [
                "-" if a == b else f"{summary['beats']['counts'][a][b]}/{summary['beats']['paired_runs'][a][b]}"
                for b in algs
            ]
            L.append(f"| **{a}** | " + " | ".join(cells) + " |")
    L += ["", "## Figures", ""]
    for caption, name in figures:
        L += [f"![{caption}]({name})", "", f"*{caption}.*", ""]
    if hist_note:
        L += [hist_note, ""]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(L).rstrip() + "\n")
