"""mmauv.run against the command line: the same arrays bit for bit, the same summary and files."""

import json

import numpy as np
import pytest

import mmauv
from conftest import assert_bitwise, read_csv_columns, run_cli

PRESETS = ["paper-nominal", "paper-robustness", "rigid-body-nominal"]


@pytest.mark.parametrize("preset", PRESETS)
def test_preset_arrays_equal_the_clis_timeseries_csv_bit_for_bit(cli, tmp_path, preset):
    run_cli(cli, "run", preset, "--out", tmp_path, "--no-plots")
    header, cols = read_csv_columns(tmp_path / "timeseries.csv")
    r = mmauv.run(preset)
    assert list(r.timeseries) == header
    for name in header:
        assert_bitwise(r.timeseries[name], cols[name], f"{preset}: {name}")
    assert r.summary == json.loads((tmp_path / "summary.json").read_text())
    assert r.scenario == (tmp_path / "scenario.toml").read_text()
    assert r.status == "ok" and r.divergence is None
    assert len(r) == len(cols["t"]) == 10001


def test_overrides_match_the_clis_set(cli, tmp_path):
    run_cli(
        cli, "run", "paper-nominal", "--out", tmp_path, "--no-plots",
        "--set", "controller.k_e=50", "--set", "moving_mass.end_stops=false",
        "--set", "controller.delta=[-0.02, 0.0]",
    )
    _, cols = read_csv_columns(tmp_path / "timeseries.csv")
    r = mmauv.run(
        "paper-nominal",
        set={"controller.k_e": 50, "moving_mass.end_stops": False, "controller.delta": [-0.02, 0.0]},
    )
    for name, values in cols.items():
        assert_bitwise(r.timeseries[name], values, name)


def test_every_form_of_scenario_gives_the_same_run(tmp_path):
    text = mmauv.show("paper-nominal")
    path = tmp_path / "s.toml"
    path.write_text(text)
    tomllib = pytest.importorskip("tomllib")

    forms = [
        mmauv.run("paper-nominal"),
        mmauv.run(str(path)),
        mmauv.run(path),
        mmauv.run(text),
        mmauv.run(tomllib.loads(text)),
    ]
    for other in forms[1:]:
        assert other.scenario == forms[0].scenario
        for name, values in forms[0].timeseries.items():
            assert_bitwise(other.timeseries[name], values, name)


def test_numpy_values_are_accepted_in_dicts():
    a = mmauv.run("paper-nominal", set={"controller.k_e": np.float64(50.0), "simulation.duration": np.int64(20)})
    b = mmauv.run("paper-nominal", set={"controller.k_e": 50.0, "simulation.duration": 20})
    assert_bitwise(a.timeseries["x"], b.timeseries["x"], "x")
    assert len(a) == 201


def test_results_are_identical_run_to_run_and_across_threads():
    from concurrent.futures import ThreadPoolExecutor

    first = mmauv.run("paper-robustness")
    with ThreadPoolExecutor(2) as pool:
        others = list(pool.map(lambda _: mmauv.run("paper-robustness"), range(4)))
    for r in others:
        for name, values in first.timeseries.items():
            assert_bitwise(r.timeseries[name], values, name)
        assert r.summary == first.summary


def test_write_gives_the_clis_files(cli, tmp_path):
    run_cli(cli, "run", "paper-nominal", "--out", tmp_path / "cli")
    r = mmauv.run("paper-nominal")
    files = r.write(tmp_path / "py")
    entries = sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert sorted(p.name for p in (tmp_path / "py").iterdir()) == entries
    # What write() returns is the outputs; the dot files are mmauv's own
    # bookkeeping of the folder (its list of files and its lock).
    names = [n for n in entries if not n.startswith(".")]
    assert {".mmauv-files", ".mmauv.lock"} <= set(entries)
    assert sorted(p.name for p in files) == names
    for name in names:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name


