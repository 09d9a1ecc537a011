"""Vehicles: a quadrotor's physical parameters as a data file, flown with ``--vehicle NAME|FILE``
(``vehicles/README.md``: the shipped vehicles, the schema, the mapping and its reasons).

A vehicle file (``vehicles/NAME.json`` at the repository root, schema ``quadrotor-vehicle/1``)
is flat JSON in SI units. Required keys:

==============================  =========  ====================================================
key                             unit       meaning
==============================  =========  ====================================================
``schema``                      --         ``"quadrotor-vehicle/1"``
``name``                        --         the file's stem
``title``                       --         one line: what the vehicle is
``mass``                        kg         total flying mass
``frame``                       --         ``plus`` (rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y) or
                                           ``x`` (1 front-right, 2 rear-right, 3 rear-left,
                                           4 front-left): the FMUs' ``frame``
``arm_length``                  m          centre of mass to rotor axis, in the rotor plane
``Ix``, ``Iy``, ``Iz``          kg m^2     principal moments of inertia, rotors included
``rotor_thrust_min/_max``       N          thrust limits of one rotor
``motor_time_constant_up``      s          first-order lag of a rotor's thrust while it rises
``motor_time_constant_down``    s          ... while it falls
``yaw_moment_coefficient``      m          reaction torque per newton of rotor thrust (N m/N)
``drag_linear``                 N s/m      linear airspeed drag of the whole vehicle
``drag_quadratic``              N s^2/m^2  quadratic drag, 1/2 rho C_d A
``source``                      --         a citation (and derivation) for every field above
==============================  =========  ====================================================

Optional: ``description``, ``rotors`` (four ``{id, x, y, spin, yaw_sign, source_name?}``: the
layout in the body frame (x forward, y left, z up, m) in the plant's numbering for ``frame``,
checked against ``frame`` and ``arm_length``), ``extra`` and ``derived`` (informative numbers, not
read). ``g`` describes the environment, not the vehicle, so it is not a vehicle field.

:data:`MAPPING` is the one table from vehicle fields to the two FMUs' parameters. The controller
has a single ``motor_time_constant`` (the lead of its rate loop, and the rotor lag of the thrust
its position laws are told): it gets the mean of the up and down constants. Its commands are
mostly differential -- a roll, pitch or yaw torque raises some rotors and lowers the others by
the same amount -- so the torque lags by the rising rotors' and the falling rotors' lag together,
whose first-order fit is their mean; the collective's small corrections rise and fall alike. For
a symmetric lag (``paper``) the mean is the constant itself, bit for bit. The plant gets both;
``motor_time_constant_down`` = 0 when the two are equal, the plant's encoding of a symmetric lag
(its start value).

Precedence when a run names a vehicle (lowest first): the FMUs' start values, the scenario's
parameters, the vehicle's, the parameter set's (``--params``), then ``--set``. The vehicle replaces
the scenario's values of the parameters it maps (the scenario files restate the paper vehicle's
rotor limits and lag; a scenario's deliberate model error on a vehicle parameter, such as
``train_figure8_fast``'s plant mass, gives way to the vehicle too) and their per-algorithm values.
A vehicle does not change the controller's limits (``u1_max``, ``max_tilt``, ``fz_min``, ...) or
gains: a vehicle those limits do not suit is refused by the controller FMU's own checks.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .scenarios import Scenario, ScenarioError, overlaid, read_data_file

HERE = os.path.dirname(os.path.abspath(__file__))
VEHICLE_DIR = os.path.normpath(os.path.join(HERE, "..", "..", "vehicles"))
SCHEMA = "quadrotor-vehicle/1"
FRAMES = ("plus", "x")
G = 9.8
"""m/s^2, the plant's default (Table 1): the weight the rotors must lift (hover check)."""

NUMBERS = (
    "mass",
    "arm_length",
    "Ix",
    "Iy",
    "Iz",
    "rotor_thrust_min",
    "rotor_thrust_max",
    "motor_time_constant_up",
    "motor_time_constant_down",
    "yaw_moment_coefficient",
    "drag_linear",
    "drag_quadratic",
)
"""The vehicle's numeric fields (SI units, module docstring)."""
FIELDS = ("frame", *NUMBERS)
"""Every physical field: each has a citation in ``source`` and a row in :data:`MAPPING`."""
REQUIRED = ("schema", "name", "title", *FIELDS, "source")
OPTIONAL = ("description", "rotors", "extra", "derived")
POSITIVE = (
    "mass",
    "arm_length",
    "Ix",
    "Iy",
    "Iz",
    "motor_time_constant_up",
    "motor_time_constant_down",
    "yaw_moment_coefficient",
)
NON_NEGATIVE = ("rotor_thrust_min", "drag_linear", "drag_quadratic")

