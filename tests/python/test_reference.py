"""The FMUs, coupled by the co-simulation master, against the independent Python reference
implementation (reference_impl.py) of the same closed loop: the paper's plant and its eso_rbf
law flying Case 2.

Tolerance. Both sides compute the same arithmetic with the same libm, but not in the same order
(nalgebra's Pade exponential vs a Taylor one for the ESO and filter maps, an LU solve vs the
closed form for Xi, u1/m vs u1*(1/m), hypot vs sqrt, ...): every sample each side injects
differences of about one ulp, which the closed loop carries on. The loop does not amplify them:
an initial offset of the plant's x moves x by at most 1.0x, theta by 1.3x and u3 by 140 N per
metre over the flight (`test_the_loop_does_not_amplify_small_differences` measures it). One ulp
of a 5 m position per sample over 4000 samples is at most 4000 * 8.9e-16 m * 1.3 = 5e-12 m; the
observed differences are about 3e-12 m. The tolerances below (1e-9 m, 1e-9 rad, 1e-7 rad/s,
1e-7 N for u1, 1e-6 N for u2 and u3) leave a factor of ~100-300 for other machines and library
versions, while any difference in what is computed shows up far above them: the same reference
with the ESO discretised by forward Euler instead of the exact zero-order hold is off by
millimetres (`test_a_different_discretisation_is_detected`).

The Case 2 disturbances start at 25 s in the paper; to keep the test short the disturbed
scenario starts them at 1 s (the payload signals are the paper's functions of absolute time, the
white-noise wind is the plant's seeded counter-based sequence, reproduced exactly by the
reference).
"""

from typing import Any

import numpy as np
import pytest

import reference_impl as ref
from quadsim import parameter_sets as PS
from quadsim.master import CoSimulation

DURATION = 4.0
ONSET = 1.0

TOLERANCE = {
    "x": 1e-9,
    "y": 1e-9,
    "z": 1e-9,
    "phi": 1e-9,
    "theta": 1e-9,
    "psi": 1e-9,
    "phi_dot": 1e-7,
    "theta_dot": 1e-7,
    "psi_dot": 1e-7,
    "u1": 1e-7,
    "u2": 1e-6,
    "u3": 1e-6,
    "u4": 1e-6,
}

SCENARIOS: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "undisturbed": ({}, dict(payload=False, wind=False)),
    "payload+wind": (
        {"payload_model": "paper_case2", "wind_model": "paper_white_noise", "disturbance_onset": ONSET},
        dict(payload=True, wind=True, onset=ONSET),
    ),
}


@pytest.fixture(scope="module")
def fmu_runs(controller_fmu, plant_fmu):
    out = {}
    with CoSimulation(controller_fmu, plant_fmu) as sim:
        for name, (plant_params, _) in SCENARIOS.items():
            res = sim.run(
                DURATION,
                1e-3,
                controller_params={**PS.load("paper").controller, "algorithm": "eso_rbf", "trajectory": "case2"},
                plant_params=plant_params,
                record_plant=["wind_acc_x", "wind_acc_y", "wind_acc_z", "wind_x", "wind_y", "wind_z"],
            )
            assert res.error is None, res.error
            out[name] = res
    return out


@pytest.fixture(scope="module")
def reference_runs():
    return {name: ref.fly(DURATION, **kw) for name, (_, kw) in SCENARIOS.items()}


def deviations(fmu, reference):
    return {n: float(np.max(np.abs(fmu[n][:-1] - reference[n][:-1]))) for n in TOLERANCE}


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_fmus_fly_the_reference_trajectory(scenario, fmu_runs, reference_runs) -> None:
    fmu, reference = fmu_runs[scenario], reference_runs[scenario]
    assert np.array_equal(fmu.time, reference["time"])
    dev = deviations(fmu, reference)
    print(
        f"\n{scenario}: max |FMU - reference| over {DURATION} s: " + ", ".join(f"{n} {v:.2e}" for n, v in dev.items())
    )
    # The flight is not trivial: the helix starts 5 m away, the vehicle tilts by more than
    # 0.4 rad and the thrust saturates at its 30 N limit.
    assert max(np.max(np.abs(reference["phi"])), np.max(np.abs(reference["theta"]))) > 0.4
    assert np.max(reference["u1"]) == pytest.approx(30.0)
    bad = {n: (v, TOLERANCE[n]) for n, v in dev.items() if not v <= TOLERANCE[n]}
    assert not bad, f"deviations above tolerance: {bad}"


def test_white_noise_wind_is_reproduced_exactly(fmu_runs) -> None:
    fmu = fmu_runs["payload+wind"]
    wind = ref.WhiteNoiseWind(seed=1, onset=ONSET)
    expected = np.array([wind.at(t) for t in fmu.time])
    got = np.column_stack([fmu["wind_acc_x"], fmu["wind_acc_y"], fmu["wind_acc_z"]])
    assert np.any(expected != 0.0) and np.all(np.abs(expected) <= 5.0)
    assert np.array_equal(got, expected)
    # An acceleration, not a velocity: the wind velocity outputs stay 0 with this model.
    assert not np.any([fmu["wind_x"], fmu["wind_y"], fmu["wind_z"]])


def test_the_loop_does_not_amplify_small_differences(reference_runs) -> None:
    delta = 1e-9
    x0 = np.zeros(12)
    x0[0] = delta
    base = reference_runs["undisturbed"]
    moved = ref.fly(DURATION, x0=x0)
    gain = {n: float(np.max(np.abs(moved[n] - base[n]))) / delta for n in ("x", "y", "z", "theta", "u1", "u3")}
    print("\nresponse to a 1e-9 m offset of x0, per metre: " + ", ".join(f"{n} {g:.3g}" for n, g in gain.items()))
    assert all(gain[n] < 2.0 for n in ("x", "y", "z", "theta"))
    assert gain["u1"] < 10.0 and gain["u3"] < 1000.0


def test_a_different_discretisation_is_detected(fmu_runs) -> None:
    fmu = fmu_runs["undisturbed"]
    euler = ref.fly(DURATION, discretisation="euler")
    dev = deviations(fmu, euler)
    print("\nforward-Euler ESO: max |FMU - reference| " + ", ".join(f"{n} {v:.2e}" for n, v in dev.items()))
    assert dev["x"] > 1e3 * TOLERANCE["x"] and dev["z"] > 1e3 * TOLERANCE["z"]
