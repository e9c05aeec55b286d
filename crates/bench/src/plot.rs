//! SVG figures (plotters, SVG backend).

use std::path::Path;

use plotters::prelude::*;

use crate::mode1::Row;
use crate::mode2::Series;
use crate::BenchError;

fn err<E: std::fmt::Display>(e: E) -> BenchError {
    BenchError::Plot(e.to_string())
}

const COLOURS: [RGBColor; 4] = [
    RGBColor(0x99, 0x99, 0x99),
    RGBColor(0xe4, 0x57, 0x2e),
    RGBColor(0x2e, 0x86, 0xab),
    RGBColor(0x3b, 0xb2, 0x73),
];

/// A grouped bar chart of one metric per method and category.
pub fn mode1_bars(
    path: &Path,
    rows: &[Row],
    title: &str,
    metric: fn(&Row) -> f64,
) -> Result<(), BenchError> {
    let mut cats: Vec<&str> = Vec::new();
    let mut methods: Vec<&str> = Vec::new();
    for r in rows {
        if !cats.contains(&r.category.as_str()) {
            cats.push(&r.category);
        }
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    let ymax = rows
        .iter()
        .map(metric)
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(1e-9)
        * 1.2;
    let root = SVGBackend::new(path, (760, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let groups = cats.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..groups, 0.0..ymax)
        .map_err(err)?;
    let cat_names: Vec<String> = cats.iter().map(|s| s.to_string()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(cats.len() * 2 + 1)
        .x_label_formatter(&|x| {
            let i = x.floor() as usize;
            if (x - i as f64 - 0.5).abs() < 0.26 && i < cat_names.len() {
                cat_names[i].clone()
            } else {
                String::new()
            }
        })
        .y_desc(title)
        .draw()
        .map_err(err)?;
    let width = 0.8 / methods.len() as f64;
    for (mi, m) in methods.iter().enumerate() {
        let colour = COLOURS[mi % COLOURS.len()];
        let bars: Vec<Rectangle<(f64, f64)>> = cats
            .iter()
            .enumerate()
            .filter_map(|(ci, c)| {
                let r = rows.iter().find(|r| r.method == *m && r.category == *c)?;
                let v = metric(r);
                if !v.is_finite() {
                    return None;
                }
                let x0 = ci as f64 + 0.1 + mi as f64 * width;
                Some(Rectangle::new(
                    [(x0, 0.0), (x0 + width * 0.9, v)],
                    colour.filled(),
                ))
            })
            .collect();
        chart
            .draw_series(bars)
            .map_err(err)?
            .label(*m)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// The mode-2 comparison figure: task progress (left) and expected remaining travel distance
/// (right) over time, one line per policy.
pub fn mode2_progress(path: &Path, series: &[(&str, Series)]) -> Result<(), BenchError> {
    let root = SVGBackend::new(path, (1000, 400)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (left, right) = root.split_horizontally(500);
    let tmax = series
        .iter()
        .filter_map(|(_, s)| s.0.last().copied())
        .fold(1.0f64, f64::max);
    let dmax = series
        .iter()
        .flat_map(|(_, s)| s.2.iter().copied())
        .fold(1.0f64, f64::max)
        * 1.05;
    for (area, title, ymax, pick) in [
        (&left, "Task completion", 1.05, 1usize),
        (
            &right,
            "Expected remaining travel distance (m)",
            dmax,
            2usize,
        ),
    ] {
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(48)
            .build_cartesian_2d(0.0..tmax, 0.0..ymax)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .draw()
            .map_err(err)?;
        for (k, (name, s)) in series.iter().enumerate() {
            let colour = COLOURS[(k + 2) % COLOURS.len()];
            let ys = if pick == 1 { &s.1 } else { &s.2 };
            chart
                .draw_series(LineSeries::new(
                    s.0.iter().copied().zip(ys.iter().copied()),
                    colour.stroke_width(2),
                ))
                .map_err(err)?
                .label(*name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(err)?;
    }
    root.present().map_err(err)
}
