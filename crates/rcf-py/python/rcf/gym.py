"""The Gymnasium environment ``rcf/Trot-v0``: HyQ trotting under the RCF controller in rcf's
simulator, a policy adding a residual to the controller's joint torques.

``import rcf.gym`` registers it; ``gymnasium.make("rcf.gym:rcf/Trot-v0")`` imports and makes it in
one call.

- Observation (49 float64): joint positions, velocities and torques (12 each, leg order LF, RF, LH,
  RH), the IMU orientation ``(w, x, y, z)``, angular velocity and specific force (trunk frame), and
  the command ``(vx, vy, yaw_rate)`` — what the controller measures, plus what it was asked.
- Action (12 in [-1, 1]): ``tau = tau_rcf + residual_scale * action`` [N m]; zeros is the RCF
  controller alone.
- Each step is ``decimation`` ticks of 1 ms (default 10: a 100 Hz policy).
- Reward: ``1 - |v_xy - v_cmd| - 0.25 |yaw_rate - yaw_rate_cmd| - 0.01 |action|^2 / 12`` (ground
  truth, in the trunk's heading frame).
- Terminated when the robot is down (trunk below 0.35 m or tilted beyond 45 degrees), the
  controller reports a fault, or a step fails; truncated after ``max_steps`` steps.
- Reset starts from a copy of one warm-up (stood up and trotting in place), with a command drawn
  from ``command_range`` using the seed (or ``options={"command": (vx, vy, yaw_rate)}``).
"""

from __future__ import annotations

from typing import Any, Optional

import gymnasium
import numpy as np
from gymnasium import spaces

from ._rcf import ACTION_SIZE, OBSERVATION_SIZE, TrotCore, VecTrot

ENV_ID = "rcf/Trot-v0"

__all__ = ["ENV_ID", "TrotEnv", "VecTrot", "register_envs"]


class TrotEnv(gymnasium.Env):
    """HyQ trotting under the RCF controller, with a residual torque action (module docstring)."""

    metadata = {"render_modes": []}

    def __init__(
        self,
        residual_scale: float = 10.0,
        decimation: int = 10,
        max_steps: int = 1000,
        command_range: tuple = ((0.0, 0.4), (0.0, 0.0), (0.0, 0.0)),
    ) -> None:
        self._core = TrotCore(residual_scale=residual_scale, decimation=decimation, max_steps=max_steps)
        self._range = np.asarray(command_range, dtype=np.float64)
        if self._range.shape != (3, 2) or not np.all(self._range[:, 0] <= self._range[:, 1]):
            raise ValueError(f"command_range: expected three (low, high) pairs, found {command_range!r}")
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(OBSERVATION_SIZE,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(ACTION_SIZE,), dtype=np.float64)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if options and "command" in options:
            command = np.asarray(options["command"], dtype=np.float64)
        else:
            command = self.np_random.uniform(self._range[:, 0], self._range[:, 1])
        obs = self._core.reset(*map(float, command))
        return obs, {"command": command}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        obs, reward, terminated, truncated = self._core.step(np.asarray(action, dtype=np.float64))
        info = {"time": self._core.time}
        if self._core.error is not None:
            info["error"] = self._core.error
        return obs, reward, terminated, truncated, info


def register_envs() -> None:
    """Registers ``rcf/Trot-v0`` with Gymnasium (done on import; repeated calls are harmless)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="rcf.gym:TrotEnv")


register_envs()
