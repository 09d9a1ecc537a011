"""The paper's scenarios through fmpy: the quadsim package, its command line, the SSP.

Shortened flights (a few seconds, the disturbance onset moved to 1 s so that it acts) of every
scenario for every algorithm check the metrics.json schema, finiteness and bounded errors; one
full-length Case 1 and Case 2 flight of eso_rbf checks the RMSE against the values this
implementation reproducibly gets (the paper's are printed beside them, not asserted).
"""

import json
import math
import os
import pathlib
import subprocess
import zipfile

import numpy as np
import pytest

from quadsim import cli, metrics, modeldesc, runner, scenarios, ssp
from quadsim.master import CoSimulation

ROOT = pathlib.Path(__file__).resolve().parents[2]
ALL = modeldesc.algorithm_names()  # the controller FMU's, in its order
AXES = ("x", "y", "z")

# Full-length (60 s, 1 ms, seed 1) whole-run RMSE of eso_rbf, m, as this implementation gets
# them (bit-identical from run to run on one machine); the band allows for benign changes
# (compiler, libm) but catches any change of behaviour.
REPRODUCED_RMSE = {
    "case1": {"x": 0.0728, "y": 0.0906, "z": 0.0106},
    "case2": {"x": 0.0798, "y": 0.6311, "z": 0.0104},
}
BAND = 0.10  # relative

# Shortened runs: the largest |error| any algorithm may show, m (Case 2 and 3 start 5 m and
# 4 m off the helix in y; the experiment climbs 1 m from the ground). mftsmc does not survive
# the experiment's sensor noise (it falls), so there it is only required to stay finite.
SHORT_BOUND = {"case1": 1.0, "case2": 5.5, "case3": 4.5, "experiment": 1.5}
# The realistic scenarios (rotor lag and limits, sensor noise): the vehicle is not lost (an
# error below the lost threshold in Case 1; in Cases 2 and 3 the start offset of 5 m and 4 m
# plus an overshoot that the 8 N rotors cannot brake as hard as ideal ones).
SHORT_BOUND.update({"case1_realistic": 2.0, "case2_realistic": 8.0, "case3_realistic": 6.0, "case1_rotor_fault": 2.0})
# The training scenarios (scripts/fly tune) start on their reference, on real rotors behind the
# default paper_pd inner loop (adfoc's transient on the fast figure-eight reaches about 1 m):
# not lost.
SHORT_BOUND.update({"train_hover_gusts": 2.0, "train_helix_slow": 2.0, "train_figure8_fast": 2.0})
# The tuned pid (Ti = 1.35 s) winds up on case3_realistic's 4 m start offset and overshoots by
# 7.3 m within 3 s (the 60 s flight recovers: median RMSE 0.67 m in x over 30 seeds).
SHORT_UNBOUNDED = {("experiment", "mftsmc"), ("case3_realistic", "pid")}

# SSP (fmpy.ssp.simulate_ssp, Jacobi) against our default Gauss-Seidel master, Case 1.
# fmpy's SSP master is Jacobi: the plant gets the controller's output one sample (1 ms) late,
# and every connection starts at 0 (u = 0 for the first step). Measured over 60 s in Cases 1
# and 2 (all five algorithms): positions within 7.5 mm, whole-run RMSE within 0.7 %.
SSP_POSITION_TOL = 0.01  # m, any sample
SSP_RMSE_REL_TOL = 0.02  # relative, or
SSP_RMSE_ABS_TOL = 0.001  # m, whichever is larger


@pytest.fixture(autouse=True)
def _use_fixture_fmus(monkeypatch, controller_fmu, plant_fmu) -> None:
    """The CLI flies the FMUs of the pytest run and never starts a cargo build from a test."""
    import quadsim.build

    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))


def _run_cli(args):
    return cli.main(args)


def _load(out):
    with open(os.path.join(out, "metrics.json")) as f:
        return json.load(f)


def _csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return header, data


