//! The comparison as text: the Markdown table (printed and `compare.md`),
//! `compare.csv` and `compare.json`.
//!
//! Markdown has one row per pair: scenario, controller, status, then one
//! cell per total and one per per-joint metric (the joints' values joined
//! by ` / `, the joint order given in a legend under the table), with 4
//! significant digits ([`sig4`]); the reasons of the runs that did not
//! complete are listed, numbered, under the table. The CSV and JSON files
//! carry the numbers in Rust's shortest round-trip form (`{}` of `f64`,
//! which parses back to the same bits); a non-finite number is `NaN`,
//! `inf` or `-inf` in the CSV and `null` in the JSON.

use std::fmt::Write as _;

use sim::SimError;
use sim::headline::CaseStatus;

use super::{Comparison, Row};
use crate::output::CRATE_VERSION;

/// The per-joint metric prefixes, in table order.
pub const PER_JOINT: [&str; 7] = [
    "rms", "rms_last", "max", "max_last", "max_u", "effort", "chat",
];

/// The totals, in table order.
pub const TOTALS: [&str; 5] = ["rms", "rms_last", "max_u", "effort", "chat"];

/// What each metric is, for the legends.
pub const LEGEND: &str = "`rms`, `max`: RMS and max |e| of the joint error over the run; \
`rms_last`, `max_last`: the same over the final window (`sim.window`, 10 s unless the \
scenario says otherwise; the whole run when shorter); `max_u`: max |u|; `effort`: \
Ts sum u^2; `chat`: chattering, mean |u_k - u_(k-1)|. Totals: `rms` and `rms_last` \
are the norm over the joints, `max_u` the max, `effort` and `chat` the sums. \
Units are the joints' (m or rad; N or N m).";

/// `v` with 4 significant digits (`1.234e-3`); `NaN`, `inf`, `-inf` as such.
pub fn sig4(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        format!("{v}")
    }
}

/// `v` in Rust's shortest round-trip form.
fn exact(v: f64) -> String {
    format!("{v}")
}

