"""mmauv.campaign: the CLI's runs.csv and aggregate, identical for any thread count."""

import csv
import json

import numpy as np
import pytest

import mmauv
from conftest import assert_bitwise, run_cli

SPEC = """
name = "py-test"
base = "paper-robustness"
runs = 3
seed = 7
set = ["simulation.duration=60", "simulation.settle_time=20"]
[success]
max_abs_ey_settled = 0.3
[keep]
worst = 2
by = "max_abs_ey_settled"
[[vary]]
key = "controller.k_e"
values = [10.0, 30.0]
[[vary]]
key = "controller.model_error.m11"
uniform = { low = -0.05, high = 0.05 }
"""


def test_a_campaign_equals_the_clis_runs_csv_and_aggregate(cli, tmp_path):
    path = tmp_path / "c.toml"
    path.write_text(SPEC)
    run_cli(cli, "campaign", path, "--out", tmp_path / "out", "--no-plots", "--threads", "2")
    with open(tmp_path / "out" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    c = mmauv.campaign(SPEC, threads=2)
    assert len(c) == len(rows) == 6
    assert list(c.runs) == list(rows[0])
    for name, values in c.runs.items():
        given = [r[name] for r in rows]
        if values.dtype == np.float64:
            assert_bitwise(values, [float(v) if v else np.nan for v in given], name)
        elif values.dtype == np.bool_:
            assert [str(v).lower() for v in values] == given, name
        elif name == "index":
            assert values.tolist() == [int(v) for v in given]
        else:
            assert [("" if v is None else v) for v in values] == given, name
    agg = json.loads((tmp_path / "out" / "aggregate.json").read_text())
    for w in agg["worst"]:
        del w["folder"]
    assert c.aggregate == agg


def test_thread_count_and_form_do_not_change_the_results():
    tomllib = pytest.importorskip("tomllib")

    one = mmauv.campaign(SPEC, threads=1)
    two = mmauv.campaign(tomllib.loads(SPEC), threads=2)
    assert one.aggregate == two.aggregate
    for name, values in one.runs.items():
        if values.dtype == np.float64:
            assert_bitwise(two.runs[name], values, name)
        else:
            assert list(two.runs[name]) == list(values), name


def test_campaign_errors():
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.campaign(SPEC.replace('key = "controller.k_e"', 'key = "controller.k_ee"'))
    assert "k_ee" in str(e.value)
    with pytest.raises(mmauv.ScenarioError) as e:
        mmauv.campaign(SPEC, set={"controller.k_e": -1})
    assert e.value.problems[0].location == "--set controller.k_e=-1"
    with pytest.raises(ValueError, match="threads = 0"):
        mmauv.campaign(SPEC, threads=0)
    with pytest.raises(mmauv.ScenarioError, match="cannot read campaign"):
        mmauv.campaign("no-such-campaign")


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    c = mmauv.campaign(SPEC)
    df = c.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 6
    assert df["status"].tolist() == ["ok"] * 6
