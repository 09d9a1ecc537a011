"""Named controller/plant parameter sets, flown on top of any scenario (``--params NAME``).

A scenario fixes the flight (trajectory, disturbances, plant, seed) and the paper's gains; a
parameter set is a documented alternative configuration of the FMUs -- for instance the inner
loop and limits for real rotors, or the paper's literal configuration -- that anyone can fly on
any scenario, so that a configuration is never a property of a scenario.

A parameter set file (``parameter_sets/NAME.json``) holds ``name``, ``title``, ``controller`` and
``plant`` (parameters by name, enumerations by item name), optional ``algorithm_params``
(``{algorithm: {"controller": {...}, "plant": {...}}}``) and ``choices`` (``{topic: sentence}``:
why each value, and how it was chosen). Precedence, lowest first: the scenario's parameters,
the scenario's per-algorithm parameters, the set's parameters, the set's per-algorithm
parameters, then ``--set``.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field

from .scenarios import Scenario, ScenarioError, algorithm_params_of, read_data_file

HERE = os.path.dirname(os.path.abspath(__file__))
SET_DIR = os.path.join(HERE, "parameter_sets")
UNITS = ("controller", "plant")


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


def load(name_or_path: str) -> ParameterSet:
    """A parameter set by name (``realistic``) or by the path of a JSON file of the same shape."""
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
    return ParameterSet(
        name=d["name"],
        title=str(d.get("title", d["name"])),
        controller=dict(d.get("controller", {})),
        plant=dict(d.get("plant", {})),
        algorithm_params={a: {u: dict(v.get(u, {})) for u in UNITS} for a, v in algp.items()},
        choices=dict(d.get("choices", {})),
        path=os.path.abspath(path),
    )


def apply(scenario: Scenario, ps: ParameterSet | None) -> Scenario:
    """The scenario flown with the set: a new Scenario (the original is not changed) whose
    parameters follow the precedence of the module docstring; ``parameter_set`` names the set."""
    if ps is None:
        return scenario
    units = {"controller": dict(scenario.controller), "plant": dict(scenario.plant)}
    algp: dict = {a: {u: dict(v.get(u, {})) for u in UNITS} for a, v in scenario.algorithm_params.items()}
    for unit in UNITS:
        given = getattr(ps, unit)
        units[unit].update(given)
        # The set's general values win over the scenario's per-algorithm ones of the same name.
        for extra in algp.values():
            for name in given:
                extra[unit].pop(name, None)
    for alg, extra in ps.algorithm_params.items():
        mine = algp.setdefault(alg, {u: {} for u in UNITS})
        for unit in UNITS:
            mine[unit].update(extra.get(unit, {}))
    return dataclasses.replace(
        scenario,
        controller=units["controller"],
        plant=units["plant"],
        algorithm_params=algp,
        parameter_set=ps.name,
    )
