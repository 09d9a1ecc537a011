"""Our two FMUs in other importers: libcosim (libcosimpy), ecos (ecospy) and a single
container FMU (fmu-manipulation-toolbox) flown in fmpy.simulate_fmu.

Every run flies a short Case 2 (controller ``trajectory = case2``; the plant undisturbed, or with
the paper's Case 2 payload disturbance from t = 0) for 5 s at 1 ms and compares the final true
position (plant outputs x_true, y_true, z_true) with our own fmpy master
(scripts/quadsim/master.py).

Tolerances, from the coupling order
-----------------------------------
Our master is Gauss-Seidel: at t_k the controller samples y(t_k) and its u_k drives the plant
over [t_k, t_k + h). libcosim's fixed-step algorithm and ecos's are Jacobi: every FMU steps
from the values exchanged at the previous communication point, so the plant runs on u_(k-1) and
the loop has one step (1 ms) more delay. We fly the same FMUs through a Jacobi loop of our own
(``jacobi_final_position``, fmpy, below), and measure:

- importer against our Jacobi loop: identical, to 1e-9 m (measured: 0.0; same binaries, same
  exchange schedule, so only the order of floating-point operations could differ, and it doesn't);
- our Jacobi loop against our Gauss-Seidel master: 3.9e-5 m on the default trajectory, 1.1e-4 m
  on Case 2, 2.3e-4 m on Case 2 disturbed: the one step of extra delay. The yardstick for one
  step of delay is the distance flown in one step, |v| h = 1.85 mm on the Case 2 helix
  (|v| = sqrt((5/3)^2 + 0.8^2) m/s); the feedback takes most of it out again.
- so importer against our master: within COUPLING_TOL = 1 mm, about half that yardstick and
  4 times the largest measured coupling difference. Our Jacobi loop must differ from our master
  by more than 1e-6 m (so the two checks tell the couplings apart) and by less than COUPLING_TOL.

The container runs its FMUs in sequence, controller first (Gauss-Seidel, like our master), and
must equal our master to 1e-9 m (measured: 0.0).

Enumerations
------------
libcosim and ecos ignore FMI 2.0 Enumeration variables (see scripts/interop/retype.py), so the
Enumeration parameters ``trajectory`` and ``payload_model`` cannot be set there. Case 2 is flown
with copies of our FMUs whose Enumerations are declared as Integer (same binaries, same value
references: the importer makes the very fmi2SetInteger call an Enumeration setter makes). The
FMUs as shipped are also flown, on their default trajectory (Case 1), and simulated standalone.

Logs
----
Both libraries log from C++ to the process's stdout/stderr; interop.capture collects it, and the
tests fail on any warning or error line except the filtered ones named in each test.
"""

from __future__ import annotations

import importlib
import os
import re
import shutil
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy import extract, instantiate_fmu, read_model_description
from fmpy.validation import validate_fmu

from interop.capture import captured_output
from interop.retype import enumerations_as_integers
from quadsim.master import fly
from quadsim.modeldesc import item_value

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "build" / "fmu"

DURATION = 5.0
STEP = 1e-3
N_STEPS = 5000
POSITION = ("x_true", "y_true", "z_true")

# Item values of the Enumeration parameters (importers without Enumerations set them as
# Integers), from the FMUs' model descriptions.
CASE2 = item_value(str(FMU_DIR / "QuadrotorController.fmu"), "trajectory", "case2")
PAPER_CASE2 = item_value(str(FMU_DIR / "QuadrotorPlant.fmu"), "payload_model", "paper_case2")

# name -> (controller parameters, plant parameters); "as_shipped" keeps every default (Case 1).
VARIANTS = {
    "case2": ({"trajectory": CASE2}, {}),
    "case2_disturbed": ({"trajectory": CASE2}, {"payload_model": PAPER_CASE2, "disturbance_onset": 0.0}),
    "as_shipped": ({}, {}),
    # Off the origin and tilted: the container must hand y(t_0) to the controller before its
    # first step, as our master does.
    "case2_offset_start": ({"trajectory": CASE2}, {"x0": 0.5, "z0": 0.3, "phi0": 0.1}),
}
CASE2_VARIANTS = ["case2", "case2_disturbed"]

