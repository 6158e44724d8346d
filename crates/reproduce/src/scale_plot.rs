//! `scale.svg`: log-log panels of the scaling figure, one line per method, under one shared
//! legend, with 1-2-5 ticks labelled in plain numbers (at least two per axis).

use std::path::Path;

use plotters::prelude::*;

use crate::output::{SummaryRow, write_atomic};
use crate::plot::{colour, draw_legend, legend_height, legend_per_row};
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
    let w = 420 * columns as u32;
    let shown: Vec<(String, RGBColor)> = Figure::Scale
        .methods()
        .iter()
        .enumerate()
        .filter(|(_, m)| panels.iter().any(|p| p.3.iter().any(|(v, pts)| v == *m && !pts.is_empty())))
        .map(|(place, m)| (m.name(), colour(place)))
        .collect();
    let per_row = legend_per_row(w);
    let legend = legend_height(shown.len(), per_row);
    let h = 320 * panel_rows.max(1) as u32 + 40 + legend;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, rest) = root.split_vertically(40);
        let (legend_area, body) = rest.split_vertically(legend);
        title.titled("Scaling: time and EVOI against n and model size (log-log)", ("sans-serif", 20))?;
        draw_legend(&legend_area, &shown, per_row)?;
        let areas = body.split_evenly((panel_rows.max(1), columns));
        for (i, (caption, x_label, y_label, lines)) in panels.iter().enumerate() {
            let all: Vec<(f64, f64)> = lines.iter().flat_map(|(_, p)| p.iter().copied()).collect();
            let (x0, x1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
            let (y0, y1) = all.iter().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
            let (x0, x1, y0, y1) = (x0 * 0.8, x1 * 1.25, y0 * 0.5, y1 * 3.0);
            let mut chart = ChartBuilder::on(&areas[i])
                .caption(caption, ("sans-serif", 15))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(55)
                .build_cartesian_2d(
                    (x0..x1).log_scale().with_key_points(ticks(x0, x1)),
                    (y0..y1).log_scale().with_key_points(ticks(y0, y1)),
                )?;
            chart
                .configure_mesh()
                .x_desc(*x_label)
                .y_desc(*y_label)
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| tick_label(*v))
                .draw()?;
            for (m, pts) in lines {
                let place = Figure::Scale.methods().iter().position(|v| v == m).unwrap_or(0);
                let color = colour(place);
                chart.draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?;
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
            }
        }
        root.present()?;
    }
    Ok(write_atomic(&dir.join("scale.svg"), svg.as_bytes())?)
}

/// Tick values for a log axis over [lo, hi]: the powers of ten inside it when there are at least
/// three, else 1, 2 and 5 times them (a range of more than a factor of 5 has two of those),
/// else the ends of the range.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let inside = |mantissas: &[f64]| -> Vec<f64> {
        let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        (first..=last)
            .flat_map(|e| mantissas.iter().map(move |m| m * 10f64.powi(e)))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    };
    let decades = inside(&[1.0]);
    if decades.len() >= 3 {
        return decades;
    }
    let more = inside(&[1.0, 2.0, 5.0]);
    if more.len() >= 2 { more } else { vec![lo, hi] }
}

/// A tick in plain numbers: whole numbers without a decimal point and with thousands separated
/// (1,000,000), others with the digits they need (0.001, 1.3).
fn tick_label(v: f64) -> String {
    if v >= 1.0 && v.fract() == 0.0 {
        let digits = format!("{v:.0}");
        let mut out = String::new();
        for (i, c) in digits.chars().enumerate() {
            if i > 0 && (digits.len() - i) % 3 == 0 {
                out.push(',');
            }
            out.push(c);
        }
        out
    } else {
        // Two significant digits past the first nonzero one.
        let decimals = ((-v.log10()).ceil().max(0.0) as usize + 2).min(12);
        let shown = format!("{v:.decimals$}");
        shown.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::{tick_label, ticks};

    #[test]
    fn ticks_are_plain_and_at_least_two() {
        assert_eq!(ticks(4.0, 1250.0), vec![10.0, 100.0, 1000.0]);
        assert_eq!(ticks(0.65, 12.0), vec![1.0, 2.0, 5.0, 10.0]);
        assert_eq!(ticks(1.3, 1.9), vec![1.3, 1.9]);
        for (v, shown) in [
            (1000.0, "1,000"),
            (1e6, "1,000,000"),
            (10.0, "10"),
            (0.001, "0.001"),
            (0.0005, "0.0005"),
            (0.5, "0.5"),
            (1.3, "1.3"),
        ] {
            assert_eq!(tick_label(v), shown);
        }
    }
}
