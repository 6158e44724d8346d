//! One SVG per figure in the paper's form: bars per method grouped by setting, with 95%
//! intervals; EVOI on a linear axis, times on a log axis.

use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use evoi_study::PALETTE;

use super::output::{SummaryRow, write_atomic};
use super::spec::{DataPoint, Domain, FIGURE_METHODS, Figure, Variant};

/// The colour of the method at `place` in a figure's palette: the workspace's colours, then,
/// for the pool variants of Sampling, lighter shades of sampling-10's and sampling-50's.
pub(crate) fn colour(place: usize) -> RGBColor {
    const POOL: [RGBColor; 2] = [RGBColor(197, 176, 213), RGBColor(196, 156, 148)];
    PALETTE.get(place).copied().unwrap_or(POOL[place.saturating_sub(PALETTE.len()) % POOL.len()])
}

fn color(variant: Variant) -> RGBColor {
    colour(FIGURE_METHODS.iter().position(|&m| m == variant.method).unwrap_or(0))
}

/// Which quantity a panel shows.
#[derive(Clone, Copy, PartialEq)]
enum Measure {
    Evoi,
    Seconds,
}

/// Panels of a figure: one per (n, k), each with EVOI or time.
fn panels(figure: Figure, rows: &[SummaryRow]) -> Vec<((usize, usize), Measure)> {
    let mut nk: Vec<(usize, usize)> = rows.iter().map(|r| (r.cell.n, r.cell.k)).collect();
    nk.sort();
    nk.dedup();
    match figure {
        Figure::Fig3 => nk.iter().flat_map(|&p| [(p, Measure::Evoi), (p, Measure::Seconds)]).collect(),
        Figure::Fig6 => nk.into_iter().map(|p| (p, Measure::Seconds)).collect(),
        _ => nk.into_iter().map(|p| (p, Measure::Evoi)).collect(),
    }
}

/// Height of one row of the shared legend.
const LEGEND_ROW: u32 = 22;
/// Width of one legend entry: a swatch and the longest method name.
const LEGEND_ENTRY: u32 = 150;

/// Draws one of the paper's figures as its SVG: its panels under one shared legend, so that no
/// legend covers data.
pub fn plot(dir: &Path, figure: Figure, rows: &[SummaryRow]) -> anyhow::Result<()> {
    let panels = panels(figure, rows);
    if panels.is_empty() {
        return Ok(());
    }
    let columns = if panels.len() > 3 { 2 } else { panels.len() };
    let panel_rows = panels.len().div_ceil(columns);
    // Wider panels when both protocols put six groups of bars in each.
    let groups = panels
        .iter()
        .map(|((n, k), _)| {
            groups(&rows.iter().filter(|r| r.cell.n == *n && r.cell.k == *k).collect::<Vec<_>>()).len()
        })
        .max()
        .unwrap_or(1);
    let panel_width = 520 * groups.div_ceil(3).max(1) as u32;
    let w = panel_width * columns as u32;
    let shown: Vec<Variant> =
        figure.methods().iter().copied().filter(|m| rows.iter().any(|r| r.variant == *m)).collect();
    let per_row = legend_per_row(w);
    let legend_height = legend_height(shown.len(), per_row);
    let h = 330 * panel_rows as u32 + 40 + legend_height;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        let (title, rest) = root.split_vertically(40);
        let (legend, body) = rest.split_vertically(legend_height);
        let entries: Vec<(String, RGBColor)> = shown.iter().map(|&v| (v.name(), color(v))).collect();
        draw_legend(&legend, &entries, per_row)?;
        let name = match figure {
            Figure::Fig3 => "Figure 3: policy queries, rock collection",
            Figure::Fig5 => "Figure 5: EVOI, rock collection",
            Figure::Fig6 => "Figure 6: computation time, rock collection",
            Figure::Fig7 | Figure::Scale | Figure::Criteria => "Figure 7: driving",
        };
        title.titled(name, ("sans-serif", 22))?;
        // Panels fill columns top to bottom, as in the paper (n = 5 left, n = 10 right).
        let areas = body.split_evenly((panel_rows, columns));
        for (i, ((n, k), measure)) in panels.iter().enumerate() {
            let (col, row) = if figure == Figure::Fig3 {
                (i % columns, i / columns)
            } else {
                (i / panel_rows, i % panel_rows)
            };
            let area = &areas[row * columns + col];
            let data: Vec<&SummaryRow> = rows.iter().filter(|r| r.cell.n == *n && r.cell.k == *k).collect();
            draw_panel(area, figure, &data, *measure, *n, *k)?;
        }
        root.present()?;
    }
    Ok(write_atomic(&dir.join(format!("{}.svg", figure.stem())), svg.as_bytes())?)
}

/// The height of a legend of `entries` in rows of `per_row`.
pub(crate) fn legend_height(entries: usize, per_row: usize) -> u32 {
    LEGEND_ROW * entries.div_ceil(per_row.max(1)) as u32 + 8
}

