"""Tuning and comparison campaigns: ``scripts/fly tune``, ``scripts/fly compare`` and
their statistics.

The tunes fly one training scenario with one seed at budget 3; the comparisons fly copies of
Case 1 and the flight test cut to 3 s (onset 1 s), so each test takes seconds. Statistics are
checked against scipy and against values worked out by hand.
"""

from __future__ import annotations

import json
import math
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy import stats as scipy_stats

from quadsim import modeldesc
from quadsim import scenarios as S
from quadsim.campaign import stats as ST
from quadsim.campaign import tune as T

ROOT = pathlib.Path(__file__).resolve().parents[2]
FLY = str(ROOT / "scripts" / "fly")
TRAIN = "train_hover_gusts"


def fly(*args, timeout=600):
    return subprocess.run([FLY, *map(str, args)], capture_output=True, text=True, timeout=timeout)


def files(d) -> dict:
    d = pathlib.Path(d)
    return {p.name: p.read_bytes() for p in sorted(d.iterdir()) if p.is_file()}


def short_copy(tmp_path, name: str, duration: float = 3.0, onset: float = 1.0) -> str:
    d = json.loads((pathlib.Path(S.SCENARIO_DIR) / f"{name}.json").read_text())
    d.update(duration=duration, onset=onset)
    if "push_window" in d["plant"]:
        d["plant"]["push_window"] = duration - onset
    folder = tmp_path / "scenarios"
    folder.mkdir(exist_ok=True)
    path = folder / f"{name}.json"
    path.write_text(json.dumps(d))
    return str(path)


# --- statistics ---------------------------------------------------------------------------------


def test_wilcoxon_matches_scipy_and_the_exact_distribution():
    rng = np.random.default_rng(3)
    d = rng.normal(0.01, 0.02, 30)
    assert ST.wilcoxon_p(d) == pytest.approx(scipy_stats.wilcoxon(d).pvalue, rel=1e-12)
    # ten positive differences, no ties: the exact two-sided p is 2 / 2^10
    assert ST.wilcoxon_p(np.arange(1.0, 11.0)) == pytest.approx(2 / 1024, rel=1e-12)
    assert ST.wilcoxon_p([0.0, 0.0, 0.0]) == 1.0


def test_bootstrap_interval_agrees_with_scipy_percentile_bootstrap():
    rng = np.random.default_rng(11)
    x = rng.lognormal(-2.0, 0.5, 30)
    ours = ST.bootstrap_ci(x)
    theirs = scipy_stats.bootstrap(
        (x,), np.median, method="percentile", n_resamples=20000, random_state=np.random.default_rng(5)
    ).confidence_interval
    spread = float(np.max(x) - np.min(x))
    assert abs(ours[0] - theirs.low) < 0.03 * spread
    assert abs(ours[1] - theirs.high) < 0.03 * spread
    assert ours[0] <= np.median(x) <= ours[1]
    assert ST.bootstrap_ci(x) == ours  # seeded: the same interval every time
    assert ST.bootstrap_ci([0.5, 0.5, 0.5]) == (0.5, 0.5)


def test_paired_difference_win_rate_and_failed_flights():
    ref = [1.0, 2.0, 3.0, 4.0]
    other = [0.5, 2.0, 3.5, None]  # lower, tie, higher, failed (counts as 1000 m)
    p = ST.paired(other, ref)
    assert p["median_difference"] == pytest.approx(np.median([-0.5, 0.0, 0.5, 996.0]))
    assert p["win_rate"] == pytest.approx((1 + 0.5) / 4)
    assert p["p_value"] == pytest.approx(scipy_stats.wilcoxon([-0.5, 0.0, 0.5, 996.0], zero_method="wilcox").pvalue)
    assert ST.values([math.nan, math.inf, 0.1]).tolist() == [ST.FAIL_VALUE, ST.FAIL_VALUE, 0.1]
    with pytest.raises(ValueError):
        ST.paired([1.0], [1.0, 2.0])


def test_holm_adjustment_by_hand():
    assert ST.holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    assert ST.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])


