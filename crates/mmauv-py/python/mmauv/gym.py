"""A gymnasium environment over ``mmauv.Simulation``: track a scenario's reference path.

Needs gymnasium (``pip install gymnasium``); ``import mmauv`` works without it, and importing
this module then raises ``ImportError`` saying so. Importing it registers the id
``"mmauv/Tracking-v0"`` for ``gymnasium.make``.

``TrackingEnv(scenario="paper-nominal", set=None, effort_weight=0.0, w1c_bound=None,
divergence_penalty=1000.0)``; one environment step is one control period of the scenario
(0.1 s in the paper's presets). Everything in SI units, the paper's notation:

**Observation** (``float64``, shape ``(11,)``), at the current sample:

====  ==========  ======  ============================================================
 i    name        unit    what
====  ==========  ======  ============================================================
 0    ``e1``      m       along-track error, body frame: ``R^T(theta) (q - q_d)``
 1    ``e2``      m       heave error, body frame
 2    ``u``       m/s     surge velocity (body)
 3    ``v``       m/s     heave velocity (body)
 4    ``r``       rad/s   pitch rate
 5    ``theta``   rad     pitch, nose up positive
 6    ``s``       m       offset of the moving mass along the slot
 7    ``s_dot``   m/s     its velocity
 8    ``w1``      N       servo force on the hull (eq. (21)'s lagged output)
 9    ``gamma1``  m/s     reference velocity in the body frame: ``R^T(theta) q_d_dot``
 10   ``gamma2``  m/s     its heave component
====  ==========  ======  ============================================================

**Action** (``float64``, shape ``(2,)``): ``[F, w1c]``, the thrust (N, within the scenario's
thruster limits) and the servo command (N, within ``+-w1c_bound``: the scenario's
``moving_mass.w1_max`` when finite, else 1 N, about 15 times what the paper's controller
uses). Actions outside the box are clipped to it. The command is held over the control period
against the plant, its end stops, disturbance and current, exactly as ``Simulation.step``.

**Reward** after each step: ``-(ex^2 + ey^2) - effort_weight * w1c^2``, with ``ex = x - x_d``
and ``ey = y - y_d`` (m) at the new sample and ``w1c`` the applied servo command;
``-divergence_penalty`` instead when the run diverges.

**Episode end**: ``terminated`` when the simulation diverges (``info["status"] ==
"diverged"``; the observation is then the first bad state, which may hold ``inf`` or
``nan``); ``truncated`` when it reaches the scenario's ``duration`` (the final sample is
then recorded with the last action, and ``env.simulation.result()`` holds the whole episode
as a ``mmauv.Result``).

``reset(seed=..., options={"set": {...}})``: a seed sets ``simulation.seed`` (the random
disturbance terms of the scenario; the rest is deterministic), and ``options["set"]`` adds
overrides for that episode, e.g. ``{"initial.y": 0.5}``.

``info``: ``t`` (s), ``status``, ``ex``, ``ey`` (m), and ``divergence`` when it diverged.
"""

from __future__ import annotations

import math
from typing import Any, Dict, Mapping, Optional, Tuple

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - exercised only without gymnasium
    raise ImportError(
        "mmauv.gym needs gymnasium (pip install gymnasium); the rest of mmauv works without it"
    ) from e

import numpy as np

from . import Simulation

__all__ = ["TrackingEnv", "OBSERVATION_NAMES"]

#: The names of the observation's components, in order.
OBSERVATION_NAMES = (
    "e1",
    "e2",
    "u",
    "v",
    "r",
    "theta",
    "s",
    "s_dot",
    "w1",
    "gamma1",
    "gamma2",
)


class TrackingEnv(gymnasium.Env):
    """Tracking of a scenario's reference by thrust and servo commands (see the module doc)."""

    metadata: Dict[str, Any] = {"render_modes": []}

    def __init__(
        self,
        scenario: Any = "paper-nominal",
        set: Optional[Mapping[str, Any]] = None,
        effort_weight: float = 0.0,
        w1c_bound: Optional[float] = None,
        divergence_penalty: float = 1000.0,
    ) -> None:
        super().__init__()
        self._scenario = scenario
        self._set = dict(set or {})
        self.effort_weight = float(effort_weight)
        self.divergence_penalty = float(divergence_penalty)
        # Validates the scenario now, so that a bad one fails at construction.
        self.simulation = Simulation(self._scenario, self._set)
        f_min, f_max = self.simulation.thrust_limits
        if w1c_bound is None:
            w1_max = self.simulation.w1_max
            w1c_bound = w1_max if math.isfinite(w1_max) else 1.0
        if not (math.isfinite(w1c_bound) and w1c_bound > 0):
            raise ValueError(f"w1c_bound = {w1c_bound}: expected a finite number > 0, N")
        self.action_space = spaces.Box(
            low=np.array([f_min, -w1c_bound]),
            high=np.array([f_max, w1c_bound]),
            dtype=np.float64,
        )
        self.observation_space = spaces.Box(
            low=-np.inf, high=np.inf, shape=(len(OBSERVATION_NAMES),), dtype=np.float64
        )

    def _observe(self) -> np.ndarray:
        st = self.simulation.state
        ref = self.simulation.reference
        c, s = math.cos(st["theta"]), math.sin(st["theta"])
        ex, ey = st["x"] - ref["x_d"], st["y"] - ref["y_d"]
        vx, vy = ref["x_d_dot"], ref["y_d_dot"]
        return np.array(
            [
                c * ex + s * ey,
                -s * ex + c * ey,
                st["u"],
                st["v"],
                st["r"],
                st["theta"],
                st["s"],
                st["s_dot"],
                st["w1"],
                c * vx + s * vy,
                -s * vx + c * vy,
            ],
            dtype=np.float64,
        )

    def _info(self) -> Dict[str, Any]:
        st = self.simulation.state
        ref = self.simulation.reference
        info: Dict[str, Any] = {
            "t": self.simulation.t,
            "status": self.simulation.status,
            "ex": st["x"] - ref["x_d"],
            "ey": st["y"] - ref["y_d"],
        }
        if self.simulation.divergence is not None:
            info["divergence"] = self.simulation.divergence
        return info

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        overrides = dict(self._set)
        if seed is not None:
            overrides["simulation.seed"] = int(seed)
        if options and options.get("set"):
            overrides.update(options["set"])
        self.simulation = Simulation(self._scenario, overrides)
        return self._observe(), self._info()

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        a = np.clip(
            np.asarray(action, dtype=np.float64).reshape(2),
            self.action_space.low,
            self.action_space.high,
        )
        thrust, w1c = float(a[0]), float(a[1])
        sim = self.simulation
        sim.step(thrust, w1c)
        if sim.status == "diverged":
            return self._observe(), -self.divergence_penalty, True, False, self._info()
        info = self._info()
        reward = -(info["ex"] ** 2 + info["ey"] ** 2) - self.effort_weight * w1c**2
        truncated = sim.index == sim.periods
        if truncated:
            # Record the final sample (with the last action) so that the episode's result
            # is complete.
            sim.step(thrust, w1c)
        return self._observe(), float(reward), False, truncated, info


if "mmauv/Tracking-v0" not in gymnasium.registry:
    gymnasium.register(id="mmauv/Tracking-v0", entry_point="mmauv.gym:TrackingEnv")
