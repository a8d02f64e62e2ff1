//! The controller binds its legs to the model by name: HyQ written with its legs in another
//! order (LF, LH, RF, RH) is the same robot and walks as the original (before the binding it fell
//! at 0.57 s). Not to the bit: the rigid-body algorithms (the simulator's and the controller's)
//! sum the legs' contributions to the base in the model's order, so the two runs differ in the
//! last bits of the base's terms from the first step, and a walk amplifies that (measured: 2e-7 m
//! after 6 s).

use rcf_control::controller::{Command, ControllerParams};
use rcf_dynamics::{hyq, model_from_urdf_str, Model, RootJoint};
use rcf_lab::closed_loop::{ClosedLoop, START_PENETRATION};
use rcf_sim::{SimConfig, Terrain, World};

/// HyQ's URDF text with the RF and LH legs swapped in the document (so the model's joint order
/// becomes LF, LH, RF, RH).
fn reordered_urdf() -> String {
    let t = hyq::HYQ_URDF;
    let at = |s: &str| t.find(s).unwrap_or_else(|| panic!("{s} in the HyQ URDF"));
    let (rf, lh, rh) = (at("<!-- ===== RF leg"), at("<!-- ===== LH leg"), at("<!-- ===== RH leg"));
    format!("{}{}{}{}", &t[..rf], &t[lh..rh], &t[rf..lh], &t[rh..])
}

fn on_flat_ground(model: Model) -> ClosedLoop {
    let mut q = hyq::standing(&model);
    q[2] += hyq::FOOT_RADIUS - START_PENETRATION;
    let v = vec![0.0; model.nv];
    let mut world = World::new(model, Terrain::default(), SimConfig::default()).unwrap();
    world.set_state(&q, &v).unwrap();
    ClosedLoop::new(world, ControllerParams::default()).unwrap()
}

/// The joint positions of `cl` by name, in the order of `names`.
fn joints_by_name(cl: &ClosedLoop, names: &[String]) -> Vec<f64> {
    let m = cl.world.model();
    let q = cl.world.q();
    names.iter().map(|n| q[m.joints[m.joint_id(n).unwrap()].idx_q]).collect()
}

#[test]
fn hyq_with_its_legs_in_another_order_walks_as_the_original() {
    let original = hyq::model();
    let reordered = model_from_urdf_str(&reordered_urdf(), RootJoint::FreeFlyer).unwrap();
    let j = |m: &Model, k: usize| m.joints[m.v_joint[k]].name.clone();
    assert_eq!((j(&reordered, 9), j(&reordered, 12)), ("lh_haa_joint".into(), "rf_haa_joint".into()));
    let names: Vec<String> = (6..18).map(|k| j(&original, k)).collect();
    let (mut a, mut b) = (on_flat_ground(original), on_flat_ground(reordered));
    let walk = Command { walk: true, forward_velocity: 0.35, ..Command::default() };
    let mut worst = (0.0f64, 0.0f64);
    for tick in 0..6000 {
        if tick == 2000 {
            a.controller.set_command(walk).unwrap();
            b.controller.set_command(walk).unwrap();
        }
        a.step().unwrap();
        b.step().unwrap();
        let (ta, tb) = (a.world.truth(), b.world.truth());
        worst.0 = worst.0.max((ta.base_position - tb.base_position).amax());
        let (qa, qb) = (joints_by_name(&a, &names), joints_by_name(&b, &names));
        worst.1 = worst.1.max(qa.iter().zip(&qb).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max));
    }
    eprintln!("largest difference over 6 s: base {:e} m, joints {:e} rad", worst.0, worst.1);
    let t = a.world.truth();
    assert!(t.base_position.z > 0.5 && t.base_position.x > 0.8, "the original walks: {:?}", t.base_position);
    assert!(worst.0 < 1e-5 && worst.1 < 1e-5, "{worst:?}");
}
