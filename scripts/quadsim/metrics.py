"""Tracking and estimation metrics of one flight, and the comparison with the paper's ordering.

The error is the TRUE position (the plant's ``x_true``, ``y_true``, ``z_true``: no sensor noise)
minus the reference the controller used at that sample (``x_d``, ``y_d``, ``z_d``), at every
controller sample t_k = k h with t_k < duration. (The master's last row, at t = duration,
pairs the final state with the reference of the previous sample and is left out.)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .scenarios import AXES, ESTIMATORS

LOST_THRESHOLD = 2.0
"""m: an algorithm whose error exceeds this on some axis in the last tenth of the run is
marked lost (diverged or fallen), as is one with a non-finite error."""

ONSET_TOL = 1e-9


def sample_mask(time: np.ndarray, duration: float, step: float) -> np.ndarray:
    return time < duration - 0.5 * step


def _stats(e: np.ndarray) -> tuple[float, float, float]:
    if e.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(np.sqrt(np.mean(e * e))), float(np.mean(np.abs(e))), float(np.max(np.abs(e))))


def compute(result, algorithm: str, duration: float, step: float, onset: float) -> dict:
    """The metrics of one algorithm's run (see metrics.json in the README/issue)."""
    t = result.time
    keep = sample_mask(t, duration, step)
    after = keep & (t >= onset - ONSET_TOL)
    out: dict[str, Any] = {
        k: {}
        for k in (
            "rmse",
            "mean_abs_error",
            "max_abs_error",
            "rmse_after_onset",
            "mean_abs_error_after_onset",
            "max_abs_error_after_onset",
            "disturbance_estimate_rmse",
        )
    }
    for a in AXES:
        e = result[f"{a}_true"] - result[f"{a}_d"]
        out["rmse"][a], out["mean_abs_error"][a], out["max_abs_error"][a] = _stats(e[keep])
        (out["rmse_after_onset"][a], out["mean_abs_error_after_onset"][a], out["max_abs_error_after_onset"][a]) = (
            _stats(e[after])
        )
        if algorithm in ESTIMATORS:
            de = result[f"d_hat_{a}"] - result[f"d_{a}"]
            out["disturbance_estimate_rmse"][a] = _stats(de[after])[0]
        else:
            out["disturbance_estimate_rmse"][a] = None
    out["wall_seconds"] = float(result.wall_seconds)
    out["real_time_factor"] = float(duration / result.wall_seconds) if result.wall_seconds > 0 else None
    out["samples"] = int(keep.sum())
    out["samples_after_onset"] = int(after.sum())
    out["has_disturbance_estimate"] = algorithm in ESTIMATORS
    # Lost: a non-finite error, or an error above LOST_THRESHOLD on some axis somewhere in the
    # last tenth of the run (a diverging controller, not a slow start such as Case 2's 5 m).
    idx = np.nonzero(keep)[0]
    tail = idx[int(0.9 * len(idx)) :] if len(idx) else idx
    finite = all(math.isfinite(out["max_abs_error"][a]) for a in AXES)
    tail_max = (
        max((float(np.max(np.abs(result[f"{a}_true"][tail] - result[f"{a}_d"][tail]))) for a in AXES), default=0.0)
        if len(tail)
        else 0.0
    )
    out["max_abs_error_last_tenth"] = tail_max
    out["lost"] = bool(not finite or not math.isfinite(tail_max) or tail_max > LOST_THRESHOLD)
    return out


def ranking(values: dict, axis: str) -> list[str]:
    """Algorithms sorted by increasing value on one axis (ties by name)."""
    return sorted(values, key=lambda alg: (values[alg][axis], alg))


def compare_ordering(ours: dict, paper: dict) -> dict:
    """Per axis: the paper's ranking and ours over the algorithms both have, whether they
    differ, which algorithms changed rank, and which baselines beat (or equal) eso_rbf.

    ``ours`` and ``paper`` map algorithm -> {"x", "y", "z"} of the same metric."""
    common = [a for a in paper if a in ours and ours[a] is not None]
    out = {}
    for axis in AXES:
        entry: dict[str, Any] = {"paper": None, "ours": None, "differs": False, "moved": []}
        if len(common) >= 2:
            p = ranking({a: paper[a] for a in common}, axis)
            o = ranking({a: ours[a] for a in common}, axis)
            entry.update(paper=p, ours=o, differs=p != o, moved=[a for a in common if p.index(a) != o.index(a)])
        if "eso_rbf" in ours and ours["eso_rbf"] is not None:
            ref = ours["eso_rbf"][axis]
            entry["beat_eso_rbf"] = sorted(
                (a for a in ours if a != "eso_rbf" and ours[a] is not None and ours[a][axis] <= ref),
                key=lambda a: ours[a][axis],
            )
        out[axis] = entry
    return out