def test_summary_cell():
    s = ST.summary([0.1, 0.2, 0.3, None])
    assert s["median"] == pytest.approx(0.25)
    assert s["mean"] == pytest.approx((0.6 + ST.FAIL_VALUE) / 4)
    assert s["ci95"][0] <= s["median"] <= s["ci95"][1]


# --- the search spaces --------------------------------------------------------------------------


@pytest.mark.parametrize("params", [None, "realistic"])
def test_every_box_is_inside_the_declared_range_and_holds_the_defaults(controller_fmu, params):
    from quadsim import cli

    md = modeldesc.model_description(controller_fmu)
    spaces = T.load_spaces(controller_fmu)
    algs = [a for a in modeldesc.algorithm_names(controller_fmu) if a in spaces]
    tuned = {p.name[: -len(".json")] for p in pathlib.Path(T.TUNED_DIR).glob("*.json")}
    assert tuned <= set(spaces), "every tuned law declares the search space it was tuned in"
    T.check_spaces(md, algs, spaces)
    sc = cli.load_scenario(TRAIN, params)
    for a in algs:
        d = T.default_gains(sc, a, md, spaces[a])
        for g in spaces[a]:
            if g.choices:
                assert d[g.name] in g.choices
            else:
                assert g.low <= d[g.name] <= g.high, f"{a}: default {g.name} = {d[g.name]} outside its box"


def test_flight_cost():
    ok = {"status": "ok", "lost": False, "rmse": {"x": 0.3, "y": 0.6, "z": 0.0}, "effort": {}}
    ok["effort"] = {"tilt_rate_rms": 2.0, "thrust_rate_rms": 100.0, "rotor_saturation_fraction": 0.25}
    assert T.flight_cost(ok) == pytest.approx(0.3 + 0.002 + 0.01 + 0.05)
    assert T.flight_cost({**ok, "lost": True}) == T.FAILURE_COST
    assert T.flight_cost({**ok, "status": "fmu_error"}) == T.FAILURE_COST
    assert T.flight_cost({**ok, "effort": {"tilt_rate_rms": None, "thrust_rate_rms": 1.0}}) == T.FAILURE_COST


def test_training_and_test_scenarios_are_apart():
    assert S.train_names(), "there are training scenarios"
    assert not set(S.train_names()) & set(S.test_names())
    for n in S.train_names():
        sc = S.load(n)
        assert sc.paper == {}
        for t in S.test_names():
            assert S.load(t).seed != sc.seed


# --- scripts/fly tune -----------------------------------------------------------------------------


def tiny_tune_args(out, budget=3, workers=0) -> list:
    """The tiny tune: eso_rbf and ladrc, one seed of the training hover, ``budget`` trials."""
    return ["tune", "eso_rbf,ladrc", "--train", TRAIN, "--seeds", 1, "--budget", budget, "--workers", workers,
            "--out", out]  # fmt: skip


@pytest.fixture(scope="module")
def tiny_tune(tmp_path_factory):
    out = tmp_path_factory.mktemp("tune") / "t"
    r = fly(*tiny_tune_args(out), "--quiet")
    assert r.returncode == 0, r.stderr
    return out, r


def test_tiny_tune_writes_gains_ssv_and_trials(tiny_tune, controller_fmu):
    out, r = tiny_tune
    assert "Tuned gains" in r.stdout
    for a in ("eso_rbf", "ladrc"):
        doc = json.loads((out / f"{a}.json").read_text())
        assert doc["budget"] == 3 and doc["training"]["scenarios"] == [TRAIN] and doc["training"]["seeds"] == 1
        assert doc["sampler"]["library"] == "optuna" and doc["sampler"]["version"]
        assert doc["objective"]["definition"] == T.OBJECTIVE_TEXT
        trials = (out / f"{a}.trials.csv").read_text().splitlines()
        assert len(trials) == 1 + 3
        values = [float(line.split(",")[1]) for line in trials[1:]]
        assert doc["objective"]["value"] == min(values) <= doc["objective"]["default_gains_value"] == values[0]
        assert set(doc["gains"]) == {g.name for g in T.load_spaces(controller_fmu)[a]}
        root = ET.parse(out / f"{a}.ssv").getroot()
        names = [
            p.get("name") for p in root.iter("{http://ssp-standard.org/SSP1/SystemStructureParameterValues}Parameter")
        ]
        assert names == [f"controller.{k}" for k in doc["gains"]]
    # trial 0 is the default gains
    md = modeldesc.model_description(controller_fmu)
    ladrc = json.loads((out / "ladrc.json").read_text())
    assert ladrc["default_gains"] == T.default_gains(S.load(TRAIN), "ladrc", md, T.load_spaces(controller_fmu)["ladrc"])


