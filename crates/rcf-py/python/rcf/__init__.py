"""rcf: the Reactive Controller Framework (Barasuol et al., ICRA 2013) for quadrupeds, in Rust.

- ``Model``: rigid-body dynamics (RNEA, CRBA, ABA, frame placements and Jacobians, CoM).
- ``Controller``, ``Measurement``, ``Output``, ``Status``: the RCF controller for any simulator.
- ``Sim``: rcf's own simulator (compliant ground, terrains, pushes, noisy sensors, ground truth).
- ``run_scenario``: a scenario file's run log as NumPy arrays.
- ``rcf.gym``: the Gymnasium environment ``rcf/Trot-v0`` and ``VecTrot`` (parallel stepping).

Joint vectors have 12 entries in the model's joint order (for HyQ the leg order LF, RF, LH, RH,
HAA, HFE, KFE each; the controller binds the legs by name); quaternions
are ``(w, x, y, z)`` except in a model configuration ``q``, which stores the base quaternion as
``(x, y, z, w)`` after the base position (Pinocchio's layout).
"""

from ._rcf import (
    ACTION_SIZE,
    OBSERVATION_SIZE,
    Controller,
    Measurement,
    Model,
    Output,
    Sim,
    Status,
    TrotCore,
    VecTrot,
    __version__,
    hyq_urdf,
    run_scenario,
)

__all__ = [
    "ACTION_SIZE",
    "OBSERVATION_SIZE",
    "Controller",
    "Measurement",
    "Model",
    "Output",
    "Sim",
    "Status",
    "TrotCore",
    "VecTrot",
    "__version__",
    "hyq_urdf",
    "run_scenario",
]
