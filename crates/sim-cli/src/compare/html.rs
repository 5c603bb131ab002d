//! The offline page `index.html` of a comparison: the table, the figure
//! and the reasons of the runs that did not complete.

use std::fmt::Write as _;

use sim::headline::CaseStatus;

use super::Comparison;
use super::table::{
    LEGEND, PER_JOINT, TOTALS, counts, header, joint_cell, joint_orders, reasons, total_cell,
};
use crate::output::CRATE_VERSION;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `text` with its `code` spans (between backticks) as `<code>`, escaped.
fn inline_code(text: &str) -> String {
    let mut out = String::new();
    for (i, part) in text.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", escape(part));
        } else {
            out.push_str(&escape(part));
        }
    }
    out
}

/// The page (module docs).
pub(super) fn index_html(c: &Comparison) -> String {
    let mut h = String::new();
    let (n_s, n_c) = counts(c);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>sim compare</title>\n<style>\n\
body {{ font-family: sans-serif; margin: 2em; max-width: 1400px; }}\n\
table {{ border-collapse: collapse; margin: 0.5em 0 1.5em 0; }}\n\
th, td {{ border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }}\n\
th:nth-child(-n+3), td:nth-child(-n+3) {{ text-align: left; }}\n\
img {{ max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }}\n\
.ok {{ color: #087; font-weight: bold; }} .bad {{ color: #c30; font-weight: bold; }}\n\
</style>\n</head>\n<body>\n<h1>Comparison</h1>\n\
<p>{} pairs ({n_s} scenarios, {n_c} controllers); sim {CRATE_VERSION}.</p>\n",
        c.rows.len()
    );
    if c.interrupted() {
        let _ = writeln!(
            h,
            "<p><span class=\"bad\">Interrupted</span>: {} of {} pairs ran ({} of them stopped before the end); the others are not in this table.</p>",
            c.rows.len(),
            c.planned,
            c.interrupted_rows()
        );
    }
    h.push_str(
        "<p>Files: <a href=\"compare.md\">compare.md</a>, <a href=\"compare.csv\">compare.csv</a>, \
<a href=\"compare.json\">compare.json</a>, <a href=\"compare.svg\">compare.svg</a>.</p>\n",
    );
    h.push_str("<h2>Headline metrics</h2>\n<table>\n<tr>");
    for col in header() {
        let _ = write!(h, "<th>{}</th>", escape(&col));
    }
    h.push_str("</tr>\n");
    let reasons = reasons(c);
    for r in &c.rows {
        let class = if r.headline.status == CaseStatus::Completed {
            "ok"
        } else {
            "bad"
        };
        let mut status = r.headline.status.as_str().to_string();
        if let Some((n, _, _)) = reasons.iter().find(|(_, row, _)| std::ptr::eq(*row, r)) {
            let _ = write!(status, " <a href=\"#reason-{n}\">({n})</a>");
        }
        let _ = write!(
            h,
            "<tr><td>{}</td><td>{}</td><td><span class=\"{class}\">{status}</span></td>",
            escape(&r.scenario),
            escape(&r.controller)
        );
        for t in TOTALS {
            let _ = write!(h, "<td>{}</td>", escape(&total_cell(r, t)));
        }
        for p in PER_JOINT {
            let _ = write!(h, "<td>{}</td>", escape(&joint_cell(r, p)));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<p>Per-joint cells (<code>_J</code>) list the joints, separated by <code>/</code>, in this order:</p>\n<ul>\n");
    for (joints, scenarios) in joint_orders(c) {
        let _ = writeln!(
            h,
            "<li><code>{}</code>: {}</li>",
            escape(&joints.join(" / ")),
            escape(&scenarios.join(", "))
        );
    }
    let _ = writeln!(h, "</ul>\n<p>{}</p>", inline_code(LEGEND));
    if !reasons.is_empty() {
        h.push_str("<h2>Runs that did not complete</h2>\n<ol>\n");
        for (n, r, why) in &reasons {
            let _ = writeln!(
                h,
                "<li id=\"reason-{n}\"><code>{}</code> / <code>{}</code>: {}</li>",
                escape(&r.scenario),
                escape(&r.controller),
                escape(why)
            );
        }
        h.push_str("</ol>\n");
    }
    h.push_str(
        "<h2>Figure</h2>\n<p><img src=\"compare.svg\" alt=\"compare.svg: rms_last and chat of every pair\"></p>\n</body>\n</html>\n",
    );
    h
}