def test_tune_is_the_same_on_dask_workers(tiny_tune, tmp_path):
    out, _ = tiny_tune
    again = tmp_path / "t"
    r = fly(*tiny_tune_args(again, workers=1), "--quiet")
    assert r.returncode == 0, r.stderr
    assert files(again) == files(out)


def test_interrupted_tune_resumes_to_identical_files(tiny_tune, tmp_path):
    out, _ = tiny_tune
    cut = tmp_path / "t"
    cut.mkdir()
    lines = (out / "flights.jsonl").read_bytes().splitlines(keepends=True)
    # two flights landed, the third was being written when the campaign was killed
    (cut / "flights.jsonl").write_bytes(b"".join(lines[:2]) + lines[2][:40])
    (cut / "tune.json").write_bytes((out / "tune.json").read_bytes())
    r = fly(*tiny_tune_args(cut), "--quiet")
    assert r.returncode == 2 and "--resume" in r.stderr
    r = fly(*tiny_tune_args(cut), "--resume", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "flew 4 flight(s)" in r.stderr
    assert files(cut) == files(out)
    r = fly(*tiny_tune_args(cut, budget=4), "--resume")
    assert r.returncode == 2 and "different budget" in r.stderr


@pytest.mark.parametrize(
    "args, words",
    [
        (["nosuch"], "unknown algorithm 'nosuch'"),
        (["ladrc", "--budget", "0"], "--budget must be at least 1"),
        (["ladrc", "--train", "case1"], "case1 is a test scenario"),
        (["ladrc", "--train", "experiment,train_hover_gusts"], "experiment is a test scenario"),
        (["ladrc", "--train", "nosuch"], "unknown scenario 'nosuch'"),
        (["ladrc", "--seeds", "0"], "--seeds must be at least 1"),
        (["ladrc", "--workers", "-1"], "--workers"),
    ],
)
def test_tune_refuses_bad_arguments_in_one_line(args, words, tmp_path):
    r = fly("tune", *args, "--out", tmp_path / "t")
    assert r.returncode == 2, r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "t" / "flights.jsonl").exists()


def test_tune_takes_a_test_scenario_with_allow_test(tmp_path):
    r = fly(
        "tune", "pid", "--train", short_copy(tmp_path, "case1"), "--allow-test", "--seeds", 1, "--budget", 1,
        "--workers", 0, "--out", tmp_path / "t", "--quiet",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "t" / "pid.json").read_text())["training"]["scenarios"] == ["case1"]


# --- scripts/fly compare --------------------------------------------------------------------------


def compare_args(tmp_path, tuned, out, *extra):
    scs = ",".join(short_copy(tmp_path, n) for n in ("case1", "experiment"))
    return ["compare", "--gains", f"default,tuned:{tuned}", "--scenarios", scs, "--algorithms", "eso_rbf,ladrc",
            "--seeds", 2, "--out", out, "--quiet", *extra]  # fmt: skip


@pytest.fixture(scope="module")
def tiny_compare(tiny_tune, tmp_path_factory):
    tuned, _ = tiny_tune
    tmp = tmp_path_factory.mktemp("compare")
    out = tmp / "c"
    r = fly(*compare_args(tmp, tuned, out, "--workers", 0))
    assert r.returncode == 0, r.stderr
    return tmp, tuned, out, r