AXIS_KEYS = ("rmse", "mean_abs_error", "max_abs_error", "rmse_after_onset", "disturbance_estimate_rmse")


def _check_schema(doc, scenario, algorithms, duration, step, seed) -> None:
    assert doc["scenario"] == scenario
    assert doc["duration"] == duration and doc["step"] == step and doc["seed"] == seed
    assert set(doc["algorithms"]) == set(algorithms)
    # the paper's ESO estimates the disturbance (a law without an estimate outputs d_hat = 0)
    assert doc["algorithms"].get("eso_rbf", {"has_disturbance_estimate": True})["has_disturbance_estimate"]
    for alg, m in doc["algorithms"].items():
        for key in AXIS_KEYS:
            assert set(m[key]) == set(AXES), (alg, key)
        for key in ("rmse", "mean_abs_error", "max_abs_error", "rmse_after_onset"):
            for a in AXES:
                assert isinstance(m[key][a], float) and math.isfinite(m[key][a]), (alg, key, a)
        for a in AXES:
            d = m["disturbance_estimate_rmse"][a]
            if m["has_disturbance_estimate"]:
                assert isinstance(d, float) and math.isfinite(d), (alg, a)
            else:
                assert d is None
        assert isinstance(m["wall_seconds"], float) and m["wall_seconds"] > 0
        for a in AXES:
            assert m["rmse"][a] <= m["max_abs_error"][a] + 1e-12
            assert m["mean_abs_error"][a] <= m["rmse"][a] + 1e-12
    assert isinstance(doc["paper"], dict)
    for vals in doc["paper"].values():
        assert set(vals) == set(AXES)


# ---- shortened flights of every scenario and algorithm ------------------------------------------


@pytest.mark.parametrize("scenario", scenarios.ordered_names())
def test_short_flight_of_every_algorithm(scenario, tmp_path) -> None:
    out = str(tmp_path / scenario)
    code = _run_cli(["run", scenario, "--duration", "3", "--onset", "1", "--out", out, "--no-figures", "--quiet"])
    assert code == 0
    doc = _load(out)
    sc = scenarios.load(scenario)
    _check_schema(doc, scenario, ALL, 3.0, 0.001, sc.seed)
    assert doc["paper"] == scenarios.load(scenario).paper
    assert doc["onset"] == 1.0
    for alg in ALL:
        header, data = _csv(os.path.join(out, f"{alg}.csv"))
        assert header == runner.CSV_COLUMNS
        assert data.shape == (300, len(header))  # every 10 ms, t < 3 s
        assert np.all(np.isfinite(data)), alg
        col = {h: data[:, i] for i, h in enumerate(header)}
        # the disturbance is off before the onset and on after it
        d = np.abs(col["d_x"]) + np.abs(col["d_y"]) + np.abs(col["d_z"])
        # Dryden wind and the cable act from t = 0 (the experiment, the training hover and helix)
        if sc.plant.get("wind_model") != "dryden" and sc.plant.get("payload_model") != "pendulum":
            assert np.all(d[col["time"] < 0.999] == 0.0), alg
        assert np.any(d[col["time"] >= 1.0] > 0.0), alg
        if (scenario, alg) not in SHORT_UNBOUNDED:
            worst = max(doc["algorithms"][alg]["max_abs_error"].values())
            assert worst < SHORT_BOUND[scenario], (alg, worst)


