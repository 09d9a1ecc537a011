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

from .scenarios import AXES

LOST_THRESHOLD = 2.0
"""m: a flight whose RMS error over the last tenth of the run exceeds this on some axis is lost
(it did not come back: diverged, fallen, or still that far off at the end), as is one with a
non-finite error. A flight whose error passes it after the disturbance onset and comes back is
an *excursion* (``excursion``), counted beside the lost flights, never instead of them."""

ONSET_TOL = 1e-9

TILT_LIMIT_TOL = 1e-9
"""rad: a commanded tilt within this of the controller's ``max_tilt`` (or beyond) is at the limit."""

TILT_NEAR_LIMIT_TOL = 0.01
"""rad (0.6 degrees): ``tilt_near_limit_fraction``. The controller's phi_d, theta_d are the command
filter's outputs, which approach the allocation's tilt limit only asymptotically, so the 1e-9 rad
test of ``tilt_limit_fraction`` almost never fires even while the allocation clips the tilt."""

G_HAT_BOUND_RTOL = 1e-12
"""Relative tolerance of "G-hat on its projection bound" (eso_rbf's ``g_hat_min``/``g_hat_max``)."""

EFFORT_KEYS = (
    "thrust_rate_rms",
    "tilt_rate_rms",
    "rotor_saturation_fraction",
    "tilt_limit_fraction",
    "tilt_near_limit_fraction",
    "g_hat_on_bound_fraction",
)
"""The control-effort metrics (see :func:`effort`)."""

LIMIT_PARAMETERS = ("max_tilt", "g_hat_min", "g_hat_max")
"""Controller parameters the effort metrics compare with (the FMU's start values unless the
scenario sets them)."""


def json_ready(v: Any) -> Any:
    """``v`` with every non-finite float (NaN, +-inf) replaced by None, through dicts and lists:
    what metrics.json, summary.json and the campaigns' files write (JSON has no NaN)."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: json_ready(x) for k, x in v.items()}
    if isinstance(v, list):
        return [json_ready(x) for x in v]
    return v


def sample_mask(time: np.ndarray, duration: float, step: float) -> np.ndarray:
    return time < duration - 0.5 * step


def _stats(e: np.ndarray) -> tuple[float, float, float]:
    if e.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(np.sqrt(np.mean(e * e))), float(np.mean(np.abs(e))), float(np.max(np.abs(e))))


def _series(result, name: str) -> np.ndarray | None:
    try:
        return np.asarray(result[name], dtype=float)
    except KeyError:
        return None


def commanded_tilt(phi_d: np.ndarray, theta_d: np.ndarray) -> np.ndarray:
    """The angle between the commanded thrust direction (body z at roll ``phi_d``, pitch
    ``theta_d``, Z-Y-X Euler angles as eq. (1)) and the vertical, rad; independent of yaw.
    atan2 of the horizontal and vertical parts, accurate near zero (unlike acos)."""
    cp, sp = np.cos(phi_d), np.sin(phi_d)
    horizontal = np.sqrt((cp * np.sin(theta_d)) ** 2 + sp * sp)
    return np.arctan2(horizontal, cp * np.cos(theta_d))


def _rate_rms(t: np.ndarray, v: np.ndarray) -> float | None:
    if len(v) < 2:
        return None
    rate = np.diff(v) / np.diff(t)
    return float(np.sqrt(np.mean(rate * rate)))


def effort(result, algorithm: str, duration: float, step: float, limits: dict | None = None) -> dict:
    """The control-effort metrics of one run, over the controller samples t_k < duration (the
    rows :func:`compute` uses); ``None`` where a signal was not recorded or does not apply.

    * ``thrust_rate_rms``, N/s: RMS of the finite difference (u1_k+1 - u1_k)/(t_k+1 - t_k) of the
      COMMANDED total thrust u1 (the controller's output; the rotors' lag smooths the achieved
      u1_actual, which would hide what the controller asks for);
    * ``tilt_rate_rms``, rad/s: the same of the commanded tilt, the angle between the vertical
      and the thrust direction at the controller's (command-filtered) phi_d, theta_d;
    * ``rotor_saturation_fraction``: share of the communication steps in which some rotor's
      thrust request is at or beyond [rotor_thrust_min, rotor_thrust_max] (the plant's
      ``rotors_at_limit`` > 0 at the end of the step, which reflects the request held over it;
      with ideal rotors nothing is clipped and this is how often real rotors would clip);
    * ``tilt_limit_fraction``: share of samples whose commanded tilt is within 1e-9 rad of the
      controller's ``max_tilt`` or beyond (phi_d, theta_d are the command filter's outputs, so
      this counts the filtered command sitting on the limit, not each sample the allocation
      clips); ``tilt_near_limit_fraction``: the same within 0.01 rad, which does see it;
    * ``g_hat_on_bound_fraction`` (eso_rbf only): share of samples with any of g_hat_x/y/z on
      ``g_hat_min`` or ``g_hat_max`` (relative tolerance 1e-12) or beyond.

    ``limits``: the controller's ``max_tilt``, ``g_hat_min``, ``g_hat_max``."""
    limits = dict(limits or {})
    # A limit left at 0 is derived by the FMU from the vehicle: the value it used, when known.
    for name, v in getattr(result, "in_use", {}).items():
        if name in limits and not limits[name]:
            limits[name] = v
    t = result.time
    keep = sample_mask(t, duration, step)
    idx = np.nonzero(keep)[0]
    out: dict[str, Any] = dict.fromkeys(EFFORT_KEYS)
    tk = t[idx]
    u1 = _series(result, "u1")
    if u1 is not None:
        out["thrust_rate_rms"] = _rate_rms(tk, u1[idx])
    phi_d, theta_d = _series(result, "phi_d"), _series(result, "theta_d")
    if phi_d is not None and theta_d is not None:
        tilt = commanded_tilt(phi_d[idx], theta_d[idx])
        out["tilt_rate_rms"] = _rate_rms(tk, tilt)
        if limits.get("max_tilt") is not None and len(tilt):
            out["tilt_limit_fraction"] = float(np.mean(tilt >= limits["max_tilt"] - TILT_LIMIT_TOL))
            out["tilt_near_limit_fraction"] = float(np.mean(tilt >= limits["max_tilt"] - TILT_NEAR_LIMIT_TOL))
    at_limit = _series(result, "rotors_at_limit")
    if at_limit is not None:
        ends = idx + 1  # the plant's row at the end of step k
        ends = ends[ends < len(t)]
        if len(ends):
            out["rotor_saturation_fraction"] = float(np.mean(at_limit[ends] > 0))
    lo, hi = limits.get("g_hat_min"), limits.get("g_hat_max")
    if algorithm == "eso_rbf" and lo is not None and hi is not None and len(idx):
        on = np.zeros(len(idx), dtype=bool)
        for a in AXES:
            g = _series(result, f"g_hat_{a}")
            if g is None:
                return out
            g = g[idx]
            on |= (g <= lo + G_HAT_BOUND_RTOL * abs(lo)) | (g >= hi - G_HAT_BOUND_RTOL * abs(hi))
        out["g_hat_on_bound_fraction"] = float(np.mean(on))
    return out