def test_tiny_compare_writes_the_documented_shape(tiny_compare):
    _, _, out, r = tiny_compare
    doc = json.loads((out / "comparison.json").read_text())
    assert doc["seeds"] == 2 and doc["gains"][0] == "default" and doc["gains"][1].startswith("tuned:")
    for label in doc["gains"]:
        g = doc["by_gains"][label]
        assert g["gains"] == label and g["seeds"] == 2
        assert sorted(g["scenarios"]) == ["case1", "experiment"]
        assert g["real_to_ideal"] == {}  # no scenario here has its ideal one beside it
        for cells in g["scenarios"].values():
            assert list(cells) == ["eso_rbf", "ladrc"]
            for a, c in cells.items():
                for m in ("rmse", "rmse_after_onset"):
                    for ax in "xyz":
                        s = c[m][ax]
                        assert s["ci95"][0] <= s["median"] <= s["ci95"][1]
                        assert set(s) >= {"mean", "median", "ci95"}
                assert set(c["effort"]) == {
                    "thrust_rate_rms",
                    "tilt_rate_rms",
                    "rotor_saturation_fraction",
                    "tilt_near_limit_fraction",
                    "g_hat_on_bound_fraction",
                }
                assert (c["effort"]["g_hat_on_bound_fraction"] is None) == (a != "eso_rbf")
                assert ("vs_eso_rbf" in c) == (a != "eso_rbf")
            v = cells["ladrc"]["vs_eso_rbf"]["x"]
            assert set(v) >= {"median_difference", "p_value", "win_rate"} and 0 <= v["p_value"] <= 1
    claims = [(v["gains"], v["scenario"]) for v in doc["verdicts"]]
    assert claims == [(g, s) for g in doc["gains"] for s in ("case1", "experiment")]
    for v in doc["verdicts"]:
        # two seeds cannot reach p < 0.05 with a signed-rank test
        assert v["result"] == "not significant (p ≥ 0.05)"
        assert v["claim"] and v["evidence"]
    csv_lines = (out / "flights.csv").read_text().splitlines()
    assert len(csv_lines) == 1 + 2 * 2 * 2 * 2
    report = (out / "report.md").read_text()
    assert (out / "case1.png").stat().st_size > 0 and "## Verdicts" in report
    # The report says why no verdict can be significant, not only the console.
    assert "with 2 seeds no claim can be significant" in report
    assert "Verdicts:" in r.stdout


def test_real_to_ideal_is_the_ratio_of_the_medians():
    from quadsim.campaign import compare as C

    def cell(x, y, z):
        return {"rmse": {"x": {"median": x}, "y": {"median": y}, "z": {"median": z}}}

    scs = [S.load(n) for n in ("case1", "case1_realistic", "case1_rotor_fault", "experiment")]
    cells = {
        "case1": {"eso_rbf": cell(0.1, 0.2, 0.01), "ladrc": cell(0.1, 0.1, 0.05)},
        "case1_realistic": {"eso_rbf": cell(0.3, 0.2, 0.04), "ladrc": cell(0.15, 0.1, 0.05)},
        "case1_rotor_fault": {"eso_rbf": cell(0.5, 0.5, 0.0), "ladrc": cell(0.2, 0.3, 0.1)},
        "experiment": {"eso_rbf": cell(1, 1, 1), "ladrc": cell(1, 1, 1)},
    }
    r = C.real_to_ideal(scs, cells)
    assert sorted(r) == ["case1_realistic", "case1_rotor_fault"]  # experiment names no ideal scenario
    assert r["case1_realistic"]["ideal"] == "case1"
    assert r["case1_realistic"]["eso_rbf"] == pytest.approx({"x": 3.0, "y": 1.0, "z": 4.0})
    assert r["case1_rotor_fault"]["ladrc"] == pytest.approx({"x": 2.0, "y": 3.0, "z": 2.0})
    # without its ideal scenario in the comparison a realistic one has no ratio
    assert C.real_to_ideal(scs[1:], {k: v for k, v in cells.items() if k != "case1"}) == {}
    table = "\n".join(C.ratio_table("default", r))
    assert "| case1_realistic (case1) | 3.00 / 1.00 / 4.00 | 1.50 / 1.00 / 1.00 |" in table


