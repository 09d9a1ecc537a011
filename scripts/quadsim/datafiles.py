"""The data files' common ground: how scenarios, parameter sets and vehicles are found and read,
the error a bad one gives, and the shape of their parameters (``controller`` and ``plant``, and
per-algorithm ``algorithm_params``).
"""

from __future__ import annotations

import json
import os
from typing import Any


class ScenarioError(ValueError):
    """A scenario file that cannot be used (one-line message)."""


def read_data_file(name_or_path: str, directory: str, what: str, known: list[str]) -> tuple[str, bytes, Any]:
    """(path, bytes, parsed JSON) of a data file named ``name_or_path`` in ``directory`` (``NAME``
    is ``directory/NAME.json``) or given by its path (ending in .json or with a separator);
    ScenarioError (one line) for an unknown name, naming ``what`` and the ``known`` ones, or for a
    file that cannot be read. Scenarios and parameter sets are found and read this way."""
    if name_or_path.endswith(".json") or os.sep in name_or_path:
        path = name_or_path
    else:
        path = os.path.join(directory, name_or_path + ".json")
    if not os.path.isfile(path):
        raise ScenarioError(f"unknown {what} {name_or_path!r} (known: {', '.join(known)}, or a .json file)")
    try:
        with open(path, "rb") as fb:
            raw = fb.read()
        return path, raw, json.loads(raw)
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read the {what}: {e}") from None


UNITS = ("controller", "plant")
"""The two FMUs whose parameters a scenario, a parameter set or a vehicle gives."""


def merged_algorithm_params(base: dict, extra: dict) -> dict:
    """Per-algorithm parameters (``{algorithm: {unit: {name: value}}}``): ``extra``'s over
    ``base``'s, in new dictionaries."""
    out = {a: {u: dict(v.get(u, {})) for u in UNITS} for a, v in base.items()}
    for a, v in extra.items():
        mine = out.setdefault(a, {u: {} for u in UNITS})
        for u in UNITS:
            mine[u].update(v.get(u, {}))
    return out


def algorithm_params_of(d: dict, where: str) -> dict:
    """A data file's ``algorithm_params`` (``{algorithm: {"controller": {...}, "plant": {...}}}``),
    checked; ScenarioError for another shape."""
    algp = d.get("algorithm_params", {}) or {}
    for alg, extra in algp.items():
        if not isinstance(extra, dict) or not set(extra) <= {"controller", "plant"}:
            raise ScenarioError(f"{where}: algorithm_params.{alg} takes 'controller' and 'plant'")
    return algp


DEFAULT_CONFIGURATION = "default"
"""The configuration name that means the FMUs' own start values (no parameter set)."""
