"""The paper's scenarios, read from the JSON data files in ``scenarios/``.

A scenario file holds (see ``scenarios/case1.json``):

* ``name``, ``title``, ``paper_reference``: what it is and where in the paper;
* ``duration`` (s), ``step`` (s), ``seed``, ``onset`` (s): the run, and the disturbance onset
  (it becomes the plant's ``disturbance_onset`` and the start of the after-onset window);
* ``controller``, ``plant``: parameters of the two FMUs by name (enumerations by item name);
* ``algorithm_params`` (optional): ``{algorithm: {"controller": {...}, "plant": {...}}}``;
* ``paper_algorithms``: the controllers the paper flew in this case;
* ``table``: ``{"metric": ..., "title": ..., "source": ...}`` -- which of our metrics the paper's
  numbers are comparable with (``rmse`` for Tables 2 and 3, ``mean_abs_error_after_onset`` for
  the flight test);
* ``paper``: ``{algorithm: {"x": .., "y": .., "z": ..}}``, the paper's printed values (empty
  where the paper prints none: Case 3 and the scenarios beyond the paper, e.g. the realistic ones);
* ``choices``: ``{topic: sentence}``, every decision the paper leaves open;
* ``ideal`` (optional): for a scenario that adds real-world effects (rotor lag and limits, sensor
  noise, a rotor fault) to one of the paper's, that scenario's name: ``scripts/reproduce`` prints
  the RMSE ratio to it beside the table.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from dataclasses import dataclass, field
from typing import Any

from . import parameter_sets as PS
from .datafiles import (
    DEFAULT_CONFIGURATION,
    UNITS,
    ScenarioError,
    algorithm_params_of,
    merged_algorithm_params,
    read_data_file,
)

HERE = os.path.dirname(os.path.abspath(__file__))
SCENARIO_DIR = os.path.join(HERE, "scenarios")

# The algorithms themselves (names, order, descriptions) are the controller FMU's: see
# quadsim.modeldesc. A scenario may name algorithms in ``paper`` and ``algorithm_params``; that
# the FMU has them is checked against the FMU (quadsim.runner.check_parameters).

PAPER_METHOD = "eso_rbf"
"""The paper's own controller: the one the baselines are compared with."""

AXES = ("x", "y", "z")


ONSET_TOL = 1e-9
"""s: a duration within this of the onset counts as ending at the onset."""


@dataclass
class Scenario:
    name: str
    title: str
    duration: float
    step: float
    seed: int
    onset: float
    controller: dict
    plant: dict
    paper: dict
    table: dict
    choices: dict
    paper_algorithms: list
    algorithm_params: dict = field(default_factory=dict)
    paper_reference: str = ""
    description: str = ""
    path: str = ""
    ideal: str = ""
    file_onset: float | None = None
    """The onset the scenario file gives (``onset`` may be moved, e.g. by ``--onset``)."""
    sha256: str = ""
    """SHA-256 of the scenario file's bytes (a sweep's ``--resume`` compares it)."""
    parameter_set: str = ""
    """The parameter set flown on top of the scenario's own parameters (quadsim.parameter_sets), or ""."""
    vehicle: str = ""
    """The vehicle whose parameters replace the scenario's own (quadsim.vehicles), or ""."""
    configuration: str = "default"
    """The controller configuration the scenario is judged with: a parameter set's name
    (``paper`` for the paper's cases) or ``default``, the controller FMU's own start values."""

    def __post_init__(self) -> None:
        if self.file_onset is None:
            self.file_onset = self.onset

    @property
    def onset_moved(self) -> bool:
        return self.file_onset is not None and self.onset != self.file_onset

    def undisturbed(self, duration: float) -> bool:
        """True when a flight of ``duration`` s ends at or before the disturbance onset: no
        disturbed sample (the metrics' samples are t_k < duration), so nothing after the onset
        to measure or to compare with the paper."""
        return duration <= self.onset + ONSET_TOL

    @property
    def ssp_default_algorithm(self) -> str:
        return PAPER_METHOD

    @property
    def metric(self) -> str:
        return self.table.get("metric", "rmse")

    def parameters(self, algorithm: str, seed: int | None = None, sets: dict | None = None) -> tuple[dict, dict]:
        """(controller parameters, plant parameters) for one algorithm; ``sets`` =
        ``{"controller": {...}, "plant": {...}}`` overrides given on the command line."""
        cp = dict(self.controller)
        cp["algorithm"] = algorithm
        pp = dict(self.plant)
        pp["disturbance_onset"] = self.onset
        pp["seed"] = self.seed if seed is None else int(seed)
        extra = self.algorithm_params.get(algorithm, {})
        cp.update(extra.get("controller", {}))
        pp.update(extra.get("plant", {}))
        if sets:
            cp.update(sets.get("controller", {}))
            pp.update(sets.get("plant", {}))
        return cp, pp


def names() -> list[str]:
    return sorted(f[:-5] for f in os.listdir(SCENARIO_DIR) if f.endswith(".json"))


ORDER = (
    "case1",
    "case2",
    "case3",
    "experiment",
    "case1_realistic",
    "case2_realistic",
    "case3_realistic",
    "case1_rotor_fault",
)


def ordered_names() -> list[str]:
    all_names = names()
    return [n for n in ORDER if n in all_names] + [n for n in all_names if n not in ORDER]


TRAIN_PREFIX = "train_"
"""Training scenarios (``scripts/fly tune``) are named ``train_*``; no table reports on them."""


def is_training(name: str) -> bool:
    return name.startswith(TRAIN_PREFIX)


