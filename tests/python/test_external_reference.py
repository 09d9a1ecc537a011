"""A position-only external reference, as a new user connects it: the controller FMU with
trajectory = external, our plant FMU undisturbed, both driven by a plain fmpy loop (FMU2Slave,
no quadsim master), and only x_ref, y_ref, z_ref set, every step, to a circle of radius 2 m at
0.5 rad/s at z = 1 m. The plant starts at rest on the circle's first point.

Measured (issue 16), maximum distance from the reference over 10-30 s:
before the reference filter 1.29 m (eso_rbf) and 0.85 m (ladrc) -- the laws took the
unconnected velocity and acceleration inputs as 0 and braked against the motion; with the
defaults that trajectory = external now gets (reference_filter = third_order, bandwidth
10 rad/s) 0.019 m and 0.024 m. reference_filter = none is the old behaviour.
"""

import math

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import FMU2Slave

RADIUS, RATE, HEIGHT = 2.0, 0.5, 1.0
STEP, DURATION = 1e-3, 30.0
MEASURED = ["x", "y", "z", "phi", "theta", "psi", "phi_dot", "theta_dot", "psi_dot"]


def _slave(path: str, name: str) -> tuple[FMU2Slave, dict]:
    md = fmpy.read_model_description(path)
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=fmpy.extract(path),
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName=name,
    )
    fmu.instantiate()
    return fmu, {v.name: v for v in md.modelVariables}


def _item(var, name: str) -> int:
    return next(int(i.value) for i in var.declaredType.items if i.name == name)


def circle_error(controller_fmu: str, plant_fmu: str, algorithm: str, enums: dict | None = None) -> float:
    """Flies the position-only circle; returns the maximum distance (m) between the plant's true
    position and the reference over 10-30 s."""
    c, cv = _slave(controller_fmu, "controller-circle")
    p, pv = _slave(plant_fmu, "plant-circle")
    try:
        for name, item in {"algorithm": algorithm, "trajectory": "external", **(enums or {})}.items():
            c.setInteger([cv[name].valueReference], [_item(cv[name], item)])
        p.setReal([pv["x0"].valueReference, pv["z0"].valueReference], [RADIUS, HEIGHT])
        vr_meas_p = [pv[n].valueReference for n in MEASURED]
        vr_meas_c = [cv[n].valueReference for n in MEASURED]
        vr_ref = [cv[n].valueReference for n in ("x_ref", "y_ref", "z_ref")]
        vr_u_c = [cv[n].valueReference for n in ("u1", "u2", "u3", "u4")]
        vr_u_p = [pv[n].valueReference for n in ("u1", "u2", "u3", "u4")]
        vr_true = [pv[n].valueReference for n in ("x_true", "y_true", "z_true")]

        def ref(t: float) -> list[float]:
            return [RADIUS * math.cos(RATE * t), RADIUS * math.sin(RATE * t), HEIGHT]

        c.setReal(vr_ref, ref(0.0))
        for f in (c, p):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
        n = int(round(DURATION / STEP))
        worst = 0.0
        for k in range(n + 1):
            t = k * STEP
            if t >= 10.0 - 1e-9:
                worst = max(worst, math.dist(p.getReal(vr_true), ref(t)))
            if k == n:
                break
            c.setReal(vr_meas_c, p.getReal(vr_meas_p))
            c.setReal(vr_ref, ref(t))
            c.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            p.setReal(vr_u_p, c.getReal(vr_u_c))
            p.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        for f in (c, p):
            f.terminate()
        return worst
    finally:
        for f in (c, p):
            f.freeInstance()


@pytest.mark.parametrize("algorithm", ["eso_rbf", "ladrc"])
def test_position_only_circle_is_tracked_within_a_decimetre_at_the_defaults(
    controller_fmu, plant_fmu, algorithm
) -> None:
    err = circle_error(controller_fmu, plant_fmu, algorithm)
    assert np.isfinite(err)
    assert err <= 0.1, f"{algorithm}: {err:.4f} m"


@pytest.mark.parametrize("algorithm", ["eso_rbf", "ladrc"])
def test_without_the_filter_positions_alone_lag_by_most_of_a_metre(controller_fmu, plant_fmu, algorithm) -> None:
    # The behaviour before the filter, still what reference_filter = none gives: the laws take
    # the unconnected velocity and acceleration as 0.
    err = circle_error(controller_fmu, plant_fmu, algorithm, {"reference_filter": "none"})
    assert err > 0.5, f"{algorithm}: {err:.4f} m"
