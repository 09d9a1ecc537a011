"""A position-only external reference, as a new user connects it: the controller FMU with
trajectory = external, our plant FMU undisturbed, both driven by a plain fmpy loop (FMU2Slave,
no quadsim master), and only x_ref, y_ref, z_ref set, every step, to a circle of radius 2 m at
0.5 rad/s at z = 1 m. The plant starts at rest on the circle's first point.

Without the reference filter (reference_filter = none) the laws take the unconnected velocity
and acceleration inputs as 0 and brake against the motion: 1.29 m (eso_rbf) and 0.85 m (ladrc)
of maximum distance from the reference over 10-30 s. A lemniscate with 1.5 rad/s components,
flown on real rotors with sensor noise, holds every law's default to 0.05 m RMSE per axis.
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


def fly_external(
    controller_fmu: str,
    plant_fmu: str,
    algorithm: str,
    ref,
    enums: dict | None = None,
    realistic: bool = False,
) -> np.ndarray:
    """Flies the position-only reference ``ref(t) -> [x, y, z]`` from rest at ``ref(0)``; returns
    the plant's true position minus the reference, one row per step over 10-30 s. ``realistic``:
    the plant's first-order rotors (20 ms, 0-8 N) and sensor noise (seed 1)."""
    c, cv = _slave(controller_fmu, "controller-external")
    p, pv = _slave(plant_fmu, "plant-external")
    try:
        for name, item in {"algorithm": algorithm, "trajectory": "external", **(enums or {})}.items():
            c.setInteger([cv[name].valueReference], [_item(cv[name], item)])
        start = ref(0.0)
        p.setReal([pv[n].valueReference for n in ("x0", "y0", "z0")], start)
        if realistic:
            p.setInteger([pv["rotor_model"].valueReference], [_item(pv["rotor_model"], "first_order")])
            p.setBoolean([pv["measurement_noise"].valueReference], [True])
        vr_meas_p = [pv[n].valueReference for n in MEASURED]
        vr_meas_c = [cv[n].valueReference for n in MEASURED]
        vr_ref = [cv[n].valueReference for n in ("x_ref", "y_ref", "z_ref")]
        vr_u_c = [cv[n].valueReference for n in ("u1", "u2", "u3", "u4")]
        vr_u_p = [pv[n].valueReference for n in ("u1", "u2", "u3", "u4")]
        vr_true = [pv[n].valueReference for n in ("x_true", "y_true", "z_true")]
        c.setReal(vr_ref, start)
        for f in (c, p):
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            f.exitInitializationMode()
        n = int(round(DURATION / STEP))
        errors = []
        for k in range(n + 1):
            t = k * STEP
            if t >= 10.0 - 1e-9:
                errors.append(np.subtract(p.getReal(vr_true), ref(t)))
            if k == n:
                break
            c.setReal(vr_meas_c, p.getReal(vr_meas_p))
            c.setReal(vr_ref, ref(t))
            c.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            p.setReal(vr_u_p, c.getReal(vr_u_c))
            p.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        for f in (c, p):
            f.terminate()
        return np.array(errors)
    finally:
        for f in (c, p):
            f.freeInstance()


def circle(t: float) -> list[float]:
    return [RADIUS * math.cos(RATE * t), RADIUS * math.sin(RATE * t), HEIGHT]


def lemniscate(t: float) -> list[float]:
    """Gerono's lemniscate, 4 m wide, at 0.75 rad/s in x and 1.5 rad/s in y, with z moving at
    1.5 rad/s too: the fastest components the filter's defaults are held to."""
    return [2.0 * math.sin(0.75 * t), math.sin(1.5 * t), HEIGHT + 0.3 * math.sin(1.5 * t)]


def circle_error(controller_fmu: str, plant_fmu: str, algorithm: str, enums: dict | None = None) -> float:
    """Flies the position-only circle; returns the maximum distance (m) between the plant's true
    position and the reference over 10-30 s."""
    return float(np.linalg.norm(fly_external(controller_fmu, plant_fmu, algorithm, circle, enums), axis=1).max())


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


@pytest.mark.parametrize("algorithm", ["eso_rbf", "ladrc", "smc", "mftsmc", "adfoc", "pid"])
def test_position_only_lemniscate_at_speed_on_real_rotors(controller_fmu, plant_fmu, algorithm) -> None:
    # Every law at the FMU's defaults, real rotors and sensor noise: within 0.05 m RMSE per axis
    # (measured at the 30 rad/s default: eso_rbf's y 0.033 m the worst; at 10 rad/s 0.107 m).
    e = fly_external(controller_fmu, plant_fmu, algorithm, lemniscate, realistic=True)
    rmse = np.sqrt((e**2).mean(axis=0))
    assert np.all(rmse <= 0.05), f"{algorithm}: RMSE x, y, z = {rmse}"
