//! A small document model rendered twice: Markdown and standalone HTML.
//!
//! Text may hold `code` spans in backticks; nothing else is interpreted.

/// One block of the document.
#[derive(Debug, Clone)]
pub enum Block {
    /// A heading of level 1 to 3.
    Heading(u8, String),
    /// A paragraph.
    Para(String),
    /// A bullet list.
    List(Vec<String>),
    /// A table: header, rows.
    Table(Vec<String>, Vec<Vec<String>>),
    /// An image: relative path, caption.
    Figure(String, String),
}

/// The document as Markdown.
pub fn markdown(blocks: &[Block]) -> String {
    let mut out = String::new();
    for b in blocks {
        match b {
            Block::Heading(level, t) => {
                out.push_str(&"#".repeat(usize::from(*level)));
                out.push(' ');
                out.push_str(t);
                out.push('\n');
            }
            Block::Para(t) => {
                out.push_str(t);
                out.push('\n');
            }
            Block::List(items) => {
                for i in items {
                    out.push_str("- ");
                    out.push_str(i);
                    out.push('\n');
                }
            }
            Block::Table(head, rows) => {
                out.push_str(&format!("| {} |\n", head.join(" | ")));
                out.push_str(&format!("|{}\n", "---|".repeat(head.len())));
                for r in rows {
                    out.push_str(&format!("| {} |\n", r.join(" | ")));
                }
            }
            Block::Figure(path, caption) => {
                out.push_str(&format!("![{caption}]({path})\n\n*{caption}*\n"));
            }
        }
        out.push('\n');
    }
    out
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Escaped text with its backtick spans as `<code>`.
fn inline(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            out.push_str(&format!("<code>{}</code>", escape(part)));
        } else {
            out.push_str(&escape(part));
        }
    }
    out
}

/// The document as one offline HTML page titled `title`.
pub fn html(title: &str, blocks: &[Block]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n<style>\nbody {{ font-family: sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; line-height: 1.45; }}\ntable {{ border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }}\nth, td {{ border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; }}\nth {{ background: #eee; }}\nimg {{ max-width: 100%; }}\nfigure {{ margin: 1em 0; }}\ncode {{ background: #f4f4f4; padding: 0 0.2em; }}\n</style>\n</head>\n<body>\n",
        escape(title)
    );
    for b in blocks {
        match b {
            Block::Heading(level, t) => {
                out.push_str(&format!("<h{level}>{}</h{level}>\n", inline(t)));
            }
            Block::Para(t) => out.push_str(&format!("<p>{}</p>\n", inline(t))),
            Block::List(items) => {
                out.push_str("<ul>\n");
                for i in items {
                    out.push_str(&format!("<li>{}</li>\n", inline(i)));
                }
                out.push_str("</ul>\n");
            }
            Block::Table(head, rows) => {
                out.push_str("<table>\n<tr>");
                for h in head {
                    out.push_str(&format!("<th>{}</th>", inline(h)));
                }
                out.push_str("</tr>\n");
                for r in rows {
                    out.push_str("<tr>");
                    for c in r {
                        out.push_str(&format!("<td>{}</td>", inline(c)));
                    }
                    out.push_str("</tr>\n");
                }
                out.push_str("</table>\n");
            }
            Block::Figure(path, caption) => {
                out.push_str(&format!(
                    "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                    escape(path),
                    escape(caption),
                    inline(caption)
                ));
            }
        }
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// `x` with 4 significant digits (`-` for none).
pub fn sig(x: Option<f64>) -> String {
    match x {
        None => "-".into(),
        Some(v) if !v.is_finite() => format!("{v}"),
        Some(0.0) => "0".into(),
        Some(v) => {
            let a = v.abs();
            if (1e-3..1e5).contains(&a) {
                let digits = (3 - libm::floor(libm::log10(a)) as i32).max(0) as usize;
                format!("{v:.digits$}")
            } else {
                format!("{v:.3e}")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(sig(Some(0.0022766)), "0.002277");
        assert_eq!(sig(Some(96.6107)), "96.61");
        assert_eq!(sig(Some(1.595e-8)), "1.595e-8");
        assert_eq!(sig(Some(123456.0)), "1.235e5");
        assert_eq!(sig(Some(0.0)), "0");
        assert_eq!(sig(None), "-");
        assert_eq!(sig(Some(f64::NAN)), "NaN");
    }

    #[test]
    fn both_renderings_hold_the_same_content() {
        let blocks = [
            Block::Heading(2, "A & B".into()),
            Block::Para("`x < y` holds".into()),
            Block::Table(vec!["a".into()], vec![vec!["1".into()]]),
        ];
        let md = markdown(&blocks);
        assert!(md.starts_with("## A & B\n"));
        assert!(md.contains("| a |\n|---|\n| 1 |\n"));
        let html = html("t", &blocks);
        assert!(html.contains("<h2>A &amp; B</h2>"));
        assert!(html.contains("<p><code>x &lt; y</code> holds</p>"));
        assert!(html.contains("<td>1</td>"));
    }
}
