"""HyQ in MuJoCo, driven by rcf's controller through the Python bindings.

The robot is MuJoCo's import of rcf's own HyQ URDF (``rcf.hyq_urdf()``) with a free joint on
the trunk, a ground plane, a 1 ms step and an accelerometer at the trunk origin. Every tick the
controller gets what a robot measures — joint encoders and torques, the IMU's orientation,
angular velocity and specific force — and its torques go to the joints; MuJoCo's state is used
only for the printed metrics. MuJoCo's default contact model (not rcf-sim's) is used.

    python examples/mujoco_hyq.py                  # stand 2 s, then trot at 0.2 m/s until 10 s
    python examples/mujoco_hyq.py --vx 0 --duration 5 --walk-at 100   # stand only
"""

from __future__ import annotations

import argparse

import mujoco
import numpy as np

import rcf

LEGS = ("lf", "rf", "lh", "rh")
JOINTS = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in ("haa", "hfe", "kfe"))


def make_inertias_positive(spec: mujoco.MjSpec, floor: float = 1e-9) -> None:
    """MuJoCo refuses inertia tensors that are not positive definite. The source URDF's dummy
    links (the 1e-6 kg root with a rank-one 1e-6 tensor, the feet and the 18 g IMU with zero
    tensors) have such tensors; rcf merges them into their parents. Here each such tensor becomes
    the nearest one with eigenvalues ≥ ``floor`` [kg m²] (negligible beside the legs' 1e-2)."""
    for body in spec.bodies:
        ixx, iyy, izz, ixy, ixz, iyz = body.fullinertia
        tensor = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        w, v = np.linalg.eigh(tensor)
        if np.all(np.isfinite(w)) and w.min() > floor:
            continue
        fixed = v @ np.diag(np.maximum(w, floor)) @ v.T
        body.fullinertia = [fixed[0, 0], fixed[1, 1], fixed[2, 2], fixed[0, 1], fixed[0, 2], fixed[1, 2]]


def build() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """MuJoCo's HyQ: the URDF with a free trunk, a floor, an IMU; standing on its feet."""
    spec = mujoco.MjSpec.from_string(rcf.hyq_urdf())
    spec.option.timestep = 0.001
    make_inertias_positive(spec)
    spec.compiler.balanceinertia = True  # the same dummy tensors then meet the triangle inequality
    root = spec.worldbody.first_body()
    root.add_freejoint()
    root.add_site(name="imu", pos=[0.0, 0.0, 0.0])
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10.0, 10.0, 0.1])
    spec.add_sensor(type=mujoco.mjtSensor.mjSENS_ACCELEROMETER, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")
    model = spec.compile()
    data = mujoco.MjData(model)
    # rcf's standing pose: q = [x, y, z, qx, qy, qz, qw, joints in rcf's order].
    rmodel = rcf.Model.hyq()
    q = rmodel.standing()
    names = rmodel.joint_names[1:]
    data.qpos[0:3] = q[0:3] + [0.0, 0.0, 0.02175 - 0.0005]  # foot spheres resting on the floor
    data.qpos[3:7] = [q[6], q[3], q[4], q[5]]
    for name, value in zip(names, q[7:]):
        data.qpos[model.joint(name).qposadr[0]] = value
    mujoco.mj_forward(model, data)
    return model, data


class Robot:
    """What a robot's sensors give, read from MuJoCo, and its joint torque inputs."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model, self.data = model, data
        self.qadr = np.array([model.joint(n).qposadr[0] for n in JOINTS])
        self.dadr = np.array([model.joint(n).dofadr[0] for n in JOINTS])
        self.acc = model.sensor_adr[0]
        self.tau = np.zeros(12)

    def measure(self) -> rcf.Measurement:
        d = self.data
        return rcf.Measurement(
            time=d.time,
            joint_position=d.qpos[self.qadr],
            joint_velocity=d.qvel[self.dadr],
            joint_torque=self.tau,
            imu_orientation=d.qpos[3:7],  # (w, x, y, z), world from trunk
            imu_angular_velocity=d.qvel[3:6],  # trunk frame (MuJoCo's free-joint convention)
            imu_linear_acceleration=d.sensordata[self.acc : self.acc + 3],  # specific force, trunk frame
        )

    def actuate(self, tau: np.ndarray) -> None:
        self.tau = np.asarray(tau)
        self.data.qfrc_applied[:] = 0.0
        self.data.qfrc_applied[self.dadr] = self.tau


def run(duration: float, walk_at: float, vx: float) -> dict:
    """Runs the loop; returns the trunk height's range and the distance walked."""
    model, data = build()
    robot = Robot(model, data)
    controller = rcf.Controller(dt=model.opt.timestep)
    heights, walking = [], False
    x0 = None
    while data.time < duration - 1e-9:
        if not walking and data.time >= walk_at:
            controller.set_command(vx=vx)
            walking, x0 = True, float(data.qpos[0])
        out = controller.step(robot.measure())
        robot.actuate(out.tau)
        mujoco.mj_step(model, data)
        heights.append(float(data.qpos[2]))
    h = np.array(heights)
    late = h[len(h) // 2 :]
    return {
        "status": controller.status,
        "height_min": float(h.min()),
        "height_late_mean": float(late.mean()),
        "height_late_std": float(late.std()),
        "distance": float(data.qpos[0] - x0) if x0 is not None else 0.0,
        "time": float(data.time),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    p.add_argument("--walk-at", type=float, default=2.0, help="start trotting at this time [s]")
    p.add_argument("--vx", type=float, default=0.2, help="forward speed command [m/s]")
    a = p.parse_args()
    r = run(a.duration, a.walk_at, a.vx)
    print(
        f"MuJoCo {mujoco.__version__}, rcf {rcf.__version__}: {r['time']:.2f} s, status {r['status'].name}, "
        f"trunk height min {r['height_min']:.3f} m, second half {r['height_late_mean']:.3f} ± {r['height_late_std']:.4f} m, "
        f"walked {r['distance']:.2f} m"
    )


if __name__ == "__main__":
    main()
