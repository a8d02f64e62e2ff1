"""Calls per second from Python: rcf's bindings beside Pinocchio's, in one run.

    pip install pin==4.1.0          # Pinocchio's Python bindings (not needed by rcf)
    python crates/rcf-py/bench/bench_python.py [--repeats 7]

Times `rnea` and `crba` on HyQ with both libraries (the same URDF, the same random state; each
timing the best of `repeats` rounds of `calls` calls, interleaved rcf / Pinocchio so that machine
load hits both), then rcf's `Controller.step` (one control tick, a Measurement from NumPy arrays
built in the loop as a robot driver would) and `VecTrot.step` for 1 and 8 environments
(10 ticks each; the GIL released, rayon across the cores).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

import rcf

REPO = Path(__file__).resolve().parents[3]


def rate(fn, calls: int, repeats: int) -> tuple[float, float]:
    """(median, spread) of calls per second over `repeats` rounds; spread = (max - min) / median."""
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        rates.append(calls / (time.perf_counter() - t0))
    med = statistics.median(rates)
    return med, (max(rates) - min(rates)) / med


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--calls", type=int, default=20000)
    a = p.parse_args()
    rows = []
    m = rcf.Model.hyq()
    rng = np.random.default_rng(0)
    q = m.standing()
    v, acc = rng.normal(size=m.nv), rng.normal(size=m.nv)
    try:
        import pinocchio as pin

        pm = pin.buildModelFromUrdf(str(REPO / "models/hyq/hyq.urdf"), pin.JointModelFreeFlyer())
        pd = pm.createData()
        # Pinocchio orders the legs differently (LF, LH, RF, RH); for timing any valid q serves.
        pq = np.asarray(q)
        pins = {"rnea": lambda: pin.rnea(pm, pd, pq, v, acc), "crba": lambda: pin.crba(pm, pd, pq)}
        pin_version = pin.__version__
    except ImportError:
        pins, pin_version = {}, None
    ours = {"rnea": lambda: m.rnea(q, v, acc), "crba": lambda: m.crba(q)}
    for name in ours:
        r, s = rate(ours[name], a.calls, a.repeats)
        if name in pins:
            pr, ps = rate(pins[name], a.calls, a.repeats)
            rows.append((f"{name} (HyQ)", r, s, pr, ps))
        else:
            rows.append((f"{name} (HyQ)", r, s, None, None))

    sim, ctl = rcf.Sim(), rcf.Controller()
    for _ in range(2000):
        sim.step(ctl.step(sim.sensors()).tau)
    ctl.set_command(vx=0.3)
    meas = sim.sensors()
    arrays = [meas.joint_position, meas.joint_velocity, meas.joint_torque, meas.imu_orientation,
              meas.imu_angular_velocity, meas.imu_linear_acceleration]

    def tick():
        ctl.step(rcf.Measurement(meas.time, *arrays))

    r, s = rate(tick, a.calls // 4, a.repeats)
    rows.append(("Controller.step (Measurement built from NumPy each call)", r, s, None, None))
    for n in (1, 8):
        vec = rcf.VecTrot(n, max_steps=10**9)  # no truncation inside the timing
        vec.reset(np.tile([0.3, 0.0, 0.0], (n, 1)))
        zeros = np.zeros((n, rcf.ACTION_SIZE))
        r, s = rate(lambda: vec.step(zeros), 200, a.repeats)
        rows.append((f"VecTrot({n}).step (10 ticks each), env-steps/s", r * n, s, None, None))

    print(f"rcf {rcf.__version__}, Pinocchio {pin_version}, {os.cpu_count()} cores; calls/s, median of {a.repeats} (spread)")
    print("| call | rcf calls/s | Pinocchio calls/s | rcf / Pinocchio |")
    print("|---|---|---|---|")
    for name, r, s, pr, ps in rows:
        pin_cell = f"{pr:,.0f} (±{ps:.0%})" if pr else "—"
        ratio = f"{r / pr:.2f}" if pr else "—"
        print(f"| {name} | {r:,.0f} (±{s:.0%}) | {pin_cell} | {ratio} |")


if __name__ == "__main__":
    main()
