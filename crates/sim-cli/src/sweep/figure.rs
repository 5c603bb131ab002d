//! `ecdf.svg`: the empirical distribution function of the key metrics
//! over the completed rows, one panel per metric and one curve per
//! controller (plotters, SVG backend; the colours and fonts of the run
//! figures). A metric whose values are all positive and span more than two
//! decades is drawn on a logarithmic axis.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::SweepCliError;
use super::outputs::Results;
use sim::headline::CaseStatus;

/// The figure's file name.
pub const FIGURE: &str = "ecdf.svg";

/// The metrics drawn, one panel each.
pub const KEY_METRICS: [&str; 3] = ["rms_last", "max_u", "chat"];

/// The run figures' palette (Okabe-Ito, colour-blind friendly).
const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

fn draw_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> SweepCliError {
    SweepCliError::Sim(sim::SimError::Io(std::io::Error::other(format!(
        "drawing {FIGURE}: {e}"
    ))))
}

/// A label for a tick `v`: 3 significant digits.
fn label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            format!("{v}")
        };
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let d = (2 - libm::floor(libm::log10(a)) as i64).clamp(0, 6) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.1e}")
    }
}

/// One controller's sorted values of a metric.
struct Curve {
    label: String,
    values: Vec<f64>,
}

/// The staircase of an ECDF: `(x_i, i/n)` to `(x_i, (i+1)/n)`.
fn staircase(values: &[f64]) -> Vec<(f64, f64)> {
    let n = values.len() as f64;
    let mut pts = Vec::with_capacity(2 * values.len());
    for (i, &x) in values.iter().enumerate() {
        pts.push((x, i as f64 / n));
        pts.push((x, (i + 1) as f64 / n));
    }
    pts
}

fn panel<DB, X>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_spec: X,
    curves: &[Curve],
) -> Result<(), SweepCliError>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(50)
        .build_cartesian_2d(x_spec, 0.0..1.0)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(title)
        .y_desc("fraction of cases <= x")
        .x_label_formatter(&|v: &f64| label(*v))
        .y_label_formatter(&|v: &f64| label(*v))
        .light_line_style(RGBColor(240, 240, 240))
        .max_light_lines(1)
        .x_labels(6)
        .y_labels(6)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(draw_err)?;
    for (i, c) in curves.iter().enumerate() {
        let style = PALETTE[i % PALETTE.len()].stroke_width(2);
        chart
            .draw_series(LineSeries::new(staircase(&c.values), style))
            .map_err(draw_err)?
            .label(format!("{} (n = {})", c.label, c.values.len()))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(draw_err)?;
    Ok(())
}

/// The figure of `r`, or `None` when no key metric has a completed value.
pub fn ecdf_svg(r: &Results) -> Result<Option<String>, SweepCliError> {
    let panels: Vec<(&str, Vec<Curve>)> = KEY_METRICS
        .iter()
        .map(|&metric| {
            let curves = r
                .manifest
                .controllers
                .iter()
                .enumerate()
                .map(|(c, label)| {
                    let mut values: Vec<f64> = r
                        .rows
                        .iter()
                        .filter(|row| row.controller == c && row.status == CaseStatus::Completed)
                        .filter_map(|row| row.metric(metric))
                        .filter(|v| v.is_finite())
                        .collect();
                    values.sort_by(f64::total_cmp);
                    Curve {
                        label: label.clone(),
                        values,
                    }
                })
                .filter(|c| !c.values.is_empty())
                .collect::<Vec<_>>();
            (metric, curves)
        })
        .filter(|(_, curves)| !curves.is_empty())
        .collect();
    if panels.is_empty() {
        return Ok(None);
    }
    let (w, h) = (480u32, 360u32);
    let mut svg = String::new();
    {
        let size = (w * panels.len() as u32, h + 36);
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let root = root
            .titled(
                &format!(
                    "{}: distribution over {} cases (completed rows)",
                    r.manifest.name, r.manifest.cases
                ),
                ("sans-serif", 20),
            )
            .map_err(draw_err)?;
        let areas = root.split_evenly((1, panels.len()));
        for (area, (metric, curves)) in areas.iter().zip(&panels) {
            let all = curves.iter().flat_map(|c| c.values.iter().copied());
            let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            if lo > 0.0 && hi > 100.0 * lo {
                let (a, b) = (lo / 1.2, hi * 1.2);
                panel(area, metric, (a..b).log_scale(), curves)?;
            } else {
                let span = hi - lo;
                let pad = if span > 0.0 {
                    0.05 * span
                } else {
                    0.05 * lo.abs().max(1e-300)
                };
                panel(area, metric, (lo - pad)..(hi + pad), curves)?;
            }
        }
        root.present().map_err(draw_err)?;
    }
    Ok(Some(svg))
}