def has_disturbance_estimate(data) -> bool:
    """Whether the flight's ``d_hat_x/y/z`` are a disturbance estimate: a law without one (it
    rejects the disturbance by robustness alone) outputs 0 there at every sample, so any other
    value means an estimate. ``data``: the flight's columns by name."""
    return any(bool(np.any(np.asarray(data[f"d_hat_{a}"]) != 0.0)) for a in AXES)


def compute(result, algorithm: str, duration: float, step: float, onset: float, limits: dict | None = None) -> dict:
    """The metrics of one algorithm's run (the fields of metrics.json); ``limits``
    (the controller's max_tilt, g_hat_min, g_hat_max) for the effort metrics (:func:`effort`)."""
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
    estimates = has_disturbance_estimate(result)
    for a in AXES:
        e = result[f"{a}_true"] - result[f"{a}_d"]
        out["rmse"][a], out["mean_abs_error"][a], out["max_abs_error"][a] = _stats(e[keep])
        (out["rmse_after_onset"][a], out["mean_abs_error_after_onset"][a], out["max_abs_error_after_onset"][a]) = (
            _stats(e[after])
        )
        if estimates:
            de = result[f"d_hat_{a}"] - result[f"d_{a}"]
            out["disturbance_estimate_rmse"][a] = _stats(de[after])[0]
        else:
            out["disturbance_estimate_rmse"][a] = None
    out["wall_seconds"] = float(result.wall_seconds)
    out["real_time_factor"] = float(duration / result.wall_seconds) if result.wall_seconds > 0 else None
    out["samples"] = int(keep.sum())
    out["samples_after_onset"] = int(after.sum())
    out["has_disturbance_estimate"] = estimates
    # Lost: a non-finite error, or an RMS error above LOST_THRESHOLD on some axis over the last
    # tenth of the run: the vehicle did not come back (a diverging controller, not a slow start
    # such as Case 2's 5 m). The RMS, not the peak: one gust that throws the vehicle 2.5 m off at
    # 54 s and is rejected by 56 s is an excursion, exactly as the same gust at 50 s would be; a
    # peak rule counted it as lost only when it fell inside the window.
    idx = np.nonzero(keep)[0]
    tail = idx[int(0.9 * len(idx)) :] if len(idx) else idx
    finite = all(math.isfinite(out["max_abs_error"][a]) for a in AXES)
    tail_e = [result[f"{a}_true"][tail] - result[f"{a}_d"][tail] for a in AXES] if len(tail) else []
    tail_max = max((float(np.max(np.abs(e))) for e in tail_e), default=0.0)
    tail_rms = max((float(np.sqrt(np.mean(e * e))) for e in tail_e), default=0.0)
    out["max_abs_error_last_tenth"] = tail_max
    out["rms_error_last_tenth"] = tail_rms
    out["lost"] = bool(not finite or not math.isfinite(tail_rms) or tail_rms > LOST_THRESHOLD)
    # Excursion: the error passed LOST_THRESHOLD on some axis after the disturbance onset (lost
    # flights and non-finite errors included; a flight that ends before the onset has none).
    peaks = [out["max_abs_error_after_onset"][a] for a in AXES] if after.any() else []
    out["excursion"] = bool(out["lost"] or any(not math.isfinite(v) or v > LOST_THRESHOLD for v in peaks))
    out.update(effort(result, algorithm, duration, step, limits))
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
