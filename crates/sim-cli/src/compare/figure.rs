//! `compare.svg`: grouped horizontal bars (plotters, SVG backend only), one
//! group per scenario and one bar per controller, coloured by controller,
//! on a logarithmic axis: (a) `rms_last`, the total RMS error over the final
//! window, (b) `chat`, the total chattering. A run that did not complete
//! (diverged, invalid, failed, interrupted) has no bar but its status
//! written in its place; so has a value that a log axis cannot show (zero,
//! negative or not finite).

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use sim::SimError;
use sim::headline::CaseStatus;

use super::{Comparison, Row};

/// Bar colours by controller (colour-blind friendly, Okabe-Ito, then black
/// and grey).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(150, 150, 150),
];
const BAD: RGBColor = RGBColor(204, 51, 0);

/// Height of one bar's slot (px).
const SLOT_PX: u32 = 11;
/// Width of the whole figure (px).
const WIDTH: u32 = 1200;

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> SimError {
    SimError::Io(std::io::Error::other(format!("drawing a figure: {e}")))
}

/// One bar's place: its row and the slot from the top.
struct Slot<'a> {
    row: &'a Row,
    slot: usize,
    colour: RGBColor,
}

/// The layout shared by both panels: each scenario's rows in consecutive
/// slots, one empty slot between scenarios.
struct Layout<'a> {
    slots: Vec<Slot<'a>>,
    /// Scenario name and its first and last slot.
    groups: Vec<(&'a str, usize, usize)>,
    n_slots: usize,
    controllers: Vec<&'a str>,
}

impl<'a> Layout<'a> {
    fn of(c: &'a Comparison) -> Self {
        let mut controllers: Vec<&str> = Vec::new();
        for r in &c.rows {
            if !controllers.contains(&r.controller.as_str()) {
                controllers.push(&r.controller);
            }
        }
        let mut slots = Vec::new();
        let mut groups: Vec<(&str, usize, usize)> = Vec::new();
        let mut next = 0;
        for r in &c.rows {
            match groups.last_mut() {
                Some(g) if g.0 == r.scenario => g.2 = next,
                Some(_) => {
                    next += 1;
                    groups.push((&r.scenario, next, next));
                }
                None => groups.push((&r.scenario, next, next)),
            }
            let k = controllers
                .iter()
                .position(|n| *n == r.controller)
                .unwrap_or(0);
            slots.push(Slot {
                row: r,
                slot: next,
                colour: PALETTE[k % PALETTE.len()],
            });
            next += 1;
        }
        Self {
            slots,
            groups,
            n_slots: next.max(1),
            controllers,
        }
    }

    /// The y coordinate (bottom-up) of the top edge of slot `s`.
    fn top(&self, s: usize) -> f64 {
        (self.n_slots - s) as f64
    }
}

/// The value a log axis can show, if any.
fn shown(r: &Row, metric: &str) -> Option<f64> {
    (r.headline.status == CaseStatus::Completed)
        .then(|| r.headline.get(metric))
        .flatten()
        .filter(|v| v.is_finite() && *v > 0.0)
}

/// `[lo, hi]` by whole decades around the values (1e-6..1 when none).
fn decades(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (1e-6, 1.0);
    }
    let lo_e = libm::floor(libm::log10(lo));
    let mut hi_e = libm::ceil(libm::log10(hi));
    if hi_e <= lo_e {
        hi_e = lo_e + 1.0;
    }
    (libm::pow(10.0, lo_e), libm::pow(10.0, hi_e))
}

/// A power-of-ten tick label (`1e-3`).
fn decade_label(v: &f64) -> String {
    format!("{v:.0e}")
}

struct Panel<'a> {
    title: &'a str,
    metric: &'a str,
    x_desc: &'a str,
}

fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    layout: &Layout<'_>,
    panel: &Panel<'_>,
    label_px: u32,
) -> Result<(), SimError>
where
    DB::ErrorType: 'static,
{
    let (lo, hi) = decades(
        layout
            .slots
            .iter()
            .filter_map(|s| shown(s.row, panel.metric)),
    );
    let n_decades = libm::round(libm::log10(hi / lo)).max(1.0) as usize;
    // Just outside the end decades, so that plotters (which finds the
    // decades of the range with rounding errors) labels both.
    let (lo, hi) = (lo * 0.99, hi * 1.01);
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, ("sans-serif", 17))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(40)
        .y_label_area_size(label_px)
        .build_cartesian_2d((lo..hi).log_scale(), 0.0..layout.n_slots as f64)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        // Every decade up to 8 labels, else every second one or more
        // (plotters' log axis).
        .x_labels((n_decades + 1).min(8))
        .x_label_formatter(&decade_label)
        .x_desc(panel.x_desc)
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(225, 225, 225))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(draw_err)?;
    // Scenario names beside their groups, separators between groups.
    let name_style = ("sans-serif", 13)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Right, VPos::Center));
    for (i, &(name, first, last)) in layout.groups.iter().enumerate() {
        let mid = (layout.top(first) + layout.top(last) - 1.0) / 2.0;
        let (x, y) = chart.backend_coord(&(lo, mid));
        root.draw(&Text::new(name.to_string(), (x - 8, y), name_style.clone()))
            .map_err(draw_err)?;
        if i > 0 {
            let y = layout.top(first) + 0.5;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(lo, y), (hi, y)],
                    RGBColor(200, 200, 200).stroke_width(1),
                )))
                .map_err(draw_err)?;
        }
    }
    let bars = layout.slots.iter().filter_map(|s| {
        shown(s.row, panel.metric).map(|v| {
            let top = layout.top(s.slot);
            Rectangle::new([(lo, top - 0.1), (v, top - 0.9)], s.colour.filled())
        })
    });
    chart.draw_series(bars).map_err(draw_err)?;
    let note_style = ("sans-serif", 11)
        .into_font()
        .color(&BAD)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let notes = layout
        .slots
        .iter()
        .filter(|s| shown(s.row, panel.metric).is_none())
        .map(|s| {
            let h = &s.row.headline;
            let what = if h.status == CaseStatus::Completed {
                match h.get(panel.metric) {
                    Some(v) => format!("{}: {} = {v}", s.row.controller, panel.metric),
                    None => format!("{}: no {}", s.row.controller, panel.metric),
                }
            } else {
                format!("{}: {}", s.row.controller, h.status.as_str())
            };
            Text::new(
                format!("x {what}"),
                (lo, layout.top(s.slot) - 0.5),
                note_style.clone(),
            )
        });
    chart.draw_series(notes).map_err(draw_err)?;
    Ok(())
}

/// The legend strip: a coloured square and the name of each controller.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    controllers: &[&str],
    left: i32,
) -> Result<(), SimError>
where
    DB::ErrorType: 'static,
{
    let style = ("sans-serif", 13)
        .into_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut x = left;
    let y = 14;
    for (k, name) in controllers.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        area.draw(&Rectangle::new(
            [(x, y - 6), (x + 12, y + 6)],
            colour.filled(),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(name.to_string(), (x + 17, y), style.clone()))
            .map_err(draw_err)?;
        x += 17 + 8 * name.chars().count() as i32 + 22;
    }
    area.draw(&Text::new(
        "x: no bar (status or value shown)".to_string(),
        (x + 10, y),
        ("sans-serif", 13)
            .into_font()
            .color(&BAD)
            .pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(draw_err)?;
    Ok(())
}

/// The figure of `c` as an SVG document (module docs).
pub fn svg(c: &Comparison) -> Result<String, SimError> {
    let layout = Layout::of(c);
    let longest = layout
        .groups
        .iter()
        .map(|(n, _, _)| n.chars().count())
        .max()
        .unwrap_or(0);
    let label_px = (16.0 + 7.5 * longest as f64) as u32;
    let plot_h = SLOT_PX * layout.n_slots as u32;
    let height = 36 + 28 + plot_h + 40 + 40;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let titled = root
            .titled(
                "Comparison: every scenario under every controller (log scale)",
                ("sans-serif", 20),
            )
            .map_err(draw_err)?;
        let (legend, plots) = titled.split_vertically(28);
        draw_legend(&legend, &layout.controllers, 16)?;
        let (left, right) = plots.split_horizontally(WIDTH / 2);
        draw_panel(
            &root,
            &left,
            &layout,
            &Panel {
                title: "(a) rms_last: RMS error over the final window",
                metric: "rms_last",
                x_desc: "rms_last (m or rad, norm over joints)",
            },
            label_px,
        )?;
        draw_panel(
            &root,
            &right,
            &layout,
            &Panel {
                title: "(b) chat: chattering, mean |u_k - u_(k-1)|",
                metric: "chat",
                x_desc: "chat (N or N m, sum over joints)",
            },
            label_px,
        )?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    // Law: the log axis spans whole decades around every value shown, and
    // never an empty range.
    use super::*;

    #[test]
    fn decades_cover_the_values() {
        assert_eq!(decades([2e-3, 5e-1].into_iter()), (1e-3, 1.0));
        let (lo, hi) = decades([1e-2].into_iter());
        assert!(lo <= 1e-2 && 1e-2 <= hi && lo < hi);
        assert_eq!(decades(std::iter::empty()), (1e-6, 1.0));
    }
}