def test_report_and_figures(tmp_path) -> None:
    out = str(tmp_path / "c2")
    assert (
        _run_cli(
            [
                "run",
                "case2",
                "--algorithms",
                "eso_rbf,ladrc",
                "--duration",
                "8",
                "--onset",
                "1",
                "--out",
                out,
                "--quiet",
            ]
        )
        == 0
    )
    files = set(os.listdir(out))
    figs = {"path3d.png", "tracking.png", "controls.png", "disturbances.png", "disturbances_zoom.png", "attitude.png"}
    assert figs | {"metrics.json", "report.md", "eso_rbf.csv", "ladrc.csv"} <= files
    for f in figs:
        with open(os.path.join(out, f), "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    report = open(os.path.join(out, "report.md")).read()
    assert "Table 3" in report and "## Choices the paper leaves open" in report
    for f in figs:
        assert f"]({f})" in report
    for topic in scenarios.load("case2").choices:
        assert topic.replace("_", " ") in report


# ---- full-length flights -------------------------------------------------------------------------


@pytest.mark.parametrize("scenario", ["case1", "case2"])
def test_full_length_eso_rbf_rmse_is_reproduced(scenario, tmp_path, controller_fmu, plant_fmu) -> None:
    sc = scenarios.load(scenario)
    sr = runner.run_scenario(sc, ["eso_rbf"], controller_fmu, plant_fmu, str(tmp_path), log=lambda m: None)
    m = sr.metrics["algorithms"]["eso_rbf"]
    paper = sc.paper["eso_rbf"]
    print(
        f"\n{scenario} eso_rbf RMSE (whole run): ours "
        + ", ".join(f"{a} {m['rmse'][a]:.4f}" for a in AXES)
        + " | paper "
        + ", ".join(f"{a} {paper[a]:.4f}" for a in AXES)
        + " | after onset "
        + ", ".join(f"{a} {m['rmse_after_onset'][a]:.4f}" for a in AXES)
    )
    for a in AXES:
        want = REPRODUCED_RMSE[scenario][a]
        assert m["rmse"][a] == pytest.approx(want, rel=BAND), (scenario, a, m["rmse"][a], "paper", paper[a])
    assert not m["lost"]


# ---- determinism ---------------------------------------------------------------------------------


def test_same_seed_gives_identical_csvs_and_another_seed_another_wind(tmp_path) -> None:
    outs = {}
    # b flies the algorithms in the other order: each run starts from fmi2Reset, so the order
    # (and what flew before on the same instances) must not matter
    for name, seed, algs in (("a", "7", "eso_rbf,smc"), ("b", "7", "smc,eso_rbf"), ("c", "8", "eso_rbf,smc")):
        outs[name] = str(tmp_path / name)
        assert (
            _run_cli(
                [
                    "run",
                    "case1",
                    "--algorithms",
                    algs,
                    "--duration",
                    "2",
                    "--onset",
                    "0.5",
                    "--seed",
                    seed,
                    "--out",
                    outs[name],
                    "--no-figures",
                    "--quiet",
                ]
            )
            == 0
        )
    for alg in ("eso_rbf", "smc"):
        a = open(os.path.join(outs["a"], f"{alg}.csv"), "rb").read()
        b = open(os.path.join(outs["b"], f"{alg}.csv"), "rb").read()
        c = open(os.path.join(outs["c"], f"{alg}.csv"), "rb").read()
        assert a == b, f"{alg}: same seed, different CSV"
        assert a != c
        ha, da = _csv(os.path.join(outs["a"], f"{alg}.csv"))
        _, dc = _csv(os.path.join(outs["c"], f"{alg}.csv"))
        i = ha.index("wind_x")
        after = da[:, 0] >= 0.5
        assert np.any(da[after, i] != dc[after, i]), "another seed must give another wind"
        assert np.all(da[~after, i] == 0.0) and np.all(dc[~after, i] == 0.0)
    assert _load(outs["a"])["algorithms"]["eso_rbf"]["rmse"] == _load(outs["b"])["algorithms"]["eso_rbf"]["rmse"]


# ---- command line --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["run", "case9"],
        ["run", "case1", "--algorithms", "eso_rbf,no_such_law"],
        ["run", "case1", "--step", "-0.001"],
        ["run", "case1", "--step", "0"],
        ["run", "case1", "--duration", "-5"],
        ["run", "case1", "--duration", "nan"],
        ["run", "case1", "--duration", "0.0015"],
        ["run", "case1", "--seed", "x"],
        ["run", "case1", "--out", "/proc/quadsim-cannot-write-here"],
        ["run", "case1", "--set", "controller.no_such_gain=1", "--duration", "0.01"],
        ["run", "case1", "--set", "plant.wind_model=hurricane", "--duration", "0.01"],
        ["run", "case1", "--engine", "fmi3"],
        ["frobnicate"],
        [],
    ],
)
def test_bad_arguments_exit_2_with_one_line(args, capsys, tmp_path) -> None:
    if "--out" not in args and args[:1] == ["run"]:
        args = args + ["--out", str(tmp_path / "out")]
    with pytest.raises(SystemExit) as e:
        cli.main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1, err
    assert "error" in err


