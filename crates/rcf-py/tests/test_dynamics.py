"""rcf.Model against Pinocchio 4.1.0's values for HyQ (the fixture the Rust tests use) and
against its own identities; bad shapes and types raise."""

import json

import numpy as np
import pytest

import rcf

TOL = 1e-9


@pytest.fixture(scope="module")
def reference(repo):
    return json.loads((repo / "crates/rcf-dynamics/tests/fixtures/hyq_pinocchio.json").read_text())


@pytest.fixture(scope="module")
def model():
    return rcf.Model.hyq()


def permutation(model, reference):
    """Pinocchio's q and v indices → ours, by joint name (its joints are in alphabetical order)."""
    ours = model.joint_names[1:]
    theirs = reference["model"]["actuated_joint_names_in_order"]
    jq = [7 + theirs.index(n) for n in ours]
    jv = [6 + theirs.index(n) for n in ours]
    return list(range(7)) + jq, list(range(6)) + jv


def close(a, b):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.all(np.abs(a - b) <= TOL * np.maximum(1.0, np.abs(b))), np.max(np.abs(a - b))


def test_every_algorithm_matches_pinocchio(model, reference):
    pq, pv = permutation(model, reference)
    for case in reference["cases"]:
        i, o = case["inputs"], case["outputs"]
        q, v, a = np.array(i["q"])[pq], np.array(i["v"])[pv], np.array(i["a"])[pv]
        close(model.rnea(q, v, a), np.array(o["rnea_tau"])[pv])
        close(model.crba(q), np.array(o["mass_matrix"])[np.ix_(pv, pv)])
        close(model.aba(q, v, np.array(i["tau_aba"])[pv]), np.array(o["aba_ddq"])[pv])
        close(model.center_of_mass(q), o["com_position_world"])
        for foot, p in o["foot_position_world"].items():
            h = model.frame_placement(q, foot)
            close(h[:3, 3], p)
            close(h[:3, :3], o["foot_rotation_world"][foot])
            close(h[3], [0, 0, 0, 1])
            j = np.array(o["foot_jacobian_local_world_aligned"][foot])[:, pv]
            close(model.frame_jacobian(q, foot), j)
    assert abs(model.mass - reference["model"]["total_mass"]) < 1e-9


def test_identities(model):
    rng = np.random.default_rng(1)
    q = model.standing()
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    tau = model.rnea(q, v, a)
    close(model.aba(q, v, tau), a)
    m = model.crba(q)
    close(m, m.T)
    close(m @ a + model.rnea(q, v, np.zeros(model.nv)), tau)
    # Index and name give the same frame; lists are accepted.
    k = model.frame_names.index("lf_foot")
    close(model.frame_placement(list(q), k), model.frame_placement(q, "lf_foot"))
    # Local and world-aligned Jacobians differ by the frame's rotation.
    r = model.frame_placement(q, "lf_foot")[:3, :3]
    jl, jw = model.frame_jacobian(q, "lf_foot", "local"), model.frame_jacobian(q, "lf_foot")
    close(r @ jl[:3], jw[:3])


def test_a_fixed_base_urdf_loads(repo):
    m = rcf.Model.from_urdf(repo / "models/hyq/hyq.urdf", floating=False)
    assert (m.nq, m.nv) == (12, 12)
    assert m.rnea(np.zeros(12), np.zeros(12), np.zeros(12)).shape == (12,)


def test_bad_input_raises(model, tmp_path):
    q = model.standing()
    with pytest.raises(ValueError, match=r"q: expected an array of shape \(19,\), found shape \(18,\)"):
        model.rnea(q[:-1], np.zeros(18), np.zeros(18))
    with pytest.raises(ValueError, match="a: expected"):
        model.rnea(q, np.zeros(18), np.zeros(17))
    with pytest.raises((TypeError, ValueError)):
        model.crba("not an array")
    with pytest.raises(ValueError, match="frame"):
        model.frame_placement(q, "no_such_frame")
    with pytest.raises(ValueError, match="below"):
        model.frame_placement(q, 10_000)
    with pytest.raises(ValueError, match="reference"):
        model.frame_jacobian(q, "lf_foot", "sideways")
    with pytest.raises(ValueError, match="missing.urdf"):
        rcf.Model.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='bogus'/></robot>")
    with pytest.raises(ValueError):
        rcf.Model.from_urdf(bad)
