"""The terminal table, DIR/report.md and the PNG figures of a scenario run."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from . import metrics as M
from . import modeldesc
from .runner import CSV_COLUMNS, unit_of
from .scenarios import AXES

# One colour per algorithm, the same in every figure of every scenario: the palette's colour at
# the algorithm's position in the controller FMU's list (quadsim.modeldesc.color); the
# reference in black.
REF_STYLE = dict(color=modeldesc.REFERENCE_COLOR, linestyle="--", linewidth=1.2)

METRIC_LABEL = {
    "rmse": "RMSE",
    "mean_abs_error": "mean |e|",
    "mean_abs_error_after_onset": "mean |e| after onset",
    "rmse_after_onset": "RMSE after onset",
}


def _f(v: float | None, width: int = 7) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-".rjust(width)
    if abs(v) >= 100:
        return f"{v:{width}.1f}"
    return f"{v:{width}.4f}"


EFFORT_COLUMNS = (
    ("thrust_rate_rms", "thrust rate", "N/s", 1.0),
    ("tilt_rate_rms", "tilt rate", "rad/s", 1.0),
    ("rotor_saturation_fraction", "rotors at limit", "%", 100.0),
    ("tilt_limit_fraction", "tilt at limit", "%", 100.0),
    ("tilt_near_limit_fraction", "tilt >= lim-0.01", "%", 100.0),
    ("g_hat_on_bound_fraction", "G-hat on bound", "%", 100.0),
)
"""The effort metrics' columns: key, label, unit, scale (fractions shown in percent)."""

EFFORT_NOTE = (
    "effort: RMS rates of the commanded u1 and of the commanded tilt (phi_d, theta_d), per sample; "
    "% of steps with a rotor request at/beyond its 0..max limits (ideal rotors: would be clipped), "
    "of samples with the commanded tilt at max_tilt (1e-9 rad; phi_d, theta_d are command-filtered) or within "
    "0.01 rad of it, and (eso_rbf) with G-hat on its projection bound."
)


def _effort_cell(m: dict, key: str, scale: float, width: int) -> str:
    v = m.get(key)
    if v is None:
        return "-".rjust(width)
    v = v * scale
    return f"{v:{width}.1f}" if abs(v) >= 100 else f"{v:{width}.3f}" if scale != 1.0 else _f(v, width)


def effort_lines(doc: dict, controller_fmu: str | None = None) -> list[str]:
    """The effort table of a run (rows in the FMU's order; controllers with an FMU error left out)."""
    algs = doc["algorithms"]
    if not any(any(k in m for k, *_ in EFFORT_COLUMNS) for m in algs.values()):
        return []  # a metrics.json written before the effort metrics
    widths = [max(len(label), len(unit) + 2, 8) for _, label, unit, _ in EFFORT_COLUMNS]
    top = f"  {'effort':<10}|" + "|".join(f" {label:>{w}} " for (_, label, _, _), w in zip(EFFORT_COLUMNS, widths))
    sub = f"  {'algorithm':<10}|" + "|".join(f" {unit:>{w}} " for (_, _, unit, _), w in zip(EFFORT_COLUMNS, widths))
    lines = [top, sub, "  " + "-" * (len(sub) - 2)]
    for alg in modeldesc.ordered(set(algs), controller_fmu):
        m = algs[alg]
        lines.append(
            f"  {alg:<10}|"
            + "|".join(f" {_effort_cell(m, k, scale, w)} " for (k, _, _, scale), w in zip(EFFORT_COLUMNS, widths))
        )
    lines.append("  " + EFFORT_NOTE)
    return lines


def overrides_text(sets: dict | None) -> str:
    """The ``--set`` overrides as ``controller.gamma=100, plant.measurement_noise=false`` (JSON
    values), or ``none``."""
    import json

    items = [
        f"{unit}.{k}={json.dumps(v)}" for unit in ("controller", "plant") for k, v in (sets or {}).get(unit, {}).items()
    ]
    return ", ".join(items) if items else "none"


def onset_text(onset: float, file_onset: float | None) -> str:
    """``onset 20 s``, or ``onset 1 s (moved by --onset from the scenario's 20 s)``."""
    if file_onset is None or float(file_onset) == float(onset):
        return f"onset {onset:g} s"
    return f"onset {onset:g} s (moved by --onset from the scenario's {file_onset:g} s)"


