"""The golden flights (quadsim.golden): every scenario with every algorithm, flown short through the
project's master, must give exactly the bits committed in tests/golden/flights.json; and the
golden command's comparison, summary and arguments.
"""

import copy
import json
import time

import pytest

from quadsim import cli, golden, modeldesc
from quadsim import scenarios as S


@pytest.fixture(scope="module")
def committed():
    return golden.load()


@pytest.fixture(autouse=True)
def _use_fixture_fmus(monkeypatch, controller_fmu, plant_fmu) -> None:
    """The CLI flies the FMUs of the pytest run and never starts a cargo build from a test."""
    import quadsim.build

    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))


def test_every_flight_gives_the_committed_bits(committed, controller_fmu, plant_fmu) -> None:
    t0 = time.perf_counter()
    flown = golden.fly(controller_fmu, plant_fmu)
    seconds = time.perf_counter() - t0
    n = len(golden._flights(flown))
    print(f"\n{n} golden flights in {seconds:.1f} s")
    lines = golden.differences(committed, flown)
    assert not lines, (
        f"{len(lines)} difference(s) from tests/golden/flights.json (if the change is intended, regenerate it "
        "with scripts/fly golden --write and commit it saying why):\n" + "\n".join(lines)
    )


def test_the_file_covers_every_scenario_and_algorithm_and_is_written_canonically(committed, controller_fmu) -> None:
    algorithms = modeldesc.algorithm_names(controller_fmu)
    assert sorted(committed["scenarios"]) == S.names()
    for name, body in committed["scenarios"].items():
        assert sorted(body["flights"]) == sorted(algorithms), name
    with open(golden.GOLDEN_PATH, encoding="utf-8") as f:
        assert f.read() == golden.dumps(committed), "the golden file is not as golden.dumps writes it"
    columns = committed["columns"]
    assert columns[0] == "time" and columns[1:] == sorted(columns[1:])


def test_every_disturbance_acts_within_the_golden_flights(committed) -> None:
    """Disturbances a scenario times itself are moved into the flight (a rotor fault, the pushes)."""
    for name, body in committed["scenarios"].items():
        sc = S.load(name)
        plant = body["set"].get("plant", {})
        if sc.plant.get("fault_rotor", 0):
            assert plant["fault_onset"] < golden.DURATION, name
        if sc.plant.get("push_count", 0):
            assert golden.ONSET + plant["push_window"] + sc.plant.get("push_duration", 0.2) < golden.DURATION, name


def _changed(doc):
    """A copy of ``doc`` with one flight's column ``x_true`` changed at its end."""
    new = copy.deepcopy(doc)
    entry = new["scenarios"]["case1"]["flights"]["eso_rbf"]
    final, digest = entry["columns"]["x_true"]
    entry["columns"]["x_true"] = [(float.fromhex(final) + 0.5).hex(), "0" * len(digest)]
    entry["sha256"] = "0" * 64
    return new


def test_a_difference_names_the_flight_its_first_column_and_the_size(committed) -> None:
    new = _changed(committed)
    lines = golden.differences(committed, new)
    assert len(lines) == 1
    assert lines[0].startswith("case1/eso_rbf: 1 of ")
    assert "first x_true" in lines[0] and "|difference| 0.5" in lines[0], lines[0]
    assert "largest final-value difference 0.5 in x_true" in lines[0]
    # a column that differs only before the end
    entry = copy.deepcopy(committed)
    e = entry["scenarios"]["case2"]["flights"]["pid"]
    e["columns"]["u1"][1] = "f" * golden.DIGEST_HEX
    (line,) = golden.differences(committed, entry)
    assert "first u1" in line and "the series differ before the end" in line


def test_the_summary_counts_changed_new_and_removed_flights(committed) -> None:
    new = _changed(committed)
    del new["scenarios"]["case2"]["flights"]["pid"]
    new["scenarios"]["case3"]["flights"]["extra"] = new["scenarios"]["case3"]["flights"]["smc"]
    text = golden.summary(committed, new)
    n = len(golden._flights(new))
    assert text.splitlines()[0] == f"{n} flights: {n - 2} the same, 1 changed, 1 new, 1 removed"
    assert "  case2/pid: removed (no longer flown)" in text
    assert "  case3/extra: new" in text
    assert golden.summary(committed, committed).splitlines() == [
        f"{n} flights: {n} the same, 0 changed, 0 new, 0 removed"
    ]


def test_dumps_is_deterministic_and_round_trips(committed) -> None:
    text = golden.dumps(committed)
    assert json.loads(text) == committed
    shuffled = json.loads(json.dumps(committed, sort_keys=False))
    shuffled["scenarios"] = dict(reversed(list(shuffled["scenarios"].items())))
    assert golden.dumps(shuffled) == text


def test_golden_bad_arguments_exit_2_with_one_line(tmp_path, capsys) -> None:
    for argv in (
        ["golden", "--bogus"],
        ["golden", "--write", "--file", str(tmp_path / "missing" / "flights.json")],
        ["golden", "--file", str(tmp_path)],
    ):
        with pytest.raises(SystemExit) as e:
            cli.main(argv)
        assert e.value.code == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "error" in err, (argv, err)


def test_golden_check_of_a_missing_file_says_how_to_write_it(tmp_path, capsys) -> None:
    assert cli.main(["golden", "--file", str(tmp_path / "none.json"), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "scripts/fly golden --write" in err and len(err.strip().splitlines()) == 1


def test_golden_command_checks_and_writes(committed, tmp_path, monkeypatch, capsys) -> None:
    """The command's exit statuses and output, with the flying replaced by given documents."""
    path = tmp_path / "flights.json"
    path.write_text(golden.dumps(committed), encoding="utf-8")
    flown = {"doc": committed}
    monkeypatch.setattr(golden, "fly", lambda c, p, log=None: flown["doc"])
    assert cli.main(["golden", "--file", str(path), "--quiet"]) == 0
    assert capsys.readouterr().out.splitlines()[0].endswith("0 changed, 0 new, 0 removed")
    flown["doc"] = _changed(committed)
    assert cli.main(["golden", "--file", str(path), "--quiet"]) == 1
    out, err = capsys.readouterr()
    assert "1 changed" in out and "case1/eso_rbf:" in out
    assert "scripts/fly golden --write" in err
    assert cli.main(["golden", "--file", str(path), "--write", "--quiet"]) == 0
    assert "case1/eso_rbf:" in capsys.readouterr().out
    assert path.read_text(encoding="utf-8") == golden.dumps(flown["doc"])
    assert cli.main(["golden", "--file", str(path), "--quiet"]) == 0