SAME_COUPLING_TOL = 1e-9  # m: same coupling order, same binaries
COUPLING_TOL = 1e-3  # m: Jacobi (one step more loop delay) against our Gauss-Seidel master
COUPLING_VISIBLE = 1e-6  # m: below this, Jacobi and Gauss-Seidel could not be told apart

# A log line at warning level or above, in libcosim's ("[warning]", "[error]", "[fatal]") or
# ecos's spdlog format ("[warning]", "[error]", "[critical]").
PROBLEM = re.compile(r"\[(warn|warning|err|error|critical|fatal)\]", re.IGNORECASE)

# What each run measured, for the summary printed when the module is done (the README table).
MEASURED: dict[tuple[str, str], tuple[float, float | None, float]] = {}  # (vs master, vs Jacobi, wall)


def _import(module: str):
    """The importer's module; a test that needs it FAILS (never skips) if it cannot be loaded."""
    try:
        return importlib.import_module(module)
    except Exception as e:  # e.g. a missing shared library: OSError: libtbb.so.12: cannot open ...
        pytest.fail(
            f"cannot import {module} ({type(e).__name__}: {e}); it is installed by scripts/setup "
            "from requirements.txt (and its Debian packages)",
            pytrace=False,
        )


def problems(lines: list[str], spurious: tuple[str, ...] = ()) -> list[str]:
    """The log lines at warning level or above, or mentioning an error, except the lines that
    end with one of the ``spurious`` messages."""
    return [
        line
        for line in lines
        if (PROBLEM.search(line) or "error" in line.lower())
        and not any(line.rstrip().endswith(message) for message in spurious)
    ]


def distance(a, b) -> float:
    return float(np.linalg.norm(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)))


def enumeration_names(fmu: str) -> list[str]:
    return [v.name for v in read_model_description(fmu).modelVariables if v.type == "Enumeration"]


def connections(controller_fmu: str, plant_fmu: str) -> tuple[list[str], list[str]]:
    """By equal names, as in our master: (plant outputs -> controller inputs, controller outputs
    -> plant inputs)."""
    c = {v.name: v.causality for v in read_model_description(controller_fmu).modelVariables}
    p = {v.name: v.causality for v in read_model_description(plant_fmu).modelVariables}
    return (
        [n for n, k in p.items() if k == "output" and c.get(n) == "input"],
        [n for n, k in c.items() if k == "output" and p.get(n) == "input"],
    )


# --- references: our Gauss-Seidel master and a Jacobi loop of our own, both with fmpy -------------


def jacobi_final_position(controller_fmu, plant_fmu, controller_params, plant_params):
    """The two FMUs in Jacobi order, as libcosim and ecos step them: after initialization and
    after every step, all connections are exchanged at once; then both FMUs step from t_k."""
    units = []
    try:
        for path, params in ((controller_fmu, controller_params), (plant_fmu, plant_params)):
            md = read_model_description(path)
            unzipdir = extract(path)
            fmu = instantiate_fmu(unzipdir, md)
            units.append((md, unzipdir, fmu))
            vs = {v.name: v for v in md.modelVariables}
            for name, value in params.items():
                v = vs[name]
                if v.type == "Real":
                    fmu.setReal([v.valueReference], [float(value)])
                else:
                    fmu.setInteger([v.valueReference], [int(value)])
        (mc, _, c), (mp, _, p) = units
        for fmu in (c, p):
            fmu.setupExperiment(startTime=0.0, stopTime=N_STEPS * STEP)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
        vc = {v.name: v.valueReference for v in mc.modelVariables}
        vp = {v.name: v.valueReference for v in mp.modelVariables}
        to_c, to_p = connections(controller_fmu, plant_fmu)
        y_out, y_in = [vp[n] for n in to_c], [vc[n] for n in to_c]
        u_out, u_in = [vc[n] for n in to_p], [vp[n] for n in to_p]

        def exchange() -> None:
            y, u = p.getReal(y_out), c.getReal(u_out)
            c.setReal(y_in, y)
            p.setReal(u_in, u)

        exchange()
        for k in range(N_STEPS):
            c.doStep(k * STEP, STEP)
            p.doStep(k * STEP, STEP)
            exchange()
        return p.getReal([vp[n] for n in POSITION])
    finally:
        for _, unzipdir, fmu in units:
            try:
                fmu.terminate()
                fmu.freeInstance()
            except Exception:
                pass
            shutil.rmtree(unzipdir, ignore_errors=True)


