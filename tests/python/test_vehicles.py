"""Vehicles (``--vehicle``): the shipped files, their schema checks, the one mapping table to the
FMUs' parameters, and where a vehicle's values stand among the scenario's, ``--params`` and
``--set``. Runs without the built FMUs: the start values come from the committed
modelDescription/*.xml."""

from __future__ import annotations

import copy
import json
import pathlib
import xml.etree.ElementTree as ET
from typing import Any

import pytest

from quadsim import cli
from quadsim import scenarios as S
from quadsim import vehicles as V

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHIPPED = ("crazyflie2", "hummingbird", "paper", "x500")


def _starts(model: str) -> dict:
    """Every parameter's start value in modelDescription/MODEL.xml, enumerations by item name."""
    root = ET.parse(ROOT / "modelDescription" / f"{model}.xml").getroot()
    items = {
        t.get("name"): {int(i.get("value", "0")): i.get("name") for i in t.iter("Item")}
        for t in root.iter("SimpleType")
    }
    out: dict[str, Any] = {}
    for v in root.iter("ScalarVariable"):
        if v.get("causality") != "parameter":
            continue
        kind = v[0]  # the type element; the Annotations (a tuning box) follow it
        start = kind.get("start", "")
        if kind.tag == "Real":
            out[v.get("name", "")] = float(start)
        elif kind.tag == "Enumeration":
            out[v.get("name", "")] = items[kind.get("declaredType")][int(start)]
        else:
            out[v.get("name", "")] = start
    return out


STARTS = {"controller": _starts("QuadrotorController"), "plant": _starts("QuadrotorPlant")}


def _draft(name: str = "x500") -> dict:
    return json.loads((ROOT / "vehicles" / f"{name}.json").read_text())


def _errors(tmp_path, d: dict, stem: str = "x500") -> list[str]:
    f = tmp_path / f"{stem}.json"
    f.write_text(json.dumps(d))
    with pytest.raises(V.VehicleError) as e:
        V.load(str(f))
    lines = str(e.value).splitlines()
    assert all(line.startswith(f"{stem}.json: ") for line in lines), lines
    return lines


def test_every_shipped_vehicle_loads_and_validates() -> None:
    assert tuple(V.names()) == SHIPPED
    for name in SHIPPED:
        v = V.load(name)
        assert v.name == name and v.title
        assert V.problems(_draft(name), name) == []
        assert set(v.source) >= set(V.FIELDS)
        # The plant takes every vehicle (its own checks, mirrored): positive mass, inertia, arm,
        # time constants >= the default 1e-4 s solver step, yaw coefficient, limits in order.
        p = v.parameters()["plant"]
        assert p["m"] > 0 and p["l"] > 0 and min(p["Ix"], p["Iy"], p["Iz"]) > 0
        assert p["motor_time_constant"] >= 1e-4 and p["motor_time_constant_down"] in (
            0.0,
            v.fields["motor_time_constant_down"],
        )
        assert p["rotor_thrust_min"] <= p["rotor_thrust_max"] and p["rotor_yaw_coefficient"] > 0
    assert V.load(str(ROOT / "vehicles" / "x500.json")).fields == V.load("x500").fields


def test_the_mapping_covers_every_field_and_names_real_parameters() -> None:
    mapped = {f for row in V.MAPPING for f in row.fields}
    assert mapped == set(V.FIELDS)
    by_unit: dict[str, set] = {"controller": set(), "plant": set()}
    for row in V.MAPPING:
        assert row.parameter in STARTS[row.unit], f"{row.unit} has no parameter {row.parameter}"
        assert row.parameter not in by_unit[row.unit], f"{row.unit}.{row.parameter} mapped twice"
        by_unit[row.unit].add(row.parameter)
    assert by_unit["plant"] == {
        "m", "l", "Ix", "Iy", "Iz", "frame", "rotor_thrust_min", "rotor_thrust_max", "motor_time_constant",
        "motor_time_constant_down", "rotor_yaw_coefficient", "drag_linear", "drag_quadratic",
    }  # fmt: skip
    assert by_unit["controller"] == {
        "m", "l", "Ix", "Iy", "Iz", "frame", "rotor_thrust_min", "rotor_thrust_max", "motor_time_constant",
        "rotor_yaw_coefficient",
    }  # fmt: skip
    x500 = V.load("x500").parameters()
    assert x500["plant"]["motor_time_constant"] == 0.0125 and x500["plant"]["motor_time_constant_down"] == 0.025
    assert x500["controller"]["motor_time_constant"] == pytest.approx(0.01875, rel=1e-15)  # the mean of up and down
    assert x500["plant"]["frame"] == x500["controller"]["frame"] == "x"


