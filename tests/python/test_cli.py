"""The command line never loses or fakes a result, and the fmpy API's errors.

Regression tests: a failed run leaves the previous results as they
were; ``--set`` values are checked against the model descriptions before flying; ``--resume``
refuses a different sweep naming the field; a flight that ends before the disturbance onset is
refused unless ``--allow-undisturbed`` (and then not compared with the paper); ``fly summary``
reads sweep folders; unknown record names give one line; the overrides, the coupling and the onset
actually used appear in every header and report. Short flights (at most 2 s); nothing here
depends on the machine's speed.
"""

from __future__ import annotations

import hashlib
import json
import os
import pathlib

import pytest

from quadsim import cli, runner, scenarios, sweep
from quadsim.master import CoSimulation, fly

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _use_fixture_fmus(monkeypatch, controller_fmu, plant_fmu) -> None:
    """The CLI flies the FMUs of the pytest run and never starts a cargo build from a test."""
    import quadsim.build

    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))


def _tree(d) -> dict:
    """name -> SHA-256 of every file of folder ``d`` (and nothing else in it)."""
    d = pathlib.Path(d)
    out = {}
    for p in sorted(d.iterdir()):
        assert p.is_file(), p
        out[p.name] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def _exit_2(args, capsys) -> str:
    """Runs the CLI, expects exit status 2 and one line on stderr; returns that line."""
    with pytest.raises(SystemExit) as e:
        cli.main(args)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "error" in err[0]
    return err[0]


def _broken_scenario(tmp_path) -> str:
    """Case 1 with smc started at a roll rate that rolls it past 90 degrees within 10 ms (the
    plant's fmi2DoStep then fails): an FMU error in one algorithm."""
    sc = json.loads((pathlib.Path(scenarios.SCENARIO_DIR) / "case1.json").read_text())
    sc["name"] = "case1_broken_smc"
    sc["algorithm_params"] = {"smc": {"plant": {"phi_dot0": 200.0}}}
    path = tmp_path / "broken.json"
    path.write_text(json.dumps(sc))
    return str(path)


SHORT = ["--duration", "1", "--onset", "0.5", "--no-figures", "--quiet"]


# ---- a failed run leaves the previous results untouched --------------------------------------------


def test_a_failed_run_leaves_the_previous_results_untouched(tmp_path, capsys) -> None:
    out = tmp_path / "case1"
    assert cli.main(["run", "case1", "--algorithms", "eso_rbf,ladrc", "--out", str(out), *SHORT]) == 0
    before = _tree(out)
    assert {"metrics.json", "report.md", "run.log", "eso_rbf.csv", "ladrc.csv"} <= set(before)
    capsys.readouterr()

    # an FMU error in one algorithm (exit 1): nothing of the good run changes
    code = cli.main(["run", _broken_scenario(tmp_path), "--algorithms", "eso_rbf,smc", "--out", str(out), *SHORT])
    assert code == 1
    err = capsys.readouterr().err
    assert _tree(out) == before
    assert f"{out} is left as it was" in err
    partial = [p for p in tmp_path.iterdir() if p.name.startswith("case1.incomplete-")]
    assert len(partial) == 1 and str(partial[0]) in err and "run.log" in err
    # ... and the failed run's own files are all there, consistent with each other
    files = set(os.listdir(partial[0]))
    assert {"metrics.json", "report.md", "run.log", "eso_rbf.csv", "smc.csv"} == files
    doc = json.loads((partial[0] / "metrics.json").read_text())
    assert doc["scenario"] == "case1_broken_smc" and set(doc["errors"]) == {"smc"}
    assert set(doc["algorithms"]) == {"eso_rbf"}
    log = (partial[0] / "run.log").read_text()
    assert "FMU ERROR" in log and "roll angle" in log and log.startswith("$ scripts/fly run ")
    assert "FMU error" in (partial[0] / "report.md").read_text()

    # an out-of-range --set: refused before anything flies (exit 2), no new folder
    line = _exit_2(
        ["run", "case1", "--set", "controller.kp=-1", "--algorithms", "eso_rbf", "--out", str(out), *SHORT], capsys
    )
    assert "controller.kp=-1" in line and "[0, 10000]" in line
    assert _tree(out) == before
    assert len([p for p in tmp_path.iterdir() if ".incomplete-" in p.name]) == 1

    # a successful run replaces the folder whole: no file of the previous run is left over
    assert cli.main(["run", "case1", "--algorithms", "smc", "--out", str(out), *SHORT]) == 0
    assert set(_tree(out)) == {"metrics.json", "report.md", "run.log", "smc.csv"}
    assert set(json.loads((out / "metrics.json").read_text())["algorithms"]) == {"smc"}
    assert not [p for p in tmp_path.iterdir() if p.name.startswith("case1.previous-")]


