//! The merged outputs against the outputs of one process: the same files,
//! each byte for byte, but `summary.json`, which may differ in its
//! `wall_time_s` alone.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;

use super::Fail;

/// The one file compared as JSON, and its field allowed to differ.
const SUMMARY: &str = "summary.json";
/// The field of [`SUMMARY`] that measures the run, not its result.
const WALL_TIME: &str = "wall_time_s";

/// The files under `dir`, as paths relative to it, sorted.
fn files(dir: &Path) -> Result<Vec<PathBuf>, Fail> {
    /// Collect the files under `dir` (relative to `root`) into `out`.
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), Fail> {
        let entries = fs::read_dir(dir)
            .map_err(|e| Fail::new(format!("cannot read {}: {e}", dir.display())))?;
        for entry in entries {
            let entry =
                entry.map_err(|e| Fail::new(format!("cannot read {}: {e}", dir.display())))?;
            let path = entry.path();
            if path.is_dir() {
                walk(root, &path, out)?;
            } else {
                out.push(path.strip_prefix(root).unwrap_or(&path).to_path_buf());
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out)?;
    out.sort();
    Ok(out)
}

/// `summary.json`'s value without its top-level [`WALL_TIME`] field, and
/// whether it had one.
fn summary_without_wall_time(path: &Path) -> Result<(Value, bool), Fail> {
    let text = fs::read_to_string(path)
        .map_err(|e| Fail::new(format!("cannot read {}: {e}", path.display())))?;
    let mut value: Value = serde_json::from_str(&text)
        .map_err(|e| Fail::new(format!("{} is not JSON: {e}", path.display())))?;
    let had = value
        .as_object_mut()
        .is_some_and(|o| o.remove(WALL_TIME).is_some());
    Ok((value, had))
}

/// Where two byte strings first differ: the line (1-based) and its two
/// versions, or the byte offset if one is not text.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    match (std::str::from_utf8(a), std::str::from_utf8(b)) {
        (Ok(a), Ok(b)) => {
            let (mut la, mut lb) = (a.lines(), b.lines());
            for n in 1.. {
                match (la.next(), lb.next()) {
                    (Some(x), Some(y)) if x == y => {}
                    (x, y) => {
                        let show = |l: Option<&str>| {
                            l.map_or_else(|| "(end of file)".to_owned(), |l| format!("`{l}`"))
                        };
                        return format!("line {n}: {} against {}", show(x), show(y));
                    }
                }
            }
            unreachable!("`1..` does not end")
        }
        _ => {
            let at = a
                .iter()
                .zip(b)
                .position(|(x, y)| x != y)
                .unwrap_or(a.len().min(b.len()));
            format!("byte {at} ({} and {} bytes)", a.len(), b.len())
        }
    }
}

/// The names of the top-level fields in which two JSON objects differ.
fn differing_fields(a: &Value, b: &Value) -> Vec<String> {
    match (a.as_object(), b.as_object()) {
        (Some(a), Some(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter()
                .filter(|k| a.get(*k) != b.get(*k))
                .cloned()
                .collect()
        }
        _ => vec!["(the whole value)".to_owned()],
    }
}

/// Compare `merged` with `single`: the same files, each equal (see the
/// module doc). One line per file saying how it matched, or a failure
/// naming every difference.
pub(super) fn compare(single: &Path, merged: &Path) -> Result<Vec<String>, Fail> {
    let ours = files(single)?;
    let theirs = files(merged)?;
    let mut problems = Vec::new();
    for f in ours.iter().filter(|f| !theirs.contains(f)) {
        problems.push(format!(
            "{} is missing from the merged outputs",
            f.display()
        ));
    }
    for f in theirs.iter().filter(|f| !ours.contains(f)) {
        problems.push(format!(
            "{} is in the merged outputs only, not in one run's",
            f.display()
        ));
    }
    if ours.is_empty() {
        problems.push(format!("{} holds no file", single.display()));
    }
    let mut matched = Vec::new();
    for f in ours.iter().filter(|f| theirs.contains(f)) {
        let (a, b) = (single.join(f), merged.join(f));
        if f.as_os_str() == SUMMARY {
            let (va, had_a) = summary_without_wall_time(&a)?;
            let (vb, had_b) = summary_without_wall_time(&b)?;
            if va == vb {
                let without = if had_a && had_b {
                    format!("equal but for `{WALL_TIME}`")
                } else {
                    format!("equal (no `{WALL_TIME}` in one of them)")
                };
                matched.push(format!("{}: {without}", f.display()));
            } else {
                problems.push(format!(
                    "{} differs in {}",
                    f.display(),
                    differing_fields(&va, &vb).join(", ")
                ));
            }
            continue;
        }
        let read = |p: &Path| {
            fs::read(p).map_err(|e| Fail::new(format!("cannot read {}: {e}", p.display())))
        };
        let (ba, bb) = (read(&a)?, read(&b)?);
        if ba == bb {
            matched.push(format!("{}: {} bytes, identical", f.display(), ba.len()));
        } else {
            problems.push(format!(
                "{} differs at {}",
                f.display(),
                first_difference(&ba, &bb)
            ));
        }
    }
    if problems.is_empty() {
        Ok(matched)
    } else {
        Err(Fail::new(format!(
            "the merged outputs ({}) differ from one run's ({}):\n   {}",
            merged.display(),
            single.display(),
            problems.join("\n   ")
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty folder under the system's temporary folder.
    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("xtask-slurm-compare-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("fig")).unwrap();
        dir
    }

    /// Write the outputs of a run that took `wall` seconds into `dir`.
    fn outputs(dir: &Path, wall: f64, csv: &str) {
        fs::write(dir.join("cases.csv"), csv).unwrap();
        fs::write(dir.join("fig/cost.svg"), "<svg/>").unwrap();
        let summary = serde_json::json!({"cases": 2, "wall_time_s": wall, "rmse": [0.1, 0.2]});
        fs::write(dir.join(SUMMARY), summary.to_string()).unwrap();
    }

    #[test]
    fn only_the_wall_time_may_differ() {
        let (a, b) = (scratch("a"), scratch("b"));
        outputs(&a, 1.5, "case,rmse\n0,0.1\n1,0.2\n");
        outputs(&b, 9.0, "case,rmse\n0,0.1\n1,0.2\n");
        let matched = compare(&a, &b).unwrap();
        assert_eq!(matched.len(), 3, "{matched:?}");
        assert!(
            matched
                .iter()
                .any(|m| m == "summary.json: equal but for `wall_time_s`")
        );

        outputs(&b, 9.0, "case,rmse\n0,0.1\n1,0.3\n");
        fs::write(b.join("extra.txt"), "").unwrap();
        let err = compare(&a, &b).unwrap_err();
        let msg = err.message();
        assert!(
            msg.contains("cases.csv differs at line 3: `1,0.2` against `1,0.3`"),
            "{msg}"
        );
        assert!(
            msg.contains("extra.txt is in the merged outputs only"),
            "{msg}"
        );

        let summary = serde_json::json!({"cases": 3, "wall_time_s": 1.0, "rmse": [0.1, 0.2]});
        fs::write(b.join(SUMMARY), summary.to_string()).unwrap();
        let msg = compare(&a, &b).unwrap_err().message().to_owned();
        assert!(msg.contains("summary.json differs in cases"), "{msg}");
        let _ = fs::remove_dir_all(a);
        let _ = fs::remove_dir_all(b);
    }
}
