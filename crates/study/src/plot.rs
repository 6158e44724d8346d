//! The plot of a study's summary: mean regret per method and round with its interval, the
//! legend saying what each method's intervals are over.

use plotters::prelude::*;

use crate::{StudyError, Summary};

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

/// The SVG of regret against rounds: one line per method with its 95% intervals, and in the
/// legend what they are over ("t, 5 truth candidates").
pub fn to_svg(summary: &Summary, title: &str) -> Result<String, StudyError> {
    let curves: Vec<Curve> = summary
        .curves
        .iter()
        .filter_map(|c| {
            let first = c.first()?;
            let label = format!(
                "{} (95% {}, {})",
                first.method.name(),
                summary.kind.name(),
                first.unit.count(first.regret.units)
            );
            Some((label, c.iter().map(|p| (p.regret.mean, p.regret.bounds)).collect()))
        })
        .collect();
    let rounds = curves.iter().map(|(_, c)| c.len()).max().unwrap_or(1).max(2) - 1;
    let top = curves
        .iter()
        .flat_map(|(_, c)| c.iter().map(|(m, b)| b.map_or(*m, |(_, hi)| hi)))
        .fold(0.0f64, f64::max)
        .max(1e-9)
        * 1.1;
    let mut svg = String::new();
    draw(&mut svg, &curves, rounds, top, title).map_err(|e| StudyError::Plot(e.to_string()))?;
    Ok(svg.replacen("<svg ", "<!-- written by evoi simulate -->\n<svg ", 1))
}

/// A method's label and, per round, its mean and interval.
type Curve = (String, Vec<(f64, Option<(f64, f64)>)>);

fn draw(
    svg: &mut String,
    curves: &[Curve],
    rounds: usize,
    top: f64,
    title: &str,
) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    {
        // The legend gets rows of its own under the chart: it never covers data.
        let legend_height = 28 + 20 * curves.len() as u32;
        let root = SVGBackend::with_string(svg, (760, 460 + legend_height)).into_drawing_area();
        root.fill(&WHITE)?;
        let (plot, legend) = root.split_vertically(460);
        let mut chart = ChartBuilder::on(&plot)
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
        let font = ("sans-serif", 13).into_font();
        legend.draw(&Text::new(
            "Bars: 95% intervals of the mean over independent units (truths when no seed changes a session)",
            (76, 4),
            font.clone(),
        ))?;
        for (i, (label, curve)) in curves.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let dx = (i as f64 - (curves.len() as f64 - 1.0) / 2.0) * spread;
            let points: Vec<(f64, f64)> =
                curve.iter().enumerate().map(|(r, (m, _))| (r as f64 + dx, *m)).collect();
            chart.draw_series(LineSeries::new(points, colour.stroke_width(2)))?;
            // One unit gives no interval, and no bar.
            chart.draw_series(curve.iter().enumerate().filter_map(|(r, (m, b))| {
                let (lo, hi) = (*b)?;
                Some(ErrorBar::new_vertical(r as f64 + dx, lo.max(0.0), *m, hi, colour.filled(), 6))
            }))?;
            let y = 26 + 20 * i as i32;
            legend.draw(&PathElement::new(vec![(76, y + 7), (100, y + 7)], colour.stroke_width(2)))?;
            legend.draw(&Text::new(label.as_str(), (108, y), font.clone()))?;
        }
        root.present()?;
    }
    Ok(())
}
