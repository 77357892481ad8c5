"""mmauv: simulate and control an AUV steered by an internal moving mass and a rear thruster.

After "Tracking Control of Autonomous Underwater Vehicles with Internal Moving Mass". SI units
and the paper's notation throughout (state ``x, y, theta, u, v, r, s, s_dot, w1``; thrust ``F``;
servo command ``w1c``); results are bit-identical run to run and to the ``mmauv`` command line.

- ``run(scenario, set=None)``: a run to its end, as a ``Result`` (``timeseries``: numpy arrays,
  ``summary``, ``scenario``, ``to_pandas()``, ``write(dir)``).
- ``Simulation(scenario, set=None)``: the closed loop stepped from Python, for controllers
  written in Python (``step(thrust, w1c)``) or the scenario's own (``step()``).
- ``check``, ``presets``, ``show``: validate a scenario, list and print the presets.
- ``campaign(spec, set=None, threads=None)``: Monte Carlo campaigns and sweeps.
- ``ScenarioError``: bad input (a ``ValueError``), with the CLI's messages in ``problems``.
- ``mmauv.gym.TrackingEnv``: a gymnasium environment (when gymnasium is installed).
"""

from ._mmauv import (
    STATE_NAMES,
    CampaignResult,
    Problem,
    Result,
    ScenarioError,
    ScenarioWarning,
    Simulation,
    __version__,
    campaign,
    check,
    presets,
    run,
    show,
)

__all__ = [
    "STATE_NAMES",
    "CampaignResult",
    "Problem",
    "Result",
    "ScenarioError",
    "ScenarioWarning",
    "Simulation",
    "__version__",
    "campaign",
    "check",
    "presets",
    "run",
    "show",
]
