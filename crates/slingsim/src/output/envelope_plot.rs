//! `envelope.png`: the damping ratio of each mode against speed (a root-locus view of
//! the envelope) and, when a parameter is swept, the safe speed against it.

use std::path::Path;

use plotters::prelude::*;

use super::plots::{atomically, err, range, register_fonts, PlotResult, COLOURS};
use crate::envelope::modes::MODE_NAMES;

/// The damping ratios of one parameter combination: per mode, (speed, ζ) points.
pub struct ZetaSeries {
    /// One list per entry of [`MODE_NAMES`].
    pub zeta: Vec<Vec<(f64, f64)>>,
}

/// Draws `envelope.png`. `safe` is (parameter value, safe speed) for the first swept
/// parameter, drawn as a second panel when present.
pub fn envelope_png(
    path: &Path,
    speed_label: &str,
    series: &[ZetaSeries],
    safe: Option<(&str, &[(f64, f64)])>,
) -> PlotResult {
    atomically(path, |tmp| draw(tmp, speed_label, series, safe))
}

fn draw(
    path: &Path,
    speed_label: &str,
    series: &[ZetaSeries],
    safe: Option<(&str, &[(f64, f64)])>,
) -> PlotResult {
    register_fonts();
    let height = if safe.is_some() { 1300 } else { 700 };
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let areas = if safe.is_some() {
        root.split_evenly((2, 1))
    } else {
        vec![root.clone()]
    };
    let (x0, x1) = range(
        series
            .iter()
            .flat_map(|s| s.zeta.iter().flatten().map(|p| p.0)),
    );
    // ζ of a divergence is −1 and of an overdamped pair > 1: show −1.1 … 1.5.
    let (y0, y1) = (-1.1, 1.5);
    let mut chart = ChartBuilder::on(&areas[0])
        .caption(
            "Damping ratio of each mode (ζ < 0 grows; −1: static divergence)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(speed_label)
        .y_desc("damping ratio ζ")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(x0, 0.0), (x1, 0.0)],
            BLACK.stroke_width(1),
        )))
        .map_err(err)?;
    for (k, name) in MODE_NAMES.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        for (j, s) in series.iter().enumerate() {
            let pts: Vec<(f64, f64)> = s.zeta[k]
                .iter()
                .map(|&(x, z)| (x, z.clamp(y0, y1)))
                .filter(|p| p.1.is_finite())
                .collect();
            let drawn = chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(err)?;
            if j == 0 {
                drawn.label(name.to_string()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                });
            }
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, c.filled())))
                .map_err(err)?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    if let Some((name, pts)) = safe {
        let (px0, px1) = range(pts.iter().map(|p| p.0));
        let (sy0, sy1) = range(pts.iter().map(|p| p.1).chain([0.0]));
        let mut chart = ChartBuilder::on(&areas[1])
            .caption(
                "Safe speed (the highest speed safe from the lowest up)",
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(px0..px1, sy0..sy1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(name)
            .y_desc(speed_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        let finite: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1.is_finite()).collect();
        chart
            .draw_series(LineSeries::new(finite.clone(), COLOURS[0].stroke_width(2)))
            .map_err(err)?;
        chart
            .draw_series(
                finite
                    .iter()
                    .map(|&p| Circle::new(p, 4, COLOURS[0].filled())),
            )
            .map_err(err)?;
    }
    root.present().map_err(err)
}