@pytest.fixture(scope="module")
def references(controller_fmu, plant_fmu):
    """Per variant: (our master's final position, our Jacobi loop's final position)."""
    out = {}
    for name, (cp, pp) in VARIANTS.items():
        t0 = time.perf_counter()
        r = fly(
            controller_fmu,
            plant_fmu,
            DURATION,
            STEP,
            controller_params=cp,
            plant_params=pp,
            record_plant=list(POSITION),
        )
        wall = time.perf_counter() - t0
        assert r.error is None, str(r.error)
        assert r.time[-1] == pytest.approx(DURATION)
        gs = [r[n][-1] for n in POSITION]
        MEASURED[("our fmpy master (Gauss-Seidel)", name)] = (0.0, None, wall)
        t0 = time.perf_counter()
        jac = jacobi_final_position(controller_fmu, plant_fmu, cp, pp)
        MEASURED[("our fmpy Jacobi loop", name)] = (distance(jac, gs), 0.0, time.perf_counter() - t0)
        out[name] = (np.array(gs), np.array(jac))
    return out


@pytest.fixture(scope="module")
def retyped(tmp_path_factory, controller_fmu, plant_fmu):
    """(controller, plant): copies with their Enumerations declared as Integer."""
    d = tmp_path_factory.mktemp("retyped")
    c, p = str(d / "QuadrotorController.fmu"), str(d / "QuadrotorPlant.fmu")
    for src, dst in ((controller_fmu, c), (plant_fmu, p)):
        enums = [v.name for v in fmpy.read_model_description(src).modelVariables if v.type == "Enumeration"]
        assert enums, src
        assert sorted(enumerations_as_integers(src, dst)) == sorted(enums)
    return c, p


@pytest.fixture(autouse=True, scope="module")
def summary(pytestconfig):
    """Prints what was measured (the README's table) when the module's tests are done."""
    yield
    capture = pytestconfig.pluginmanager.getplugin("capturemanager")
    if not MEASURED or capture is None:
        return
    with capture.global_and_fixture_disabled():
        print("\ninterop: final position after 5 s at 1 ms, distance to our master and to our Jacobi loop; wall time")
        for (importer, variant), (to_master, to_jacobi, wall) in sorted(MEASURED.items()):
            jac = "" if to_jacobi is None else f"{to_jacobi:.2e} m"
            print(f"  {importer:36s} {variant:18s} {to_master:9.2e} m {jac:>10s} {wall:7.3f} s")


def test_references_tell_the_two_coupling_orders_apart(references) -> None:
    for name in CASE2_VARIANTS + ["as_shipped"]:
        gs, jac = references[name]
        d = distance(jac, gs)
        assert COUPLING_VISIBLE < d < COUPLING_TOL, (name, d)


def test_retyped_copies_are_valid_and_differ_only_in_the_declared_types(retyped, controller_fmu, plant_fmu) -> None:
    for original, copy in zip((controller_fmu, plant_fmu), retyped):
        assert validate_fmu(copy) == []
        a, b = read_model_description(original), read_model_description(copy)
        assert a.guid == b.guid
        assert [(v.name, v.valueReference, v.causality, v.start) for v in a.modelVariables] == [
            (v.name, v.valueReference, v.causality, v.start) for v in b.modelVariables
        ]
        assert {v.type for v in b.modelVariables} == {"Real", "Integer", "Boolean"}


# --- libcosim, through libcosimpy -----------------------------------------------------------------


def _raise_with_log(error: BaseException | None, log, importer: str) -> None:
    if error is not None:
        raise AssertionError(f"{importer}: {type(error).__name__}: {error}\n--- log ---\n{log.text}") from error