def test_paper_is_the_fmus_start_values() -> None:
    paper = V.load("paper").parameters()
    for unit, params in paper.items():
        for name, value in params.items():
            assert value == STARTS[unit][name], (
                f"{unit}.{name}: paper.json gives {value}, the FMU starts at {STARTS[unit][name]}"
            )
    d = _draft("paper")
    assert (d["mass"], d["frame"], d["arm_length"], d["Ix"], d["Iy"], d["Iz"]) == (
        1.2,
        "plus",
        0.16,
        1.7e-2,
        1.7e-2,
        2.8e-2,
    )
    assert (
        d["rotor_thrust_min"],
        d["rotor_thrust_max"],
        d["motor_time_constant_up"],
        d["motor_time_constant_down"],
    ) == (
        0.0,
        8.0,
        0.02,
        0.02,
    )
    assert (d["yaw_moment_coefficient"], d["drag_linear"], d["drag_quadratic"]) == (0.016, 0.25, 0.03)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.pop("mass"), "missing 'mass'"),
        (lambda d: d.update(frame="h"), "frame = 'h' must be one of plus, x"),
        (lambda d: d.update(mass=-2.0), "mass = -2.0 must be positive"),
        (lambda d: d.update(Ix="heavy"), "Ix = 'heavy' must be a finite number"),
        (lambda d: d.update(drag_linear=-0.1), "drag_linear = -0.1 must not be negative"),
        (lambda d: d.update(rotor_thrust_min=9.0), "rotor_thrust_max = 8.5486 must exceed rotor_thrust_min = 9.0"),
        (lambda d: d.update(rotor_thrust_max=5.0), "four rotors give 20 N, not more than the weight"),
        (lambda d: d.update(Iz=0.1), "Ix + Iy = 0.047782 is less than Iz = 0.1"),
        (lambda d: d["source"].pop("drag_quadratic"), "source.drag_quadratic is missing"),
        (lambda d: d.update(wingspan=1.0), "unknown key 'wingspan'"),
        (lambda d: d.update(schema="quadrotor-vehicle/2"), "schema is 'quadrotor-vehicle/2'"),
        (lambda d: d.update(name="x600"), "name = 'x600' must be the file's name 'x500'"),
        (lambda d: d["rotors"][0].update(x=-0.174), "rotors[0] at (-0.174, -0.174) m is not rotor 1 of the x frame"),
        (lambda d: d.update(frame="plus"), "rotors[0] at (0.174, -0.174) m is not rotor 1 of the plus frame"),
    ],
)
def test_bad_files_are_refused_with_one_clear_line_per_problem(tmp_path, change, words) -> None:
    d = copy.deepcopy(_draft())
    change(d)
    lines = _errors(tmp_path, d)
    assert any(words in line for line in lines), lines


def test_every_problem_is_its_own_line(tmp_path, capsys) -> None:
    d = _draft()
    d.update(mass=0.0, frame="y", drag_quadratic=float("inf"))
    f = tmp_path / "x500.json"
    f.write_text(json.dumps(d).replace("Infinity", "1e999"))
    with pytest.raises(SystemExit) as e:
        cli.main(["run", "case1", "--vehicle", str(f), "--duration", "21", "--out", str(tmp_path / "out")])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3, err
    assert all(line.startswith("quadsim: error: x500.json: ") for line in err), err
    assert not (tmp_path / "out").exists()
    with pytest.raises(cli.UsageError, match="unknown vehicle 'x5000' \\(known: crazyflie2, hummingbird, paper, x500"):
        cli.load_scenario("case1", None, "x5000")
    with pytest.raises(V.VehicleError, match="a vehicle file is a JSON object"):
        (tmp_path / "list.json").write_text("[]")
        V.load(str(tmp_path / "list.json"))