/// Legend entries that fit in a row of `width` pixels.
pub(crate) fn legend_per_row(width: u32) -> usize {
    (width / LEGEND_ENTRY).max(1) as usize
}

/// One legend for the whole figure, in rows of `per_row` entries (name and colour) above the
/// panels.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, RGBColor)],
    per_row: usize,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", 13).into_font();
    for (i, (name, colour)) in entries.iter().enumerate() {
        let x = 12 + (i % per_row) as i32 * LEGEND_ENTRY as i32;
        let y = 4 + (i / per_row) as i32 * LEGEND_ROW as i32;
        area.draw(&Rectangle::new([(x, y + 3), (x + 12, y + 15)], colour.filled()))?;
        area.draw(&Text::new(name.as_str(), (x + 18, y + 2), font.clone()))?;
    }
    Ok(())
}

fn groups(data: &[&SummaryRow]) -> Vec<DataPoint> {
    let mut cells: Vec<DataPoint> = data.iter().map(|r| r.cell).collect();
    cells.sort();
    cells.dedup();
    cells
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    figure: Figure,
    data: &[&SummaryRow],
    measure: Measure,
    n: usize,
    k: usize,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let order: Vec<Variant> =
        figure.methods().iter().copied().filter(|m| data.iter().any(|r| r.variant == *m)).collect();
    let cells = groups(data);
    let get = |r: &SummaryRow| match measure {
        Measure::Evoi => r.evoi,
        Measure::Seconds => r.seconds,
    };
    let caption = format!("n = {n}, k = {k}");
    let x_range = 0f64..cells.len() as f64;
    let group_label = |x: &f64| -> String {
        let i = x.floor() as usize;
        match cells.get(i) {
            Some(c) if (x - x.floor() - 0.5).abs() < 1e-6 => match c.domain {
                Domain::Rock => format!("setting #{}", c.setting_label()),
                Domain::RockAuthors => format!("#{} (authors' code)", c.setting_label()),
                Domain::Driving | Domain::RockKinds => c.domain.name().to_string(),
            },
            _ => String::new(),
        }
    };
    let bar_width = 0.8 / order.len().max(1) as f64;
    let bars = |r: &SummaryRow| -> Option<(f64, f64)> {
        let g = cells.iter().position(|c| *c == r.cell)? as f64;
        let j = order.iter().position(|m| *m == r.variant)? as f64;
        let x0 = g + 0.1 + j * bar_width;
        Some((x0, x0 + bar_width))
    };
    match measure {
        Measure::Evoi => {
            let top = data.iter().map(|r| get(r).mean + get(r).ci95).fold(0.0f64, f64::max).max(1e-6) * 1.08;
            let bottom = data.iter().map(|r| get(r).mean - get(r).ci95).fold(0.0f64, f64::min);
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(x_range, bottom..top)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .light_line_style(TRANSPARENT)
                .x_labels(cells.len() * 2 + 1)
                .x_label_formatter(&group_label)
                .y_desc("EVOI")
                .draw()?;
            draw_bars(&mut chart, data, &order, &bars, &get, |v| v)?;
        }
        Measure::Seconds => {
            let positive = |v: f64| v.max(1e-6);
            let top = data.iter().map(|r| positive(get(r).mean + get(r).ci95)).fold(1e-6, f64::max) * 2.0;
            let bottom =
                data.iter().map(|r| positive(get(r).mean)).fold(f64::INFINITY, f64::min).min(top / 10.0)
                    / 2.0;
            let mut chart = ChartBuilder::on(area)
                .caption(caption, ("sans-serif", 16))
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(60)
                .build_cartesian_2d(x_range, (bottom..top).log_scale())?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .light_line_style(TRANSPARENT)
                .x_labels(cells.len() * 2 + 1)
                .x_label_formatter(&group_label)
                .y_desc("seconds (log scale)")
                .draw()?;
            let floor = bottom;
            draw_bars(&mut chart, data, &order, &bars, &get, move |v| v.max(floor))?;
        }
    }
    Ok(())
}

fn draw_bars<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    data: &[&SummaryRow],
    order: &[Variant],
    bars: &dyn Fn(&SummaryRow) -> Option<(f64, f64)>,
    get: &dyn Fn(&SummaryRow) -> super::output::MeanCi,
    clamp: impl Fn(f64) -> f64,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
    Y: Ranged<ValueType = f64>,
{
    let base = clamp(0.0);
    for &variant in order {
        let style = color(variant).filled();
        let rows: Vec<&&SummaryRow> = data.iter().filter(|r| r.variant == variant).collect();
        chart.draw_series(rows.iter().filter_map(|r| {
            let (x0, x1) = bars(r)?;
            Some(Rectangle::new([(x0, base), (x1, clamp(get(r).mean))], style))
        }))?;
        chart.draw_series(rows.iter().filter_map(|r| {
            let (x0, x1) = bars(r)?;
            let m = get(r);
            let x = (x0 + x1) / 2.0;
            Some(PathElement::new(vec![(x, clamp(m.mean - m.ci95)), (x, clamp(m.mean + m.ci95))], BLACK))
        }))?;
    }
    Ok(())
}