def libcosim_run(fmus: dict[str, str], connect: bool, initial: dict, read: dict, duration: float):
    """An execution of local slaves (instance name -> FMU), connected by equal names when
    ``connect`` (instances "controller" and "plant"); ``initial``: instance -> {variable: value};
    returns (instance -> values of the variables ``read[instance]``, log lines, wall time)."""
    _import("libcosimpy.CosimExecution")
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    OUTPUT, INPUT = CosimVariableCausality.OUTPUT.value, CosimVariableCausality.INPUT.value
    values, error, wall = {}, None, 0.0
    with captured_output() as log:
        try:
            t0 = time.perf_counter()
            log_output_level(CosimLogLevel.INFO)
            execution = CosimExecution.from_step_size(step_size=round(STEP * 1e9))  # in ns
            slaves, index, variables = [], {}, {}
            for name, path in fmus.items():
                slaves.append(CosimLocalSlave(fmu_path=path, instance_name=name))
                index[name] = execution.add_local_slave(local_slave=slaves[-1])
                assert index[name] >= 0, f"cannot add {path}"
                variables[name] = {v.name.decode(): v for v in execution.slave_variables(index[name])}
            if connect:
                for src, dst in (("plant", "controller"), ("controller", "plant")):
                    for n, v in variables[src].items():
                        w = variables[dst].get(n)
                        if v.causality == OUTPUT and w is not None and w.causality == INPUT:
                            rc = execution.connect_real_variables(index[src], v.reference, index[dst], w.reference)
                            assert rc == 0, f"cannot connect {src}.{n} -> {dst}.{n}"
            for name, params in initial.items():
                for n, value in params.items():
                    v = variables[name][n]
                    if v.type == CosimVariableType.REAL.value:
                        assert execution.real_initial_value(index[name], v.reference, float(value)), n
                    else:
                        assert execution.integer_initial_value(index[name], v.reference, int(value)), n
            observer = CosimObserver.create_last_value()
            assert execution.add_observer(observer=observer)
            assert execution.simulate_until(target_time=round(duration * 1e9)), "simulate_until failed"
            status = execution.status()
            assert status.current_time == round(duration * 1e9) and status.error_code == 0, status
            for name, names in read.items():
                values[name] = observer.last_real_values(index[name], [variables[name][n].reference for n in names])
            wall = time.perf_counter() - t0
            del observer, execution, slaves
        except Exception as e:
            error = e
    _raise_with_log(error, log, "libcosim")
    return values, log.lines(), wall


@pytest.mark.parametrize("variant", CASE2_VARIANTS)
def test_libcosim_flies_case2_like_our_jacobi_loop_and_within_tolerance_of_our_master(
    variant, retyped, references
) -> None:
    (c, p), (cp, pp) = retyped, VARIANTS[variant]
    values, log, wall = libcosim_run(
        {"controller": c, "plant": p}, True, {"controller": cp, "plant": pp}, {"plant": list(POSITION)}, DURATION
    )
    assert problems(log) == []
    gs, jac = references[variant]
    final = values["plant"]
    MEASURED[("libcosim (libcosimpy 0.0.6)", variant)] = (distance(final, gs), distance(final, jac), wall)
    assert distance(final, jac) <= SAME_COUPLING_TOL
    assert distance(final, gs) <= COUPLING_TOL


def libcosim_enumeration_warnings(fmu: str) -> tuple[str, ...]:
    # libcosim's own message, not a defect of our FMU: libcosim does not support FMI 2.0
    # Enumeration variables and says so for each one it skips (open-simulation-platform/libcosim#246;
    # ignoring them instead of failing is libcosim#252). Exactly these messages, one per
    # Enumeration variable of the FMU, are filtered.
    return tuple(
        f"FMI 2.0 Enumeration variable type not supported, variable with name {n} will be ignored"
        for n in enumeration_names(fmu)
    )


def test_libcosim_flies_the_fmus_as_shipped_on_their_default_trajectory(controller_fmu, plant_fmu, references) -> None:
    values, log, wall = libcosim_run(
        {"controller": controller_fmu, "plant": plant_fmu}, True, {}, {"plant": list(POSITION)}, DURATION
    )
    spurious = libcosim_enumeration_warnings(controller_fmu) + libcosim_enumeration_warnings(plant_fmu)
    assert problems(log, spurious) == []
    gs, jac = references["as_shipped"]
    final = values["plant"]
    MEASURED[("libcosim (libcosimpy 0.0.6)", "as_shipped")] = (distance(final, gs), distance(final, jac), wall)
    assert distance(final, jac) <= SAME_COUPLING_TOL
    assert distance(final, gs) <= COUPLING_TOL


