//! Small SVG line plots (plotters' SVG backend: no fonts or system libraries needed).

use plotters::prelude::*;
use std::path::Path;

/// One named polyline.
pub struct Series<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Points (x, y).
    pub points: &'a [(f64, f64)],
}

/// A line segment ((x0, y0), (x1, y1)).
pub type Segment = ((f64, f64), (f64, f64));

/// A group of line segments drawn in one colour with one legend entry (e.g. the trunk's z axis
/// drawn at successive instants, as in the paper's Fig. 6).
pub struct Segments<'a> {
    /// Legend label.
    pub label: &'a str,
    /// Segments ((x0, y0), (x1, y1)).
    pub segments: &'a [Segment],
}

/// What a figure draws besides its polylines.
#[derive(Default)]
pub struct Extras<'a> {
    /// Grey filled rectangles (x0, y0, x1, y1) under the data, without legend (obstacles).
    pub rects: &'a [(f64, f64, f64, f64)],
    /// Segment groups, coloured after the polylines.
    pub segments: &'a [Segments<'a>],
}

/// Writes an SVG line plot with a title, axis labels (with units) and a legend.
pub fn line_plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> anyhow::Result<()> {
    plot(path, title, x_label, y_label, series, &Extras::default())
}

/// [`line_plot`] with rectangles and segment groups.
pub fn plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    extras: &Extras,
) -> anyhow::Result<()> {
    let seg_points: Vec<(f64, f64)> =
        extras.segments.iter().flat_map(|g| g.segments.iter().flat_map(|&(a, b)| [a, b])).collect();
    let all = series.iter().flat_map(|s| s.points.iter()).chain(seg_points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let (dx, dy) = (((x1 - x0) * 0.05).max(1e-9), ((y1 - y0) * 0.08).max(1e-9));
    crate::output::refuse_symlink(path)?;
    let root = SVGBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - dx)..(x1 + dx), (y0 - dy)..(y1 + dy))?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw()?;
    let grey = RGBColor(190, 190, 190).mix(0.6).filled();
    chart.draw_series(extras.rects.iter().map(|&(a, b, c, d)| Rectangle::new([(a, b), (c, d)], grey)))?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))?
            .label(s.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    for (k, g) in extras.segments.iter().enumerate() {
        let color = Palette99::pick(series.len() + k).to_rgba();
        chart
            .draw_series(g.segments.iter().map(|&(a, b)| PathElement::new(vec![a, b], color.stroke_width(2))))?
            .label(g.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
    }
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw()?;
    root.present()?;
    Ok(())
}
