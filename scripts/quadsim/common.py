"""What every command of the package shares, at the bottom of its layers (it imports no other
module of the package): the usage error, the argument types, the checks of ``--set``,
``--algorithms`` and an output folder, and the progress display.

A command raises :class:`UsageError` for a bad argument; ``quadsim.cli`` prints it as one line on
stderr and exits with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from typing import Any


class UsageError(Exception):
    """A bad argument (one line; exit status 2)."""


# --- argument types -----------------------------------------------------------------------------


def _number_arg(kind: str, ok: Callable[[float], bool], requirement: str) -> Callable[[str], float]:
    """An argparse type: a finite number for which ``ok`` holds; the message says ``kind`` (the
    option) must be ``requirement``."""

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a number, not {text!r}") from None
        if not math.isfinite(v) or not ok(v):
            raise argparse.ArgumentTypeError(f"{kind} must be {requirement}, not {text}")
        return v

    return parse


def positive_arg(kind: str) -> Callable[[str], float]:
    """An argparse type: a positive finite number; ``kind`` (the option) names it in the message."""
    return _number_arg(kind, lambda v: v > 0, "positive and finite")


def nonnegative_arg(kind: str) -> Callable[[str], float]:
    """An argparse type: a finite number, not negative."""
    return _number_arg(kind, lambda v: v >= 0, "finite and not negative")


def seed_arg(text: str) -> int:
    """An argparse type: a seed, 0 .. 2^31 - 1."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--seed must be an integer, not {text!r}") from None
    if not 0 <= v <= 2**31 - 1:
        raise argparse.ArgumentTypeError(f"--seed must be in 0 .. 2147483647, not {v}")
    return v


def count_arg(kind: str) -> Callable[[str], int]:
    """An argparse type: a whole number, at least 1."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{kind} must be a whole number, not {text!r}") from None
        if v < 1:
            raise argparse.ArgumentTypeError(f"{kind} must be at least 1, not {v}")
        return v

    return parse


# --- --set, --algorithms, --out -----------------------------------------------------------------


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
    """``path`` is (or can be made) a folder this process can write; UsageError otherwise."""
    try:
        os.makedirs(path, exist_ok=True)
        probe = os.path.join(path, ".quadsim-write-probe")
        with open(probe, "w") as f:
            f.write("")
        os.remove(probe)
    except OSError as e:
        raise UsageError(f"cannot write to --out {path}: {e.strerror or e}") from None


# --- progress -----------------------------------------------------------------------------------


class LineProgress:
    """Progress for a log file or pipe: one plain line at every tenth of the flights (a bar's
    carriage-return redraws would pile up in the file)."""

    def __init__(self, total: int, desc: str, file: Any = None) -> None:
        self.total, self.desc, self.n, self.postfix = max(total, 1), desc, 0, ""
        self.file = file
        self._next = 1
        self._t0 = time.monotonic()

    def update(self, k: int = 1) -> None:
        self.n += k
        while self._next <= 10 and self.n * 10 >= self._next * self.total:
            rate = self.n / max(time.monotonic() - self._t0, 1e-9)
            print(
                f"{self.desc}: {self.n}/{self.total} flights ({10 * self._next} %, {rate:.2f} flight/s){self.postfix}",
                file=self.file or sys.stderr,
            )
            self._next += 1

    def set_postfix_str(self, s: str, refresh: bool = True) -> None:
        self.postfix = f", {s}"

    def close(self) -> None:
        pass


def progress_bar(total: int, desc: str, enabled: bool) -> Any:
    """A progress bar on a terminal; on a file or pipe, a line at every tenth (None: quiet).
    Every command that flies many flights shows its progress through this."""
    if not enabled:
        return None
    if not sys.stderr.isatty():
        return LineProgress(total, desc)
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=desc,
        unit="flight",
        file=sys.stderr,
        mininterval=0.5,
        smoothing=0.05,
        dynamic_ncols=True,
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt} flights [{elapsed}<{remaining}, {rate_fmt}]",
    )
