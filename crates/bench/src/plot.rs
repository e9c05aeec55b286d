//! SVG figures (plotters, SVG backend).

use std::path::Path;

use plotters::prelude::*;

use crate::mode1::{Row, SweepRow};
use crate::mode2::{Series, SweepPoint};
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

/// The sweep over the price on distance: mean passability questions against mean path length,
/// one point per μ (labelled), joined in μ order, and the paper's policy as a separate marker.
pub fn distance_sweep(path: &Path, rows: &[SweepRow]) -> Result<(), BenchError> {
    let finite: Vec<&SweepRow> = rows
        .iter()
        .filter(|r| r.path_length.is_finite() && r.traversability_queries.is_finite())
        .collect();
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y1 = 0.0f64;
    for r in &finite {
        x0 = x0.min(r.path_length);
        x1 = x1.max(r.path_length);
        y1 = y1.max(r.traversability_queries);
    }
    if finite.is_empty() {
        (x0, x1) = (0.0, 1.0);
    }
    let pad = ((x1 - x0) * 0.15).max(0.05);
    let root = SVGBackend::new(path, (760, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "price on distance μ: questions vs path length",
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0.0..(y1 * 1.25).max(0.5))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("mean path length (m)")
        .y_desc("mean passability questions")
        .draw()
        .map_err(err)?;
    let priced: Vec<&SweepRow> = finite.iter().copied().filter(|r| r.mu.is_some()).collect();
    let line = COLOURS[2];
    chart
        .draw_series(LineSeries::new(
            priced
                .iter()
                .map(|r| (r.path_length, r.traversability_queries)),
            line.stroke_width(2),
        ))
        .map_err(err)?
        .label("--distance-cost μ")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 14, y)], line.stroke_width(2)));
    // Several μ often give the same point (the same policies): one label lists them all.
    let mut points: Vec<((f64, f64), Vec<String>)> = Vec::new();
    for r in &priced {
        let at = (r.path_length, r.traversability_queries);
        let mu = format!("{}", r.mu.unwrap_or(0.0));
        match points
            .iter_mut()
            .find(|(p, _)| (p.0 - at.0).abs() < 1e-9 && (p.1 - at.1).abs() < 1e-9)
        {
            Some((_, mus)) => mus.push(mu),
            None => points.push((at, vec![mu])),
        }
    }
    chart
        .draw_series(points.iter().map(|(at, mus)| {
            EmptyElement::at(*at)
                + Circle::new((0, 0), 4, line.filled())
                + Text::new(
                    format!("μ = {}", mus.join(", ")),
                    (6, -16),
                    ("sans-serif", 13),
                )
        }))
        .map_err(err)?;
    let paper = COLOURS[1];
    chart
        .draw_series(finite.iter().filter(|r| r.mu.is_none()).map(|r| {
            EmptyElement::at((r.path_length, r.traversability_queries))
                + Cross::new((0, 0), 7, paper.stroke_width(2))
                + Text::new("paper's policy", (10, 2), ("sans-serif", 13))
        }))
        .map_err(err)?
        .label("paper's policy (no price on distance)")
        .legend(move |(x, y)| Cross::new((x + 6, y), 5, paper.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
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

/// The price-of-a-question sweep: time saved by asking against questions per episode, one line
/// per policy and human pattern through its prices (each point labelled with its price).
pub fn ask_sweep(path: &Path, title: &str, points: &[SweepPoint]) -> Result<(), BenchError> {
    let mut lines: Vec<(String, Vec<&SweepPoint>)> = Vec::new();
    for p in points {
        let key = format!("{} · {}", p.policy, p.human);
        match lines.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(p),
            None => lines.push((key, vec![p])),
        }
    }
    for (_, v) in &mut lines {
        v.sort_by(|a, b| a.price.total_cmp(&b.price));
    }
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    let x1 = points
        .iter()
        .map(|p| finite(p.questions))
        .fold(0.0, f64::max);
    let (y0, y1) = points
        .iter()
        .map(|p| finite(p.saved))
        .fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let ypad = ((y1 - y0) * 0.15).max(0.05);
    let root = SVGBackend::new(path, (760, 460)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..(x1 * 1.6).max(0.1), (y0 - ypad)..(y1 + ypad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("questions per episode")
        .y_desc("time saved by asking (s)")
        .draw()
        .map_err(err)?;
    let palette = [
        RGBColor(0x2e, 0x86, 0xab),
        RGBColor(0x3b, 0xb2, 0x73),
        RGBColor(0xe4, 0x57, 0x2e),
        RGBColor(0x6a, 0x4c, 0x93),
        RGBColor(0xf0, 0xa0, 0x30),
        RGBColor(0x55, 0x55, 0x55),
    ];
    for (i, (key, v)) in lines.iter().enumerate() {
        let colour = palette[i % palette.len()];
        chart
            .draw_series(LineSeries::new(
                v.iter().map(|p| (finite(p.questions), finite(p.saved))),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(key.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 14, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(v.iter().map(|p| {
                EmptyElement::at((finite(p.questions), finite(p.saved)))
                    + Circle::new((0, 0), 3, colour.filled())
                    + Text::new(format!("{} s", p.price), (5, -14), ("sans-serif", 11))
            }))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}