def test_an_interrupted_run_leaves_the_previous_results_untouched(tmp_path, capsys, monkeypatch) -> None:
    out = tmp_path / "case1"
    assert cli.main(["run", "case1", "--algorithms", "eso_rbf", "--out", str(out), *SHORT]) == 0
    before = _tree(out)
    capsys.readouterr()

    def interrupted(*a, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "run_scenario", interrupted)
    assert cli.main(["run", "case1", "--algorithms", "eso_rbf", "--out", str(out), *SHORT]) == 130
    err = capsys.readouterr().err
    assert _tree(out) == before
    assert "interrupted" in err and f"{out} is left as it was" in err and ".incomplete-" in err


def test_an_out_folder_with_other_files_is_refused(tmp_path, capsys) -> None:
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    line = _exit_2(["run", "case1", "--algorithms", "eso_rbf", "--out", str(out), *SHORT], capsys)
    assert "notes.txt" in line
    assert os.listdir(out) == ["notes.txt"]
    assert os.listdir(tmp_path) == ["mine"]


# ---- --set checked against the model descriptions ----------------------------------------------------


@pytest.mark.parametrize(
    "item, words",
    [
        ("controller.kp=-1", ["controller.kp=-1", "[0, 10000]", "1/s2"]),
        ("controller.rbf_nodes=100", ["rbf_nodes=100", "[1, 64]"]),
        ("controller.rbf_nodes=2.5", ["rbf_nodes", "integer"]),
        ("plant.m=0", ["plant.m=0", "1e-06"]),
        ("controller.trajectory=99", ["trajectory=99", "case2 = 3"]),
        ("controller.trajectory=circle", ["circle", "case1, case2"]),
        ("plant.measurement_noise=1", ["measurement_noise", "true or false"]),
        ("controller.kp=nan", ["controller.kp", "finite number"]),
        ("controller.x=1", ["no parameter 'x'"]),  # an input, not a parameter
    ],
)
def test_set_values_are_checked_before_flying(item, words, tmp_path, capsys) -> None:
    out = tmp_path / "out"
    line = _exit_2(["run", "case1", "--set", item, "--algorithms", "eso_rbf", "--out", str(out), *SHORT], capsys)
    for w in words:
        assert w in line, (w, line)
    assert os.listdir(tmp_path) == []  # nothing written, not even a temporary folder


def test_an_out_of_range_set_exits_2_naming_the_value(tmp_path, capsys) -> None:
    """`scripts/fly run case1 --set controller.kp=-1 --duration 1 --algorithms eso_rbf`:
    exit 2 before flying, with the declared range, not exit 1 from the FMU after overwriting metrics.json."""
    line = _exit_2(
        ["run", "case1", "--set", "controller.kp=-1", "--duration", "1", "--algorithms", "eso_rbf"]
        + ["--out", str(tmp_path / "case1")],
        capsys,
    )
    assert line == "quadsim: error: --set controller.kp=-1: -1 is outside the FMU's declared range [0, 10000] 1/s2"