@pytest.mark.parametrize("which", ["controller_fmu", "plant_fmu"])
def test_libcosim_simulates_each_fmu_standalone_with_default_inputs(which, request) -> None:
    fmu = request.getfixturevalue(which)
    read = ["z", "vz"] if which == "plant_fmu" else ["u1", "u2", "u3", "u4", "z_d"]
    values, log, _ = libcosim_run({"unit": fmu}, False, {}, {"unit": read}, 1.0)
    assert problems(log, libcosim_enumeration_warnings(fmu)) == []
    v = dict(zip(read, values["unit"]))
    assert all(np.isfinite(list(v.values())))
    if which == "plant_fmu":  # all inputs 0: free fall, z = -g t^2 / 2
        assert v["z"] == pytest.approx(-0.5 * 9.8, rel=1e-9)
        assert v["vz"] == pytest.approx(-9.8, rel=1e-9)
    else:  # default trajectory case1: z_d = 0.7 t
        assert v["z_d"] == pytest.approx(0.7 * (1.0 - STEP), rel=1e-9)
        assert 0.0 <= v["u1"] <= 30.0


def test_libcosim_ignores_enumerations_so_case2_needs_the_retyped_copies(controller_fmu) -> None:
    # A canary for the workaround: when libcosim supports Enumerations, this fails; then fly the
    # FMUs as shipped and drop interop.retype.
    _, log, _ = libcosim_run({"unit": controller_fmu}, False, {}, {}, STEP)
    for message in libcosim_enumeration_warnings(controller_fmu):
        assert any(line.endswith(message) for line in log), message


def test_libcosim_log_shows_our_fmus_errors_so_the_checks_would_see_them(plant_fmu, tmp_path) -> None:
    # The log checks are not blind: an invalid mass makes the plant reject fmi2SetReal with an
    # error message through the FMI logger, which libcosim logs at [error]. In a subprocess,
    # because libcosim (libcosimpy 0.0.6) then terminates the process: the cosim::error it throws
    # while initializing in simulate_until is not caught ("terminate called after throwing an
    # instance of 'cosim::error'").
    script = textwrap.dedent("""\
        import sys
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimSlave import CosimLocalSlave
        log_output_level(CosimLogLevel.INFO)
        execution = CosimExecution.from_step_size(step_size=10**6)
        slave = CosimLocalSlave(fmu_path=sys.argv[1], instance_name="unit")
        index = execution.add_local_slave(local_slave=slave)
        m = next(v for v in execution.slave_variables(index) if v.name == b"m")
        assert execution.real_initial_value(index, m.reference, -1.0)
        execution.simulate_until(target_time=10**7)
    """)
    # TMPDIR: the aborted process cannot remove the directory libcosim unpacked the FMU into.
    env = dict(os.environ, TMPDIR=str(tmp_path))
    r = subprocess.run([sys.executable, "-c", script, plant_fmu], capture_output=True, text=True, timeout=60, env=env)
    log = (r.stdout + r.stderr).splitlines()
    flagged = problems(log, libcosim_enumeration_warnings(plant_fmu))
    # libcosim's form of a message the FMU logged with status fmi2Error: "[error] [FMI status=error, ...".
    assert any("[error]" in line and "FMI status=error" in line for line in flagged), log


# --- ecos, through ecospy -------------------------------------------------------------------------


