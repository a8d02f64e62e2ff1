//! The physical limits of HyQ's push recovery ([`rcf_lab::limits`]): the largest 1 s lateral
//! push and yaw torque that any foot placement of the paper's trot can recover, with the
//! quantities behind them. No arguments:
//!
//! `cargo run --release -p rcf-lab --example physical_limits`

use rcf_lab::limits::{physical_limits, LimitSetup};

fn main() -> anyhow::Result<()> {
    let model = rcf_dynamics::hyq::model();
    let setup = LimitSetup::hyq(&model);
    let t0 = std::time::Instant::now();
    let l = physical_limits(&model, &setup)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let [p0, p1] = l.lateral_push_by_pair_n;
    println!("Physical limits of HyQ's push recovery (optimistic model, rcf_lab::limits)");
    println!("lateral push, 1 s, at the trunk's side centre: {:.0} N", l.lateral_push_1s_n);
    println!("  from LF/RH's swing start {p0:.1} N, from RF/LH's {p1:.1} N");
    println!("  without the flywheel credit {:.0} N", l.lateral_push_without_flywheel_n);
    println!("  diagonal estimate (not a bound) {:.0} N", l.lateral_push_diagonal_n);
    println!("  held for ever on the best single foothold {:.0} N", l.static_push_n);
    if let (Some(c), Some(d), Some(w)) =
        (l.lateral_push_clamped_n, l.lateral_push_clamped_diagonal_n, setup.step_workspace)
    {
        println!(
            "  footholds inside the controller's step workspace (±{:.2} m lateral, ±{:.2} m sagittal, ≥ {:.2} m from the centre line): {c:.0} N, diagonal estimate {d:.0} N",
            w.lateral, w.sagittal, w.min_midline_distance
        );
    }
    let a = l.lateral_at_limit;
    println!(
        "  at the limit: {:?} {:.2} s after the push start; travel {:.2} m, peak speed {:.2} m/s, longest step {:.2} m",
        a.end, a.time, a.travel, a.peak_speed, a.longest_step
    );
    for f in [400.0, 500.0, 600.0] {
        println!("  the paper's {f:.0} N is {:.2} of the bound", f / l.lateral_push_1s_n);
    }
    let [y0, y1] = l.yaw_torque_by_pair_nm;
    println!("yaw torque, 1 s, rotation stopped within the push: {:.0} N·m", l.yaw_torque_1s_nm);
    println!("  from LF/RH's swing start {y0:.1} N·m, from RF/LH's {y1:.1} N·m");
    println!("robot: m {:.2} kg, z0 {:.3} m, ω {:.3} rad/s", l.mass_kg, l.com_height_m, l.omega_rad_s);
    println!("trot: period {:.3} s, first touchdown {:.3} s after the push start", l.period_s, l.first_touchdown_s);
    println!(
        "friction μ {:.2}: μ m g {:.0} N, μ z0 {:.3} m; push {:.3} m above the centre of mass",
        setup.friction, l.friction_force_n, l.friction_offset_m, l.push_height_m
    );
    println!("reach at stance height, from the centre of mass (lateral min .. max, radius):");
    for (name, r) in ["LF", "RF", "LH", "RH"].iter().zip(&l.reach) {
        println!(
            "  {name}: {:+.3} .. {:+.3} m (furthest at forward {:+.3} m), radius {:.3} m ({} footholds)",
            r.lateral_min, r.lateral_max, r.forward_at_lateral_max, r.radius_max, r.footholds
        );
    }
    println!(
        "furthest foothold along the push {:.3} m, from the centre of mass {:.3} m; on the diagonals (LF/RH, RF/LH) {:.3}, {:.3} m",
        l.lateral_reach_m, l.max_radius_m, l.diagonal_reach_m[0], l.diagonal_reach_m[1]
    );
    println!("stance before the push: lateral {:.3?} m, radius {:.3?} m", l.stance_lateral_m, l.stance_radius_m);
    println!(
        "composite inertia about the centre of mass: roll {:.2}, yaw {:.2} kg·m²; flywheel credit {:.3} m",
        l.roll_inertia_kgm2, l.yaw_inertia_kgm2, l.flywheel_credit_m
    );
    println!("computed in {ms:.1} ms");
    Ok(())
}
