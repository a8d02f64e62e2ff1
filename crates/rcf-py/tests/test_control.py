"""rcf.Controller and rcf.Sim stepped from Python give the same run as the Rust closed loop of a
scenario file; bad commands and measurements raise."""

import numpy as np
import pytest

import rcf

STAND = """
name = "py_stand"
duration = 1.0
[controller]
push_recovery = true
"""


def python_loop(seconds, **params):
    sim, ctl = rcf.Sim(), rcf.Controller(**params)
    heights = [sim.truth()["base_position"][2]]
    for k in range(int(round(seconds / sim.dt))):
        out = ctl.step(sim.sensors())
        sim.step(out.tau)
        if (k + 1) % 10 == 0:
            heights.append(sim.truth()["base_position"][2])
    return np.array(heights), ctl, sim


def test_the_python_loop_is_the_rust_scenario_run(tmp_path):
    f = tmp_path / "py_stand.toml"
    f.write_text(STAND)
    log = rcf.run_scenario(f)
    heights, ctl, _ = python_loop(1.0, push_recovery=True)
    assert log["base_z"].shape == heights.shape
    np.testing.assert_array_equal(log["base_z"], heights)  # bit for bit
    assert log["fell_at"] is None
    assert log["status"][-1] == "standing_up" or log["status"][-1] == "standing"


def test_stands_up_and_trots():
    sim, ctl = rcf.Sim(), rcf.Controller()
    for _ in range(2000):
        sim.step(ctl.step(sim.sensors()).tau)
    assert ctl.status == rcf.Status.Standing
    ctl.set_command(vx=0.3)
    for _ in range(4000):
        out = ctl.step(sim.sensors())
        sim.step(out.tau)
    assert out.status == rcf.Status.Walking and out.status.name == "Walking"
    t = sim.truth()
    assert not sim.is_down() and t["base_position"][0] > 0.6
    assert out.tau.shape == (12,) and out.q_des.shape == (12,) and out.fault is None
    assert abs(ctl.velocity_estimate[0] - 0.3) < 0.15


def test_a_push_moves_the_robot():
    sim, ctl = rcf.Sim(), rcf.Controller()
    for _ in range(2000):
        sim.step(ctl.step(sim.sensors()).tau)
    y0 = sim.truth()["base_position"][1]
    sim.push(force=[0.0, 200.0, 0.0], point=[0.0, -0.17, 0.0], duration=0.2)
    for _ in range(300):
        sim.step(ctl.step(sim.sensors()).tau)
    assert sim.truth()["base_position"][1] > y0 + 0.005
    assert not sim.is_down()


def test_measurement_round_trip_and_faults():
    m = rcf.Measurement(0.0, np.zeros(12), np.zeros(12), np.zeros(12), [1, 0, 0, 0], [0, 0, 0], [0, 0, 9.81])
    np.testing.assert_array_equal(m.imu_orientation, [1, 0, 0, 0])
    np.testing.assert_array_equal(m.imu_linear_acceleration, [0, 0, 9.81])
    ctl = rcf.Controller()
    nan = rcf.Measurement(0.001, np.full(12, np.nan), np.zeros(12), np.zeros(12), [1, 0, 0, 0], [0, 0, 0], [0, 0, 9.81])
    ctl.step(m)
    out = ctl.step(nan)
    assert out.status == rcf.Status.Fault and out.fault == "non_finite_measurement"
    assert np.all(np.isfinite(out.tau))


def test_bad_input_raises():
    with pytest.raises(ValueError, match="joint_position: expected an array of shape \\(12,\\)"):
        rcf.Measurement(0.0, np.zeros(11), np.zeros(12), np.zeros(12), [1, 0, 0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="imu_orientation"):
        rcf.Measurement(0.0, np.zeros(12), np.zeros(12), np.zeros(12), [0, 0, 0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="controller.kp_stance"):
        rcf.Controller(kp_stance=-5.0)
    with pytest.raises(ValueError, match="no_such_switch"):
        rcf.Controller(no_such_switch=True)
    with pytest.raises(ValueError, match="gait"):
        rcf.Controller().set_command(gait="gallop")
    with pytest.raises(ValueError):
        rcf.Controller().set_command(vx=float("nan"))
    with pytest.raises(ValueError, match="terrain"):
        rcf.Sim(terrain={"kind": "lava"})
    sim = rcf.Sim()
    with pytest.raises(ValueError, match="tau"):
        sim.step(np.zeros(3))
    with pytest.raises(ValueError, match="exactly one"):
        sim.push(duration=1.0)
    with pytest.raises(ValueError):
        rcf.run_scenario("/no/such/file.toml")


def test_scenario_files_run(repo):
    log = rcf.run_scenario(repo / "scenarios/trot_flat.toml", duration=3.0)
    assert log["time"][-1] == pytest.approx(3.0)
    assert {"base_x", "base_z", "q_lf_haa", "fz_rh", "status"} <= set(log)
    assert len(log["status"]) == len(log["time"])


@pytest.mark.parametrize("robot", ["anymal_c", "a1", "solo12"])
def test_other_robots_stand_up(robot):
    sim, ctl = rcf.Sim(robot=robot), rcf.Controller(robot=robot)
    h0 = sim.truth()["base_position"][2]
    for _ in range(2500):
        sim.step(ctl.step(sim.sensors()).tau)
    assert ctl.status == rcf.Status.Standing and not sim.is_down()
    assert abs(sim.truth()["base_position"][2] - h0) < 0.1 * h0
    with pytest.raises(ValueError, match="robot"):
        rcf.Controller(robot="no_such_robot")
