"""Named controller/plant parameter sets: the configuration a scenario is judged with, or any
other one flown on top of it (``--params NAME|FILE|default``).

A scenario fixes the flight (trajectory, disturbances, plant, seed) and names the controller
configuration it is judged with (``configuration``: ``paper`` for the paper's cases, ``default``
-- the controller FMU's own start values, the real-rotor configuration -- for the others); a
parameter set is a documented configuration of the FMUs that anyone can fly on any scenario.
``paper.json`` is generated from the controller's declarations (each parameter's preset value,
``scripts/fmutool xml``); the others are written by hand.

A parameter set file (``parameter_sets/NAME.json``) holds ``name``, ``title``, ``controller`` and
``plant`` (parameters by name, enumerations by item name), optional ``extends`` (another set,
whose values these go on top of), optional ``algorithm_params`` (``{algorithm: {"controller":
{...}, "plant": {...}}}``) and ``choices`` (``{topic: sentence}``: why each value, and how it was
chosen). Precedence, lowest first: the scenario's parameters, the scenario's per-algorithm
parameters, the set's parameters, the set's per-algorithm parameters, then ``--set``
(:func:`quadsim.scenarios.configure` flies a scenario with a set).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from .datafiles import (
    DEFAULT_CONFIGURATION,
    UNITS,
    ScenarioError,
    algorithm_params_of,
    merged_algorithm_params,
    read_data_file,
)

HERE = os.path.dirname(os.path.abspath(__file__))
SET_DIR = os.path.join(HERE, "parameter_sets")


@dataclass
class ParameterSet:
    name: str
    title: str
    controller: dict
    plant: dict
    algorithm_params: dict = field(default_factory=dict)
    choices: dict = field(default_factory=dict)
    path: str = ""


def names() -> list[str]:
    return sorted(f[:-5] for f in os.listdir(SET_DIR) if f.endswith(".json"))


def load(name_or_path: str, _seen: tuple = ()) -> ParameterSet:
    """A parameter set by name (``realistic``) or by the path of a JSON file of the same shape.
    A set with ``"extends": NAME`` is that set with its own values on top (per unit and per
    algorithm)."""
    if name_or_path == DEFAULT_CONFIGURATION:
        raise ScenarioError(f"{DEFAULT_CONFIGURATION!r} is the FMU's own start values, not a parameter set")
    path, _, d = read_data_file(name_or_path, SET_DIR, "parameter set", names())
    where = os.path.basename(path)
    if not isinstance(d, dict) or not isinstance(d.get("name"), str):
        raise ScenarioError(f"{where}: a parameter set is a JSON object with a 'name'")
    for unit in UNITS:
        if not isinstance(d.get(unit, {}), dict):
            raise ScenarioError(f"{where}: {unit!r} must be an object")
    if "algorithm" in d.get("controller", {}) or "seed" in d.get("plant", {}):
        raise ScenarioError(f"{where}: 'algorithm' and 'seed' are chosen per run, not in a parameter set")
    algp = algorithm_params_of(d, where)
    base = d.get("extends")
    if base is not None:
        if not isinstance(base, str) or base in _seen or base == d["name"]:
            raise ScenarioError(f"{where}: 'extends' names another parameter set (no cycles)")
        b = load(base, (*_seen, d["name"]))
        for unit in UNITS:
            d[unit] = {**getattr(b, unit), **d.get(unit, {})}
        algp = merged_algorithm_params(b.algorithm_params, algp)
    return ParameterSet(
        name=d["name"],
        title=str(d.get("title", d["name"])),
        controller=dict(d.get("controller", {})),
        plant=dict(d.get("plant", {})),
        algorithm_params={a: {u: dict(v.get(u, {})) for u in UNITS} for a, v in algp.items()},
        choices=dict(d.get("choices", {})),
        path=os.path.abspath(path),
    )