def train_names() -> list[str]:
    return [n for n in ordered_names() if is_training(n)]


def test_names() -> list[str]:
    """The scenarios the comparison reports on: every packaged one but the training ones."""
    return [n for n in ordered_names() if not is_training(n)]


def _number(d: dict, key: str, where: str, positive: bool = True) -> float:
    v = d.get(key)
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
        raise ScenarioError(f"{where}: {key!r} must be a finite number")
    if positive and v <= 0:
        raise ScenarioError(f"{where}: {key!r} must be positive")
    return float(v)


def overlaid(scenario: Scenario, general: dict, per_algorithm: dict | None = None, **fields: Any) -> Scenario:
    """A new Scenario (the original is not changed) with ``general`` (``{unit: {name: value}}``)
    over its parameters -- a name given there also replaces the scenario's per-algorithm value
    of that name -- and then ``per_algorithm`` over its per-algorithm parameters; ``fields`` are
    set on it (which parameter set or vehicle it flies)."""
    units = {u: {**getattr(scenario, u), **general.get(u, {})} for u in UNITS}
    own = {
        a: {u: {k: x for k, x in v.get(u, {}).items() if k not in general.get(u, {})} for u in UNITS}
        for a, v in scenario.algorithm_params.items()
    }
    return dataclasses.replace(
        scenario,
        controller=units["controller"],
        plant=units["plant"],
        algorithm_params=merged_algorithm_params(own, per_algorithm or {}),
        **fields,
    )


def configure(scenario: Scenario, configuration: str | None) -> Scenario:
    """The scenario with a controller configuration: ``configuration`` (a parameter set's name or
    file, or ``default`` for the FMU's own start values) or, when None, the one the scenario
    names."""
    chosen = scenario.configuration if configuration is None else configuration
    if chosen == DEFAULT_CONFIGURATION:
        return dataclasses.replace(scenario, parameter_set="")
    return apply_parameter_set(scenario, PS.load(chosen))


def apply_parameter_set(scenario: Scenario, ps: PS.ParameterSet | None) -> Scenario:
    """The scenario flown with the set: a new Scenario (the original is not changed) whose
    parameters follow the precedence of quadsim.parameter_sets; ``parameter_set`` names the set."""
    if ps is None:
        return scenario
    return overlaid(scenario, {u: getattr(ps, u) for u in UNITS}, ps.algorithm_params, parameter_set=ps.name)


def load(name_or_path: str, configuration: str | None = None) -> Scenario:
    """A scenario by name (``case1``) or by the path of a JSON file of the same shape, flown with
    its own ``configuration`` (the parameter set it names, or the FMU's defaults) or, when
    ``configuration`` is given, with that one instead: a parameter set's name or file, or
    ``default`` for the FMU's own start values (quadsim.parameter_sets)."""
    return configure(load_file(name_or_path), configuration)


def load_file(name_or_path: str) -> Scenario:
    """The scenario as its file gives it, without the configuration it names."""
    path, raw, d = read_data_file(name_or_path, SCENARIO_DIR, "scenario", ordered_names())
    where = os.path.basename(path)
    if not isinstance(d, dict):
        raise ScenarioError(f"{where}: a scenario is a JSON object")
    for key in ("name", "controller", "plant", "choices"):
        if key not in d:
            raise ScenarioError(f"{where}: missing {key!r}")
    for key in ("controller", "plant", "choices"):
        if not isinstance(d[key], dict):
            raise ScenarioError(f"{where}: {key!r} must be an object")
    if "disturbance_onset" in d["plant"]:
        raise ScenarioError(f"{where}: give the onset as the top-level 'onset', not plant.disturbance_onset")
    if "algorithm" in d["controller"] or "seed" in d["plant"]:
        raise ScenarioError(f"{where}: 'algorithm' and 'seed' are chosen per run, not in the parameters")
    seed = d.get("seed", 1)
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise ScenarioError(f"{where}: 'seed' must be an integer")
    paper = d.get("paper", {}) or {}
    for alg, vals in paper.items():
        if not isinstance(vals, dict) or set(vals) != set(AXES):
            raise ScenarioError(f"{where}: paper values of {alg} need exactly x, y, z")
    ideal = d.get("ideal", "")
    if not isinstance(ideal, str):
        raise ScenarioError(f"{where}: 'ideal' names a scenario")
    algp = algorithm_params_of(d, where)
    configuration = d.get("configuration", DEFAULT_CONFIGURATION)
    if not isinstance(configuration, str) or not configuration:
        raise ScenarioError(f"{where}: 'configuration' names a parameter set or is {DEFAULT_CONFIGURATION!r}")
    return Scenario(
        name=str(d["name"]),
        title=str(d.get("title", d["name"])),
        description=str(d.get("description", "")),
        paper_reference=str(d.get("paper_reference", "")),
        duration=_number(d, "duration", where),
        step=_number(d, "step", where),
        seed=seed,
        onset=_number(d, "onset", where, positive=False),
        controller=dict(d["controller"]),
        plant=dict(d["plant"]),
        paper=paper,
        table=dict(d.get("table", {"metric": "rmse"})),
        choices=dict(d["choices"]),
        paper_algorithms=list(d.get("paper_algorithms", list(paper))),
        algorithm_params=algp,
        path=os.path.abspath(path),
        ideal=ideal,
        sha256=hashlib.sha256(raw).hexdigest(),
        configuration=configuration,
    )


def load_all() -> list[Scenario]:
    return [load(n) for n in ordered_names()]
