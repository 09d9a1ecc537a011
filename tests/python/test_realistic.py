"""The realistic scenarios (the paper's Cases 1-3 with first-order rotors and the flight test's
sensor noise, and Case 1 with a rotor fault), the effort metrics, and the plant's rotor fault
through fmpy."""

import math

import numpy as np
import pytest

from quadsim import metrics, modeldesc, runner, scenarios
from quadsim.master import CoSimulation, Result

REALISTIC = {
    "case1_realistic": "case1",
    "case2_realistic": "case2",
    "case3_realistic": "case3",
    "case1_rotor_fault": "case1",
}
ROTORS = {"rotor_model": "first_order", "motor_time_constant": 0.02, "rotor_thrust_min": 0.0, "rotor_thrust_max": 8.0}
NOISE_KEYS = ("measurement_noise", "position_noise_std", "attitude_noise_std", "rate_noise_std")
FAULT = {"fault_rotor": 1, "fault_efficiency": 0.7, "fault_onset": 30.0}
RECORD_PLANT = runner.RECORD["plant"]
RECORD_CONTROLLER = runner.RECORD["controller"]


@pytest.mark.parametrize("name", sorted(REALISTIC))
def test_realistic_scenario_is_the_ideal_one_with_rotors_and_noise(name) -> None:
    sc = scenarios.load_file(name)
    ideal = scenarios.load_file(REALISTIC[name])
    experiment = scenarios.load_file("experiment")
    assert sc.ideal == ideal.name
    # The paper's cases are judged with the paper's configuration, their realistic variants with
    # the FMU's own defaults, which stand for real flight.
    assert (ideal.configuration, sc.configuration) == ("paper", "default")
    assert sc.paper == {} and sc.metric == "rmse"
    for key in ("duration", "step", "seed", "onset", "controller", "paper_algorithms"):
        assert getattr(sc, key) == getattr(ideal, key), key
    expected = dict(ideal.plant, **ROTORS, **{k: experiment.plant[k] for k in NOISE_KEYS})
    if name == "case1_rotor_fault":
        expected.update(FAULT)
    assert sc.plant == expected
    assert sc.plant["measurement_noise"] is True
    # nothing per algorithm: the controller's choices are the configuration's
    assert sc.algorithm_params == experiment.algorithm_params == {}
    for topic in ("realistic", "rotors", "measurement_noise", "configuration"):
        assert len(sc.choices.get(topic, "")) > 40, topic
    if name == "case1_rotor_fault":
        assert "30 s" in sc.choices["fault"] and "70 %" in sc.choices["fault"]
    assert name in scenarios.ordered_names()


@pytest.fixture(scope="module")
def sim(controller_fmu, plant_fmu):
    s = CoSimulation(controller_fmu, plant_fmu)
    yield s
    s.close()


@pytest.mark.parametrize("algorithm", modeldesc.algorithm_names())
def test_three_seconds_of_case1_realistic_do_not_lose_the_vehicle(sim, controller_fmu, algorithm) -> None:
    sc = scenarios.load("case1_realistic")
    cp, pp = sc.parameters(algorithm)
    pp["disturbance_onset"] = 1.0
    r = sim.run(3.0, sc.step, cp, pp, record_plant=RECORD_PLANT, record_controller=RECORD_CONTROLLER)
    assert r.error is None, r.error
    worst = max(float(np.max(np.abs(r[f"{a}_true"] - r[f"{a}_d"]))) for a in "xyz")
    assert math.isfinite(worst) and worst < metrics.LOST_THRESHOLD, worst
    f = np.stack([r[f"rotor_thrust_{i}"] for i in range(1, 5)])
    assert np.all((f >= 0.0) & (f <= 8.0))  # first-order rotors: achieved within the limits
    assert np.all(np.isin(r["rotors_at_limit"], [0.0, 1.0, 2.0, 3.0, 4.0]))
    limits = runner.controller_limits(modeldesc.model_description(controller_fmu), cp)
    # Derived by the FMU from the vehicle (0: derived), and reported after initialisation.
    assert limits["max_tilt"] == 0.0
    assert r.in_use["max_tilt"] == pytest.approx(math.pi / 4)
    assert r.in_use["g_hat_min"] == pytest.approx(0.5 / 1.2) and r.in_use["u1_max"] == 32.0
    assert r.in_use["position_time_scale"] == 1.0  # 20 ms rotors: the attitude loop the gains were tuned behind
    m = metrics.compute(r, algorithm, 3.0, sc.step, 1.0, limits)
    for key in metrics.EFFORT_KEYS:
        assert key in m
        if key != "g_hat_on_bound_fraction" or algorithm == "eso_rbf":
            assert m[key] is not None and math.isfinite(m[key]) and m[key] >= 0.0, key
    assert (m["g_hat_on_bound_fraction"] is None) == (algorithm != "eso_rbf")
    for key in ("rotor_saturation_fraction", "tilt_limit_fraction", "tilt_near_limit_fraction"):
        assert 0.0 <= m[key] <= 1.0