def configuration_text(coupling: str, parameter_set: str | None, sets: dict | None, vehicle: str | None = None) -> str:
    """How the FMUs were coupled and configured, the common end of every settings line: ``coupling
    C, [vehicle (--vehicle): V, ]configuration (--params): P, overrides (--set): O`` (the vehicle
    only when one was flown; P is the parameter set flown, the scenario's own or ``--params``, or
    ``default``: the FMU's start values)."""
    return (
        f"coupling {coupling}, "
        + (f"vehicle (--vehicle): {vehicle}, " if vehicle else "")
        + f"configuration (--params): {parameter_set or 'default'}, "
        f"overrides (--set): {overrides_text(sets)}"
    )


def run_settings_text(duration, step, seed, sc, engine: str, coupling: str, sets: dict | None) -> str:
    """The settings of a run in one line, as every header shows them."""
    return (
        f"{duration:g} s at {step:g} s, seed {seed}, {onset_text(sc.onset, sc.file_onset)}, engine {engine}, "
        + configuration_text(coupling, sc.parameter_set, sets, sc.vehicle)
    )


def _doc_settings(doc: dict) -> str:
    """:func:`run_settings_text` of a metrics.json (one written before the coupling, the
    scenario's onset or the overrides were recorded shows what it has)."""
    return (
        f"{doc['duration']:g} s, step {doc['step']:g} s, seed {doc['seed']}, "
        f"{onset_text(doc['onset'], doc.get('scenario_onset'))}, engine {doc['engine']}, "
        + configuration_text(
            doc.get("coupling", "gauss-seidel"), doc.get("parameter_set"), doc.get("overrides"), doc.get("vehicle")
        )
    )


def _undisturbed_note(doc: dict) -> str:
    return (
        f"undisturbed flight (it ends at {doc['duration']:g} s, at or before the onset at {doc['onset']:g} s; "
        "--allow-undisturbed): not compared with the paper"
    )


def _secondary(metric: str) -> list[str]:
    if metric == "rmse":
        return ["rmse_after_onset"]
    return ["mean_abs_error", "rmse_after_onset"]


def _moved(doc: dict) -> dict:
    """axis -> set of algorithms whose rank differs from the paper's."""
    return {a: set(doc["ordering"][a].get("moved") or []) for a in AXES}