def test_sweep_set_values_are_checked_and_reach_the_flights(tmp_path, capsys, controller_fmu, plant_fmu) -> None:
    line = _exit_2(
        ["sweep", "case1", "--runs", "1", "--set", "controller.gamma=-5", "--out", str(tmp_path / "s")], capsys
    )
    assert "controller.gamma=-5" in line and "declared range" in line
    args = cli.build_parser().parse_args(
        ["sweep", "case1", "--runs", "1", "--onset", "0.5", "--duration", "1", "--set", "controller.gamma=0"]
    )
    sw = sweep.build_sweep(args, controller_fmu, plant_fmu)
    assert all(sweep.task(sw, 0, a)["controller_params"]["gamma"] == 0 for a in sw.algorithms)
    assert sweep.definition(sw)["overrides"] == {"controller": {"gamma": 0}}


# ---- the disturbance onset ------------------------------------------------------------------------


def test_the_onset_rule_counts_the_samples() -> None:
    sc = scenarios.load("case1")
    assert sc.onset == 20.0
    assert sc.undisturbed(10.0) and sc.undisturbed(20.0)  # samples t_k < duration: none at 20 s
    assert not sc.undisturbed(20.001)


def test_a_flight_that_ends_before_the_onset_is_refused(tmp_path, capsys) -> None:
    out = str(tmp_path / "out")
    line = _exit_2(["run", "case1", "--duration", "1", "--algorithms", "eso_rbf", "--out", out], capsys)
    assert "onset at 20 s" in line and "--allow-undisturbed" in line
    line = _exit_2(["run", "case1", "--duration", "1", "--onset", "1", "--algorithms", "eso_rbf", "--out", out], capsys)
    assert "onset at 1 s" in line
    line = _exit_2(["sweep", "case1", "--runs", "1", "--duration", "20", "--out", out], capsys)
    assert "ends at 20 s" in line and "--allow-undisturbed" in line
    assert os.listdir(tmp_path) == []