def test_compare_statistics_from_its_own_flights(tiny_compare):
    """comparison.json's numbers are the statistics of flights.csv's rows."""
    import csv

    _, _, out, _ = tiny_compare
    doc = json.loads((out / "comparison.json").read_text())
    rows = list(csv.DictReader(open(out / "flights.csv")))

    def col(gains, sc, alg, key):
        return [float(r[key]) for r in rows if (r["gains"], r["scenario"], r["algorithm"]) == (gains, sc, alg)]

    for gains in doc["gains"]:
        c = doc["by_gains"][gains]["scenarios"]["case1"]
        x_e, x_l = col(gains, "case1", "eso_rbf", "rmse_x"), col(gains, "case1", "ladrc", "rmse_x")
        assert c["eso_rbf"]["rmse"]["x"]["median"] == pytest.approx(np.median(x_e), rel=1e-12)
        assert c["ladrc"]["vs_eso_rbf"]["x"]["median_difference"] == pytest.approx(
            np.median(np.array(x_l) - np.array(x_e)), rel=1e-12
        )


def test_interrupted_compare_resumes_to_identical_files(tiny_compare):
    tmp, tuned, out, _ = tiny_compare
    cut = tmp / "cut"
    cut.mkdir()
    lines = (out / "flights.jsonl").read_bytes().splitlines(keepends=True)
    (cut / "flights.jsonl").write_bytes(b"".join(lines[:5]))
    (cut / "compare.json").write_bytes((out / "compare.json").read_bytes())
    r = fly(*compare_args(tmp, tuned, cut, "--workers", 0, "--resume"))
    assert r.returncode == 0, r.stderr
    assert "flew 11 " in r.stderr
    assert files(cut) == files(out)


@pytest.mark.parametrize(
    "args, words",
    [
        (["--scenarios", "nosuch"], "unknown scenario 'nosuch'"),
        (["--scenarios", "train_hover_gusts"], "train_hover_gusts is a training scenario"),
        (["--gains", "best"], "--gains takes default, tuned or tuned:DIR"),
        (["--algorithms", "nosuch"], "unknown algorithm 'nosuch'"),
        (["--seeds", "0"], "--seeds must be at least 1"),
    ],
)
def test_compare_refuses_bad_arguments_in_one_line(args, words, tmp_path):
    r = fly("compare", *args, "--out", tmp_path / "c")
    assert r.returncode == 2, r.stderr
    assert words in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_compare_refuses_tuned_gains_with_another_parameter_set(tiny_tune, tmp_path):
    tuned, _ = tiny_tune
    r = fly(
        "compare",
        "--gains",
        f"tuned:{tuned}",
        "--algorithms",
        "ladrc",
        "--params",
        "realistic",
        "--out",
        tmp_path / "c",
    )
    assert r.returncode == 2 and "were tuned with --params (none)" in r.stderr, r.stderr
    r = fly("compare", "--gains", f"tuned:{tmp_path / 'nosuch'}", "--algorithms", "ladrc", "--out", tmp_path / "c")
    assert r.returncode == 2 and "is not a folder of tuned gains" in r.stderr, r.stderr


# --- a law that has never been tuned --------------------------------------------------------------


def test_compare_flies_a_law_without_tuned_gains_with_its_defaults(tmp_path, capsys):
    """A law with no ALGORITHM.json (a new one, say): one line, and its tuned set is its defaults."""
    from quadsim.campaign import compare as C

    (tmp_path / "ladrc.json").write_text((pathlib.Path(T.TUNED_DIR) / "ladrc.json").read_text())
    sets = C.parse_gains(f"default,tuned:{tmp_path}", ["eso_rbf", "ladrc"], "realistic")
    assert [label for label, _, _ in sets] == ["default", f"tuned:{tmp_path}"]
    gains = sets[1][1]
    assert gains["eso_rbf"] == {} and gains["ladrc"] == T.load_tuned(str(tmp_path), "ladrc")["gains"]
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "no tuned gains for eso_rbf" in lines[0] and "its defaults" in lines[0], lines


