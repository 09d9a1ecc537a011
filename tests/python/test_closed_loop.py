"""The packaged controller and plant FMUs flying the paper's cases through fmpy (our master), with
the paper's configuration (the parameter set ``paper``: the controller's preset values)."""

import numpy as np
import pytest

from quadsim import modeldesc
from quadsim import parameter_sets as PS
from quadsim.master import CoSimulation

PAPER = PS.load("paper").controller

ALGORITHMS = modeldesc.algorithm_names()  # the controller FMU's, in its order
CASES = {
    # trajectory, payload signals, onset of the paper's disturbances (s)
    "case1": ("case1", "paper_case1", 20.0),
    "case2": ("case2", "paper_case2", 25.0),
}


@pytest.fixture(scope="module")
def sim(controller_fmu, plant_fmu):
    with CoSimulation(controller_fmu, plant_fmu, instance_suffix="-closed-loop") as s:
        yield s


def fly(sim, algorithm, case, duration=60.0):
    traj, payload, onset = CASES[case]
    r = sim.run(
        duration,
        1e-3,
        controller_params={**PAPER, "algorithm": algorithm, "trajectory": traj},
        plant_params={"payload_model": payload, "wind_model": "paper_white_noise", "disturbance_onset": onset},
        record_plant=["x_true", "y_true", "z_true"],
        record_controller=["x_d", "y_d", "z_d"],
    )
    assert r.error is None, str(r.error)
    err = np.stack([r["x_true"] - r["x_d"], r["y_true"] - r["y_d"], r["z_true"] - r["z_d"]])
    return r.time, err


def test_case2_stays_within_half_a_metre_after_5_s(sim) -> None:
    # A sanity bound for the paper's method (not the paper's numbers).
    t, err = fly(sim, "eso_rbf", "case2")
    assert t[-1] == pytest.approx(60.0)
    assert np.all(np.isfinite(err))
    assert np.max(np.abs(err[:, t > 5.0])) < 0.5


@pytest.mark.parametrize("algorithm", ALGORITHMS)
@pytest.mark.parametrize("case", sorted(CASES))
def test_every_algorithm_flies_the_papers_cases_with_bounded_error(sim, algorithm, case) -> None:
    t, err = fly(sim, algorithm, case)
    assert np.all(np.isfinite(err))
    # Case 2 starts 5 m off the helix (errata 11): judge after the initial transient. The
    # paper's method within 0.5 m and 0.25 m RMSE after the onset; every law within 1 m (half
    # the 2 m at which the tools call a flight lost) and 0.5 m RMSE. (pid, the paper-class PID
    # without a disturbance estimate, measures 0.74 m and 0.28 m: wind over its kp.)
    paper = algorithm == "eso_rbf"
    assert np.max(np.abs(err[:, t > 5.0])) < (0.5 if paper else 1.0)
    rmse_after = np.sqrt(np.mean(err[:, t > CASES[case][2]] ** 2, axis=1))
    assert np.all(rmse_after < (0.25 if paper else 0.5)), rmse_after
