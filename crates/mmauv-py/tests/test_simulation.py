"""mmauv.Simulation: stepped from Python, with the built-in controller or one written in Python."""

import math

import numpy as np
import pytest

import mmauv
from conftest import assert_bitwise, read_csv_columns

# The columns a command from outside leaves as they are: all but s_c and the controller's signals.
def common_columns(r):
    sim = mmauv.Simulation(r.name)
    return [c for c in r.timeseries if c not in sim.signals and c != "s_c"]


def drive_builtin(sim):
    while not sim.done:
        sim.step()
    return sim.result()


@pytest.mark.parametrize("preset", ["paper-nominal", "paper-robustness"])
def test_step_with_the_builtin_controller_is_mmauv_run(preset):
    sim = mmauv.Simulation(preset)
    assert sim.t == 0.0 and sim.index == 0 and sim.status == "running"
    r = drive_builtin(sim)
    ref = mmauv.run(preset)
    assert list(r.timeseries) == list(ref.timeseries)
    for name, values in ref.timeseries.items():
        assert_bitwise(r.timeseries[name], values, name)
    assert r.summary == ref.summary
    assert sim.status == "ok" and sim.t == sim.duration == 1000.0
    assert sim.result() is r


def python_backstepping(sim):
    """A 'Python controller' that reproduces the built-in backstepping by calling it."""
    c = sim.controller_command()
    return c["thrust"], c["w1c"]


@pytest.mark.parametrize("preset", ["paper-nominal", "paper-robustness"])
def test_a_python_controller_calling_the_builtin_one_matches_run(preset):
    sim = mmauv.Simulation(preset)
    while not sim.done:
        sim.step(*python_backstepping(sim))
    r = sim.result()
    ref = mmauv.run(preset)
    for name in common_columns(ref):
        assert_bitwise(r.timeseries[name], ref.timeseries[name], name)
    # A command from outside publishes no signals and no commanded offset.
    assert np.isnan(r.timeseries["s_c"]).all() and np.isnan(r.timeseries["V3"]).all()
    for k, v in ref.summary.items():
        if k != "frac_s_saturated":
            assert r.summary[k] == v, k
    assert r.summary["frac_s_saturated"] is None


def test_the_builtin_controller_is_asked_once_per_sample():
    """With the finite-difference alpha_dot the controller remembers the previous sample: asking
    it twice per sample would change the run. It is asked once, however often Python asks."""
    preset, fd = "paper-nominal", {"controller.alpha_dot": "finite-difference"}
    ref = mmauv.run(preset, set=fd)
    sim = mmauv.Simulation(preset, set=fd)
    while not sim.done:
        a = sim.controller_command()
        b = sim.controller_command()
        assert a == b
        sim.step()
    r = sim.result()
    for name, values in ref.timeseries.items():
        assert_bitwise(r.timeseries[name], values, name)
    # And a Python controller that asks it, then applies the same command itself.
    sim = mmauv.Simulation(preset, set=fd)
    while not sim.done:
        sim.controller_command()
        sim.step(*python_backstepping(sim))
    for name in common_columns(ref):
        assert_bitwise(sim.result().timeseries[name], ref.timeseries[name], name)


def test_a_python_controller_runs_against_the_plant_and_its_end_stops():
    """A crude depth-keeping law written in Python: full thrust and a servo that shifts the
    mass nose-down whenever the vehicle is above the reference."""
    sim = mmauv.Simulation("paper-nominal", set={"simulation.duration": 100})
    f_min, f_max = sim.thrust_limits
    half_slot = 0.1
    while not sim.done:
        st, ref = sim.state, sim.reference
        w1c = 0.05 * np.sign(st["y"] - ref["y_d"]) - 0.5 * st["s_dot"]
        sim.step(2.0, w1c)
    r = sim.result()
    assert r.status == "ok" and len(r) == 1001
    assert (np.abs(r.timeseries["s"]) <= half_slot).all(), "the end stops hold the mass"
    assert r.timeseries["contacts"][-1] > 0
    assert (r.timeseries["F"] == 2.0).all() and r.timeseries["x"][-1] > 1.0


def test_a_diverging_simulation_ends_with_a_status():
    with pytest.warns(mmauv.ScenarioWarning):
        sim = mmauv.Simulation("paper-nominal", set={"controller.k_w": 40})
    while not sim.done:
        sim.step()
    assert sim.status == "diverged"
    d = sim.divergence
    assert d is not None and 1.0 < d["t"] < 10.0
    assert sim.state == d["state"]
    with pytest.warns(mmauv.ScenarioWarning):
        ref = mmauv.run("paper-nominal", set={"controller.k_w": 40})
    r = sim.result()
    assert r.status == "diverged" and r.summary == ref.summary
    for name, values in ref.timeseries.items():
        assert_bitwise(r.timeseries[name], values, name)
    # Commands far beyond what the servo can follow diverge too.
    sim = mmauv.Simulation("paper-nominal")
    while not sim.done:
        sim.step(1.0, 1e9)
    assert sim.status == "diverged" and "w1" in sim.divergence["reason"]


def test_misuse_raises_clear_errors():
    sim = mmauv.Simulation("paper-nominal", set={"simulation.duration": 0.2})
    with pytest.raises(RuntimeError, match="step it to the end first"):
        sim.result()
    with pytest.raises(TypeError, match="both thrust and w1c"):
        sim.step(1.0)
    with pytest.raises(ValueError, match=r"thrust = nan: expected a finite number, N"):
        sim.step(math.nan, 0.0)
    with pytest.raises(ValueError, match=r"w1c = inf"):
        sim.step(1.0, math.inf)
    assert sim.index == 0, "a refused command does not advance"
    for _ in range(3):
        sim.step()
    assert sim.done and sim.status == "ok" and sim.index == 2
    with pytest.raises(RuntimeError, match="the simulation is over"):
        sim.step()
    with pytest.raises(RuntimeError, match="the simulation is over"):
        sim.controller_command()
    assert len(sim.result()) == 3


def test_state_reference_and_properties():
    sim = mmauv.Simulation("paper-nominal")
    assert list(sim.state) == mmauv.STATE_NAMES
    assert sim.state["x"] == 0.0 and sim.contact == "free"
    assert set(sim.reference) == {"x_d", "y_d", "x_d_dot", "y_d_dot", "x_d_ddot", "y_d_ddot"}
    assert sim.control_period == 0.1 and sim.periods == 10000
    assert sim.thrust_limits == (0.0, 500.0) and sim.w1_max == math.inf
    assert sim.signals[0] == "V3"
    c = sim.controller_command()
    assert set(c) == {"thrust", "w1c", "s_c"}
    sim.step()
    assert sim.t == 0.1 and sim.index == 1
    assert "t = 0.1 s of 1000 s" in repr(sim)


def test_write_replays_the_python_commands(tmp_path):
    sim = mmauv.Simulation("paper-robustness", set={"simulation.duration": 200})
    while not sim.done:
        c = sim.controller_command()
        sim.step(1.1 * c["thrust"], c["w1c"])  # a modified law
    r = sim.result()
    r.write(tmp_path, plots=False)
    header, cols = read_csv_columns(tmp_path / "timeseries.csv")
    assert header == list(r.timeseries)
    for name in header:
        assert_bitwise(r.timeseries[name], cols[name], name)
    import json

    assert json.loads((tmp_path / "summary.json").read_text()) == r.summary