@pytest.fixture
def _fixture_fmus(monkeypatch, controller_fmu, plant_fmu) -> None:
    import quadsim.build

    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))


def _without(monkeypatch, drop) -> None:
    """T.load_spaces leaves out the laws for which ``drop(name)`` is true."""
    load = T.load_spaces
    monkeypatch.setattr(T, "load_spaces", lambda fmu: {a: g for a, g in load(fmu).items() if not drop(a)})


def test_tune_refuses_a_law_without_a_search_space_in_one_line(monkeypatch, tmp_path, capsys, _fixture_fmus):
    from quadsim import cli

    _without(monkeypatch, lambda a: a == "pid")
    with pytest.raises(SystemExit) as e:
        cli.main(["tune", "pid", "--train", TRAIN, "--seeds", "1", "--budget", "1", "--out", str(tmp_path / "t")])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pid has no search space" in err[0] and "src/control/pid.rs" in err[0], err
    assert not (tmp_path / "t").exists()


def test_tune_all_leaves_out_a_law_without_a_search_space(monkeypatch, tmp_path, capsys, _fixture_fmus, controller_fmu):
    from quadsim import cli

    _without(monkeypatch, lambda a: a != "ladrc")
    short = short_copy(tmp_path, TRAIN, duration=1.5, onset=0.5)
    args = ["tune", "all", "--train", short, "--seeds", "1", "--budget", "1", "--workers", "0", "--quiet"]
    assert cli.main([*args, "--out", str(tmp_path / "t")]) == 0
    err = capsys.readouterr().err.splitlines()
    left_out = [line for line in err if "left out" in line]
    others = len(modeldesc.algorithm_names(controller_fmu)) - 1
    assert len(left_out) == others and all("has no search space" in line for line in left_out), err
    assert sorted(p.name for p in (tmp_path / "t").glob("*.json")) == ["ladrc.json", "tune.json"]


def _description(controller_fmu, tmp_path, edit) -> str:
    """The controller FMU's modelDescription.xml with ``edit(text)`` applied, as a file."""
    import zipfile

    with zipfile.ZipFile(controller_fmu) as z:
        text = z.read("modelDescription.xml").decode()
    folder = tmp_path / f"description{len(list(tmp_path.iterdir()))}"
    folder.mkdir()
    path = folder / "modelDescription.xml"
    path.write_text(edit(text))
    return str(path)


def test_the_boxes_come_from_the_fmus_declarations_in_their_order(controller_fmu, tmp_path):
    """Each law's box is read from the annotations of its gains in the model description, in
    its order; the committed tuned gains were tuned in exactly these boxes."""
    spaces = T.load_spaces(controller_fmu)
    assert set(spaces) <= set(modeldesc.algorithm_names(controller_fmu)), sorted(spaces)
    order = [v.name for v in modeldesc.model_description(controller_fmu).modelVariables]
    for space in spaces.values():
        names = [g.name for g in space]
        assert names == sorted(names, key=order.index)
    assert spaces["pid"][0] == T.Gain("pid_kp", 0.5, 40.0, log=True)
    assert spaces["eso_rbf"][-1] == T.Gain("adaptive_law", choices=("paper", "e_modification", "normalized"))
    for a in _tuned_laws(controller_fmu):
        assert T.search_space_doc(spaces[a]) == T.load_tuned(T.TUNED_DIR, a)["search_space"], a
    # the same from a modelDescription.xml on its own
    assert T.load_spaces(_description(controller_fmu, tmp_path, lambda t: t)) == spaces


def test_a_box_of_no_algorithm_or_malformed_is_named(controller_fmu, tmp_path):
    from quadsim.common import UsageError

    stray = _description(controller_fmu, tmp_path, lambda t: t.replace('group="pid"', 'group="nope"', 1))
    with pytest.raises(
        UsageError, match="tuning box of pid_kp is in the group 'nope', which is none of its algorithms"
    ):
        T.load_spaces(stray)
    bad = _description(controller_fmu, tmp_path, lambda t: t.replace('log="true"', 'log="yes"', 1))
    with pytest.raises(UsageError, match="the tuning box of omega_o is malformed"):
        T.load_spaces(bad)


