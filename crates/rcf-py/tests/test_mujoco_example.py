"""The MuJoCo example: rcf's controller stands HyQ in MuJoCo for 5 s and trots it."""

import importlib.util
import sys

import pytest

mujoco = pytest.importorskip("mujoco", reason="the MuJoCo wheel is an optional dependency (pip install mujoco)")


@pytest.fixture(scope="module")
def example(repo):
    path = repo / "crates/rcf-py/examples/mujoco_hyq.py"
    spec = importlib.util.spec_from_file_location("mujoco_hyq", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["mujoco_hyq"] = module
    spec.loader.exec_module(module)
    return module


def test_stands_for_five_seconds(example):
    r = example.run(duration=5.0, walk_at=100.0, vx=0.0)
    assert r["status"].name == "Standing"
    assert r["height_min"] > 0.5 and r["height_late_std"] < 0.001


def test_trots_forward(example):
    r = example.run(duration=8.0, walk_at=2.0, vx=0.2)
    assert r["status"].name == "Walking" and r["height_min"] > 0.5
    assert r["distance"] > 0.5