def _and(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def table_text(doc: dict, controller_fmu: str | None = None) -> str:
    metric = doc["paper_metric"]
    algs = doc["algorithms"]
    paper = doc["paper"]
    moved = _moved(doc)
    sec = _secondary(metric)
    compare = not doc.get("undisturbed")
    lines = []
    lines.append(f"{doc['scenario']}: {doc['title']}")
    lines.append(f"  {_doc_settings(doc)}")
    lines.append(f"  paper: {doc['paper_source'] or '-'}" if compare else f"  {_undisturbed_note(doc)}")
    mlabel = METRIC_LABEL.get(metric, metric)
    w = 8
    if compare:
        group1 = 3 * (2 * (w + 1) + 1)
        top = f"  {'':<10}|{(' ' + mlabel + ', m: ours / paper'):<{group1}}"
        sub = f"  {'algorithm':<10}|" + "".join(f"{a + ' ours':>{w + 1}}{a + ' paper':>{w + 1}} " for a in AXES)
    else:
        top = f"  {'':<10}|{(' ' + mlabel + ', m'):<{3 * w + 1}}"
        sub = f"  {'algorithm':<10}|" + "".join(f"{a:>{w}}" for a in AXES) + " "
    for s_ in sec:
        title = f" {METRIC_LABEL.get(s_, s_)}, m"
        top += f"|{title:<{3 * w + 1}}"
        sub += "|" + "".join(f"{a:>{w}}" for a in AXES) + " "
    top += "| loop"
    sub += "|    s"
    lines += [top, sub, "  " + "-" * (len(sub) - 2)]
    order = modeldesc.ordered(set(algs) | set(doc["errors"]), controller_fmu)
    for alg in order:
        if alg in doc["errors"]:
            e = doc["errors"][alg]
            t = "?" if e["time"] is None else f"{e['time']:.6g}"
            lines.append(f"  {alg:<10}| FMU error in {e['unit']}.{e['function']} at t = {t} s: {e['message']}")
            continue
        m = algs[alg]
        row = f"  {alg:<10}|"
        for a in AXES:
            if not compare:
                row += _f(m[metric][a], w)
                continue
            mark = "*" if alg in moved[a] else " "
            pv = paper.get(alg, {}).get(a)
            row += f"{_f(m[metric][a], w)}{mark}{_f(pv, w)}  "
        if not compare:
            row += " "
        for s_ in sec:
            row += "|" + "".join(_f(m[s_][a], w) for a in AXES) + " "
        row += f"|{m['wall_seconds']:5.2f}"
        if m.get("lost"):
            row += f"  LOST (RMS error > {doc.get('lost_threshold_m', 2.0):g} m over the last tenth)"
        elif m.get("excursion"):
            row += f"  excursion (error > {doc.get('lost_threshold_m', 2.0):g} m after the onset, came back)"
        lines.append(row)
    if not compare:
        lines.append(f"  {mlabel} in m; {_undisturbed_note(doc)}.")
    elif any(doc["ordering"][a].get("paper") for a in AXES):
        lines.append(f"  {mlabel} in m. * = this controller's rank on that axis differs from the paper's.")
    elif paper:
        lines.append(f"  {mlabel} in m; the paper gives values for {', '.join(paper)} only: compared, not ranked.")
    else:
        lines.append(f"  {mlabel} in m; the paper prints no values for this case.")
    for a in AXES:
        o = doc["ordering"][a]
        if o.get("paper"):
            verdict = "DIFFERS" if o["differs"] else "same"
            lines.append(f"  ordering {a}: paper {' < '.join(o['paper'])}; ours {' < '.join(o['ours'])} -- {verdict}")
    beat = []
    for a in AXES:
        b = doc["ordering"][a].get("beat_eso_rbf") or []
        if b and "eso_rbf" in algs:
            ref = algs["eso_rbf"][metric][a]
            beat.append(f"{a}: " + ", ".join(f"{x} {algs[x][metric][a]:.4f}" for x in b) + f" <= eso_rbf {ref:.4f}")
    if beat:
        lines.append("  baselines doing as well as or better than eso_rbf (" + mlabel + "): " + "; ".join(beat))
    elif "eso_rbf" in algs and len(algs) > 1:
        lines.append(f"  eso_rbf has the lowest {mlabel} on every axis.")
    lines += effort_lines(doc, controller_fmu)
    return "\n".join(lines)


# ---- report.md --------------------------------------------------------------------------------


def _md_label(metric: str) -> str:
    return METRIC_LABEL.get(metric, metric).replace("|e|", "abs. error")  # no '|' in a table


def _md_table(doc: dict, controller_fmu: str | None = None) -> list[str]:
    metric = doc["paper_metric"]
    algs = doc["algorithms"]
    paper = doc["paper"]
    moved = _moved(doc)
    sec = _secondary(metric)
    mlabel = _md_label(metric)
    compare = not doc.get("undisturbed")
    head = ["algorithm"]
    for a in AXES:
        head += [f"{a}: {mlabel}", f"{a}: paper"] if compare else [f"{a}: {mlabel}"]
    for s in sec:
        head += [f"{a}: {_md_label(s)}" for a in AXES]
    head += ["loop s", "real-time factor"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for alg in modeldesc.ordered(set(algs) | set(doc["errors"]), controller_fmu):
        if alg in doc["errors"]:
            e = doc["errors"][alg]
            t = "?" if e["time"] is None else f"{e['time']:.6g}"
            out.append(
                f"| {alg} | FMU error in {e['unit']}.{e['function']} at t = {t} s: {e['message']} |"
                + " |" * (len(head) - 2)
            )
            continue
        if alg not in algs:
            continue
        m = algs[alg]
        cells = [f"**{alg}**" if alg == "eso_rbf" else alg]
        for a in AXES:
            v = _f(m[metric][a]).strip() + (" \\*" if alg in moved[a] else "")
            cells += [v, _f(paper.get(alg, {}).get(a)).strip()] if compare else [v]
        for s in sec:
            cells += [_f(m[s][a]).strip() for a in AXES]
        rtf = m.get("real_time_factor")
        cells += [f"{m['wall_seconds']:.2f}", "-" if rtf is None else f"{rtf:.0f}"]
        if m.get("lost"):
            cells[0] += " (lost)"
        out.append("| " + " | ".join(cells) + " |")
    return out


def write_report(sr, figures: list[tuple[str, str]], command: str) -> str:
    doc = sr.metrics
    sc = sr.scenario
    metric = doc["paper_metric"]
    mlabel = _md_label(metric)
    L = [f"# {sc.name}: {sc.title}", ""]
    if sc.paper_reference:
        L += [f"Paper: {sc.paper_reference}.", ""]
    if sc.description:
        L += [sc.description, ""]
    onset = f"disturbance onset {doc['onset']:g} s"
    if sc.onset_moved:
        onset += (
            f" (moved by `--onset` from the scenario's {sc.file_onset:g} s: where the title, the description and "
            f"the choices below say {sc.file_onset:g} s, this run used {doc['onset']:g} s)"
        )
    undisturbed = bool(doc.get("undisturbed"))
    L += [
        f"Run: {doc['duration']:g} s at a {doc['step']:g} s communication step, seed {doc['seed']}, "
        f"{onset}, engine `{doc['engine']}`, coupling `{doc['coupling']}`, overrides (`--set`): "
        f"{'`' + overrides_text(doc.get('overrides')) + '`' if doc.get('overrides') else 'none'}. "
        f"Reproduce with `{command}`.",
        "",
    ]
    if undisturbed:
        L += [f"**{_undisturbed_note(doc)[0].upper() + _undisturbed_note(doc)[1:]}.**", "", "## Results", ""]
    else:
        L += ["## Results beside the paper", ""]
    L += [
        f"{sc.table.get('title', mlabel)}. "
        + (f"Paper: {doc['paper_source'] or 'no printed values'}. " if not undisturbed else "")
        + "Our errors are the true position (no sensor noise) minus the reference the controller used, "
        f'at every controller sample; "after onset" is t >= {doc["onset"]:g} s.',
        "",
    ]
    L += _md_table(doc, sr.controller_fmu)
    L.append("")
    if any(doc["ordering"][a].get("paper") for a in AXES):
        L += ["\\* this controller's rank on that axis differs from its rank in the paper.", ""]
    for a in AXES:
        o = doc["ordering"][a]
        if o.get("paper"):
            L.append(
                f"- ordering on {a}: paper {' < '.join(o['paper'])}; ours {' < '.join(o['ours'])}"
                f" ({'differs' if o['differs'] else 'same'})"
            )
    if doc["paper_metric"] == "rmse":
        for a in AXES:
            o = (doc.get("ordering_after_onset") or {}).get(a) or {}
            if o.get("paper"):
                L.append(
                    f"- ordering on {a} by the RMSE after the onset: ours {' < '.join(o['ours'])}"
                    f" ({'differs from' if o['differs'] else 'same as'} the paper's whole-run ordering)"
                )
    algs = doc["algorithms"]
    for a in AXES:
        b = doc["ordering"][a].get("beat_eso_rbf") or []
        if b:
            L.append(
                f"- on {a}, "
                + ", ".join(f"{x} ({algs[x][metric][a]:.4f} m)" for x in b)
                + f" {'does' if len(b) == 1 else 'do'} as well as or better than eso_rbf ({algs['eso_rbf'][metric][a]:.4f} m)"
            )
    lost = [a for a, m in algs.items() if m.get("lost")]
    if lost:
        L.append(
            f"- lost (RMS error above {doc['lost_threshold_m']:g} m over the last tenth of the run): {', '.join(lost)}"
        )
    came_back = [a for a, m in algs.items() if m.get("excursion") and not m.get("lost")]
    if came_back:
        L.append(
            f"- excursions (error above {doc['lost_threshold_m']:g} m after the onset, then back): {', '.join(came_back)}"
        )
    eff = [m for m in algs.values() if any(k in m for k, *_ in EFFORT_COLUMNS)]
    if eff:
        L += ["", "### Control effort", ""]
        head = ["algorithm"] + [f"{label} [{unit}]" for _, label, unit, _ in EFFORT_COLUMNS]
        L += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for alg, m in algs.items():
            L.append(
                "| "
                + " | ".join([alg] + [_effort_cell(m, k, sc_, 0).strip() for k, _, _, sc_ in EFFORT_COLUMNS])
                + " |"
            )
        L += [
            "",
            "Thrust rate: RMS of the finite difference of the commanded total thrust u1 between controller samples. "
            "Tilt rate: the same of the commanded tilt (the angle between the vertical and the thrust direction at the "
            "controller's command-filtered phi_d, theta_d). Rotors at limit: share of the communication steps in which "
            "some rotor's thrust request (u1..u4 unmixed) is at or beyond [rotor_thrust_min, rotor_thrust_max] "
            "(with ideal rotors nothing is clipped: the share real rotors would clip). Tilt at limit: share of samples "
            "with the commanded tilt within 1e-9 rad of max_tilt, and within 0.01 rad of it (phi_d, theta_d are the "
            "command filter's outputs, which reach the allocation's limit only asymptotically). G-hat on bound (eso_rbf): share of samples with "
            "any of g_hat_x/y/z on g_hat_min or g_hat_max.",
        ]
    L += ["", "### More metrics", ""]
    head = ["algorithm"] + [f"{k} {a}" for k in ("mean abs", "max abs", "max abs after onset") for a in AXES]
    L += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for alg, m in algs.items():
        cells = [alg] + [
            _f(m[k][a]).strip() for k in ("mean_abs_error", "max_abs_error", "max_abs_error_after_onset") for a in AXES
        ]
        L.append("| " + " | ".join(cells) + " |")
    no_estimate = [a for a, m in algs.items() if not m.get("has_disturbance_estimate")]
    L += [
        "",
        "Disturbance estimate RMSE after the onset (d_hat against the plant's true d, m/s^2"
        + (f"; {_and(no_estimate)} {'has' if len(no_estimate) == 1 else 'have'} no estimate" if no_estimate else "")
        + "):",
        "",
    ]
    L += ["| algorithm | x | y | z |", "|---|---|---|---|"]
    for alg, m in algs.items():
        d = m["disturbance_estimate_rmse"]
        L.append(f"| {alg} | " + " | ".join(_f(d[a]).strip() for a in AXES) + " |")
    if doc["errors"]:
        L += ["", "## FMU errors", ""]
        for alg, e in doc["errors"].items():
            t = "?" if e["time"] is None else f"{e['time']:.6g}"
            L.append(
                f"- **{alg}**: {e['unit']}.{e['function']} at t = {t} s: {e['message']} "
                f"(its time series up to the error is in {alg}.csv; it has no metrics)"
            )
    L += ["", "## Choices the paper leaves open", ""]
    for k, v in sc.choices.items():
        L.append(f"- **{k.replace('_', ' ')}**: {v}")
    L += [
        "",
        "## Parameters",
        "",
        "Controller (every algorithm; `algorithm` set per run):",
        "",
        "```json",
        _json(doc["controller_parameters"]),
        "```",
        "",
        "Plant:",
        "",
        "```json",
        _json(doc["plant_parameters"]),
        "```",
        "",
    ]
    if doc.get("algorithm_parameters"):
        L += ["Per algorithm:", "", "```json", _json(doc["algorithm_parameters"]), "```", ""]
    if doc.get("overrides"):
        L += ["Command-line overrides (`--set`):", "", "```json", _json(doc["overrides"]), "```", ""]
    L += [
        f"Files: `metrics.json`, one `<algorithm>.csv` per algorithm (every {doc['csv_step']:g} s; "
        "metrics use every step), and the figures. CSV columns and units: "
        + ", ".join(f"`{c}` [{unit_of(c)}]" for c in CSV_COLUMNS)
        + ".",
        "",
    ]
    L += ["## Figures", ""]
    for fname, caption in figures:
        L += [f"![{caption}]({fname})", "", f"*{caption}*", ""]
    text = "\n".join(L)
    with open(os.path.join(sr.out_dir, "report.md"), "w") as f:
        f.write(text)
    return text


def _json(v) -> str:
    import json

    return json.dumps(v, indent=2)


# ---- figures ------------------------------------------------------------------------------------


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 9})
    return plt