def test_precedence_scenario_vehicle_params_then_set(tmp_path) -> None:
    base = S.load("case1_realistic")
    assert base.plant["rotor_thrust_max"] == 8.0  # the scenario restates the paper vehicle's
    sc = cli.load_scenario("case1_realistic", None, "x500")
    assert sc.vehicle == "x500" and sc.parameter_set == ""
    cp, pp = sc.parameters("eso_rbf", 3)
    # The vehicle replaces the scenario's values of what it maps, and sets the rest ...
    assert pp["rotor_thrust_max"] == 8.5486 and pp["m"] == 2.0643 and pp["frame"] == "x"
    assert cp["m"] == 2.0643 and cp["rotor_thrust_max"] == 8.5486 and cp["frame"] == "x"
    # ... and leaves everything else of the scenario as it was.
    assert pp["rotor_model"] == base.plant["rotor_model"] and pp["seed"] == 3
    assert cp["trajectory"] == base.controller["trajectory"]
    # A scenario's per-algorithm value of a vehicle parameter gives way to the vehicle too.
    f = tmp_path / "s.json"
    d = json.loads(pathlib.Path(base.path).read_text())
    d["algorithm_params"] = {"ladrc": {"plant": {"m": 1.35}, "controller": {"ladrc_omega_o": 40.0}}}
    f.write_text(json.dumps(d))
    sc2 = cli.load_scenario(str(f), None, "x500")
    cp2, pp2 = sc2.parameters("ladrc")
    assert pp2["m"] == 2.0643 and cp2["ladrc_omega_o"] == 40.0
    # --params on top of the vehicle, --set on top of everything.
    p = tmp_path / "p.json"
    p.write_text(json.dumps({"name": "p", "controller": {"m": 2.5}, "plant": {}, "choices": {"why": "a test"}}))
    sc3 = cli.load_scenario("case1_realistic", str(p), "x500")
    assert sc3.vehicle == "x500" and sc3.parameter_set == "p"
    assert sc3.parameters("eso_rbf")[0]["m"] == 2.5 and sc3.parameters("eso_rbf")[1]["m"] == 2.0643
    cp4, pp4 = sc3.parameters("eso_rbf", sets={"plant": {"m": 2.2}, "controller": {"frame": "plus"}})
    assert pp4["m"] == 2.2 and cp4["frame"] == "plus"
    # The scenario itself is unchanged, and without --vehicle nothing moves.
    assert S.load("case1_realistic").plant == base.plant
    assert cli.load_scenario("case1_realistic", None).parameters("eso_rbf") == base.parameters("eso_rbf")
    # The paper vehicle flies the scenario's own parameters, value for value, where the
    # scenario sets them.
    paper = cli.load_scenario("case1_realistic", None, "paper")
    for unit in ("controller", "plant"):
        for name, value in getattr(base, unit).items():
            assert getattr(paper, unit)[name] == value, (unit, name)


def test_every_vehicle_passes_the_fmus_declared_ranges(controller_fmu, plant_fmu) -> None:
    """Every shipped vehicle's values are inside both FMUs' declared parameter ranges."""
    from quadsim import modeldesc, runner

    cmd, pmd = modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)
    for name in SHIPPED:
        sc = cli.load_scenario("case1_realistic", None, name)
        runner.check_parameters(cmd, pmd, sc, ["eso_rbf"], {})


