use nalgebra::{DMatrix, SMatrix, SVector};
use rcf_control::inverse_dynamics::contact_consistent_torques;
use rcf_dynamics::{self as dy, ReferenceFrame};

#[test]
fn standing_id_supports_the_weight() {
    let model = dy::hyq::model();
    let mut data = dy::Data::new(&model);
    let q = dy::hyq::standing(&model);
    let g = dy::generalized_gravity(&model, &mut data, &q).unwrap().clone();
    dy::compute_joint_jacobians(&model, &mut data, &q).unwrap();
    let mut j = DMatrix::zeros(6, 18);
    let mut jc = [SMatrix::<f64, 3, 18>::zeros(); 4];
    for (k, f) in ["lf_foot", "rf_foot", "lh_foot", "rh_foot"].iter().enumerate() {
        dy::frame_jacobian(&model, &data, model.frame_id(f).unwrap(), ReferenceFrame::LocalWorldAligned, &mut j)
            .unwrap();
        for r in 0..3 {
            for c in 0..18 {
                jc[k][(r, c)] = j[(r, c)];
            }
        }
    }
    let b = SVector::<f64, 18>::from_column_slice(g.as_slice());
    let (tau, lambda) = contact_consistent_torques(&b, &jc, 4);
    eprintln!("g base {:?}", &g.as_slice()[..6]);
    eprintln!("lambda {:?}", lambda.as_slice());
    eprintln!("tau {:?}", tau.as_slice());
    let fz: f64 = (0..4).map(|k| lambda[3 * k + 2]).sum();
    assert!((fz - model.total_mass() * 9.81).abs() < 1e-3, "{fz}");
}