def _limits(values: list, pad: float = 0.08) -> tuple[float, float] | None:
    vals = [np.asarray(v) for v in values if v is not None and len(v)]
    if not vals:
        return None
    lo = min(float(np.nanmin(v)) for v in vals)
    hi = max(float(np.nanmax(v)) for v in vals)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return None
    span = hi - lo if hi > lo else max(abs(hi), 1.0) * 0.1
    return lo - pad * span, hi + pad * span


def _label(alg: str, runs: dict, metrics: dict) -> str:
    m = metrics["algorithms"].get(alg)
    if m is None:
        return f"{alg} (FMU error)"
    return f"{alg} (lost)" if m.get("lost") else alg


def _draw_order(runs: dict, doc: dict, controller_fmu: str | None = None) -> list[str]:
    """Lost algorithms first (underneath), then the others in the FMU's order reversed, so that
    the first (eso_rbf, the paper's) is drawn last (on top)."""
    lost = [a for a in runs if (doc["algorithms"].get(a) or {}).get("lost", True)]
    rest = modeldesc.ordered([a for a in runs if a not in lost], controller_fmu)
    return lost + rest[::-1]


def _legend(fig, ax_with_lines, rank: dict[str, int], ncol=6) -> None:
    """The figure's legend: the reference first, then the algorithms by ``rank`` (their
    position in the controller FMU's list)."""
    handles, labels = ax_with_lines.get_legend_handles_labels()
    order = sorted(range(len(labels)), key=lambda i: (labels[i] != "reference", rank.get(labels[i].split()[0], -1)))
    fig.legend(
        [handles[i] for i in order],
        [labels[i] for i in order],
        loc="upper center",
        ncol=ncol,
        bbox_to_anchor=(0.5, 0.962),
        frameon=False,
    )


