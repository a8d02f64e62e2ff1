//! The text report of `rcf model`.

use anyhow::Result;
use rcf_dynamics::{self as dy, JointType, Model, Shape};
use std::fmt::Write;

/// Frames that are the end of a chain (links with no child link): the feet of a legged robot.
fn leaf_links(model: &Model) -> Vec<usize> {
    let links: Vec<usize> = (0..model.frames.len()).filter(|&f| model.frames[f].kind == dy::FrameKind::Link).collect();
    links
        .iter()
        .copied()
        .filter(|&f| {
            // A leaf: the last link frame of a body that no movable joint hangs from.
            let j = model.frames[f].parent;
            let has_child_joint = model.joints.iter().any(|jj| jj.parent == j && j.is_some());
            let last_on_body = links.iter().rev().find(|&&o| model.frames[o].parent == j) == Some(&f);
            !has_child_joint && last_on_body && j.is_some()
        })
        .collect()
}

/// Renders the model report.
pub fn report(model: &Model, q: &[f64], pose_name: &str) -> Result<String> {
    let mut data = dy::Data::new(model);
    dy::forward_kinematics(model, &mut data, q)?;
    dy::update_frame_placements(model, &mut data)?;
    let com = dy::center_of_mass(model, &mut data, q)?;
    let mut s = String::new();
    writeln!(
        s,
        "robot '{}': {} joints, nq = {}, nv = {}, {} frames, {} collision shapes",
        model.name,
        model.njoints(),
        model.nq,
        model.nv,
        model.frames.len(),
        model.collisions.len()
    )?;
    writeln!(s, "total mass {:.6} kg, gravity {:?} m/s^2", model.total_mass(), model.gravity.as_slice())?;
    let mut meshes: Vec<&str> =
        model.collisions.iter().filter(|c| matches!(c.shape, Shape::Mesh { .. })).map(|c| c.link.as_str()).collect();
    meshes.dedup();
    if !meshes.is_empty() {
        writeln!(s, "collision meshes (rcf-sim's contact uses primitives only; ignored): {}", meshes.join(", "))?;
    }
    writeln!(s)?;
    writeln!(s, "bodies (one per joint; fixed links lumped in):")?;
    writeln!(s, "  {:<16} {:>10}  {:<28} links", "joint", "mass [kg]", "CoM in joint frame [m]")?;
    for (i, j) in model.joints.iter().enumerate() {
        let links: Vec<&str> = model
            .frames
            .iter()
            .filter(|f| f.parent == Some(i) && f.kind == dy::FrameKind::Link)
            .map(|f| f.name.as_str())
            .collect();
        let c = j.inertia.com;
        writeln!(
            s,
            "  {:<16} {:>10.6}  ({:>8.5}, {:>8.5}, {:>8.5})  {}",
            j.name,
            j.inertia.mass,
            c.x,
            c.y,
            c.z,
            links.join(", ")
        )?;
    }
    writeln!(s)?;
    writeln!(s, "joints:")?;
    writeln!(
        s,
        "  {:<16} {:<10} {:<14} {:<22} {:>9} {:>9} {:>8} {:>8} {:>7}",
        "name", "type", "parent", "axis (joint frame)", "lower", "upper", "vel", "effort", "damping"
    )?;
    for j in &model.joints {
        let parent = j.parent.map(|p| model.joints[p].name.clone()).unwrap_or_else(|| "world".into());
        let axis = match j.jtype {
            JointType::FreeFlyer => "-".to_string(),
            JointType::Revolute { axis } | JointType::Prismatic { axis } => {
                format!("({:.3}, {:.3}, {:.3})", axis.x, axis.y, axis.z)
            }
        };
        let l = &j.limits;
        writeln!(
            s,
            "  {:<16} {:<10} {:<14} {:<22} {:>9.4} {:>9.4} {:>8.2} {:>8.1} {:>7.3}",
            j.name,
            j.jtype.kind_name(),
            parent,
            axis,
            l.lower,
            l.upper,
            l.velocity,
            l.effort,
            j.damping
        )?;
    }
    writeln!(s)?;
    writeln!(s, "pose '{pose_name}':")?;
    writeln!(s, "  q = {:?}", q.iter().map(|x| (x * 1e6).round() / 1e6).collect::<Vec<_>>())?;
    writeln!(s, "  centre of mass (world) = ({:.6}, {:.6}, {:.6}) m", com.x, com.y, com.z)?;
    writeln!(s, "  end links (feet) in the world:")?;
    for f in leaf_links(model) {
        let p = data.world_x_frame[f].trans;
        let radius = model.collisions.iter().filter(|c| c.frame == f).find_map(|c| match c.shape {
            Shape::Sphere { radius } => Some(radius),
            _ => None,
        });
        let extra = radius.map(|r| format!("  (sphere r = {r} m)")).unwrap_or_default();
        writeln!(s, "    {:<16} ({:>9.6}, {:>9.6}, {:>9.6}){}", model.frames[f].name, p.x, p.y, p.z, extra)?;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hyq_report_lists_the_feet_and_the_mass() {
        let m = dy::hyq::model();
        let q = dy::hyq::standing(&m);
        let r = report(&m, &q, "standing").unwrap();
        assert!(r.contains("total mass 86.774005 kg"), "{r}");
        for foot in dy::hyq::FOOT_FRAMES {
            assert!(r.contains(foot), "{foot} missing from\n{r}");
        }
        // Feet of the standing pose (hyq_model.md §5): (±0.370773, ±0.324067, ≈0).
        assert!(r.contains("0.370773,  0.324067"), "{r}");
    }
}
