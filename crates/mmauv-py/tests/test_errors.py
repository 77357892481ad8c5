"""Bad input: ScenarioError with the CLI's messages, one Problem per problem; divergence is a
status, not an exception."""

import warnings

import pytest

import mmauv
from conftest import run_cli


def cli_error(cli, *args):
    p = run_cli(cli, *args, check=False)
    assert p.returncode == 2, p.stderr
    assert p.stderr.startswith("error: ")
    return p.stderr[len("error: "):].rstrip("\n")


def test_scenario_error_is_a_value_error_with_the_clis_message(cli):
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.check("paper-nominal", set={"controller.k_e": -1, "controller.k_ee": 3})
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error(
        cli, "check", "paper-nominal", "--set", "controller.k_e=-1", "--set", "controller.k_ee=3"
    )
    p = e.value.problems
    assert [x.path for x in p] == ["controller.k_e", "controller.k_ee"]
    assert p[0].location == "--set controller.k_e=-1"
    assert p[0].message.startswith("= -1: expected a gain, kg/s")
    assert "did you mean `k_e`?" in p[1].message
    assert str(p[0]) == "--set controller.k_e=-1: controller.k_e: " + p[0].message


def test_a_file_with_problems_has_the_clis_message_with_lines(cli, tmp_path):
    text = mmauv.show("paper-nominal").replace("k_e = 30.0", "k_e = -30.0")
    text = text.replace("f_max = 500.0", 'f_max = "fast"')
    assert "-30.0" in text and '"fast"' in text
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run(str(path))
    assert str(e.value) == cli_error(cli, "check", str(path))
    assert len(e.value.problems) == 2
    assert all(p.location.startswith(f"{path}:") for p in e.value.problems)
    # The same text as a string: located in it, named <string>.
    with pytest.raises(mmauv.ScenarioError) as s:
        mmauv.run(text)
    assert str(s.value) == str(e.value).replace(str(path), "<string>")


def test_dicts_name_the_key_path_of_bad_values():
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run({"name": "x", "controller": {"k_e": None, "delta": [0.1, object()]}})
    paths = [p.path for p in e.value.problems]
    assert paths == ["controller.k_e"] or paths == ["controller.k_e", "controller.delta[1]"]
    assert "= None: a NoneType is not a scenario value" in str(e.value)
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run({"name": "x", "controller": {"k_ee": 1.0}})
    assert e.value.problems[0].path == "controller.k_ee"
    assert e.value.problems[0].location is None
    assert str(e.value).startswith("<dict>: ")


def test_bad_set_values_and_types():
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run("paper-nominal", set={"controller.k_e": None})
    assert e.value.problems[0].location == "--set controller.k_e=None"
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run("paper-nominal", set={"simulation.duration": 10**30})
    assert "out of the range of a TOML integer" in str(e.value)
    with pytest.raises(TypeError):
        mmauv.run("paper-nominal", set=["controller.k_e=5"])
    with pytest.raises(TypeError):
        mmauv.run(42)


def test_unknown_presets_and_unreadable_files(cli):
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run("paper-nominl")
    assert str(e.value) == cli_error(cli, "check", "paper-nominl")
    assert "presets: paper-nominal" in str(e.value)
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.show("nope")
    assert str(e.value) == cli_error(cli, "show", "nope")
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.run("name = 'x'\n[controller\n")
    assert "not valid TOML" in str(e.value)


def test_warnings_are_scenario_warnings():
    with pytest.warns(mmauv.ScenarioWarning, match="sampled servo loop"):
        r = mmauv.run("paper-nominal", set={"controller.k_w": 40, "simulation.duration": 20, "simulation.settle_time": 10})
    assert len(r.warnings) == 1 and r.warnings[0].path == "controller.k_w"
    with warnings.catch_warnings():
        warnings.simplefilter("error", mmauv.ScenarioWarning)
        with pytest.raises(mmauv.ScenarioWarning):
            mmauv.check("paper-nominal", set={"controller.k_w": 40})


def test_a_divergence_is_a_status_not_an_exception(cli, tmp_path):
    with pytest.warns(mmauv.ScenarioWarning):
        r = mmauv.run("paper-nominal", set={"controller.k_w": 40})
    assert r.status == "diverged"
    assert r.summary["status"] == "diverged"
    p = run_cli(cli, "run", "paper-nominal", "--set", "controller.k_w=40", "--out", tmp_path, "--no-plots")
    assert p.returncode == 1
    import json

    cli_summary = json.loads((tmp_path / "summary.json").read_text())
    assert r.summary == cli_summary
    d = r.divergence
    assert d["t"] == r.summary["diverged_at"]
    assert d["message"] in p.stderr
    assert set(d["state"]) == set(mmauv.STATE_NAMES)
    assert len(r) == r.summary["samples"] and r.timeseries["t"][-1] < d["t"]


@pytest.mark.parametrize("key", ["controller..k_e", ".controller.k_e", "controller.k_e.", ""])
def test_malformed_set_key_paths_are_refused_as_the_clis_set_refuses_them(cli, key):
    p = run_cli(cli, "check", "paper-nominal", "--set", f"{key}=5", check=False)
    assert p.returncode == 2, p.stderr
    # clap's frame around the library's message: invalid value '...' for '--set <KEY=VALUE>': MESSAGE
    message = p.stderr.split("for '--set <KEY=VALUE>': ", 1)[1].split("\n", 1)[0]
    assert message.startswith(f"`{key}=5`: ")
    calls = [
        lambda: mmauv.check("paper-nominal", set={key: 5}),
        lambda: mmauv.run("paper-nominal", set={key: 5}),
        lambda: mmauv.Simulation("paper-nominal", set={key: 5}),
        lambda: mmauv.campaign("paper-robustness-mc", set={key: 5}),
    ]
    for call in calls:
        with pytest.raises(mmauv.ScenarioError) as e:
            call()
        assert [x.message for x in e.value.problems] == [message]
        assert str(e.value) == f"set: 1 problem found:\n  {message}"


def test_the_wrong_kind_of_input_is_named():
    scenario_text = mmauv.show("paper-nominal")
    campaign_text = mmauv.show("paper-robustness-mc")
    cases = [
        (lambda: mmauv.run(campaign_text), "base: this is a campaign (it has `base`), not a scenario"),
        (lambda: mmauv.check({"base": "paper-nominal", "runs": 2}), "this is a campaign (it has `base`), not a scenario"),
        (lambda: mmauv.campaign(scenario_text), "simulation: this is a scenario (it has [simulation]), not a campaign"),
        (lambda: mmauv.campaign("paper-nominal"), "`paper-nominal` is a scenario preset, not a campaign"),
        (lambda: mmauv.run("paper-robustness-mc"), "`paper-robustness-mc` is a campaign preset, not a scenario"),
    ]
    for call, expected in cases:
        with pytest.raises(mmauv.ScenarioError) as e:
            call()
        assert expected in str(e.value)
        assert "did you mean" not in str(e.value) and "unknown key" not in str(e.value)
