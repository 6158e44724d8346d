//! `criteria.svg`: one panel per cell and operator, each method's mean regret against answers
//! as a fraction of the regret before any question (the same for every method), under one
//! shared legend.

use std::path::Path;

use evoi_study::PALETTE;
use plotters::prelude::*;

use super::{CELLS, METHODS, Operator, ROUNDS, Summary};
use crate::output::write_atomic;
use crate::plot::{draw_legend, legend_height, legend_per_row};

/// The plot's file.
pub(super) const SVG: &str = "criteria.svg";

/// Draws `criteria.svg` into `dir`.
pub(super) fn plot(dir: &Path, summary: &Summary) -> anyhow::Result<()> {
    let shown: Vec<(String, RGBColor)> = METHODS
        .iter()
        .enumerate()
        .filter(|(_, m)| summary.rows.iter().any(|r| r.method == **m))
        .map(|(i, m)| (m.name(), PALETTE[i % PALETTE.len()]))
        .collect();
    let columns = Operator::ALL.len();
    let (w, panel_h) = (380 * columns as u32, 210u32);
    let per_row = legend_per_row(w);
    let legend = legend_height(shown.len(), per_row);
    let note = 22;
    let h = 40 + note + legend + panel_h * CELLS.len() as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, rest) = root.split_vertically(40);
        let (note_area, rest) = rest.split_vertically(note);
        let (legend_area, body) = rest.split_vertically(legend);
        title.titled(
            "Query criteria against EVOI-greedy: regret over rounds of answers",
            ("sans-serif", 20),
        )?;
        note_area.draw(&Text::new(
            "x: answers given; y: mean regret of the robot's plan / the mean before any question (means over the units; intervals in criteria_summary.csv); greedy drawn last",
            (12, 2),
            ("sans-serif", 13).into_font(),
        ))?;
        draw_legend(&legend_area, &shown, per_row)?;
        let areas = body.split_evenly((CELLS.len(), columns));
        for (c, cell) in CELLS.iter().enumerate() {
            for (o, &operator) in Operator::ALL.iter().enumerate() {
                let before = summary.row(*cell, operator, METHODS[0], 0).map_or(0.0, |r| r.regret.mean);
                let lines: Vec<(usize, Vec<(f64, f64)>)> = METHODS
                    .iter()
                    .enumerate()
                    .map(|(i, &m)| {
                        let pts = (0..=ROUNDS)
                            .filter_map(|round| {
                                let r = summary.row(*cell, operator, m, round)?;
                                let y = if before > 0.0 { r.regret.mean / before } else { 0.0 };
                                Some((round as f64, y))
                            })
                            .collect();
                        (i, pts)
                    })
                    .filter(|(_, pts): &(usize, Vec<(f64, f64)>)| !pts.is_empty())
                    .collect();
                let top = lines.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).fold(1.0f64, f64::max) * 1.05;
                let caption = format!("{}, k = {}, {}", cell.place.name(), cell.k, operator.name());
                let mut chart = ChartBuilder::on(&areas[c * columns + o])
                    .caption(caption, ("sans-serif", 14))
                    .margin(6)
                    .x_label_area_size(26)
                    .y_label_area_size(40)
                    .build_cartesian_2d(-0.2f64..ROUNDS as f64 + 0.2, 0.0f64..top)?;
                chart
                    .configure_mesh()
                    .light_line_style(TRANSPARENT)
                    .x_labels(ROUNDS + 1)
                    .y_labels(5)
                    .x_label_formatter(&|x| format!("{x:.0}"))
                    .y_label_formatter(&|y| format!("{y:.1}"))
                    .draw()?;
                // Methods are set a little apart along x, so that equal curves stay visible,
                // and EVOI-greedy (the first) is drawn last, over the others.
                let spread = 0.16 / METHODS.len() as f64;
                for (i, pts) in lines.into_iter().rev() {
                    let colour = PALETTE[i % PALETTE.len()];
                    let dx = (i as f64 - (METHODS.len() as f64 - 1.0) / 2.0) * spread;
                    let width = if i == 0 { 3 } else { 2 };
                    let shifted = pts.into_iter().map(|(x, y)| (x + dx, y));
                    chart.draw_series(LineSeries::new(shifted, colour.stroke_width(width)))?;
                }
            }
        }
        root.present()?;
    }
    Ok(write_atomic(&dir.join(SVG), svg.as_bytes())?)
}