def _synthetic(n: int = 1001, h: float = 1e-3) -> Result:
    t = np.arange(n) * h
    z = np.zeros(n)
    series = {
        "u1": 10.0 + 2.5 * t,  # a thrust ramp of 2.5 N/s
        "phi_d": 0.2 * t,  # roll command at 0.2 rad/s, no pitch: the tilt is phi_d
        "theta_d": z.copy(),
        "rotors_at_limit": np.where(np.arange(n) % 4 == 0, 2.0, 0.0),
        "g_hat_x": np.full(n, 1.0),
        "g_hat_y": np.full(n, 1.0),
        "g_hat_z": np.full(n, 1.0),
    }
    for a in "xyz":
        series[f"{a}_true"] = z.copy()
        series[f"{a}_d"] = z.copy()
        series[f"d_{a}"] = z.copy()
        series[f"d_hat_{a}"] = z.copy()
    return Result(time=t, series=series, wall_seconds=1.0)


def test_effort_metrics_of_a_known_signal() -> None:
    r = _synthetic()
    n = len(r.time) - 1  # the samples t_k < duration = 1 s
    r.series["g_hat_y"][10:20] = 0.5  # on g_hat_min for 10 samples
    r.series["g_hat_z"][15:25] = 2.0 * (1 + 1e-13)  # on g_hat_max (within 1e-12) for 10, 5 shared
    r.series["g_hat_x"][30] = 2.0 * (1 - 1e-9)  # near but not on the bound
    limits = {"max_tilt": 0.15, "g_hat_min": 0.5, "g_hat_max": 2.0}
    e = metrics.effort(r, "eso_rbf", 1.0, 1e-3, limits)
    assert e["thrust_rate_rms"] == pytest.approx(2.5, rel=1e-9)
    assert e["tilt_rate_rms"] == pytest.approx(0.2, rel=1e-9)
    # tilt = 0.2 t >= 0.15 - 1e-9 from t = 0.75 s: samples 750 .. 999
    assert e["tilt_limit_fraction"] == pytest.approx(250 / n)
    assert e["tilt_near_limit_fraction"] == pytest.approx(300 / n)  # from 0.70 s
    # rows 1..n (the end of each step): every 4th row has two rotors at a limit
    assert e["rotor_saturation_fraction"] == pytest.approx(sum(1 for k in range(1, n + 1) if k % 4 == 0) / n)
    assert e["g_hat_on_bound_fraction"] == pytest.approx(15 / n)
    # other algorithms have no G-hat bound; missing signals give None, not an error
    assert metrics.effort(r, "ladrc", 1.0, 1e-3, limits)["g_hat_on_bound_fraction"] is None
    del r.series["rotors_at_limit"]
    e = metrics.effort(r, "eso_rbf", 1.0, 1e-3, None)
    assert e["rotor_saturation_fraction"] is None and e["tilt_limit_fraction"] is None
    assert e["thrust_rate_rms"] == pytest.approx(2.5, rel=1e-9)
    # the tilt is the thrust vector's angle from the vertical, whatever the axis
    assert metrics.commanded_tilt(np.array([0.0]), np.array([0.3]))[0] == pytest.approx(0.3)
    tilt = metrics.commanded_tilt(np.array([0.3]), np.array([0.4]))[0]
    assert tilt == pytest.approx(math.acos(math.cos(0.3) * math.cos(0.4)))
    assert metrics.commanded_tilt(np.array([1e-12]), np.array([0.0]))[0] == pytest.approx(1e-12, rel=1e-6)


def test_effort_metrics_do_not_change_the_tracking_metrics() -> None:
    r = _synthetic()
    full = metrics.compute(r, "eso_rbf", 1.0, 1e-3, 0.5, {"max_tilt": 0.6, "g_hat_min": 0.5, "g_hat_max": 2.0})
    bare = metrics.compute(r, "eso_rbf", 1.0, 1e-3, 0.5)
    for key in set(full) - set(metrics.EFFORT_KEYS) - {"wall_seconds", "real_time_factor"}:
        assert full[key] == bare[key], key


