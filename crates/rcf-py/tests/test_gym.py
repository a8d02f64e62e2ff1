"""The Gymnasium environment passes Gymnasium's checker, stays up with the controller alone, and
the vectorised environments give the single environment's numbers."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import rcf
import rcf.gym


def test_check_env_passes():
    check_env(gymnasium.make(rcf.gym.ENV_ID).unwrapped, skip_render_check=True)


def test_the_controller_alone_trots_and_is_rewarded():
    env = gymnasium.make("rcf.gym:rcf/Trot-v0", max_steps=200)
    obs, info = env.reset(seed=3, options={"command": (0.3, 0.0, 0.0)})
    assert obs.shape == (rcf.OBSERVATION_SIZE,) and np.all(obs[-3:] == [0.3, 0.0, 0.0])
    total, steps = 0.0, 0
    while True:
        obs, r, terminated, truncated, info = env.step(np.zeros(rcf.ACTION_SIZE))
        total, steps = total + r, steps + 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 200
    assert total / steps > 0.7  # velocity tracked within ~0.3 m/s on average


def test_a_large_residual_makes_it_fall():
    env = rcf.gym.TrotEnv(residual_scale=150.0)
    env.reset(seed=0)
    sign = np.array([1, -1, 1] * 4, dtype=float)
    for _ in range(300):
        _, _, terminated, _, _ = env.step(sign)
        if terminated:
            break
    assert terminated


def test_vectorised_equals_single():
    n = 3
    vec = rcf.VecTrot(n)
    commands = np.array([[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.1, 0.05, 0.1]])
    obs = vec.reset(commands)
    singles = [rcf.TrotCore() for _ in range(n)]
    for i, s in enumerate(singles):
        np.testing.assert_array_equal(s.reset(*commands[i]), obs[i])
    rng = np.random.default_rng(0)
    for _ in range(20):
        actions = rng.uniform(-1, 1, size=(n, rcf.ACTION_SIZE))
        obs, rewards, terminated, truncated = vec.step(actions)
        for i, s in enumerate(singles):
            o, r, te, tr = s.step(actions[i])
            np.testing.assert_array_equal(o, obs[i])
            assert r == rewards[i] and te == terminated[i] and tr == truncated[i]


def test_bad_input_raises():
    vec = rcf.VecTrot(2)
    with pytest.raises(ValueError, match=r"actions: expected shape \(2, 12\)"):
        vec.step(np.zeros((3, 12)))
    with pytest.raises(ValueError, match="commands"):
        vec.reset(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="below 2"):
        vec.reset_one(5)
    with pytest.raises(ValueError, match="decimation"):
        rcf.TrotCore(decimation=0)
    with pytest.raises(ValueError, match="command_range"):
        rcf.gym.TrotEnv(command_range=((1.0, 0.0), (0, 0), (0, 0)))
