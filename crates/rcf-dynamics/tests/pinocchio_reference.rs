//! Agreement with Pinocchio 4.1.0 on the real HyQ model (fixtures/hyq_pinocchio.json, see
//! fixtures/README.md). The model is loaded from the project's own `models/hyq/hyq.urdf`, whose
//! numbers equal the reference URDF's.
//!
//! Tolerance: every entry agrees to 1e-9 × max(1, |reference|). The numbers are O(1)–O(1e3)
//! and both sides compute in f64 with different operation orders; the observed differences are
//! ~1e-13 relative, so 1e-9 leaves room for summation-order noise without hiding a real error
//! (any modelling mistake — a missing dummy mass, a wrong lumping — shows at ≥ 1e-6).

use nalgebra::DMatrix;
use rcf_dynamics::*;
use serde_json::Value;

const TOL: f64 = 1e-9;

fn fixture() -> Value {
    serde_json::from_str(include_str!("fixtures/hyq_pinocchio.json")).unwrap()
}

fn vecf(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn mat(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vecf).collect()
}

/// Maps Pinocchio's q and v indices to ours, by joint name.
struct Perm {
    q: Vec<usize>,
    v: Vec<usize>,
}

fn perm(model: &Model, fx: &Value) -> Perm {
    let mut q: Vec<usize> = (0..7).collect();
    let mut v: Vec<usize> = (0..6).collect();
    for name in fx["model"]["actuated_joint_names_in_order"].as_array().unwrap() {
        let j = &model.joints[model.joint_id(name.as_str().unwrap()).unwrap()];
        q.push(j.idx_q);
        v.push(j.idx_v);
    }
    Perm { q, v }
}

fn to_ours(p: &[usize], x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; x.len()];
    for (k, &i) in p.iter().enumerate() {
        out[i] = x[k];
    }
    out
}

fn close(what: &str, case: &str, ours: f64, reference: f64) -> f64 {
    let err = (ours - reference).abs() / reference.abs().max(1.0);
    assert!(err <= TOL, "{case}: {what}: ours {ours:e}, Pinocchio {reference:e}, scaled error {err:e}");
    err
}

#[test]
fn hyq_matches_pinocchio_on_every_case() {
    let fx = fixture();
    let model = hyq::model();
    assert_eq!(model.nq, 19);
    assert_eq!(model.nv, 18);
    let mut data = Data::new(&model);
    let p = perm(&model, &fx);
    let mut worst = [0.0f64; 9];
    for case in fx["cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let inp = &case["inputs"];
        let out = &case["outputs"];
        let q = to_ours(&p.q, &vecf(&inp["q"]));
        let v = to_ours(&p.v, &vecf(&inp["v"]));
        let a = to_ours(&p.v, &vecf(&inp["a"]));
        let tau_aba = to_ours(&p.v, &vecf(&inp["tau_aba"]));

        let tau = rnea(&model, &mut data, &q, &v, &a).unwrap().clone();
        let nle = nonlinear_effects(&model, &mut data, &q, &v).unwrap().clone();
        let g = generalized_gravity(&model, &mut data, &q).unwrap().clone();
        let m = crba(&model, &mut data, &q).unwrap().clone();
        let ddq = aba(&model, &mut data, &q, &v, &tau_aba, None).unwrap().clone();
        for (k, &i) in p.v.iter().enumerate() {
            worst[0] = worst[0].max(close("rnea", name, tau[i], vecf(&out["rnea_tau"])[k]));
            worst[1] = worst[1].max(close("nle", name, nle[i], vecf(&out["nonlinear_effects"])[k]));
            worst[2] = worst[2].max(close("gravity", name, g[i], vecf(&out["generalized_gravity"])[k]));
            worst[3] = worst[3].max(close("aba", name, ddq[i], vecf(&out["aba_ddq"])[k]));
        }
        let m_ref = mat(&out["mass_matrix"]);
        for (r, &ir) in p.v.iter().enumerate() {
            for (c, &ic) in p.v.iter().enumerate() {
                worst[4] = worst[4].max(close("M", name, m[(ir, ic)], m_ref[r][c]));
            }
        }
        // Kinematics: feet, joints, CoM, mass.
        compute_joint_jacobians(&model, &mut data, &q).unwrap();
        update_frame_placements(&model, &mut data).unwrap();
        let mut jf = DMatrix::zeros(6, model.nv);
        for (foot, pos) in out["foot_position_world"].as_object().unwrap() {
            let f = model.frame_id(foot).unwrap();
            let x = data.world_x_frame[f];
            for k in 0..3 {
                worst[5] = worst[5].max(close("foot position", name, x.trans[k], vecf(pos)[k]));
            }
            let rot_ref = mat(&out["foot_rotation_world"][foot]);
            for r in 0..3 {
                for c in 0..3 {
                    worst[5] = worst[5].max(close("foot rotation", name, x.rot[(r, c)], rot_ref[r][c]));
                }
            }
            frame_jacobian(&model, &data, f, ReferenceFrame::LocalWorldAligned, &mut jf).unwrap();
            let j_ref = mat(&out["foot_jacobian_local_world_aligned"][foot]);
            for r in 0..6 {
                for (c, &ic) in p.v.iter().enumerate() {
                    worst[6] = worst[6].max(close("foot Jacobian", name, jf[(r, ic)], j_ref[r][c]));
                }
            }
        }
        for (jname, pl) in out["joint_placements_world"].as_object().unwrap() {
            let x = data.world_x_joint[model.joint_id(jname).unwrap()];
            let t = vecf(&pl["translation"]);
            let rr = mat(&pl["rotation"]);
            for r in 0..3 {
                worst[7] = worst[7].max(close("joint translation", name, x.trans[r], t[r]));
                for c in 0..3 {
                    worst[7] = worst[7].max(close("joint rotation", name, x.rot[(r, c)], rr[r][c]));
                }
            }
        }
        let com = center_of_mass(&model, &mut data, &q).unwrap();
        let com_ref = vecf(&out["com_position_world"]);
        for k in 0..3 {
            worst[8] = worst[8].max(close("CoM", name, com[k], com_ref[k]));
        }
        close("total mass", name, model.total_mass(), out["total_mass"].as_f64().unwrap());
    }
    eprintln!(
        "worst scaled errors: rnea {:.1e}, nle {:.1e}, g {:.1e}, aba {:.1e}, M {:.1e}, feet {:.1e}, J {:.1e}, joints {:.1e}, com {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], worst[6], worst[7], worst[8]
    );
}

#[test]
fn lumped_bodies_match_pinocchio() {
    let fx = fixture();
    let model = hyq::model();
    for j in fx["model"]["joints"].as_array().unwrap() {
        let name = j["name"].as_str().unwrap();
        let ours = &model.joints[model.joint_id(name).unwrap()];
        let b = &j["body_inertia_merged"];
        close("mass", name, ours.inertia.mass, b["mass"].as_f64().unwrap());
        let c = vecf(&b["com_in_joint_frame"]);
        let ic = mat(&b["inertia_about_com_in_joint_frame"]);
        for r in 0..3 {
            close("com", name, ours.inertia.com[r], c[r]);
            for k in 0..3 {
                close("inertia", name, ours.inertia.inertia_com[(r, k)], ic[r][k]);
            }
        }
    }
}

#[test]
fn srdf_standing_pose_matches_reference() {
    let fx = fixture();
    let model = hyq::model();
    let p = perm(&model, &fx);
    let q_ref = to_ours(&p.q, &vecf(&fx["model"]["srdf_states_q"]["standing"]));
    let q = hyq::standing(&model);
    assert_eq!(q, q_ref);
}
