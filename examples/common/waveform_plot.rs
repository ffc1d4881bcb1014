//! Pressure and flow waveforms of probes as one SVG (shared by the
//! examples).

#![allow(dead_code)]

use bloodflow1d::prelude::*;
use bloodflow1d::solver::TimeSeries;
use plotters::prelude::*;

/// Draws the pressure (mmHg, top) and flow (ml/s, bottom) of `probes`
/// against time into `path`, one line per probe.
pub fn plot_waveforms(
    path: &std::path::Path,
    title: &str,
    probes: &[&TimeSeries<f64>],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(350);
    let t = &probes[0].t;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let colors = [
        RED,
        BLUE,
        BLACK,
        GREEN,
        MAGENTA,
        CYAN,
        RGBColor(255, 140, 0),
        RGBColor(128, 0, 128),
        RGBColor(120, 120, 120),
    ];
    for (area, quantity, label, scale) in [
        (&top, Quantity::Pressure, "p [mmHg]", 1.0 / 133.322),
        (&bottom, Quantity::Flow, "Q [ml/s]", 1.0e6),
    ] {
        let values: Vec<f64> = probes
            .iter()
            .flat_map(|s| s.values(quantity).iter().map(move |v| v * scale))
            .collect();
        let lo = values.iter().cloned().fold(f64::MAX, f64::min);
        let hi = values.iter().cloned().fold(f64::MIN, f64::max);
        let pad = 0.05 * (hi - lo).max(1e-12);
        let mut chart = ChartBuilder::on(area)
            .caption(format!("{title}: {label}"), ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(60)
            .build_cartesian_2d(t0..t1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .y_desc(label)
            .draw()?;
        for (k, s) in probes.iter().enumerate() {
            let color = colors[k % colors.len()];
            let v = s.values(quantity);
            chart
                .draw_series(LineSeries::new(
                    s.t.iter().zip(v).map(|(&t, &y)| (t, y * scale)),
                    color,
                ))?
                .label(s.probe.name.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart.configure_series_labels().border_style(BLACK).draw()?;
    }
    root.present()?;
    Ok(())
}

/// One panel of [`plot_panels`]: lines against a shared abscissa.
pub struct Panel<'a> {
    pub title: String,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x: &'a [f64],
    /// (label, values); a NaN-only line is left out.
    pub lines: Vec<(&'a str, &'a [f64])>,
}

/// Draws `panels` into `path` on a grid of `columns` panels a row.
pub fn plot_panels(
    path: &std::path::Path,
    panels: &[Panel<'_>],
    columns: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let rows = panels.len().div_ceil(columns);
    let root = SVGBackend::new(path, (420 * columns as u32, 320 * rows as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let colors = [BLACK, RED, BLUE, GREEN];
    for (area, panel) in root.split_evenly((rows, columns)).iter().zip(panels) {
        let finite = |v: &&f64| v.is_finite();
        let values: Vec<f64> = panel
            .lines
            .iter()
            .flat_map(|(_, v)| v.iter().filter(finite).cloned())
            .collect();
        let lo = values.iter().cloned().fold(f64::MAX, f64::min);
        let hi = values.iter().cloned().fold(f64::MIN, f64::max);
        let pad = 0.05 * (hi - lo).max(1e-12);
        let (x0, x1) = (panel.x[0], panel.x[panel.x.len() - 1]);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(55)
            .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label)
            .y_desc(panel.y_label)
            .draw()?;
        for (k, (label, v)) in panel.lines.iter().enumerate() {
            if !v.iter().any(|y| y.is_finite()) {
                continue;
            }
            let color = colors[k % colors.len()];
            chart
                .draw_series(LineSeries::new(
                    panel.x.iter().zip(v.iter()).map(|(&x, &y)| (x, y)),
                    color,
                ))?
                .label(*label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart.configure_series_labels().border_style(BLACK).draw()?;
    }
    root.present()?;
    Ok(())
}