def test_the_rotor_fault_through_fmpy(sim) -> None:
    """Rotor 1 at 70 % from 0.2 s: the flight is bit-identical to the fault-free one up to the
    onset; at the onset rotor 1's thrust is exactly 0.7 times the fault-free one (the motor
    state is continuous, the efficiency switches on the solver grid)."""
    sc = scenarios.load("case1_rotor_fault")
    cp, pp = sc.parameters("eso_rbf")
    pp["fault_onset"] = 0.2
    runs = {}
    for label, rotor in (("fault", 1), ("none", 0)):
        runs[label] = sim.run(
            0.4, 1e-3, cp, dict(pp, fault_rotor=rotor), record_plant=RECORD_PLANT, record_controller=RECORD_CONTROLLER
        )
        assert runs[label].error is None
    a, b = runs["fault"], runs["none"]
    k = int(np.argmin(np.abs(a.time - 0.2)))
    assert a.time[k] == pytest.approx(0.2, abs=1e-12)
    for name in RECORD_PLANT + RECORD_CONTROLLER:
        assert np.array_equal(a[name][:k], b[name][:k]), name
    assert a["rotor_thrust_1"][k] == 0.7 * b["rotor_thrust_1"][k]
    for i in (2, 3, 4):
        assert a[f"rotor_thrust_{i}"][k] == b[f"rotor_thrust_{i}"][k]
    assert a["u1_actual"][k] < b["u1_actual"][k]
    assert not np.array_equal(a["z_true"][k + 5 :], b["z_true"][k + 5 :])


def _with_error_x(e: np.ndarray) -> Result:
    r = _synthetic(len(e))
    r.series["x_true"] = e.copy()
    return r


def test_lost_is_an_error_that_does_not_come_back_and_an_excursion_one_that_does() -> None:
    """10 s flights (1 ms samples, onset 2 s; the last tenth is t >= 9 s): the rule of
    metrics.LOST_THRESHOLD on the error's RMS over the last tenth, and the excursions after the
    onset, with the window's edges on both sides."""
    t = np.arange(10001) * 1e-3

    def verdict(e: np.ndarray) -> tuple[bool, bool]:
        m = metrics.compute(_with_error_x(e), "ladrc", 10.0, 1e-3, 2.0)
        return m["lost"], m["excursion"]

    calm = 0.1 * np.sin(t)
    assert verdict(calm) == (False, False)
    # a gust: 2.5 m for 0.5 s at t = 9.2 s, inside the last tenth, then back -> an excursion
    gust = np.where((t >= 9.2) & (t < 9.7), 2.5, 0.0) + calm
    assert verdict(gust) == (False, True)
    # the same gust at 5 s: the same verdict (a peak rule on the last tenth told them apart)
    assert verdict(np.where((t >= 5.0) & (t < 5.5), 2.5, 0.0) + calm) == (False, True)
    # drifting off and staying off: RMS 2.5 m over the last second -> lost
    assert verdict(np.where(t >= 8.0, 2.5, 0.0)) == (True, True)
    # an oscillation of +-3 m at the end (RMS 2.12 m) is lost too, though it passes through 0
    assert verdict(np.where(t >= 8.0, 3.0 * np.sin(40 * t), 0.0)) == (True, True)
    # 1.9 m RMS is not lost, just above the threshold is
    assert verdict(np.where(t >= 9.0, 1.9, 0.0)) == (False, False)
    assert verdict(np.where(t >= 9.0, 2.0 + 1e-9, 0.0)) == (True, True)
    # a 5 m start that converges before the onset (Case 2) is neither
    assert verdict(5.0 * np.exp(-3.0 * t)) == (False, False)
    # non-finite is lost
    assert verdict(np.where(t >= 9.99, np.nan, 0.0)) == (True, True)
    # a flight that ends before the onset has no excursion window
    short = metrics.compute(_with_error_x(np.full(1001, 2.5)), "ladrc", 1.0, 1e-3, 2.0)
    assert short["lost"] and short["excursion"]
    short = metrics.compute(_with_error_x(np.where(np.arange(1001) < 500, 2.5, 0.0)), "ladrc", 1.0, 1e-3, 2.0)
    assert (short["lost"], short["excursion"]) == (False, False)