def _tuned_laws(controller_fmu) -> list[str]:
    """The controller's laws that have committed tuned gains; a tuned file of an unknown law fails."""
    files = {p.name[: -len(".json")] for p in pathlib.Path(T.TUNED_DIR).glob("*.json")}
    algs = modeldesc.algorithm_names(controller_fmu)
    assert files <= set(algs), f"tuned gains of unknown laws: {sorted(files - set(algs))}"
    return [a for a in algs if a in files]


def test_committed_tuned_gains_are_complete(controller_fmu):
    """scripts/quadsim/tuned/ holds the controllers' gains (a law not tuned yet flies its
    defaults), each inside its search box, with the command that produced them."""
    from quadsim.campaign.compare import TUNED_DIR

    tuned = _tuned_laws(controller_fmu)
    assert tuned, f"no tuned gains in {TUNED_DIR}"
    for a in tuned:
        doc = T.load_tuned(TUNED_DIR, a)
        assert doc["command"].startswith("scripts/fly tune ")
        assert all(S.is_training(n) for n in doc["training"]["scenarios"])
        for g in T.load_spaces(controller_fmu)[a]:
            v = doc["gains"][g.name]
            assert (v in g.choices) if g.choices else (g.low <= v <= g.high)


def test_the_fmus_defaults_are_the_committed_tuned_gains(controller_fmu):
    """The controller FMU's start values of every law's gains are the committed tuning
    (scripts/quadsim/tuned/ALGORITHM.json), number for number, so a new tuning cannot leave the
    FMU's defaults behind; a tuning the file marks ``"adopted": false`` (with its reason) leaves
    the published gains, the preset, as the start values."""
    from quadsim import parameter_sets
    from quadsim.campaign.compare import TUNED_DIR

    md = modeldesc.model_description(controller_fmu)
    by_name = {v.name: v for v in md.modelVariables}
    paper = parameter_sets.load("paper").controller
    for a in _tuned_laws(controller_fmu):
        doc = T.load_tuned(TUNED_DIR, a)
        if not doc.get("adopted", True):
            assert len(doc.get("not_adopted_because", "")) > 40, a
            for name in doc["gains"]:
                assert float(by_name[name].start) == float(paper.get(name, by_name[name].start)), name
            continue
        for name, v in doc["gains"].items():
            var = by_name[name]
            if var.type == "Enumeration":
                start = next(i.name for i in var.declaredType.items if int(i.value) == int(var.start))
                assert start == v, f"{a}.{name}: the FMU's start value {start} is not the tuned {v}"
            else:
                assert float(var.start) == v, f"{a}.{name}: the FMU's start value {var.start} is not the tuned {v!r}"


def test_a_tune_stopped_by_sigint_resumes_to_the_files_of_an_uninterrupted_one(tmp_path):
    """The real thing: SIGINT while flights land (exit 130, the message says --resume), then
    --resume ends with the files of a tune that was never stopped."""
    import signal
    import time

    args = ["tune", "ladrc", "--train", TRAIN, "--seeds", 10, "--budget", 4, "--workers", 0, "--quiet"]
    whole = tmp_path / "whole"
    r = fly(*args, "--out", whole)
    assert r.returncode == 0, r.stderr
    cut = tmp_path / "cut"
    proc = subprocess.Popen([FLY, *map(str, args), "--out", str(cut)], stderr=subprocess.PIPE, text=True)
    cache = cut / "flights.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if cache.exists() and cache.read_bytes().count(b"\n") >= 3:
            proc.send_signal(signal.SIGINT)
            break
        time.sleep(0.01)
    _, err = proc.communicate(timeout=120)
    if proc.returncode == 0:
        pytest.skip("the tune finished before it could be interrupted")
    assert proc.returncode == 130, err
    assert "--resume" in err
    landed = cache.read_bytes().count(b"\n")
    assert 3 <= landed < 40
    r = fly(*args, "--out", cut, "--resume")
    assert r.returncode == 0, r.stderr
    assert f"flew {40 - landed} flight(s)" in r.stderr
    assert files(cut) == files(whole)
