"""The statistics of ``scripts/fly compare``: medians with bootstrap confidence intervals, and
paired comparisons against the paper's method (median difference, Wilcoxon signed-rank test,
win rate), with Holm's correction inside a claim.

A flight that did not give a finite error (lost with a non-finite error, an FMU error) counts as
:data:`FAIL_VALUE` m: worse than any flight that flew, so medians and rank tests count it as a
loss instead of dropping it (dropping would favour the controller that crashes on hard seeds).
A lost flight that still has a finite error keeps it (it is above the 2 m loss threshold).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

FAIL_VALUE = 1000.0
"""m: the error a flight without a finite one counts as."""

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 20261216
"""The percentile bootstrap's resamples and its generator's seed (numpy PCG64): the intervals are
the same on every machine and every run."""

ALPHA = 0.05

MIN_SEEDS_FOR_A_VERDICT = 10
"""Below this many seeds no verdict can be significant: the exact signed-rank test's smallest
two-sided p with n pairs is 2/2^n, and Holm multiplies it by up to 12 (four rivals x three axes):
2 * 12 / 2^n < 0.05 needs n >= 9."""


def too_few_seeds(seeds: int) -> str:
    """Why no verdict of a comparison with fewer than :data:`MIN_SEEDS_FOR_A_VERDICT` seeds can be
    significant, in one clause."""
    return (
        f"with {seeds} seeds no claim can be significant: the signed-rank test's smallest two-sided p is "
        f"2/2^{seeds} = {2 / 2**seeds:.3g} before Holm's correction"
    )


def values(xs: Sequence[float | None]) -> np.ndarray:
    """The errors as an array, a missing or non-finite one as :data:`FAIL_VALUE`."""
    return np.array([FAIL_VALUE if x is None or not math.isfinite(x) else float(x) for x in xs], dtype=float)


def bootstrap_ci(
    x: Sequence[float] | np.ndarray,
    statistic=np.median,
    level: float = 0.95,
    resamples: int = BOOTSTRAP_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic`` (Efron & Tibshirani 1993, ch. 13): draw
    ``resamples`` samples of len(x) with replacement, take the statistic of each, and the
    (1 - level)/2 and (1 + level)/2 quantiles of those (numpy's default linear interpolation,
    as scipy.stats.bootstrap(method="percentile"))."""
    a = np.asarray(x, dtype=float)
    if a.size == 0:
        return (math.nan, math.nan)
    if a.size == 1 or np.all(a == a[0]):
        return (float(a[0]), float(a[0]))
    rng = np.random.Generator(np.random.PCG64(seed))
    idx = rng.integers(0, a.size, size=(resamples, a.size))
    stats = statistic(a[idx], axis=1)
    lo, hi = np.quantile(stats, [(1 - level) / 2, (1 + level) / 2])
    return (float(lo), float(hi))


def summary(x: Sequence[float | None]) -> dict:
    """mean, median and the 95 % bootstrap interval of the median of one cell's flights."""
    a = values(x)
    lo, hi = bootstrap_ci(a)
    return {"mean": float(np.mean(a)), "median": float(np.median(a)), "ci95": [lo, hi], "n": int(a.size)}


def wilcoxon_p(d: Sequence[float] | np.ndarray) -> float:
    """Two-sided p-value of the Wilcoxon signed-rank test of the paired differences ``d``
    (scipy.stats.wilcoxon: zero differences dropped (``zero_method="wilcox"``), the exact
    distribution up to 50 pairs without ties, the normal approximation otherwise); 1.0 when
    every difference is zero."""
    from scipy.stats import wilcoxon

    a = np.asarray(d, dtype=float)
    if a.size == 0 or np.all(a == 0):
        return 1.0
    return float(wilcoxon(a, zero_method="wilcox", alternative="two-sided").pvalue)


def paired(other: Sequence[float | None], reference: Sequence[float | None]) -> dict:
    """``other`` against ``reference`` (the same seeds, in the same order):

    * ``median_difference``: median of other - reference, m (positive: the reference, eso_rbf,
      has the lower error);
    * ``p_value``: :func:`wilcoxon_p` of the differences;
    * ``win_rate``: the share of seeds on which ``other`` has the lower error (ties count half).
    """
    a, b = values(other), values(reference)
    if a.size != b.size:
        raise ValueError(f"paired samples of different sizes ({a.size} and {b.size})")
    d = a - b
    wins = float(np.mean((d < 0) + 0.5 * (d == 0))) if d.size else math.nan
    return {
        "median_difference": float(np.median(d)) if d.size else math.nan,
        "p_value": wilcoxon_p(d),
        "win_rate": wins,
        "n": int(d.size),
    }


def one_sample(x: Sequence[float | None], target: float) -> dict:
    """``x`` against a fixed value: median of x - target, the Wilcoxon signed-rank p-value of
    x - target, and the share of flights below the target."""
    a = values(x)
    d = a - float(target)
    return {
        "median_difference": float(np.median(d)),
        "p_value": wilcoxon_p(d),
        "below_rate": float(np.mean(d < 0)),
        "n": int(d.size),
    }


def holm(p_values: Sequence[float]) -> list[float]:
    """Holm's step-down adjusted p-values (Holm 1979): controls the family-wise error of the
    tests of one claim at the nominal level."""
    m = len(p_values)
    order = sorted(range(m), key=lambda i: p_values[i])
    adjusted = [0.0] * m
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * p_values[i]))
        adjusted[i] = running
    return adjusted