def test_write_refuses_a_folder_it_cannot_create(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError) as e:
        mmauv.run("paper-nominal", set={"simulation.duration": 1}).write(blocker / "out")
    assert "cannot write" in str(e.value)


def test_the_columns_are_the_recorders_buffers_not_copies():
    r = mmauv.run("paper-nominal", set={"simulation.duration": 10})
    for name, a in r.timeseries.items():
        # numpy does not own the data: it is the Rust Vec, kept alive by the array's base.
        assert not a.flags["OWNDATA"] and a.base is not None, name
        assert a.flags["C_CONTIGUOUS"] and a.flags["WRITEABLE"], name


def test_arrays_are_float64_units_and_pandas():
    r = mmauv.run("paper-nominal", set={"simulation.duration": 10})
    assert all(a.dtype == np.float64 and a.shape == (101,) for a in r.timeseries.values())
    assert r.units["x"] == "m" and r.units["theta"] == "rad" and r.units["F"] == "N"
    assert r.timeseries is not None and r.timeseries["t"][-1] == 10.0
    pd = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(r.timeseries)
    assert df.attrs["units"]["y"] == "m"
    assert (df["x"].to_numpy() == r.timeseries["x"]).all()


def test_presets_show_and_check(cli):
    listed = run_cli(cli, "presets").stdout.splitlines()
    assert list(mmauv.presets()) == [line.split()[0] for line in listed]
    for name in mmauv.presets():
        assert mmauv.show(name) == run_cli(cli, "show", name).stdout
    c = mmauv.check("paper-robustness")
    assert c["message"] == run_cli(cli, "check", "paper-robustness").stdout.strip()
    assert c["rows"] == 10001 and c["warnings"] == []
    assert mmauv.run("paper-robustness").scenario == c["scenario"]


CTRL_C_SCRIPT = """
import sys
import time

import mmauv

what = sys.argv[1]
long = {"simulation.duration": 2e5, "simulation.settle_time": 1}
if what == "write":
    result = mmauv.run("paper-nominal", set={**long, "simulation.duration": 5e4})
print("ready", flush=True)
started = time.monotonic()
try:
    if what == "run":
        mmauv.run("paper-nominal", set=long)
    elif what == "write":
        result.write("o", plots=False)
    else:
        mmauv.campaign("paper-robustness-mc", set={"simulation.duration": 2e4}, threads=1)
except BaseException as e:
    print(type(e).__name__, flush=True)
    print(f"{time.monotonic() - started:.3f}", flush=True)
    raise
print("finished", flush=True)
"""


@pytest.mark.parametrize("what", ["run", "write", "campaign"])
def test_ctrl_c_stops_a_long_call_with_keyboard_interrupt(tmp_path, what):
    """SIGINT (Ctrl-C) during a long mmauv.run, Result.write or mmauv.campaign, GIL released:
    the call stops within a fraction of a second and raises KeyboardInterrupt (not a
    PanicException), the process ends as an interrupted Python does, and write leaves no file
    of the run, whole or in part."""
    import signal
    import subprocess
    import sys
    import time

    p = subprocess.Popen(
        [sys.executable, "-c", CTRL_C_SCRIPT, what],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=tmp_path,
    )
    try:
        assert p.stdout.readline() == "ready\n"
        time.sleep(0.3)
        assert p.poll() is None, "the call ended before the signal"
        p.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = p.communicate(timeout=30)
        waited = time.monotonic() - sent
    finally:
        p.kill()
        p.wait()
    lines = out.split()
    assert lines[:1] == ["KeyboardInterrupt"], f"{out}\n{err}"
    assert "PanicException" not in err and "panicked" not in err, err
    assert p.returncode == -signal.SIGINT, err
    assert waited < 5, f"stopped {waited:.1f} s after Ctrl-C"
    if what == "write":
        left = sorted(f.name for f in (tmp_path / "o").iterdir())
        assert all(f in (".mmauv-files", ".mmauv.lock") for f in left), left
