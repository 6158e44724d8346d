//! A study's summary: mean regret per method and round with its interval, and their plot.

use evoi_methods::Method;
use plotters::prelude::*;

use crate::{MeanCi, SimulatedRound, StudyError};

/// Mean regret and its 95% interval ([`MeanCi`]) per method and round.
pub fn regret_curves(rows: &[SimulatedRound], methods: &[Method]) -> Vec<(Method, Vec<(f64, f64)>)> {
    methods
        .iter()
        .map(|&m| {
            let rounds = rows.iter().filter(|r| r.method == m).map(|r| r.round).max().unwrap_or(0);
            let curve = (0..=rounds)
                .map(|round| {
                    let xs: Vec<f64> =
                        rows.iter().filter(|r| r.method == m && r.round == round).map(|r| r.regret).collect();
                    let c = MeanCi::of(&xs);
                    (c.mean, c.ci95)
                })
                .collect();
            (m, curve)
        })
        .collect()
}

/// The colours of every plot of the workspace, in order (matplotlib's ten).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The SVG of regret against rounds: one line per method with its 95% intervals.
pub fn to_svg(rows: &[SimulatedRound], methods: &[Method], title: &str) -> Result<String, StudyError> {
    let curves = regret_curves(rows, methods);
    let rounds = curves.iter().map(|(_, c)| c.len()).max().unwrap_or(1).max(2) - 1;
    let top =
        curves.iter().flat_map(|(_, c)| c.iter().map(|(m, ci)| m + ci)).fold(0.0f64, f64::max).max(1e-9)
            * 1.1;
    let mut svg = String::new();
    draw(&mut svg, &curves, rounds, top, title).map_err(|e| StudyError::Plot(e.to_string()))?;
    Ok(svg.replacen("<svg ", "<!-- written by evoi simulate -->\n<svg ", 1))
}

type Curves = [(Method, Vec<(f64, f64)>)];

fn draw(
    svg: &mut String,
    curves: &Curves,
    rounds: usize,
    top: f64,
    title: &str,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    {
        let root = SVGBackend::with_string(svg, (760, 480)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(-0.2f64..rounds as f64 + 0.2, 0.0f64..top)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("answers given")
            .y_desc("regret of the robot's plan")
            .x_labels(rounds + 1)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .draw()?;
        // Methods are set a little apart along x, so that equal curves stay visible.
        let spread = 0.12 / curves.len().max(1) as f64;
        for (i, (method, curve)) in curves.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let dx = (i as f64 - (curves.len() as f64 - 1.0) / 2.0) * spread;
            let points: Vec<(f64, f64)> =
                curve.iter().enumerate().map(|(r, (m, _))| (r as f64 + dx, *m)).collect();
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
                .label(method.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2)));
            chart.draw_series(curve.iter().enumerate().map(|(r, (m, ci))| {
                ErrorBar::new_vertical(r as f64 + dx, (m - ci).max(0.0), *m, m + ci, colour.filled(), 6)
            }))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .draw()?;
        root.present()?;
    }
    Ok(())
}
