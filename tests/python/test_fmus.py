"""The packaged FMUs as fmpy sees them: valid, and each simulates on its own."""

import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu


@pytest.mark.parametrize("which", ["controller_fmu", "plant_fmu"])
def test_validate_fmu_reports_no_problems(which, request):
    path = request.getfixturevalue(which)
    assert validate_fmu(path) == []


@pytest.mark.parametrize("which", ["controller_fmu", "plant_fmu"])
def test_archive_layout(which, request):
    path = request.getfixturevalue(which)
    md = fmpy.read_model_description(path)
    ident = md.coSimulation.modelIdentifier
    names = zipfile.ZipFile(path).namelist()
    assert names == sorted(names)
    assert set(names) == {
        "binaries/linux64/%s.so" % ident,
        "documentation/index.html",
        "modelDescription.xml",
    }


def test_plant_simulates_standalone_in_free_fall(plant_fmu):
    # All inputs 0: the plant falls freely, z = -g t^2 / 2.
    res = fmpy.simulate_fmu(plant_fmu, stop_time=1.0, step_size=1e-3, output=["z", "vz"])
    assert res["time"][-1] == pytest.approx(1.0)
    assert res["z"][-1] == pytest.approx(-0.5 * 9.8, rel=1e-9)
    assert res["vz"][-1] == pytest.approx(-9.8, rel=1e-9)


def test_plant_hovers_at_hover_thrust(plant_fmu):
    res = fmpy.simulate_fmu(
        plant_fmu, stop_time=2.0, step_size=1e-3, start_values={"u1": 1.2 * 9.8}, output=["z", "x"]
    )
    assert np.max(np.abs(res["z"])) < 1e-9
    assert np.max(np.abs(res["x"])) < 1e-12


def test_controller_simulates_standalone(controller_fmu):
    # No plant: the measured position stays at 0 while the built-in hover reference asks for
    # z = 1 m, so the controller commands more than hover thrust, within its limits.
    res = fmpy.simulate_fmu(
        controller_fmu,
        stop_time=0.5,
        step_size=1e-3,
        start_values={"trajectory": 4},
        output=["u1", "u2", "u3", "u4", "z_d"],
    )
    u1 = res["u1"]
    assert np.all(np.isfinite(u1))
    assert u1[-1] > 1.2 * 9.8
    assert np.all(res["z_d"] == 1.0)


@pytest.mark.parametrize(
    "models",
    [
        {"payload_model": "paper_case1", "disturbance_onset": 0.2},
        {"payload_model": "paper_case2", "disturbance_onset": 0.2, "disturbance_as_force": True},
        {"payload_model": "pendulum", "push_count": 3, "push_window": 0.5},
        {"wind_model": "paper_white_noise"},
        {"wind_model": "dryden"},
        {"wind_model": "constant"},
        {"rotor_model": "first_order"},
        {"measurement_noise": True},
    ],
    ids=lambda m: ",".join(f"{k}={v}" for k, v in m.items()),
)
def test_plant_runs_with_each_model_on(plant_fmu, models):
    md = fmpy.read_model_description(plant_fmu)
    start = {}
    for name, value in models.items():
        var = next(v for v in md.modelVariables if v.name == name)
        if var.type == "Enumeration":
            value = next(i.value for i in var.declaredType.items if i.name == value)
        start[name] = value
    start.update({"u1": 1.4 * 9.8, "z0": 1.0})
    res = fmpy.simulate_fmu(
        plant_fmu, stop_time=1.0, step_size=1e-3, start_values=start,
        output=["z", "z_true", "d_x", "d_z", "cable_tension", "u1_actual"],
    )
    for name in res.dtype.names:
        assert np.all(np.isfinite(res[name])), name
    assert res["time"][-1] == pytest.approx(1.0)