def test_an_allowed_undisturbed_flight_is_not_compared_with_the_paper(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    args = ["run", "case1", "--duration", "1", "--algorithms", "eso_rbf,ladrc", "--out", str(out)]
    assert cli.main([*args, "--allow-undisturbed", "--no-figures", "--quiet"]) == 0
    table = capsys.readouterr().out
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["undisturbed"] is True and doc["paper"] == {}
    assert all(not doc["ordering"][a]["paper"] for a in "xyz")
    assert "not compared with the paper" in table and "paper" not in table.split("\n")[3]  # the column header
    assert "0.2300" not in table and "ordering" not in table  # Table 2's eso_rbf x, the paper's ranking
    report = (out / "report.md").read_text()
    assert "Results beside the paper" not in report and "not compared with the paper" in report
    assert "x: paper" not in report
    # fly summary prints it the same way
    assert cli.main(["summary", str(out)]) == 0
    s = capsys.readouterr().out
    assert "not compared with the paper" in s and "paper 0.23" not in s


# ---- headers and reports ----------------------------------------------------------------------------


def test_overrides_coupling_and_onset_are_in_every_header_and_report(tmp_path, capsys) -> None:
    out = tmp_path / "out"
    args = ["run", "case1", "--algorithms", "eso_rbf", "--duration", "1", "--onset", "0.5", "--out", str(out)]
    args += ["--coupling", "jacobi", "--set", "controller.gamma=100", "--set", "plant.measurement_noise=true"]
    assert cli.main([*args, "--no-figures"]) == 0
    cap = capsys.readouterr()
    want = [
        "coupling jacobi",
        "overrides (--set): controller.gamma=100, plant.measurement_noise=true",
        "onset 0.5 s (moved by --onset from the scenario's 20 s)",
    ]
    header = cap.err.splitlines()[0]  # the progress header
    table_header = cap.out.splitlines()[1]
    for w in want:
        assert w in header, (w, header)
        assert w in table_header, (w, table_header)
    report = (out / "report.md").read_text()
    run_line = next(line for line in report.splitlines() if line.startswith("Run:"))
    for w in ("coupling `jacobi`", "`controller.gamma=100, plant.measurement_noise=true`", "disturbance onset 0.5 s"):
        assert w in run_line, (w, run_line)
    assert "moved by `--onset` from the scenario's 20 s" in run_line and "this run used 0.5 s" in run_line
    doc = json.loads((out / "metrics.json").read_text())
    assert doc["onset"] == 0.5 and doc["scenario_onset"] == 20.0 and doc["coupling"] == "jacobi"
    assert doc["overrides"] == {"controller": {"gamma": 100}, "plant": {"measurement_noise": True}}
    assert cli.main(["summary", str(out)]) == 0
    summary = capsys.readouterr().out.splitlines()[1]
    for w in want:
        assert w in summary, (w, summary)
    # without --onset nothing claims it moved
    args = ["run", "case1", "--algorithms", "eso_rbf", "--duration", "20.1", "--out", str(tmp_path / "o2")]
    assert cli.main([*args, "--no-figures", "--quiet"]) == 0
    cap = capsys.readouterr()
    assert (
        "onset 20 s, engine master, coupling gauss-seidel, configuration (--params): paper, overrides (--set): none"
        in cap.out.splitlines()[1]
    )
    assert "moved" not in (tmp_path / "o2" / "report.md").read_text().split("## Results")[0]


# ---- sweeps: --resume, summary ------------------------------------------------------------------


@pytest.fixture
def small_sweep(tmp_path, controller_fmu, plant_fmu):
    """A finished 1-run sweep of eso_rbf (0.2 s, onset 0.1 s) flown in this process, and its argv."""
    sc = json.loads((pathlib.Path(scenarios.SCENARIO_DIR) / "case1.json").read_text())
    sc["name"] = "sweepcli"
    path = tmp_path / "sweepcli.json"
    path.write_text(json.dumps(sc))
    argv = [str(path), "--runs", "1", "--algorithms", "eso_rbf", "--duration", "0.2", "--onset", "0.1"]
    argv += ["--vary", "plant.m=1.0:1.4"]
    out = tmp_path / "sw"
    args = cli.build_parser().parse_args(["sweep", *argv])
    sw = sweep.build_sweep(args, controller_fmu, plant_fmu)
    sweep.run_sweep(sw, str(out), client=None, progress=False, log=lambda m: None)
    return {"argv": argv, "out": out, "scenario": path}


def _replace(argv: list, option: str, value: str) -> list:
    argv = list(argv)
    if option in argv:
        argv[argv.index(option) + 1] = value
    else:
        argv += [option, value]
    return argv


@pytest.mark.parametrize(
    "option, value, words",
    [
        ("--duration", "0.3", ["duration (--duration)", "0.2 in sweep.json", "0.3 now"]),
        ("--step", "0.002", ["step (--step)"]),
        ("--seed", "5", ["base seed (--seed)", "1 in sweep.json, 5 now"]),
        ("--algorithms", "eso_rbf,ladrc", ["algorithms (--algorithms)"]),
        ("--vary", "plant.m=1.0:1.5", ["varied parameters (--vary)"]),
        ("--onset", "0.05", ["disturbance onset (--onset)", "0.1 in sweep.json, 0.05 now"]),
        ("--coupling", "jacobi", ["coupling (--coupling)", "gauss-seidel in sweep.json, jacobi now"]),
        ("--set", "controller.gamma=10", ["overrides (--set)", "absent in sweep.json"]),
        ("scenario", "", ["scenario file content (SHA-256)"]),
    ],
)
def test_resume_refuses_any_other_run_defining_setting(small_sweep, option, value, words, capsys) -> None:
    out = small_sweep["out"]
    before = _tree(out)
    if option == "scenario":
        sc = json.loads(small_sweep["scenario"].read_text())
        sc["choices"]["seed"] += " (edited)"  # any change of the file's content
        small_sweep["scenario"].write_text(json.dumps(sc))
        argv = small_sweep["argv"]
    else:
        argv = _replace(small_sweep["argv"], option, value)
    line = _exit_2(["sweep", *argv, "--out", str(out), "--resume"], capsys)
    assert "another sweep" in line
    for w in words:
        assert w in line, (w, line)
    assert _tree(out) == before


def test_resume_of_the_same_sweep_is_accepted_and_grows(small_sweep, capsys) -> None:
    out = small_sweep["out"]
    assert cli.main(["sweep", *small_sweep["argv"], "--out", str(out), "--resume"]) == 0
    assert "0 to fly" in capsys.readouterr().err


def test_resume_refuses_a_sweep_json_of_another_format(small_sweep, capsys) -> None:
    out = small_sweep["out"]
    doc = json.loads((out / "sweep.json").read_text())
    doc["format"] = 1
    for k in ("scenario_sha256", "coupling", "overrides", "scenario_onset"):
        doc.pop(k)
    (out / "sweep.json").write_text(json.dumps(doc))
    line = _exit_2(["sweep", *small_sweep["argv"], "--out", str(out), "--resume"], capsys)
    assert "format 1" in line and "cannot be resumed" in line


def test_summary_reads_sweep_folders_and_run_folders(small_sweep, tmp_path, capsys) -> None:
    run_dir = tmp_path / "run"
    assert cli.main(["run", "case1", "--algorithms", "eso_rbf", "--out", str(run_dir), *SHORT]) == 0
    capsys.readouterr()
    assert cli.main(["summary", str(small_sweep["out"]), str(run_dir)]) == 0
    text = capsys.readouterr().out
    assert "sweepcli sweep: 1 runs x 1 algorithm(s)" in text
    assert "onset 0.1 s (moved by --onset from the scenario's 20 s), coupling gauss-seidel" in text
    assert "varied (--vary): plant.m in [1, 1.4]" in text
    assert "case1: Case 1" in text
    (tmp_path / "neither").mkdir()
    assert cli.main(["summary", str(tmp_path / "neither")]) == 1
    err = capsys.readouterr().err
    assert "neither a run's folder nor a sweep's" in err


# ---- the Python API: fly() ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"record_plant": ["nosuch"]}, ["record_plant", "plant FMU", "'nosuch'", "x_true", "wind_x"]),
        ({"record_controller": ["nosuch"]}, ["record_controller", "controller FMU", "'nosuch'", "x_d", "d_hat_x"]),
        ({"record_plant": ["payload_model"]}, ["Real variables only", "Enumeration 'payload_model'"]),
        ({"record_controller": ["rbf_nodes"]}, ["Real variables only", "Integer 'rbf_nodes'"]),
        ({"plant_params": {"nosuch": 1.0}}, ["plant_params", "no variable 'nosuch'", "payload_model"]),
        ({"controller_params": {"algorithm": "pd"}}, ["controller_params", "'pd'", "eso_rbf"]),
    ],
)
def test_unknown_names_give_one_clear_line(kwargs, words, controller_fmu, plant_fmu) -> None:
    with pytest.raises(ValueError) as e:
        fly(controller_fmu, plant_fmu, 0.01, **kwargs)
    assert not isinstance(e.value, KeyError)
    msg = str(e.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_a_refused_name_leaves_the_instances_usable(controller_fmu, plant_fmu) -> None:
    """The names are checked before any FMU call: the same CoSimulation flies afterwards."""
    with CoSimulation(controller_fmu, plant_fmu) as sim:
        with pytest.raises(ValueError):
            sim.run(0.01, record_plant=["nosuch"])
        r = sim.run(0.01, record_plant=["x_true"])
        assert r.error is None and len(r["x_true"]) == 11


def test_fly_docstring_example(controller_fmu, plant_fmu) -> None:
    """The docstring's (and the README's) way of reading the result."""
    r = fly(
        controller_fmu,
        plant_fmu,
        1.0,
        controller_params={"trajectory": "case2"},
        plant_params={"payload_model": "paper_case2", "disturbance_onset": 0.5},
        record_plant=["x_true"],
        record_controller=["x_d"],
    )
    assert r.error is None
    assert len(r.time) == 1001 and r.time[0] == 0.0 and r.time[-1] == pytest.approx(1.0)
    e = r["x_true"][:-1] - r["x_d"][:-1]
    assert e.shape == (1000,) and e[0] == 0.0 and 0.0 < float(abs(e).max()) < 1.0  # the start-up transient
    assert set(r.series) >= {"x", "y", "z", "u1", "u4", "x_true", "x_d"}
    doc = fly.__doc__ or ""
    for w in ("record_plant", "result.time", "result.error", "ValueError", "FmuError", "Example"):
        assert w in doc