def _onset(ax, onset, duration) -> None:
    if 0 < onset < duration:
        ax.axvline(onset, color="0.4", linestyle=":", linewidth=1.0)


def _save(fig, sr, fname, caption, out, top=0.935) -> None:
    fig.tight_layout(rect=(0, 0, 1, top))
    fig.savefig(os.path.join(sr.out_dir, fname), dpi=110)
    out.append((fname, caption))


def make_figures(sr) -> list[tuple[str, str]]:
    """The PNG figures of a scenario run; returns [(file name, caption)]."""
    plt = _plt()
    doc = sr.metrics
    runs = {a: r for a, r in sr.runs.items() if r.data}
    if not runs:
        return []
    sc = sr.scenario
    out: list[tuple[str, str]] = []
    fmu = sr.controller_fmu
    rank = {a: k for k, a in enumerate(modeldesc.algorithm_names(fmu))}
    colors = {a: modeldesc.color(a, fmu) for a in runs}
    order = _draw_order(runs, doc, fmu)
    lost = {a for a in runs if (doc["algorithms"].get(a) or {}).get("lost", True)}
    scale_algs = [a for a in runs if a not in lost] or list(runs)
    first = runs[scale_algs[0]].data
    name = sc.name

    def style(alg: str, lw: float = 1.0) -> dict[str, Any]:
        return dict(
            color=colors[alg],
            linewidth=lw * (0.7 if alg in lost else 1.0),
            alpha=0.55 if alg in lost else 0.95,
            label=_label(alg, runs, doc),
        )

    # 1. 3D path with the reference (the paper's Figs. 4, 8, 11)
    fig = plt.figure(figsize=(8.5, 7))
    ax = fig.add_subplot(111, projection="3d")
    ax.plot(first["x_d"], first["y_d"], first["z_d"], label="reference", **REF_STYLE)
    for alg in order:
        d = runs[alg].data
        ax.plot(d["x_true"], d["y_true"], d["z_true"], **style(alg, 1.1))
    for key, setter in (("x", ax.set_xlim), ("y", ax.set_ylim), ("z", ax.set_zlim)):
        lim = _limits([first[f"{key}_d"]] + [runs[a].data[f"{key}_true"] for a in scale_algs])
        if lim:
            setter(*lim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    _legend(fig, ax, rank)
    fig.suptitle(f"{name}: 3D path (true position) and the reference")
    _save(
        fig,
        sr,
        "path3d.png",
        f"{name}: 3D path of every controller with the reference (cf. the paper's Figs. 4, 8, 11)",
        out,
    )
    plt.close(fig)

    # 2. per-axis tracking and error (Figs. 5, 9, 12)
    fig, axes = plt.subplots(3, 2, figsize=(13, 9.5), sharex=True)
    for i, a in enumerate(AXES):
        axp, axe = axes[i]
        axp.plot(first["time"], first[f"{a}_d"], label="reference", **REF_STYLE)
        errs = []
        for alg in order:
            d = runs[alg].data
            e = d[f"{a}_true"] - d[f"{a}_d"]
            axp.plot(d["time"], d[f"{a}_true"], **style(alg))
            axe.plot(d["time"], e, **style(alg, 0.9))
            if alg in scale_algs:
                errs.append(e)
        for ax, lim in (
            (axp, _limits([first[f"{a}_d"]] + [runs[x].data[f"{a}_true"] for x in scale_algs])),
            (axe, _limits(errs)),
        ):
            if lim:
                ax.set_ylim(*lim)
            _onset(ax, sc.onset, sr.duration)
        axp.set_ylabel(f"{a} [m]")
        axe.set_ylabel(f"{a} - {a}_d [m]")
    axes[0][0].set_title("true position and reference")
    axes[0][1].set_title("tracking error (true position - reference)")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    _legend(fig, axes[0][0], rank)
    fig.suptitle(f"{name}: per-axis tracking (dotted: disturbance onset at {sc.onset:g} s)")
    _save(
        fig,
        sr,
        "tracking.png",
        f"{name}: position against the reference and the tracking error per axis (cf. Figs. 5, 9, 12)",
        out,
    )
    plt.close(fig)

    # 3. control inputs (Figs. 6, 10, 17): whole run (every csv step) and 2 s at full rate
    zooms = {a: r.zoom for a, r in runs.items() if r.zoom and len(r.zoom.get("time", []))}
    fig, axes = plt.subplots(4, 2, figsize=(14, 10), sharex="col", gridspec_kw={"width_ratios": [2.2, 1]})
    labels = ["u1: total thrust [N]", "u2: roll input [N]", "u3: pitch input [N]", "u4: yaw torque [N m]"]
    for i in range(4):
        key = f"u{i + 1}"
        vals = []
        for alg in order:
            d = runs[alg].data
            axes[i][0].plot(d["time"], d[key], **style(alg, 0.8))
            if alg in scale_algs:
                vals.append(d[key])
            z = zooms.get(alg)
            if z is not None:
                w = z["time"] <= z["time"][0] + 2.0
                axes[i][1].plot(z["time"][w], z[key][w], **style(alg, 0.9))
        lim = _limits(vals, pad=0.05)
        if lim:
            axes[i][0].set_ylim(*lim)
            axes[i][1].set_ylim(*lim)
        axes[i][0].set_ylabel(labels[i])
        _onset(axes[i][0], sc.onset, sr.duration)
    axes[0][0].set_title(f"whole run (every {doc['csv_step']:g} s)")
    if zooms:
        z0 = next(iter(zooms.values()))["time"][0]
        axes[0][1].set_title(f"{z0:g} to {z0 + 2:g} s, every step")
    axes[-1][0].set_xlabel("time [s]")
    axes[-1][1].set_xlabel("time [s]")
    _legend(fig, axes[0][0], rank)
    fig.suptitle(f"{name}: control inputs requested by the controllers (cf. Figs. 6, 10, 17)")
    _save(fig, sr, "controls.png", f"{name}: control inputs u1..u4, whole run and a 2 s window at full rate", out)
    plt.close(fig)

    # 4. disturbances with the estimates over them (Figs. 3, 7): one column per estimator
    estimators = {a for a in runs if M.has_disturbance_estimate(runs[a].data)}
    est = [a for a in modeldesc.ordered(runs, fmu) if a in estimators]
    cols = est or [order[-1]]
    fig, axes = plt.subplots(3, len(cols), figsize=(4.8 * len(cols) + 1.5, 8.5), sharex=True, squeeze=False)
    for j, alg in enumerate(cols):
        d = runs[alg].data
        for i, a in enumerate(AXES):
            ax = axes[i][j]
            ax.plot(d["time"], d[f"d_{a}"], color="black", linewidth=0.9, label="true d (plant)")
            if alg in estimators:
                ax.plot(
                    d["time"], d[f"d_hat_{a}"], color=colors[alg], linewidth=0.8, alpha=0.85, label=f"{alg} estimate"
                )
            lim = _limits([d[f"d_{a}"]], pad=0.25)
            if lim:
                ax.set_ylim(*lim)
            _onset(ax, sc.onset, sr.duration)
            if j == 0:
                ax.set_ylabel(f"d_{a} [m/s^2]")
            if i == 0:
                ax.set_title(
                    f"{alg}'s flight" + (" (lost)" if alg in lost else "") if alg in estimators else "true disturbance"
                )
                ax.legend(loc="upper left")
            if i == 2:
                ax.set_xlabel("time [s]")
    fig.suptitle(
        f"{name}: lumped disturbance acceleration beyond thrust and gravity (true, black) and the observers' estimates"
    )
    _save(
        fig,
        sr,
        "disturbances.png",
        f"{name}: true lumped disturbance and the ESO / observer estimates over it (cf. Figs. 3, 7)",
        out,
        top=0.96,
    )
    plt.close(fig)

    # 4b. the same over 5 s at full rate (the estimates' lag shows there), each estimate over
    # the true disturbance of its own flight
    zcols = [a for a in cols if a in zooms]
    if zcols:
        fig, axes = plt.subplots(3, len(zcols), figsize=(4.8 * len(zcols) + 1.5, 8.5), sharex=True, squeeze=False)
        for j, alg in enumerate(zcols):
            z = zooms[alg]
            for i, a in enumerate(AXES):
                ax = axes[i][j]
                ax.plot(z["time"], z[f"d_{a}"], color="black", linewidth=1.1, label="true d (plant)")
                if alg in estimators:
                    ax.plot(z["time"], z[f"d_hat_{a}"], color=colors[alg], linewidth=1.0, label=f"{alg} estimate")
                if j == 0:
                    ax.set_ylabel(f"d_{a} [m/s^2]")
                if i == 0:
                    ax.set_title(f"{alg}'s flight" + (" (lost)" if alg in lost else ""))
                    ax.legend(loc="upper left")
                if i == 2:
                    ax.set_xlabel("time [s]")
        z = zooms[zcols[0]]
        fig.suptitle(f"{name}: disturbance and estimates, {z['time'][0]:g} to {z['time'][-1]:.4g} s, every step")
        _save(
            fig, sr, "disturbances_zoom.png", f"{name}: disturbance and estimates over 5 s at full rate", out, top=0.96
        )
        plt.close(fig)

    # 5. attitude (Fig. 13)
    fig, axes = plt.subplots(3, 1, figsize=(12, 8.5), sharex=True)
    for i, (ang, sym) in enumerate((("phi", "roll"), ("theta", "pitch"), ("psi", "yaw"))):
        ax = axes[i]
        vals = []
        for alg in order:
            d = runs[alg].data
            ax.plot(d["time"], np.degrees(d[ang]), **style(alg, 0.9))
            ax.plot(d["time"], np.degrees(d[f"{ang}_d"]), color=colors[alg], linewidth=0.7, linestyle="--", alpha=0.5)
            if alg in scale_algs:
                vals += [np.degrees(d[ang]), np.degrees(d[f"{ang}_d"])]
        lim = _limits(vals, pad=0.05)
        if lim:
            ax.set_ylim(*lim)
        ax.set_ylabel(f"{sym} {ang} [deg]")
        _onset(ax, sc.onset, sr.duration)
    axes[-1].set_xlabel("time [s]")
    _legend(fig, axes[0], rank)
    fig.suptitle(f"{name}: attitude, measured (solid) and commanded (dashed) (cf. Fig. 13)")
    _save(fig, sr, "attitude.png", f"{name}: attitude angles and their commands (cf. Fig. 13)", out)
    plt.close(fig)
    return out


def ratio_lines(doc: dict, ideal: dict, controller_fmu: str | None = None) -> list[str]:
    """The realistic scenario's RMSE (whole run) beside its ideal scenario's, per axis, with the
    ratio realistic / ideal, for the controllers flown in both."""
    metric = "rmse"
    a_real, a_ideal = doc["algorithms"], ideal["algorithms"]
    common = [a for a in modeldesc.ordered(set(a_real) & set(a_ideal), controller_fmu)]
    if not common:
        return []
    w = 8
    lines = [
        f"  {doc['scenario']} against {ideal['scenario']} (RMSE, m: realistic, ideal, ratio realistic/ideal)",
        f"  {'algorithm':<10}|"
        + "".join(f"{a + ' real':>{w + 1}}{a + ' ideal':>{w + 1}}{'ratio':>{w}} |" for a in AXES),
    ]
    lines.append("  " + "-" * (len(lines[-1]) - 2))
    for alg in common:
        row = f"  {alg:<10}|"
        for a in AXES:
            r, i = a_real[alg][metric][a], a_ideal[alg][metric][a]
            ratio = r / i if r is not None and i not in (None, 0) else None
            rtext = "-".rjust(w - 1) if ratio is None or not math.isfinite(ratio) else f"{ratio:{w - 1}.2f}"
            row += f"{_f(r, w)} {_f(i, w)} {rtext} |"
        if a_real[alg].get("lost"):
            row += " LOST"
        lines.append(row)
    return lines


def summary_lines(docs: list[dict]) -> list[str]:
    """One paragraph per scenario: eso_rbf against the paper, the best controller per axis,
    where our ordering differs from the paper's, lost controllers and FMU errors."""
    out = ["Summary"]
    for doc in docs:
        metric = doc["paper_metric"]
        mlabel = METRIC_LABEL.get(metric, metric)
        algs = doc["algorithms"]
        head = f"  {doc['scenario']} ({mlabel}, m):"
        if "eso_rbf" in algs:
            ours = algs["eso_rbf"][metric]
            p = doc["paper"].get("eso_rbf")
            head += " eso_rbf " + ", ".join(f"{a} {ours[a]:.4f}" + (f" (paper {p[a]:g})" if p else "") for a in AXES)
        out.append(head)
        alive = {a: m for a, m in algs.items() if not m.get("lost")}
        if alive:
            best = [min(alive, key=lambda x, a=a: alive[x][metric][a]) for a in AXES]  # type: ignore[misc]
            out.append("    lowest: " + ", ".join(f"{a} {b}" for a, b in zip(AXES, best)))
        differs = [a for a in AXES if doc["ordering"][a].get("differs")]
        same = [a for a in AXES if doc["ordering"][a].get("paper") and not doc["ordering"][a].get("differs")]
        if differs or same:
            out.append(
                "    ordering vs the paper: "
                + (f"differs on {', '.join(differs)}" if differs else "")
                + ("; " if differs and same else "")
                + (f"same on {', '.join(same)}" if same else "")
            )
        lost = [a for a, m in algs.items() if m.get("lost")]
        if lost:
            out.append(f"    lost: {', '.join(lost)}")
        for alg, e in (doc.get("errors") or {}).items():
            t = "?" if e["time"] is None else f"{e['time']:.6g}"
            out.append(f"    FMU error: {alg} at t = {t} s: {e['message']}")
    return out