/// The per-joint values of metric `prefix` for `row`, joined by ` / `
/// (empty when the row has no metrics).
pub(super) fn joint_cell(row: &Row, prefix: &str) -> String {
    let h = &row.headline;
    if h.values.is_empty() {
        return String::new();
    }
    h.joint_names
        .iter()
        .map(|j| h.get(&format!("{prefix}_{j}")).map_or(String::new(), sig4))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The total `name` of `row` (empty when the row has no metrics).
pub(super) fn total_cell(row: &Row, name: &str) -> String {
    row.headline.get(name).map_or(String::new(), sig4)
}

/// The table's header: scenario, controller, status, the totals, then the
/// per-joint metrics (`rms_J`, ...). The totals come first so that the
/// headline of a row stays on screen however many joints its robot has.
pub(super) fn header() -> Vec<String> {
    ["scenario", "controller", "status"]
        .iter()
        .map(|s| s.to_string())
        .chain(TOTALS.iter().map(|s| s.to_string()))
        .chain(PER_JOINT.iter().map(|p| format!("{p}_J")))
        .collect()
}

/// The rows that did not complete, numbered from 1 in table order, with
/// their reasons (led by the status unless the reason says it).
pub(super) fn reasons(c: &Comparison) -> Vec<(usize, &Row, String)> {
    c.rows
        .iter()
        .filter(|r| r.headline.status != CaseStatus::Completed)
        .enumerate()
        .map(|(i, r)| {
            let status = r.headline.status.as_str();
            let why = match r.headline.reason.as_deref() {
                None | Some("") => status.to_string(),
                Some(why) if why.starts_with(status) => why.to_string(),
                Some(why) => format!("{status}: {why}"),
            };
            (i + 1, r, why)
        })
        .collect()
}

/// The joint orders of the per-joint cells: each distinct list of joint
/// names, in the order first seen, with the scenarios that have it.
pub(super) fn joint_orders(c: &Comparison) -> Vec<(Vec<String>, Vec<String>)> {
    let mut out: Vec<(Vec<String>, Vec<String>)> = Vec::new();
    for r in c.rows.iter().filter(|r| !r.headline.joint_names.is_empty()) {
        let names = &r.headline.joint_names;
        let i = match out.iter().position(|(j, _)| j == names) {
            Some(i) => i,
            None => {
                out.push((names.clone(), Vec::new()));
                out.len() - 1
            }
        };
        if !out[i].1.contains(&r.scenario) {
            out[i].1.push(r.scenario.clone());
        }
    }
    out
}

/// How many distinct scenarios and controllers the rows have.
pub(super) fn counts(c: &Comparison) -> (usize, usize) {
    let mut s: Vec<&str> = Vec::new();
    let mut k: Vec<&str> = Vec::new();
    for r in &c.rows {
        if !s.contains(&r.scenario.as_str()) {
            s.push(&r.scenario);
        }
        if !k.contains(&r.controller.as_str()) {
            k.push(&r.controller);
        }
    }
    (s.len(), k.len())
}

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The Markdown table with its legend and the reasons (module docs), as
/// printed and written to `compare.md`.
pub fn markdown(c: &Comparison) -> String {
    let reasons = reasons(c);
    let mut cells: Vec<Vec<String>> = vec![header()];
    for r in &c.rows {
        let mut status = r.headline.status.as_str().to_string();
        if let Some((n, _, _)) = reasons.iter().find(|(_, row, _)| std::ptr::eq(*row, r)) {
            let _ = write!(status, " ({n})");
        }
        let mut line = vec![md_escape(&r.scenario), md_escape(&r.controller), status];
        line.extend(TOTALS.iter().map(|t| total_cell(r, t)));
        line.extend(PER_JOINT.iter().map(|p| joint_cell(r, p)));
        cells.push(line);
    }
    let cols = cells[0].len();
    let width: Vec<usize> = (0..cols)
        .map(|i| {
            cells
                .iter()
                .map(|l| l[i].chars().count())
                .max()
                .unwrap_or(0)
                .max(3)
        })
        .collect();
    let text_cols = 3;
    let mut s = String::new();
    let (n_s, n_c) = counts(c);
    let _ = writeln!(
        s,
        "# Comparison: {} pairs ({n_s} scenarios, {n_c} controllers)\n",
        c.rows.len()
    );
    if c.interrupted() {
        let _ = writeln!(
            s,
            "**Interrupted**: {} of {} pairs ran ({} of them stopped before the end); the others are not in this table.\n",
            c.rows.len(),
            c.planned,
            c.interrupted_rows()
        );
    }
    for (k, line) in cells.iter().enumerate() {
        s.push('|');
        for (i, cell) in line.iter().enumerate() {
            let w = width[i];
            if i < text_cols {
                let _ = write!(s, " {cell:<w$} |");
            } else {
                let _ = write!(s, " {cell:>w$} |");
            }
        }
        s.push('\n');
        if k == 0 {
            s.push('|');
            for (i, &w) in width.iter().enumerate() {
                if i < text_cols {
                    let _ = write!(s, ":{}|", "-".repeat(w + 1));
                } else {
                    let _ = write!(s, "{}:|", "-".repeat(w + 1));
                }
            }
            s.push('\n');
        }
    }
    s.push_str("\nPer-joint cells (`_J`) list the joints, separated by ` / `, in this order:\n\n");
    for (joints, scenarios) in joint_orders(c) {
        let _ = writeln!(
            s,
            "- `{}`: {}",
            joints.join(" / "),
            scenarios
                .iter()
                .map(|n| md_escape(n))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(s, "\n{LEGEND}");
    if !reasons.is_empty() {
        s.push_str("\nRuns that did not complete:\n\n");
        for (n, r, why) in &reasons {
            let _ = writeln!(
                s,
                "{n}. {} / {}: {}",
                md_escape(&r.scenario),
                md_escape(&r.controller),
                why.replace('\n', " ")
            );
        }
    }
    s
}

/// `compare.csv`: `scenario, controller, status, reason, t_end`, then one
/// column per named metric of [`Comparison::metric_columns`]; a cell is
/// empty where the row's robot has no such joint or the run has no metrics.
pub fn csv(c: &Comparison) -> Result<String, SimError> {
    let columns = c.metric_columns();
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| SimError::Io(std::io::Error::other(format!("writing CSV: {e}")));
    let mut header: Vec<&str> = vec!["scenario", "controller", "status", "reason", "t_end"];
    header.extend(columns.iter().map(String::as_str));
    w.write_record(&header).map_err(err)?;
    for r in &c.rows {
        let h = &r.headline;
        let mut rec: Vec<String> = vec![
            r.scenario.clone(),
            r.controller.clone(),
            h.status.as_str().to_string(),
            h.reason.clone().unwrap_or_default(),
            exact(h.t_end),
        ];
        rec.extend(
            columns
                .iter()
                .map(|n| h.get(n).map_or(String::new(), exact)),
        );
        w.write_record(&rec).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| SimError::Io(std::io::Error::other(format!("writing CSV: {e}"))))?;
    String::from_utf8(bytes)
        .map_err(|e| SimError::Io(std::io::Error::other(format!("writing CSV: {e}"))))
}

fn json_str(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

fn json_num(v: f64) -> String {
    if v.is_finite() {
        exact(v)
    } else {
        "null".into()
    }
}

/// `compare.json`: `{"sim_version", "planned", "pairs": [...]}`, one object
/// per pair that ran with `scenario`, `controller`, `status`, `reason`
/// (`null` when completed), `joint_names`, `t_end` and `metrics` (name to
/// value, in [`sim::headline`]'s order; empty when invalid).
pub fn json(c: &Comparison) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "{{\n  \"sim_version\": {},\n  \"planned\": {},\n  \"pairs\": [",
        json_str(CRATE_VERSION),
        c.planned
    );
    for (i, r) in c.rows.iter().enumerate() {
        let h = &r.headline;
        s.push_str(if i == 0 { "\n" } else { ",\n" });
        let _ = write!(
            s,
            "    {{\n      \"scenario\": {},\n      \"controller\": {},\n      \"status\": {},\n      \"reason\": {},\n      \"joint_names\": [{}],\n      \"t_end\": {},\n      \"metrics\": {{",
            json_str(&r.scenario),
            json_str(&r.controller),
            json_str(h.status.as_str()),
            h.reason.as_deref().map_or("null".into(), json_str),
            h.joint_names
                .iter()
                .map(|j| json_str(j))
                .collect::<Vec<_>>()
                .join(", "),
            json_num(h.t_end),
        );
        for (k, (name, v)) in h.values.iter().enumerate() {
            s.push_str(if k == 0 { "\n" } else { ",\n" });
            let _ = write!(s, "        {}: {}", json_str(name), json_num(*v));
        }
        s.push_str(if h.values.is_empty() {
            "}\n    }"
        } else {
            "\n      }\n    }"
        });
    }
    s.push_str(if c.rows.is_empty() {
        "]\n}\n"
    } else {
        "\n  ]\n}\n"
    });
    s
}

#[cfg(test)]
mod tests {
    // Law: 4 significant digits in the tables, the shortest round-trip form
    // in the files (parsed back to the same bits), and the JSON is valid
    // with every pair's fields.
    use super::*;
    use sim::headline::Headline;

    fn comparison() -> Comparison {
        let joints = vec!["a".to_string(), "b".to_string()];
        let values = sim::headline::metric_names(&joints)
            .into_iter()
            .enumerate()
            .map(|(i, n)| (n, 1.0 / (3.0 + i as f64)))
            .collect();
        Comparison {
            rows: vec![
                Row {
                    scenario: "s".into(),
                    controller: "pd".into(),
                    headline: Headline {
                        status: CaseStatus::Completed,
                        reason: None,
                        joint_names: joints,
                        t_end: 0.5,
                        values,
                    },
                },
                Row {
                    scenario: "s".into(),
                    controller: "nn".into(),
                    headline: Headline::invalid("refused \"here\""),
                },
            ],
            planned: 2,
        }
    }

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig4(1.0 / 3.0), "3.333e-1");
        assert_eq!(sig4(12345.0), "1.234e4");
        assert_eq!(sig4(0.0), "0.000e0");
        assert_eq!(sig4(f64::NAN), "NaN");
        assert_eq!(sig4(f64::INFINITY), "inf");
    }

    #[test]
    fn files_round_trip_and_parse() {
        let c = comparison();
        let text = json(&c);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let pairs = v["pairs"].as_array().unwrap();
        assert_eq!(pairs.len(), 2);
        assert_eq!(pairs[1]["status"], "invalid");
        assert_eq!(pairs[1]["reason"], "refused \"here\"");
        // The number's text (serde_json's default parser may be 1 ulp off).
        for (name, value) in &c.rows[0].headline.values {
            let key = format!("\"{name}\": ");
            let at = text.find(&key).unwrap() + key.len();
            let num: String = text[at..]
                .chars()
                .take_while(|ch| !matches!(ch, ',' | '\n'))
                .collect();
            assert_eq!(num.parse::<f64>().unwrap().to_bits(), value.to_bits());
            assert!(pairs[0]["metrics"][name].is_f64());
        }
        let text = csv(&c).unwrap();
        let mut r = ::csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().unwrap().clone();
        let rows: Vec<_> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        for (name, value) in &c.rows[0].headline.values {
            let i = header.iter().position(|h| h == name).unwrap();
            assert_eq!(
                rows[0][i].parse::<f64>().unwrap().to_bits(),
                value.to_bits()
            );
            assert_eq!(&rows[1][i], "");
        }
        let md = markdown(&c);
        assert!(md.contains("3.333e-1 / 2.500e-1"), "{md}");
        assert!(md.contains("invalid (1)"), "{md}");
        assert!(md.contains("1. s / nn: invalid: refused \"here\""), "{md}");
    }
}
