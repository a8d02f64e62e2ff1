//! The SVG figures of `rcf reproduce`: Figs. 4, 6, 7 and 8.

use super::results::{Depth, LateralPush, Results, RollResponse, RoughTerrain, StepCurves, CONFIGS};
use super::summary::outcome_text;
use crate::experiments::PushOutcome;
use crate::plot::{plot, Extras, Segment, Segments, Series};
use anyhow::Result;
use rcf_sim::terrain::Aabb;
use std::path::Path;

/// Writes every figure into `out`; `obstacles` are the boxes of the first rough-terrain seed.
pub fn write_figures(out: &Path, res: &Results, obstacles: &[Aabb]) -> Result<()> {
    for p in &res.lateral.pushes {
        fig6(out, p)?;
    }
    fig7(out, &res.roll_response)?;
    fig8(out, &res.rough, obstacles)?;
    fig4(out, &res.step)
}

/// Fig. 6: the trunk's z axis every 50 ms of the first 2.5 s, drawn at (lateral displacement,
/// height), per configuration.
fn fig6(out: &Path, p: &LateralPush) -> Result<()> {
    let groups: Vec<Vec<Segment>> = p
        .outcomes
        .iter()
        .map(|o| {
            let y0 = o.trace.first().map(|s| s.position.y).unwrap_or(0.0);
            o.trace
                .iter()
                .step_by(5)
                .take_while(|s| s.t <= 2.5)
                .map(|s| {
                    let (y, z) = (s.position.y - y0, s.position.z);
                    ((y, z), (y + 0.15 * s.z_axis.y, z + 0.15 * s.z_axis.z))
                })
                .collect()
        })
        .collect();
    let labels: Vec<String> =
        CONFIGS.iter().zip(&p.outcomes).map(|(c, o)| format!("{} ({})", c.label, outcome_text(o))).collect();
    let segs: Vec<Segments> =
        labels.iter().zip(&groups).map(|(label, g)| Segments { label: label.as_str(), segments: g }).collect();
    let f = p.force;
    plot(
        &out.join(format!("fig6_lateral_{f:.0}N.svg")),
        &format!("Lateral push {f:.0} N for 1 s: trunk z axis every 50 ms (first 2.5 s)"),
        "lateral displacement [m]",
        "trunk height [m]",
        &[],
        &Extras { rects: &[], segments: &segs },
    )
}

/// Fig. 7: roll vs time, PR on and off, with the push force.
fn fig7(out: &Path, r: &RollResponse) -> Result<()> {
    let roll = |o: &PushOutcome| o.trace.iter().map(|s| (s.t, s.rpy.x.to_degrees())).collect::<Vec<_>>();
    let (r_on, r_off) = (roll(&r.pr_on), roll(&r.pr_off));
    let f7 = r.force;
    let force: Vec<(f64, f64)> = vec![(0.0, 0.0), (0.0, f7 / 10.0), (1.0, f7 / 10.0), (1.0, 0.0), (4.0, 0.0)];
    let (l_on, l_off) =
        (format!("PR on ({})", outcome_text(&r.pr_on)), format!("PR off ({})", outcome_text(&r.pr_off)));
    plot(
        &out.join("fig7_roll.svg"),
        &format!("Roll response to a {f7:.0} N lateral push for 1 s"),
        "time since push start [s]",
        "roll [deg]; push force [10 N]",
        &[
            Series { label: &l_on, points: &r_on },
            Series { label: &l_off, points: &r_off },
            Series { label: "push force / 10 [N]", points: &force },
        ],
        &Extras::default(),
    )
}

/// Fig. 8: x(t), y(t) and the bird's-eye view of the first seed over its obstacles.
fn fig8(out: &Path, rough: &RoughTerrain, obstacles: &[Aabb]) -> Result<()> {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut xy = Vec::new();
    let mut labels = Vec::new();
    for s in &rough.seeds {
        for (name, d) in [("adaptive", Depth::Adaptive), ("fixed", Depth::Fixed)] {
            let r = s.run(d);
            labels.push(format!("{name} z_td, seed {}{}", s.seed, if r.fell { " (fell)" } else { "" }));
            xs.push(r.path.iter().map(|p| (p.t, p.x)).collect::<Vec<_>>());
            ys.push(r.path.iter().map(|p| (p.t, p.y)).collect::<Vec<_>>());
            xy.push(r.path.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>());
        }
    }
    fn series<'a>(labels: &'a [String], d: &'a [Vec<(f64, f64)>]) -> Vec<Series<'a>> {
        labels.iter().zip(d).map(|(l, p)| Series { label: l.as_str(), points: p.as_slice() }).collect()
    }
    let none = Extras::default();
    plot(
        &out.join("fig8_x.svg"),
        "Rough terrain: forward position",
        "time [s]",
        "x [m]",
        &series(&labels, &xs),
        &none,
    )?;
    plot(
        &out.join("fig8_y.svg"),
        "Rough terrain: lateral position",
        "time [s]",
        "y [m]",
        &series(&labels, &ys),
        &none,
    )?;
    let rects: Vec<(f64, f64, f64, f64)> = obstacles
        .iter()
        .filter(|b| b.min.x < 4.0 && b.max.y > -0.8 && b.min.y < 0.8)
        .map(|b| (b.min.x, b.min.y.max(-0.8), b.max.x.min(4.0), b.max.y.min(0.8)))
        .collect();
    let seed1: Vec<Series> = series(&labels, &xy).into_iter().take(2).collect();
    plot(
        &out.join("fig8_birdseye.svg"),
        "Rough terrain, seed 1: trunk paths from above (grey: obstacles 2-10 cm)",
        "x [m]",
        "y [m]",
        &seed1,
        &Extras { rects: &rects, segments: &[] },
    )
}

/// Fig. 4: the LF foot's ellipse and cut ellipse walking onto the step.
fn fig4(out: &Path, s: &StepCurves) -> Result<()> {
    plot(
        &out.join("fig4_cpg.svg"),
        "LF foot in the horizontal frame walking onto a 5 cm step (Fig. 4)",
        "x relative to the ellipse origin [m]",
        "z relative to the ellipse origin [m]",
        &[
            Series { label: "CPG primitive X_p (Eqs. 1-6): the ellipse", points: &s.primitive },
            Series { label: "filter output X_f (Eqs. 7-9): cut at touchdown", points: &s.filtered },
        ],
        &Extras::default(),
    )
}
