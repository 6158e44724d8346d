//! `scale.svg`: log-log panels of the scaling figure, one line per method.

use std::path::Path;

use plotters::prelude::*;

use crate::output::{SummaryRow, write_atomic};
use crate::plot::colour;
use crate::spec::{Figure, Series, Variant};

/// One panel: a title, the x label, and per method its (x, y) points.
type Panel = (String, &'static str, &'static str, Vec<(Variant, Vec<(f64, f64)>)>);

fn panel(rows: &[SummaryRow], series: Series, k: usize, evoi: bool) -> Panel {
    let lines = Figure::Scale
        .methods()
        .iter()
        .filter(|&&m| rows.iter().any(|r| r.variant == m))
        .map(|&m| {
            let pts = rows
                .iter()
                .filter_map(|r| Some((r, r.cell.grid?)))
                .filter(|(r, g)| g.series == series && r.cell.k == k && r.variant == m)
                .map(|(r, g)| {
                    let x = if series == Series::Size { g.pairs() } else { r.cell.n } as f64;
                    (x, if evoi { r.evoi.mean } else { r.seconds.mean })
                })
                .filter(|(_, y)| *y > 0.0)
                .collect();
            (m, pts)
        })
        .collect();
    let (title, x) = match series {
        Series::Candidates => (format!("5 x 30 rock grid, d = 20, k = {k}"), "candidates n"),
        Series::Size => ("n = 100, d = 20, k = 4".to_string(), "state-action pairs"),
    };
    (title, x, if evoi { "EVOI" } else { "seconds" }, lines)
}

/// Draws `scale.svg`.
pub(crate) fn plot(dir: &Path, rows: &[SummaryRow]) -> anyhow::Result<()> {
    let mut ks: Vec<usize> = rows
        .iter()
        .filter(|r| r.cell.grid.is_some_and(|g| g.series == Series::Candidates))
        .map(|r| r.cell.k)
        .collect();
    ks.sort();
    ks.dedup();
    let mut panels: Vec<Panel> = ks.iter().map(|&k| panel(rows, Series::Candidates, k, false)).collect();
    panels.extend(ks.iter().map(|&k| panel(rows, Series::Candidates, k, true)));
    panels.push(panel(rows, Series::Size, 4, false));
    panels.push(panel(rows, Series::Size, 4, true));
    panels.retain(|p| p.3.iter().any(|(_, pts)| !pts.is_empty()));
    let columns = ks.len().max(2);
    let panel_rows = panels.len().div_ceil(columns);
    let (w, h) = (420 * columns as u32, 320 * panel_rows.max(1) as u32 + 50);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, body) = root.split_vertically(40);
        title.titled("Scaling: time and EVOI against n and model size (log-log)", ("sans-serif", 20))?;
        let areas = body.split_evenly((panel_rows.max(1), columns));
        for (i, (caption, x_label, y_label, lines)) in panels.iter().enumerate() {
            let all: Vec<(f64, f64)> = lines.iter().flat_map(|(_, p)| p.iter().copied()).collect();
            let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
            let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let mut chart = ChartBuilder::on(&areas[i])
                .caption(caption, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(55)
                .build_cartesian_2d((x0 * 0.8..x1 * 1.25).log_scale(), (y0 * 0.5..y1 * 3.0).log_scale())?;
            chart.configure_mesh().x_desc(*x_label).y_desc(*y_label).draw()?;
            for (m, pts) in lines {
                let place = Figure::Scale.methods().iter().position(|v| v == m).unwrap_or(0);
                let color = colour(place);
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?
                    .label(m.name())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], color.stroke_width(2)));
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            }
            if i == 0 {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()?;
            }
        }
        root.present()?;
    }
    Ok(write_atomic(&dir.join("scale.svg"), svg.as_bytes())?)
}
