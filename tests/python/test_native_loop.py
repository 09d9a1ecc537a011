"""The master's native stepping loop (crate cosim_loop, ``quadsim.master.run_steps_native``)
against its Python loop (``quadsim.master.run_steps``): the same six FMI calls per step, so the
same flight bit for bit in every coupling, and the same failed step and message when an FMU call
fails mid-flight."""

from __future__ import annotations

import pytest

from quadsim import master as M
from quadsim import runner
from quadsim import scenarios as S


@pytest.fixture(scope="module")
def sim(controller_fmu, plant_fmu):
    s = M.CoSimulation(controller_fmu, plant_fmu)
    yield s
    s.close()


def both(monkeypatch, sim, *args, **kw):
    out = []
    for mode in ("1", "0"):
        monkeypatch.setenv("QUADSIM_NATIVE_LOOP", mode)
        out.append(sim.run(*args, **kw))
    return out


def test_the_native_loop_is_built_and_used(monkeypatch):
    monkeypatch.setenv("QUADSIM_NATIVE_LOOP", "1")
    assert M.native_loop() is not None, f"{M.NATIVE_LOOP_PATH} is missing: scripts/build-fmus builds it"
    monkeypatch.setenv("QUADSIM_NATIVE_LOOP", "0")
    assert M.native_loop() is None


@pytest.mark.parametrize("coupling", M.COUPLINGS)
@pytest.mark.parametrize("scenario, algorithm", [("case2", "eso_rbf"), ("experiment", "adfoc")])
def test_native_and_python_loops_fly_the_same_flight(monkeypatch, sim, coupling, scenario, algorithm):
    sc = S.load(scenario)
    cp, pp = sc.parameters(algorithm, 5)
    a, b = both(
        monkeypatch,
        sim,
        2.0,
        0.001,
        controller_params=cp,
        plant_params={**pp, "disturbance_onset": 0.5},
        record_plant=runner.RECORD["plant"],
        record_controller=runner.RECORD["controller"],
        coupling=coupling,
    )
    assert a.error is None and b.error is None
    assert a.time.tobytes() == b.time.tobytes()
    assert sorted(a.series) == sorted(b.series)
    for name in a.series:
        assert a.series[name].tobytes() == b.series[name].tobytes(), name


def test_a_failed_step_is_reported_the_same(monkeypatch, sim):
    """smc started at a roll rate that rolls the vehicle past 90 degrees: the plant's fmi2DoStep
    fails after some steps, in both loops at the same step with the same message."""
    sc = S.load("case1")
    cp, pp = sc.parameters("smc", 1)
    a, b = both(monkeypatch, sim, 1.0, 0.001, controller_params=cp, plant_params={**pp, "phi_dot0": 200.0})
    assert a.error is not None and b.error is not None
    assert (a.error.unit, a.error.function, a.error.time) == (b.error.unit, b.error.function, b.error.time)
    assert a.error.messages == b.error.messages
    assert len(a.time) == len(b.time) > 1
    for name in a.series:
        assert a.series[name].tobytes() == b.series[name].tobytes(), name