def ecos_run(fmus: dict[str, str], connect: bool, parameters: dict, read: list[str], duration: float):
    """A simulation structure of models (instance name -> FMU), with real connections by equal
    names when ``connect`` (instances "controller" and "plant"); ``parameters``:
    "instance::variable" -> value, applied as a parameter set; returns (values of the identifiers
    ``read``, log lines, wall time)."""
    ecospy = _import("ecospy")
    values, error, wall = [], None, 0.0
    with captured_output() as log:
        try:
            t0 = time.perf_counter()
            # ecos logs the messages of the FMUs (through the FMI logger) at debug level only.
            ecospy.EcosLib.set_log_level("debug")
            structure = ecospy.EcosSimulationStructure()
            for name, path in fmus.items():
                structure.add_model(name, path)
            if connect:
                to_c, to_p = connections(fmus["controller"], fmus["plant"])
                for n in to_c:
                    structure.make_real_connection(f"plant::{n}", f"controller::{n}")
                for n in to_p:
                    structure.make_real_connection(f"controller::{n}", f"plant::{n}")
            if parameters:
                structure.add_parameter_set("initial", parameters)
            with ecospy.EcosSimulation(structure=structure, step_size=STEP) as sim:
                assert sim.init(parameter_set="initial" if parameters else None), "init failed"
                # step(n), not step_until(duration): ecospy 0.7.2's step_until(5.0) at a 1 ms step
                # stops at t = 4.999000000000004, one step short.
                sim.step(round(duration / STEP))
                assert abs(sim.get_time() - duration) < 1e-9, sim.get_time()
                values = [sim.get_real(identifier) for identifier in read]
                sim.terminate()
            wall = time.perf_counter() - t0
            structure.free()
        except Exception as e:
            error = e
    _raise_with_log(error, log, "ecos")
    return values, log.lines(), wall


def ecos_parameters(variant: str) -> dict:
    cp, pp = VARIANTS[variant]
    out: dict[str, float] = {f"controller::{n}": v for n, v in cp.items()}
    out.update({f"plant::{n}": v for n, v in pp.items()})
    return out


@pytest.mark.parametrize("variant", CASE2_VARIANTS)
def test_ecos_flies_case2_like_our_jacobi_loop_and_within_tolerance_of_our_master(variant, retyped, references) -> None:
    c, p = retyped
    final, log, wall = ecos_run(
        {"controller": c, "plant": p}, True, ecos_parameters(variant), [f"plant::{n}" for n in POSITION], DURATION
    )
    assert problems(log) == []
    gs, jac = references[variant]
    MEASURED[("ecos (ecospy 0.7.2)", variant)] = (distance(final, gs), distance(final, jac), wall)
    assert distance(final, jac) <= SAME_COUPLING_TOL
    assert distance(final, gs) <= COUPLING_TOL


def test_ecos_flies_the_fmus_as_shipped_on_their_default_trajectory(controller_fmu, plant_fmu, references) -> None:
    final, log, wall = ecos_run(
        {"controller": controller_fmu, "plant": plant_fmu}, True, {}, [f"plant::{n}" for n in POSITION], DURATION
    )
    assert problems(log) == []
    gs, jac = references["as_shipped"]
    MEASURED[("ecos (ecospy 0.7.2)", "as_shipped")] = (distance(final, gs), distance(final, jac), wall)
    assert distance(final, jac) <= SAME_COUPLING_TOL
    assert distance(final, gs) <= COUPLING_TOL


@pytest.mark.parametrize("which", ["controller_fmu", "plant_fmu"])
def test_ecos_simulates_each_fmu_standalone_with_default_inputs(which, request) -> None:
    fmu = request.getfixturevalue(which)
    read = ["z", "vz"] if which == "plant_fmu" else ["u1", "u2", "u3", "u4", "z_d"]
    values, log, _ = ecos_run({"unit": fmu}, False, {}, [f"unit::{n}" for n in read], 1.0)
    assert problems(log) == []
    v = dict(zip(read, values))
    assert all(np.isfinite(list(v.values())))
    if which == "plant_fmu":
        assert v["z"] == pytest.approx(-0.5 * 9.8, rel=1e-9)
        assert v["vz"] == pytest.approx(-9.8, rel=1e-9)
    else:
        assert v["z_d"] == pytest.approx(0.7 * (1.0 - STEP), rel=1e-9)
        assert 0.0 <= v["u1"] <= 30.0


def test_ecos_ignores_enumerations_so_case2_needs_the_retyped_copies(controller_fmu) -> None:
    # The canary for ecos, which drops Enumeration variables without a word (it only warns that a
    # parameter set names a variable it does not have): when this fails, ecos supports them.
    ecospy = _import("ecospy")
    with captured_output():
        with ecospy.EcosSimulationStructure() as structure:
            structure.add_model("controller", controller_fmu)
            with ecospy.EcosSimulation(structure=structure, step_size=STEP) as sim:
                assert sim.init()
                with pytest.raises(Exception, match="No int property controller::trajectory"):
                    sim.get_integer("controller::trajectory")
                assert sim.get_integer("controller::rbf_nodes") == 5  # an Integer is there
                sim.terminate()


