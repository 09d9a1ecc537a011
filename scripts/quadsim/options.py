"""What the subcommands (run, sweep, tune, compare, golden) share above the data layer: the
``--params`` and ``--vehicle`` options, a scenario loaded with them, the FMUs built when stale,
and the refusal of a flight that ends before its disturbance.
"""

from __future__ import annotations

import sys

from . import build
from . import parameter_sets as PS
from . import scenarios as S
from . import vehicles as V
from .common import UsageError


def built_fmus(fmi: int = 2) -> tuple[str, str] | None:
    """The controller and plant FMUs (of FMI version ``fmi``: build/fmu/ or build/fmu/fmi3/),
    built first when missing or older than the sources (:func:`quadsim.build.ensure_fmus`); on a
    build failure its message goes to stderr as ``quadsim: ...`` and the result is None (the
    command then exits with status 1)."""
    try:
        return build.ensure_fmus() if fmi == 2 else build.ensure_fmus(fmi=fmi)
    except build.BuildError as e:
        print(f"quadsim: {e}", file=sys.stderr)
        return None


def undisturbed_error(sc: S.Scenario, duration: float, option: str = "--allow-undisturbed") -> str:
    return (
        f"{sc.name}: the flight ends at {duration:g} s, at or before the disturbance onset at {sc.onset:g} s, so no "
        f"disturbance would act (and nothing after the onset could be measured or compared with the paper); "
        f"give a --duration above {sc.onset:g}, an --onset below {duration:g}, or {option}"
    )


def load_scenario(name: str, params: str | None, vehicle: str | None = None) -> S.Scenario:
    """The scenario with the vehicle ``--vehicle`` and then the controller configuration: the
    parameter set ``--params`` (or ``default``, the FMU's own start values) or, without it, the
    one the scenario names (quadsim.vehicles: the precedence); UsageError if any is bad."""
    try:
        sc = S.load_file(name)
        if vehicle:
            sc = V.apply(sc, V.load(vehicle))
        return S.configure(sc, params)
    except S.ScenarioError as e:
        raise UsageError(str(e)) from None


def add_params_option(p) -> None:
    p.add_argument(
        "--params",
        metavar="NAME|FILE|default",
        help="the controller configuration instead of the one the scenario names (case1-3: paper; the others: "
        f"default): a parameter set ({', '.join(PS.names())}, or a .json file of the same shape, "
        "scripts/quadsim/parameter_sets/) on top of the scenario's parameters (before --set), or default for the "
        "FMU's own start values",
    )


def add_vehicle_option(p) -> None:
    p.add_argument(
        "--vehicle",
        metavar="NAME|FILE",
        help="fly a vehicle: its mass, arm, inertias, frame, rotor limits, motor lag, yaw coefficient and "
        "drag replace the scenario's values of those parameters; --params and --set still apply on top "
        f"(scenario < vehicle < --params < --set): {', '.join(V.names())}, or a .json file (vehicles/, "
        "schema quadrotor-vehicle/1; the controller's limits and gains stay as they are)",
    )