@pytest.mark.parametrize("name", SHIPPED)
def test_every_vehicle_flies_in_the_plant(name, tmp_path, monkeypatch, controller_fmu, plant_fmu) -> None:
    """Half a second of case1_realistic with the cascaded loop (``--params realistic``) and pid,
    which starts for every vehicle: the plant takes each one, and the flight ends without an FMU
    error (the Crazyflie is flown away by the controller's fixed limits, not refused by the plant)."""
    import quadsim.build

    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))
    out = tmp_path / name
    argv = ["run", "case1_realistic", "--vehicle", name, "--params", "realistic", "--algorithms", "pid"]
    argv += ["--duration", "0.5", "--allow-undisturbed", "--out", str(out), "--no-figures", "--quiet"]
    assert cli.main(argv) == 0
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["vehicle"] == name and doc["errors"] == {}
    assert doc["plant_parameters"]["m"] == V.load(name).fields["mass"]


@pytest.mark.parametrize("name", SHIPPED)
def test_the_defaults_derive_each_vehicles_loops(name, controller_fmu, plant_fmu) -> None:
    """With only the vehicle declared, the controller reports the values it derived: the rate
    crossover 0.6/tau (tau the mean of rise and fall); and, asked to derive it (0), the position
    laws' time scale min(1, crossover/30 rad/s) -- 1 for the 20 ms class, 0.278 behind the
    Crazyflie's 72 ms rotors."""
    from quadsim import runner
    from quadsim.master import CoSimulation

    sc = cli.load_scenario("case1_realistic", None, name)
    cp, pp = sc.parameters("pid")
    f = V.load(name).fields
    tau = 0.5 * (f["motor_time_constant_up"] + f["motor_time_constant_down"])
    sim = CoSimulation(controller_fmu, plant_fmu)
    plant_rec, controller_rec = runner.RECORD["plant"], runner.RECORD["controller"]
    try:
        r = sim.run(0.01, sc.step, cp, pp, record_plant=plant_rec, record_controller=controller_rec)
        scaled = {**cp, "position_time_scale": 0.0}
        derived = sim.run(0.01, sc.step, scaled, pp, record_plant=plant_rec, record_controller=controller_rec)
    finally:
        sim.close()
    assert r.error is None and derived.error is None, (r.error, derived.error)
    assert r.in_use["position_time_scale"] == 1.0
    crossover = min(0.6 / tau, 0.06 / 1e-3)
    assert r.in_use["rate_crossover"] == pytest.approx(crossover, rel=1e-12)
    assert derived.in_use["position_time_scale"] == pytest.approx(min(1.0, crossover / 30.0), rel=1e-12)
    assert r.in_use["u1_max"] == pytest.approx(4 * f["rotor_thrust_max"], rel=1e-12)
    # The FMU's own pid gains (none set): the tracking time is derived from them, sqrt(Ti Td).
    assert not any(k.startswith("pid_") for k in cp)
    assert 0.1 < r.in_use["pid_tracking_time"] < 2.0


def test_the_rotor_fault_demand_against_each_vehicle() -> None:
    """vehicles/README.md's ratios: the yaw- and level-balanced thrust with rotor 1 at 70 %
    (4 x 0.7 x rotor_thrust_max) over the weight, against case1_rotor_fault's vertical demand
    (g + 5 m/s^2 of wind + 1 m/s^2 of payload signal)/g; and the Crazyflie against the
    experiment's 0.2 kg payload."""
    text = (pathlib.Path(V.VEHICLE_DIR) / "README.md").read_text()
    sc = S.load("case1_rotor_fault", "default")
    assert sc.plant["fault_efficiency"] == 0.7 and sc.plant["wind_amplitude"] == 5.0
    demand = (V.G + 5.0 + 1.0) / V.G
    assert f"{demand:.2f}" in text
    flies = {}
    for name in SHIPPED:
        f = V.load(name).fields
        ratio = 4 * 0.7 * f["rotor_thrust_max"] / (f["mass"] * V.G)
        assert f"{ratio:.2f} ({name})" in text, name
        flies[name] = ratio >= demand
    assert flies == {"paper": True, "hummingbird": True, "crazyflie2": False, "x500": False}
    exp = S.load("experiment", "default")
    cf = V.load("crazyflie2").fields
    assert 4 * cf["rotor_thrust_max"] < exp.plant["payload_mass"] * V.G
