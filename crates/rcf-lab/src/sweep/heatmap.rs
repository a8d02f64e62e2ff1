//! The robustness map as an SVG heatmap.

use super::bisection::Bracket;
use super::grid::{CellResult, SweepGrid};
use super::{model_name, on_off};
use anyhow::Result;
use std::path::Path;

/// A colour for `t` in \[0, 1\]: the viridis map (dark blue-violet → green → yellow), piecewise
/// linear through 9 of its points.
pub fn viridis(t: f64) -> (u8, u8, u8) {
    const P: [(f64, f64, f64); 9] = [
        (68.0, 1.0, 84.0),
        (71.0, 44.0, 122.0),
        (59.0, 81.0, 139.0),
        (44.0, 113.0, 142.0),
        (33.0, 144.0, 141.0),
        (39.0, 173.0, 129.0),
        (92.0, 200.0, 99.0),
        (170.0, 220.0, 50.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (P.len() - 1) as f64;
    let i = (x.floor() as usize).min(P.len() - 2);
    let u = x - i as f64;
    let lerp = |a: f64, b: f64| (a + (b - a) * u).round() as u8;
    (lerp(P[i].0, P[i + 1].0), lerp(P[i].1, P[i + 1].1), lerp(P[i].2, P[i + 1].2))
}

/// The smallest of 1, 2, 2.5, 5 × 10^k at or above `x` (> 0).
fn nice_ceil(x: f64) -> f64 {
    if !(x.is_finite() && x > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * e).find(|&v| v >= x * (1.0 - 1e-12)).unwrap_or(10.0 * e)
}

/// A number with at most 3 decimals, trailing zeros dropped.
fn short(x: f64) -> String {
    let s = format!("{x:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Writes the robustness map as an SVG heatmap: push direction on x \[deg\], push phase on y,
/// colour the largest force held \[N\] (colour bar on the right, from the lowest force to a round
/// number at or above the largest force that fell, or to the highest force when a cell held it).
/// Cells where the lowest force already fell are grey; the numbers are printed in the cells when
/// they fit, with `*` where the bisection was restarted because a check push below its result
/// fell ([`CellResult::restarts`]).
pub fn write_heatmap(path: &Path, grid: &SweepGrid, rows: &[CellResult]) -> Result<()> {
    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let (lo, hi) = (grid.bisection.lo, grid.bisection.hi);
    let top = if rows.iter().any(|r| r.status == Bracket::HeldAtMax) {
        hi
    } else {
        let m = rows.iter().filter_map(|r| r.smallest_force_fell).fold(lo, f64::max);
        (lo + nice_ceil(m - lo)).min(hi).max(lo + grid.bisection.tolerance)
    };
    let colour = |f: f64| {
        let (r, g, b) = viridis((f - lo) / (top - lo));
        RGBColor(r, g, b)
    };
    let (w, h) = (360.0 / grid.directions as f64, 1.0 / grid.phases as f64);
    crate::output::refuse_symlink(path)?;
    let root = SVGBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let (plot, notes) = root.split_vertically(560);
    let (main, side) = plot.split_horizontally(860);
    let title = format!(
        "Largest push held while trotting in place ({} s push, push recovery {}{})",
        grid.duration,
        on_off(grid.push_recovery),
        if grid.push_recovery { format!(", {} capture point", model_name(grid.capture_model)) } else { String::new() }
    );
    let mut chart = ChartBuilder::on(&main)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(-0.5 * w..360.0 - 0.5 * w, -0.5 * h..1.0 - 0.5 * h)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(0)
        .y_labels(0)
        .axis_desc_style(("sans-serif", 15))
        .x_desc("push direction (deg; 0 = forward, 90 = left, world axes)")
        .y_desc("push start (fraction of gait cycle after LF/RH swing start)")
        .draw()?;
    let annotate = grid.directions <= 24 && grid.phases <= 16;
    let mut any_not_monotonic = false;
    for r in rows {
        let (x, y) = (r.direction_deg, r.phase);
        let rect = [(x - 0.5 * w, y - 0.5 * h), (x + 0.5 * w, y + 0.5 * h)];
        let star = if r.restarts > 0 { "*" } else { "" };
        any_not_monotonic |= r.restarts > 0;
        let (fill, label) = match (r.status, r.largest_force_held) {
            (Bracket::FellAtMin, _) | (_, None) => (RGBColor(190, 190, 190), format!("<{lo}")),
            (Bracket::HeldAtMax, Some(f)) => (colour(f), format!("≥{f:.0}{star}")),
            (Bracket::Bracketed, Some(f)) => (colour(f), format!("{f:.0}{star}")),
        };
        chart.draw_series(std::iter::once(Rectangle::new(rect, fill.filled())))?;
        chart.draw_series(std::iter::once(Rectangle::new(rect, WHITE.stroke_width(1))))?;
        if annotate {
            let luma = 0.299 * f64::from(fill.0) + 0.587 * f64::from(fill.1) + 0.114 * f64::from(fill.2);
            let style = ("sans-serif", 14)
                .into_font()
                .color(if luma < 128.0 { &WHITE } else { &BLACK })
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart.draw_series(std::iter::once(Text::new(label, (x, y), style)))?;
        }
    }
    // Tick labels at the cell centres (plotters would put them at round numbers).
    let tick = ("sans-serif", 13).into_font().color(&BLACK);
    let every_dir = grid.directions.div_ceil(16).max(1);
    for i in (0..grid.directions).step_by(every_dir) {
        let (px, py) = chart.backend_coord(&(grid.direction_deg(i), -0.5 * h));
        let style = tick.clone().pos(Pos::new(HPos::Center, VPos::Top));
        root.draw(&Text::new(short(grid.direction_deg(i)), (px, py + 6), style))?;
    }
    let every_phase = grid.phases.div_ceil(16).max(1);
    for k in (0..grid.phases).step_by(every_phase) {
        let (px, py) = chart.backend_coord(&(-0.5 * w, grid.phase(k)));
        let style = tick.clone().pos(Pos::new(HPos::Right, VPos::Center));
        root.draw(&Text::new(short(grid.phase(k)), (px - 6, py), style))?;
    }
    let mut bar = ChartBuilder::on(&side)
        .margin_top(50)
        .margin_bottom(67)
        .margin_right(20)
        .y_label_area_size(85)
        .build_cartesian_2d(0.0..1.0, lo..top)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(8)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .y_desc("largest push held (N)")
        .draw()?;
    let n = 100;
    bar.draw_series((0..n).map(|k| {
        let (a, b) = (lo + (top - lo) * k as f64 / n as f64, lo + (top - lo) * (k + 1) as f64 / n as f64);
        Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b)).filled())
    }))?;
    let mut note = format!(
        "bisection {lo}-{hi} N, tolerance {} N;  grey: fell already at {lo} N;  ≥: held even at {hi} N",
        grid.bisection.tolerance
    );
    if any_not_monotonic {
        note.push_str(";  *: a smaller check push fell, bisected again below it");
    }
    notes.draw(&Text::new(note, (92, 8), ("sans-serif", 13).into_font().color(&BLACK)))?;
    root.present()?;
    Ok(())
}
