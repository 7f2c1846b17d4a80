"""A Gymnasium environment of the arm's path-following task, on the ideal or the physical engine.

``import dnmm.gym`` registers ``dnmm/ArmPathFollowing-v0``::

    import gymnasium as gym, dnmm.gym
    env = gym.make("dnmm/ArmPathFollowing-v0", engine="physical")
    obs, info = env.reset(seed=0)

The task is the paper's arm task with orientation on the built-in ``paper-orientation``
scenario: bring the end effector onto the circle Π(s) with the orientation the path asks
(l_m → 0, θ̃_m → 0). The platform follows its own path under the scenario's law; the agent
commands the arm.

- **Action:** ``(u1, u2)`` in rad/s, joint 1's rate and the first gear's input rate, bounded by
  ``max_rate_rad_s`` (the scenario's actuator limits are set to the same bound, so the engine
  applies them as it does for any controller).
- **Observation:** ``(l_m, θ̃_m, θ_1, …, θ_n)``: the arm's distance to Π (m), its orientation
  error (rad) and the joint angles (rad, continuous), as the controller measures them.
- **Step:** ``ticks_per_step`` control ticks (1 ms each) with the action held.
- **Reward:** ``−(l_m² / (0.1 m)² + θ̃_m² / (0.1 rad)²)`` summed over the step's ticks, times the
  tick's length: 0 on the path, −1 per second at 0.1 m or 0.1 rad off.
- **Termination:** the end effector leaves the path's Frenet region (its projection onto Π is
  no longer unique), or the physical engine stops the run (its guard); **truncation:** the
  episode's ``duration_s`` is reached.
- **Reset:** a new run from the scenario's joint angles plus a uniform draw of
  ``±start_spread_rad`` per joint from the environment's seeded generator.
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import Scenario, ScenarioError, _dnmm

__all__ = ["ArmPathFollowing"]


class ArmPathFollowing(gym.Env):
    """The arm's path-following task (see the module's documentation)."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        engine: str = "ideal",
        ticks_per_step: int = 10,
        duration_s: float = 10.0,
        max_rate_rad_s: float = 3.0,
        start_spread_rad: float = 0.3,
        scenario: str = "paper-orientation",
        render_mode: Optional[str] = None,
    ) -> None:
        if engine not in ("ideal", "physical"):
            raise ValueError(f'engine = {engine!r}: must be "ideal" or "physical"')
        if int(ticks_per_step) < 1:
            raise ValueError(f"ticks_per_step = {ticks_per_step!r}: must be at least 1")
        if render_mode is not None:
            raise ValueError(f"render_mode = {render_mode!r}: the environment does not render")
        self.engine = engine
        self.ticks_per_step = int(ticks_per_step)
        self.start_spread_rad = float(start_spread_rad)
        rate = float(max_rate_rad_s)
        self._base = Scenario.load(
            scenario,
            set={
                "simulation.duration_s": float(duration_s),
                "limits.u1_rad_s": rate,
                "limits.u2_rad_s": rate,
            },
        )
        self._q0 = np.array(self._base["arm.initial_joints_rad"], dtype=np.float64)
        self._dt = float(self._base["simulation.control_period_s"])
        n = len(self._q0)
        self.action_space = spaces.Box(-rate, rate, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(2 + n,), dtype=np.float64)
        self._stepper: Optional[Any] = None
        self._obs: Optional[np.ndarray] = None

    def _observation(self, raw: dict) -> np.ndarray:
        return np.array([raw["l_m_arm"], raw["theta_m_err_rad"], *raw["joints_rad"]], dtype=np.float64)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self.close()
        spread = self.start_spread_rad
        # A start whose end effector has no unique projection onto Π is refused by the
        # scenario: draw again (from the same generator, so a seed still fixes the episode).
        for _ in range(100):
            q0 = self._q0 + self.np_random.uniform(-spread, spread, size=self._q0.shape)
            try:
                scenario = self._base.with_set({"arm.initial_joints_rad": [float(q) for q in q0]})
                break
            except ScenarioError:
                continue
        else:
            raise RuntimeError(f"no start within ±{spread} rad of the scenario's has a unique projection onto the path")
        self._stepper = _dnmm.Stepper(scenario._inner, self.engine)
        raw, reason = self._stepper.observe()
        if raw is None:
            raise RuntimeError(f"the run ended before its first tick: {reason}")
        self._obs = self._observation(raw)
        return self._obs.copy(), {"in_region": bool(raw["arm_in_region"])}

    def step(self, action):
        if self._stepper is None:
            raise RuntimeError("call reset() before step()")
        u = np.clip(np.asarray(action, dtype=np.float64), self.action_space.low, self.action_space.high)
        reward, terminated, truncated, info = 0.0, False, False, {}
        for _ in range(self.ticks_per_step):
            self._stepper.act(float(u[0]), float(u[1]))
            raw, reason = self._stepper.observe()
            if raw is None:
                # The run ended: at its duration, or because the engine stopped it.
                terminated, truncated = reason is not None, reason is None
                if reason is not None:
                    info["stopped"] = reason
                self.close()
                break
            self._obs = self._observation(raw)
            l_m, theta = self._obs[0], self._obs[1]
            reward -= (l_m**2 / 0.01 + theta**2 / 0.01) * self._dt
            if not raw["arm_in_region"]:
                terminated = True
                info["left_region"] = True
                self.close()
                break
        return self._obs.copy(), float(reward), terminated, truncated, info

    def close(self) -> None:
        if self._stepper is not None:
            self._stepper.close()
            self._stepper = None


gym.register(id="dnmm/ArmPathFollowing-v0", entry_point="dnmm.gym:ArmPathFollowing")
