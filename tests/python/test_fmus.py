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