ROTOR_DIRECTIONS = {
    "plus": ((1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (0.0, 1.0)),
    "x": tuple((sx * math.sqrt(0.5), sy * math.sqrt(0.5)) for sx, sy in ((1, -1), (-1, -1), (-1, 1), (1, 1))),
}
"""Unit vectors from the centre to rotors 1..4 per ``frame`` (the plant's numbering, docs/plant.md)."""
ROTOR_TOLERANCE = 0.02
"""Relative tolerance of a listed rotor position against ``arm_length`` x its frame direction."""


def _copy(v: dict, fields: tuple[str, ...]) -> Any:
    return v[fields[0]]


def _mean(v: dict, fields: tuple[str, ...]) -> float:
    return 0.5 * (v[fields[0]] + v[fields[1]])


def _down(v: dict, fields: tuple[str, ...]) -> float:
    up, down = v[fields[0]], v[fields[1]]
    return 0.0 if down == up else down


@dataclass(frozen=True)
class Row:
    """One FMU parameter a vehicle sets: ``unit`` (``plant``/``controller``), its name, the
    vehicle fields it comes from and how (``rule``: copy, mean, or down-unless-equal)."""

    unit: str
    parameter: str
    fields: tuple[str, ...]
    rule: Callable[[dict, tuple[str, ...]], Any] = _copy

    def value(self, vehicle: dict) -> Any:
        return self.rule(vehicle, self.fields)


MAPPING: tuple[Row, ...] = (
    Row("plant", "m", ("mass",)),
    Row("controller", "m", ("mass",)),
    Row("plant", "l", ("arm_length",)),
    Row("controller", "l", ("arm_length",)),
    Row("plant", "Ix", ("Ix",)),
    Row("controller", "Ix", ("Ix",)),
    Row("plant", "Iy", ("Iy",)),
    Row("controller", "Iy", ("Iy",)),
    Row("plant", "Iz", ("Iz",)),
    Row("controller", "Iz", ("Iz",)),
    Row("plant", "frame", ("frame",)),
    Row("controller", "frame", ("frame",)),
    Row("plant", "rotor_thrust_min", ("rotor_thrust_min",)),
    Row("controller", "rotor_thrust_min", ("rotor_thrust_min",)),
    Row("plant", "rotor_thrust_max", ("rotor_thrust_max",)),
    Row("controller", "rotor_thrust_max", ("rotor_thrust_max",)),
    Row("plant", "motor_time_constant", ("motor_time_constant_up",)),
    Row("plant", "motor_time_constant_down", ("motor_time_constant_up", "motor_time_constant_down"), _down),
    Row("controller", "motor_time_constant", ("motor_time_constant_up", "motor_time_constant_down"), _mean),
    Row("plant", "rotor_yaw_coefficient", ("yaw_moment_coefficient",)),
    Row("controller", "rotor_yaw_coefficient", ("yaw_moment_coefficient",)),
    Row("plant", "drag_linear", ("drag_linear",)),
    Row("plant", "drag_quadratic", ("drag_quadratic",)),
)
"""Vehicle fields -> FMU parameters, the only place the mapping is written."""


@dataclass
class Vehicle:
    name: str
    title: str
    fields: dict
    """The physical fields (:data:`FIELDS`) by name."""
    source: dict
    path: str = ""

    def parameters(self) -> dict[str, dict[str, Any]]:
        """``{"controller": {...}, "plant": {...}}``: the FMU parameters of :data:`MAPPING`."""
        out: dict[str, dict[str, Any]] = {"controller": {}, "plant": {}}
        for row in MAPPING:
            out[row.unit][row.parameter] = row.value(self.fields)
        return out


class VehicleError(ScenarioError):
    """A vehicle file that cannot be used: one line per problem."""


def names() -> list[str]:
    if not os.path.isdir(VEHICLE_DIR):
        return []
    return sorted(f[:-5] for f in os.listdir(VEHICLE_DIR) if f.endswith(".json"))


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def problems(d: Any, stem: str | None = None) -> list[str]:
    """Everything wrong with the parsed vehicle file ``d``, one sentence per problem (empty: a
    valid vehicle); ``stem`` is the file's name without ``.json``, which ``name`` must equal."""
    if not isinstance(d, dict):
        return ["a vehicle file is a JSON object"]
    errs: list[str] = []
    for key in REQUIRED:
        if key not in d:
            errs.append(f"missing {key!r}")
    for key in d:
        if key not in REQUIRED and key not in OPTIONAL:
            errs.append(f"unknown key {key!r} (the schema {SCHEMA} has {', '.join(REQUIRED + OPTIONAL)})")
    if "schema" in d and d["schema"] != SCHEMA:
        errs.append(f"schema is {d['schema']!r}, not {SCHEMA!r}")
    for key in ("name", "title"):
        if key in d and (not isinstance(d[key], str) or not d[key].strip()):
            errs.append(f"{key} = {d[key]!r} must be a non-empty string")
    if stem is not None and isinstance(d.get("name"), str) and d["name"] != stem:
        errs.append(f"name = {d['name']!r} must be the file's name {stem!r}")
    if "frame" in d and d["frame"] not in FRAMES:
        errs.append(f"frame = {d['frame']!r} must be one of {', '.join(FRAMES)}")
    ok: dict[str, float] = {}
    for key in NUMBERS:
        if key not in d:
            continue
        v = d[key]
        if not _number(v) or not math.isfinite(v):
            errs.append(f"{key} = {v!r} must be a finite number")
        elif key in POSITIVE and v <= 0:
            errs.append(f"{key} = {v!r} must be positive")
        elif key in NON_NEGATIVE and v < 0:
            errs.append(f"{key} = {v!r} must not be negative")
        else:
            ok[key] = float(v)
    if "rotor_thrust_min" in ok and "rotor_thrust_max" in ok:
        lo, hi = ok["rotor_thrust_min"], ok["rotor_thrust_max"]
        if hi <= lo:
            errs.append(f"rotor_thrust_max = {hi!r} must exceed rotor_thrust_min = {lo!r}")
        elif "mass" in ok and 4 * hi <= ok["mass"] * G:
            errs.append(
                f"rotor_thrust_max = {hi!r} N: four rotors give {4 * hi:g} N, not more than the weight "
                f"{ok['mass'] * G:g} N of mass = {ok['mass']!r} kg (g = {G}), so the vehicle cannot hover"
            )
    if all(k in ok for k in ("Ix", "Iy", "Iz")):
        for a, b, c in (("Ix", "Iy", "Iz"), ("Iy", "Iz", "Ix"), ("Iz", "Ix", "Iy")):
            if ok[a] + ok[b] < ok[c]:
                errs.append(
                    f"{a} + {b} = {ok[a] + ok[b]:g} is less than {c} = {ok[c]:g} kg m^2: no rigid body has "
                    "these principal moments of inertia"
                )
    if "source" in d:
        src = d["source"]
        if not isinstance(src, dict):
            errs.append("source must be an object: a citation per field")
        else:
            for key in FIELDS:
                if not isinstance(src.get(key), str) or not src[key].strip():
                    errs.append(f"source.{key} is missing: every field cites where its value comes from")
    if "rotors" in d:
        errs += _rotor_problems(d["rotors"], d.get("frame"), ok.get("arm_length"))
    for key in ("extra", "derived"):
        if key in d and not isinstance(d[key], dict):
            errs.append(f"{key} must be an object")
    return errs


def _rotor_problems(rotors: Any, frame: Any, arm: float | None) -> list[str]:
    if not isinstance(rotors, list) or len(rotors) != 4 or not all(isinstance(r, dict) for r in rotors):
        return ["rotors must list four rotors {id, x, y, spin, yaw_sign}"]
    errs = []
    for i, r in enumerate(rotors, start=1):
        where = f"rotors[{i - 1}]"
        if r.get("id") != i:
            errs.append(f"{where}.id = {r.get('id')!r} must be {i} (rotors are listed in the plant's order)")
        if r.get("spin") not in ("cw", "ccw"):
            errs.append(f"{where}.spin = {r.get('spin')!r} must be cw or ccw")
        if r.get("yaw_sign") not in (1, -1):
            errs.append(f"{where}.yaw_sign = {r.get('yaw_sign')!r} must be 1 or -1")
        x, y = r.get("x"), r.get("y")
        if not (_number(x) and _number(y) and math.isfinite(x) and math.isfinite(y)):
            errs.append(f"{where}: x = {x!r}, y = {y!r} must be finite numbers (m)")
        elif frame in ROTOR_DIRECTIONS and arm is not None:
            dx, dy = ROTOR_DIRECTIONS[frame][i - 1]
            off = math.hypot(x - arm * dx, y - arm * dy)
            if off > ROTOR_TOLERANCE * arm:
                errs.append(
                    f"{where} at ({x:g}, {y:g}) m is not rotor {i} of the {frame} frame at arm_length = {arm:g} m "
                    f"(expected ({arm * dx:.4g}, {arm * dy:.4g}) m)"
                )
    return errs


def load(name_or_path: str) -> Vehicle:
    """A vehicle by name (``x500``: ``vehicles/x500.json``) or by the path of a JSON file;
    VehicleError, one line per problem, for an unknown name or an invalid file."""
    try:
        path, _, d = read_data_file(name_or_path, VEHICLE_DIR, "vehicle", names())
    except ScenarioError as e:
        raise VehicleError(str(e)) from None
    stem = os.path.splitext(os.path.basename(path))[0]
    errs = problems(d, stem)
    if errs:
        where = os.path.basename(path)
        raise VehicleError("\n".join(f"{where}: {e}" for e in errs))
    return Vehicle(
        name=d["name"],
        title=d["title"],
        fields={k: d[k] for k in FIELDS},
        source=dict(d["source"]),
        path=os.path.abspath(path),
    )


def apply(scenario: Scenario, vehicle: Vehicle | None) -> Scenario:
    """The scenario flown with the vehicle: a new Scenario (the original is not changed) with the
    vehicle's parameters over the scenario's own, general and per-algorithm (module docstring);
    ``vehicle`` names it."""
    if vehicle is None:
        return scenario
    return overlaid(scenario, vehicle.parameters(), vehicle=vehicle.name)