def test_unwritable_out_through_the_entry_script(tmp_path) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):  # root ignores permissions: fall back on a path under a file
            target = tmp_path / "file"
            target.write_text("")
            out = str(target / "sub")
        else:
            out = str(ro / "sub")
        p = subprocess.run(
            [str(ROOT / "scripts" / "fly"), "run", "case1", "--out", out], capture_output=True, text=True, timeout=60
        )
    finally:
        ro.chmod(0o700)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "cannot write" in p.stderr
    assert p.stdout == ""


def test_list_names_every_scenario_and_algorithm(capsys) -> None:
    assert cli.main(["list"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(scenarios.ordered_names()) + len(ALL)
    for name in scenarios.ordered_names():
        assert any(line.split()[:2] == ["scenario", name] for line in lines)
    for alg in ALL:
        assert any(line.split()[:2] == ["algorithm", alg] for line in lines)


def test_fmu_error_in_one_algorithm_is_reported_and_the_others_still_written(tmp_path, capsys) -> None:
    sc = json.loads((pathlib.Path(scenarios.SCENARIO_DIR) / "case1.json").read_text())
    sc["name"] = "case1_broken_smc"
    sc["algorithm_params"] = {"smc": {"plant": {"phi_dot0": 200.0}}}  # rolls past 90 deg in 10 ms
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(sc))
    out = str(tmp_path / "out")
    args = ["run", str(path), "--algorithms", "eso_rbf,smc,ladrc", "--duration", "1", "--onset", "0.5", "--out", out]
    code = cli.main([*args, "--quiet"])
    assert code == 1
    err = capsys.readouterr().err
    assert "smc" in err and "roll angle" in err
    # the run is a failed one: --out is not written, its files are in the folder it names
    assert not os.path.exists(out)
    (partial,) = [str(p) for p in tmp_path.iterdir() if p.name.startswith("out.incomplete-")]
    assert partial in err
    out = partial
    doc = _load(out)
    assert set(doc["algorithms"]) == {"eso_rbf", "ladrc"}
    e = doc["errors"]["smc"]
    assert e["unit"] == "plant" and e["function"] == "fmi2DoStep"
    assert 0.0 < e["time"] < 0.05 and "left the model's validity range" in e["message"]
    for alg in ("eso_rbf", "ladrc", "smc"):
        assert os.path.exists(os.path.join(out, f"{alg}.csv"))
    assert "FMU error" in open(os.path.join(out, "report.md")).read()


# ---- the SSP -------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def ssp_file(tmp_path_factory, controller_fmu, plant_fmu):
    path = str(tmp_path_factory.mktemp("ssp") / "QuadrotorSystem.ssp")
    return ssp.write_ssp(path, controller_fmu, plant_fmu, scenarios.load_all(), runner.RECORD)


def test_ssp_package_layout_is_deterministic_and_valid(ssp_file, tmp_path, controller_fmu, plant_fmu) -> None:
    from fmpy.ssp.ssd import read_ssd, read_ssv

    again = ssp.write_ssp(str(tmp_path / "again.ssp"), controller_fmu, plant_fmu, scenarios.load_all(), runner.RECORD)
    assert open(ssp_file, "rb").read() == open(again, "rb").read()
    names = zipfile.ZipFile(ssp_file).namelist()
    assert names == sorted(names)
    assert {"SystemStructure.ssd", "resources/QuadrotorController.fmu", "resources/QuadrotorPlant.fmu"} <= set(names)
    for sc in scenarios.ordered_names():
        assert f"resources/{sc}.ssv" in names
        read_ssv(ssp_file, resource=f"resources/{sc}.ssv")  # validates against the SSV schema
    from fmpy.ssp.ssd import validate_tree
    from lxml import etree

    with zipfile.ZipFile(ssp_file) as zf:
        variants = [n for n in names if n.endswith(".ssd")]
        assert sorted(variants) == sorted(["SystemStructure.ssd"] + [f"{n}.ssd" for n in scenarios.ordered_names()[1:]])
        for v in variants:  # every variant is a valid SSD bound to its own parameter set
            root = etree.fromstring(zf.read(v))
            validate_tree(root, "SystemStructureDescription.xsd")
            want = "case1" if v == "SystemStructure.ssd" else v[:-4]
            assert f'source="resources/{want}.ssv"'.encode() in zf.read(v)
    ssd = read_ssd(ssp_file)  # validates against the SSD schema
    comps = {c.name: c for c in ssd.system.elements}
    assert set(comps) == {"controller", "plant"}
    conns = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    sim = CoSimulation(controller_fmu, plant_fmu)
    try:
        wanted = {("plant", n, "controller", n) for n in sim.to_controller} | {
            ("controller", n, "plant", n) for n in sim.to_plant
        }
    finally:
        sim.close()
    assert conns == wanted
    assert [b.source for b in ssd.system.parameterBindings] == ["resources/case1.ssv"]


def test_ssp_through_fmpy_matches_the_master(ssp_file, controller_fmu, plant_fmu) -> None:
    sc = scenarios.load("case1")
    sc.onset = 0.5
    T, h = 2.0, 1e-3
    # scenario parameters as packaged, except the onset moved to 0.5 s for a short run
    r = ssp.fly_ssp(ssp_file, sc, "eso_rbf", T, h, None, [("plant", "disturbance_onset", 0.5)])
    assert r.error is None and len(r.time) == 2001  # t_0 .. t_n, as the master's
    cp, pp = sc.parameters("eso_rbf")
    sim = CoSimulation(controller_fmu, plant_fmu)
    try:
        rec_p, rec_c = runner.RECORD["plant"], runner.RECORD["controller"]
        exact = sim.run(
            T,
            h,
            controller_params=cp,
            plant_params=pp,
            record_plant=rec_p,
            record_controller=rec_c,
            coupling="fmpy-jacobi",
        )
        gs = sim.run(T, h, controller_params=cp, plant_params=pp, record_plant=rec_p, record_controller=rec_c)
    finally:
        sim.close()
    # fmpy's master is Jacobi with every connection starting at 0: our master in that mode
    # gives the same numbers bit for bit, so the packaged parameters reached the FMUs -- every
    # recorded series, the t = 0 row (which fly_ssp adds: fmpy records none) included.
    assert np.array_equal(exact.time, r.time)
    assert set(r.series) == set(exact.series)
    for v in r.series:
        assert np.array_equal(exact[v], r[v]), v
    me = metrics.compute(exact, "eso_rbf", T, h, 0.5)
    assert metrics.compute(r, "eso_rbf", T, h, 0.5)["rmse"] == me["rmse"]
    # Against the default Gauss-Seidel coupling: one sample (1 ms) of extra actuation delay.
    dpos = max(float(np.max(np.abs(gs[f"{a}_true"] - r[f"{a}_true"]))) for a in AXES)
    assert dpos < SSP_POSITION_TOL
    mg = metrics.compute(gs, "eso_rbf", T, h, 0.5)
    ms = metrics.compute(r, "eso_rbf", T, h, 0.5)
    for a in AXES:
        assert ms["rmse"][a] == pytest.approx(mg["rmse"][a], rel=SSP_RMSE_REL_TOL, abs=SSP_RMSE_ABS_TOL), a
    print(
        f"\nSSP vs Gauss-Seidel master, case1 2 s: max |dpos| = {dpos * 1000:.2f} mm; RMSE "
        + ", ".join(f"{a} {ms['rmse'][a]:.4f}/{mg['rmse'][a]:.4f}" for a in AXES)
    )


def test_fmpy_simulate_ssp_ignores_the_parameter_binding(tmp_path, controller_fmu, plant_fmu) -> None:
    """Why fly_ssp hands the .ssv over as parameter_set: fmpy 0.3.32 parses the SSD's
    ParameterBinding but never applies it. (If this starts failing, fmpy applies bindings now:
    update ssp.py's notes.)"""
    from fmpy.ssp.simulation import simulate_ssp

    order = [scenarios.load("experiment")] + [scenarios.load(n) for n in ("case1", "case2", "case3")]
    path = ssp.write_ssp(str(tmp_path / "bound_to_experiment.ssp"), controller_fmu, plant_fmu, order, runner.RECORD)
    with zipfile.ZipFile(path) as zf:
        assert 'source="resources/experiment.ssv"' in zf.read("SystemStructure.ssd").decode()
    rows = simulate_ssp(path, stop_time=0.05, step_size=1e-3)
    # bound: trajectory = hover (x_d = 0, z_d = 1); applied: the FMU's default case1
    assert rows["controller.x_d"][-1] > 0.0 and rows["controller.z_d"][-1] < 0.1
    pset = ssp.fmpy_parameter_set(path, "experiment")
    rows = simulate_ssp(path, stop_time=0.05, step_size=1e-3, parameter_set=pset)
    assert rows["controller.x_d"][-1] == 0.0 and rows["controller.z_d"][-1] == 1.0


def test_cli_engine_ssp(tmp_path, monkeypatch, ssp_file) -> None:
    monkeypatch.setattr(ssp, "default_path", lambda: ssp_file)
    monkeypatch.setattr(ssp, "ensure_ssp", lambda c, p, path=None, force=False: ssp_file)
    out = str(tmp_path / "ssp")
    assert (
        cli.main(
            [
                "run",
                "case1",
                "--engine",
                "ssp",
                "--algorithms",
                "ladrc",
                "--duration",
                "1",
                "--onset",
                "0.2",
                "--out",
                out,
                "--no-figures",
                "--quiet",
            ]
        )
        == 0
    )
    doc = _load(out)
    assert doc["engine"] == "ssp" and "jacobi" in doc["coupling"]
    _check_schema(doc, "case1", ["ladrc"], 1.0, 0.001, 1)
    # --coupling fmpy-jacobi is fmpy's SSP master: the same series and metrics, bit for bit (it
    # was not: the SSP engine dropped the t = 0 sample, 999 samples instead of 1000 here)
    same = str(tmp_path / "fmpy-jacobi")
    args = ["run", "case1", "--coupling", "fmpy-jacobi", "--algorithms", "ladrc", "--duration", "1", "--onset", "0.2"]
    assert cli.main([*args, "--out", same, "--no-figures", "--quiet"]) == 0
    ref = _load(same)
    m, mr = doc["algorithms"]["ladrc"], ref["algorithms"]["ladrc"]
    for key in ("rmse", "rmse_after_onset", "max_abs_error", "mean_abs_error", "disturbance_estimate_rmse"):
        assert m[key] == mr[key], key
    assert m["samples"] == mr["samples"] == 1000
    assert open(os.path.join(out, "ladrc.csv"), "rb").read() == open(os.path.join(same, "ladrc.csv"), "rb").read()


@pytest.fixture(scope="module")
def early_onset_ssp(tmp_path_factory, controller_fmu, plant_fmu):
    """An SSP like the shipped one, with every scenario's onset moved to 0.01 s so that a short
    flight shows whether the bound disturbances act."""
    order = scenarios.load_all()
    for sc in order:
        sc.onset = 0.01
    return ssp.write_ssp(
        str(tmp_path_factory.mktemp("early") / "early.ssp"), controller_fmu, plant_fmu, order, runner.RECORD
    )


def test_what_fmpy_simulate_ssp_applies(early_onset_ssp) -> None:
    """The README's account of fmpy 0.3.32's SSP runner, measured. (If this starts failing,
    fmpy changed: update the README's SSP section and quadsim/ssp.py's notes.)"""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    path = early_onset_ssp
    # the binding (resources/case1.ssv: paper payload and white-noise wind) is not applied: no
    # disturbance ever acts, and the parameter connectors read 0.0 (fmpy neither sets nor reads them)
    rows = simulate_ssp(path, stop_time=0.05, step_size=1e-3)
    for v in ("plant.d_x", "plant.d_y", "plant.d_z", "plant.wind_acc_x", "plant.wind_acc_y", "plant.wind_acc_z"):
        assert np.all(rows[v] == 0.0), v
    for v in ("controller.kp", "controller.gamma", "plant.wind_amplitude", "plant.disturbance_onset"):
        assert np.all(rows[v] == 0.0), v
    # parameter_set takes a ParameterSet, not a name ...
    with pytest.raises(AttributeError, match="'str' object has no attribute 'parameters'"):
        simulate_ssp(path, stop_time=0.01, step_size=1e-3, parameter_set="case2")
    # ... and the package's .ssv as fmpy reads it fails on the enumerations (item names)
    with pytest.raises(ValueError, match="invalid literal for int"):
        simulate_ssp(path, stop_time=0.01, step_size=1e-3, parameter_set=read_ssv(path, resource="resources/case2.ssv"))
    # converted by quadsim.ssp.fmpy_parameter_set it flies the bound scenario
    rows = simulate_ssp(path, stop_time=0.05, step_size=1e-3, parameter_set=ssp.fmpy_parameter_set(path, "case2"))
    after = rows["time"] >= 0.011
    assert np.all(rows["plant.d_x"][after] != 0.0) and np.any(rows["plant.wind_acc_x"][after] != 0.0)
    # (fmpy labels each row with its step's start: the row of 0.009 s holds the outputs at 0.010 s)
    assert np.all(rows["plant.d_x"][rows["time"] < 0.0085] == 0.0)


def test_ssp_parameter_connectors(ssp_file, controller_fmu, plant_fmu) -> None:
    """Every parameter a parameter set of the package binds has a connector of kind parameter
    (SSP 1.0: an FMU variable of causality parameter) of its type, in every variant."""
    from fmpy.ssp.ssd import read_ssv
    from lxml import etree

    mds = {"controller": modeldesc.model_description(controller_fmu), "plant": modeldesc.model_description(plant_fmu)}
    variables = {c: {v.name: v for v in md.modelVariables} for c, md in mds.items()}
    ns = {
        "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
        "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    }
    bound = set()
    with zipfile.ZipFile(ssp_file) as zf:
        for name in zf.namelist():
            if name.endswith(".ssv"):
                bound |= {p.name for p in read_ssv(ssp_file, resource=name).parameters}
        assert {"controller.algorithm", "plant.seed", "plant.disturbance_onset", "plant.wind_model"} <= bound
        for variant in [n for n in zf.namelist() if n.endswith(".ssd")]:
            root = etree.fromstring(zf.read(variant))
            enums = {
                e.get("name"): {i.get("name"): int(i.get("value")) for i in e.findall("ssc:Item", ns)}
                for e in root.findall("ssd:Enumerations/ssc:Enumeration", ns)
            }
            found = set()
            for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
                for c in comp.findall("ssd:Connectors/ssd:Connector", ns):
                    if c.get("kind") != "parameter":
                        continue
                    full = f"{comp.get('name')}.{c.get('name')}"
                    v = variables[comp.get("name")][c.get("name")]
                    assert v.causality == "parameter", full
                    (t,) = list(c)
                    assert etree.QName(t).localname == v.type, full
                    if v.type == "Real" and v.unit:
                        assert t.get("unit") == v.unit, full
                    if v.type == "Enumeration":
                        assert enums[t.get("name")] == {i.name: int(i.value) for i in v.declaredType.items}, full
                    found.add(full)
            assert found == bound, variant