def test_ecos_log_shows_our_fmus_errors_so_the_checks_would_see_them(plant_fmu) -> None:
    # ecos logs the FMU's error message (at debug level, hence ecos_run's log level), but it
    # ignores the error status itself: init() returns True and the steps go on.
    values, log, _ = ecos_run({"unit": plant_fmu}, False, {"unit::m": -1.0}, ["unit::z"], 0.01)
    # ecos's form of a message the FMU logged with status fmi2Error: "[debug] [<fmu path>] fmi2Error ...".
    assert any(f"[{plant_fmu}] fmi2Error" in line for line in problems(log)), log


# --- the container FMU, in fmpy.simulate_fmu -------------------------------------------------------

# fmu-manipulation-toolbox 2.0's container (its container.so) logs three start-up messages through
# the FMI logger with a status of Warning or Error although they are informational (solver.c's
# solver_new logs "Solver configure...." with LOGGER_ERROR, a trace left in; the banner and the
# scheduling mode are logged with LOGGER_WARNING), whatever loggingOn is; every FMI call still
# returns fmi2OK. They are the container's own messages, not our FMUs': exactly these are filtered.
CONTAINER_SPURIOUS = {
    (1, "FMUContainer 'V2.0'"),
    (3, "Solver configure...."),
    (1, "Container use SEQUENTIAL mode."),
}


@pytest.fixture(scope="module")
def system_fmu(controller_fmu, plant_fmu):
    """build/fmu/QuadrotorSystem.fmu, (re)built by scripts/build-container when missing or older
    than either FMU."""
    path = FMU_DIR / "QuadrotorSystem.fmu"
    newest = max(Path(controller_fmu).stat().st_mtime, Path(plant_fmu).stat().st_mtime)
    if not path.exists() or path.stat().st_mtime < newest:
        r = subprocess.run([str(ROOT / "scripts" / "build-container")], capture_output=True, text=True)
        if r.returncode != 0:
            pytest.fail(f"scripts/build-container failed:\n{r.stdout}\n{r.stderr}", pytrace=False)
    return str(path)


def test_container_passes_fmpy_validation_and_exposes_case2(system_fmu) -> None:
    assert validate_fmu(system_fmu) == []
    md = read_model_description(system_fmu)
    vs = {v.name: v for v in md.modelVariables}
    assert md.coSimulation is not None
    assert (vs["controller.trajectory"].type, vs["controller.trajectory"].causality) == ("Integer", "parameter")
    assert (vs["plant.payload_model"].type, vs["plant.payload_model"].causality) == ("Integer", "parameter")
    assert vs["plant.disturbance_onset"].causality == "parameter"
    for n in POSITION + ("u1", "u2", "u3", "u4", "x", "z", "psi_dot", "z_d"):
        assert vs[n].causality == "output", n
    for n in ("x_ref", "psi_ref", "d_ext_x", "d_ext_z"):
        assert vs[n].causality == "input", n


@pytest.mark.parametrize("variant", CASE2_VARIANTS + ["as_shipped", "case2_offset_start"])
def test_container_flies_like_our_master(variant, system_fmu, references) -> None:
    cp, pp = VARIANTS[variant]
    start: dict[str, float] = {f"controller.{n}": v for n, v in cp.items()}
    start.update({f"plant.{n}": v for n, v in pp.items()})
    messages = []

    def logger(env, instance, status, category, message) -> None:
        messages.append((status, message.decode(errors="replace")))

    t0 = time.perf_counter()
    r = fmpy.simulate_fmu(
        system_fmu,
        stop_time=DURATION,
        step_size=STEP,
        output_interval=STEP,  # the communication step: 1 ms, the container's internal step
        start_values=start,
        output=list(POSITION),
        logger=logger,
    )
    wall = time.perf_counter() - t0
    assert [m for m in messages if m[0] != 0 and m not in CONTAINER_SPURIOUS] == []
    assert r["time"][-1] == pytest.approx(DURATION)
    final = [r[n][-1] for n in POSITION]
    gs, _ = references[variant]
    MEASURED[("container FMU in fmpy.simulate_fmu", variant)] = (distance(final, gs), None, wall)
    assert distance(final, gs) <= SAME_COUPLING_TOL
