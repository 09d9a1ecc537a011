"""Parameter sets (``--params``): documented FMU configurations flown on top of any scenario."""

from __future__ import annotations

import json

import pytest

from quadsim import cli, modeldesc, runner
from quadsim import parameter_sets as PS
from quadsim import scenarios as S


@pytest.mark.parametrize("name", PS.names())
def test_every_set_is_valid_on_every_scenario(name, controller_fmu, plant_fmu) -> None:
    ps = PS.load(name)
    assert ps.choices, f"{name}: say why each value (choices)"
    cmd, pmd = modeldesc.model_description(controller_fmu), modeldesc.model_description(plant_fmu)
    algorithms = modeldesc.algorithm_names(controller_fmu)
    for sc in S.load_all():
        runner.check_parameters(cmd, pmd, S.apply_parameter_set(sc, ps), algorithms, {})


def test_precedence_scenario_set_algorithm_then_command_line(tmp_path) -> None:
    f = tmp_path / "t.json"
    f.write_text(
        json.dumps(
            {
                "name": "t",
                "controller": {"kp": 4.0, "mftsmc_filter_order": 1},
                "plant": {"measurement_noise": False},
                "algorithm_params": {"ladrc": {"controller": {"kp": 3.0}}},
                "choices": {"why": "a test"},
            }
        )
    )
    # A scenario with a per-algorithm value of its own.
    base = json.loads(open(S.load_file("case1_realistic").path).read())
    base["algorithm_params"] = {"mftsmc": {"controller": {"mftsmc_filter_order": 2}}}
    g = tmp_path / "s.json"
    g.write_text(json.dumps(base))
    sc = S.apply_parameter_set(S.load(str(g)), PS.load(str(f)))
    assert sc.parameter_set == "t"
    cp, pp = sc.parameters("eso_rbf", 7)
    assert cp["kp"] == 4.0 and pp["measurement_noise"] is False and pp["seed"] == 7
    # The set's general value beats the scenario's per-algorithm one of the same name ...
    assert sc.parameters("mftsmc")[0]["mftsmc_filter_order"] == 1
    # ... its own per-algorithm values beat its general ones, and --set beats everything.
    assert sc.parameters("ladrc")[0]["kp"] == 3.0
    assert sc.parameters("ladrc", sets={"controller": {"kp": 2.0}})[0]["kp"] == 2.0
    # The scenario itself is unchanged.
    assert S.load(str(g)).parameters("mftsmc")[0]["mftsmc_filter_order"] == 2


def test_unknown_set_and_bad_values_are_refused_in_one_line(
    tmp_path, capsys, monkeypatch, controller_fmu, plant_fmu
) -> None:
    import quadsim.build

    with pytest.raises(cli.UsageError, match="unknown parameter set 'nosuch'"):
        cli.load_scenario("case1", "nosuch")
    monkeypatch.setattr(quadsim.build, "ensure_fmus", lambda quiet=False: (controller_fmu, plant_fmu))
    f = tmp_path / "bad.json"
    f.write_text(json.dumps({"name": "bad", "controller": {"kp": -1.0}, "choices": {"why": "x"}}))
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as e:
        cli.main(["run", "case1", "--params", str(f), "--duration", "21", "--out", str(out)])
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "with parameter set bad" in err[0] and "kp" in err[0], err
    assert not out.exists()
