"""mmauv.gym.TrackingEnv, when gymnasium is installed."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import mmauv  # noqa: E402
from mmauv.gym import OBSERVATION_NAMES, TrackingEnv  # noqa: E402


def test_the_env_passes_gymnasiums_checker():
    from gymnasium.utils.env_checker import check_env

    check_env(TrackingEnv(set={"simulation.duration": 5}), skip_render_check=True)


def test_an_episode_with_the_builtin_commands_is_the_run():
    env = TrackingEnv(set={"simulation.duration": 50})
    obs, info = env.reset(seed=1)
    assert obs.shape == (len(OBSERVATION_NAMES),) and info["t"] == 0.0
    total, steps = 0.0, 0
    while True:
        c = env.simulation.controller_command()
        obs, reward, terminated, truncated, info = env.step([c["thrust"], c["w1c"]])
        total += reward
        steps += 1
        assert reward <= 0.0 and not terminated
        if truncated:
            break
    assert steps == 500 and info["t"] == 50.0
    r = env.simulation.result()
    ref = mmauv.run("paper-nominal", set={"simulation.duration": 50, "simulation.seed": 1})
    assert np.array_equal(r.timeseries["x"], ref.timeseries["x"])
    assert np.array_equal(r.timeseries["y"], ref.timeseries["y"])
    expected = -np.sum(ref.timeseries["ex"][1:] ** 2 + ref.timeseries["ey"][1:] ** 2)
    assert np.isclose(total, expected, rtol=1e-12)


def test_divergence_terminates_with_the_penalty():
    env = TrackingEnv(w1c_bound=1e9)
    env.reset()
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step([1.0, 1e9])
        if terminated:
            break
    assert terminated and not truncated and reward == -1000.0
    assert info["status"] == "diverged" and "divergence" in info


def test_make_and_options():
    env = gymnasium.make("mmauv/Tracking-v0", set={"simulation.duration": 1})
    obs, info = env.reset(options={"set": {"initial.y": 0.5}})
    # Level at the start: the body-frame heave error is y(0) - y_d(0).
    assert obs[1] == info["ey"] == 0.5 - env.unwrapped.simulation.reference["y_d"]
    with pytest.raises(mmauv.ScenarioError):
        TrackingEnv(set={"controller.k_e": -1})
