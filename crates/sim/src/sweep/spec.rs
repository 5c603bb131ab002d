//! The study file: parsing and validation.
//!
//! Every field is checked and every dotted path is tried on the base
//! scenario (with each controller) before any case runs; a refusal is a
//! [`SweepError`] naming the field.

use std::path::Path;

use toml::{Table, Value};

use super::SweepError;
use super::cases::CaseDraw;
use super::dist::{Dist, MIN_TRUNCATED_MASS, value_literal};
use crate::registry;
use crate::scenario::{Scenario, ScenarioError, VariantName};

/// Most cases a study may have.
pub const MAX_CASES: u64 = 1_000_000;

/// The label of the base scenario's own controller when it is not a
/// variant shortcut.
pub const AS_WRITTEN: &str = "as-written";

/// One controller a study runs every case under.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerChoice {
    /// The name in tables and files (`nn`, `pd-smc`, `as-written`).
    pub label: String,
    /// The variant put in place of the base's controller; `None` keeps the
    /// base's own.
    pub variant: Option<VariantName>,
}

/// One `[[vary]]` entry: a dotted path and how its value is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The dotted path (as `--set` takes it).
    pub path: String,
    /// The distribution.
    pub dist: Dist,
}

/// A validated study (see `docs/sweeps.md` for the file format).
#[derive(Debug, Clone)]
pub struct Study {
    name: String,
    description: String,
    file: String,
    base: String,
    base_scenario: Scenario,
    cases: u64,
    seed: u64,
    controllers: Vec<ControllerChoice>,
    sets: Vec<(String, String)>,
    vary: Vec<Vary>,
    seeds_noise: bool,
}

fn type_name(v: &Value) -> String {
    match v {
        Value::String(s) => format!("the string \"{s}\""),
        other => format!("a {}", other.type_str()),
    }
}

fn wrong(field: &str, expected: &str, v: &Value) -> SweepError {
    SweepError::WrongType {
        field: field.into(),
        expected: expected.into(),
        found: type_name(v),
    }
}

fn unknown_fields(t: &Table, prefix: &str, allowed: &[&str]) -> Result<(), SweepError> {
    match t.keys().next() {
        Some(k) => Err(SweepError::UnknownField {
            field: format!("{prefix}{k}"),
            hint: format!(" (expected one of: {})", allowed.join(", ")),
        }),
        None => Ok(()),
    }
}

fn take_string(t: &mut Table, key: &str, field: &str) -> Result<Option<String>, SweepError> {
    match t.remove(key) {
        None => Ok(None),
        Some(Value::String(s)) => Ok(Some(s)),
        Some(v) => Err(wrong(field, "a string", &v)),
    }
}

fn take_f64(t: &mut Table, key: &str, field: &str) -> Result<Option<f64>, SweepError> {
    let x = match t.remove(key) {
        None => return Ok(None),
        Some(Value::Float(x)) => x,
        Some(Value::Integer(i)) => i as f64,
        Some(v) => return Err(wrong(field, "a number", &v)),
    };
    if !x.is_finite() {
        return Err(SweepError::InvalidValue {
            field: field.into(),
            value: format!("{x}"),
            reason: "must be finite".into(),
        });
    }
    Ok(Some(x))
}

fn take_u64(t: &mut Table, key: &str, field: &str) -> Result<Option<u64>, SweepError> {
    match t.remove(key) {
        None => Ok(None),
        Some(Value::Integer(i)) => {
            u64::try_from(i)
                .map(Some)
                .map_err(|_| SweepError::InvalidValue {
                    field: field.into(),
                    value: i.to_string(),
                    reason: "must be >= 0".into(),
                })
        }
        Some(v) => Err(wrong(field, "a non-negative integer", &v)),
    }
}

fn required<T>(v: Option<T>, field: &str) -> Result<T, SweepError> {
    v.ok_or_else(|| SweepError::MissingField {
        field: field.into(),
    })
}

fn invalid(field: &str, value: f64, reason: &str) -> SweepError {
    SweepError::InvalidValue {
        field: field.into(),
        value: format!("{value}"),
        reason: reason.into(),
    }
}

/// `[set]` as `(path, literal)` pairs: nested tables are flattened into
/// dotted paths (`[set] "sim.ts" = 1e-4` and `[set.sim] ts = 1e-4` are the
/// same), in key order.
fn flatten_sets(prefix: &str, t: &Table, out: &mut Vec<(String, String)>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(inner) => flatten_sets(&path, inner, out),
            other => out.push((path, value_literal(other))),
        }
    }
}

fn parse_dist(t: &mut Table, i: usize) -> Result<Dist, SweepError> {
    let p = format!("vary[{i}].");
    let field = |k: &str| format!("{p}{k}");
    let kind = required(take_string(t, "dist", &field("dist"))?, &field("dist"))?;
    let dist = match kind.as_str() {
        "uniform" | "log-uniform" => {
            let lo = required(take_f64(t, "lo", &field("lo"))?, &field("lo"))?;
            let hi = required(take_f64(t, "hi", &field("hi"))?, &field("hi"))?;
            if hi < lo {
                return Err(invalid(&field("hi"), hi, &format!("must be >= lo = {lo}")));
            }
            if kind == "uniform" {
                if !(hi - lo).is_finite() {
                    return Err(invalid(&field("hi"), hi, "hi - lo must be finite"));
                }
                unknown_fields(t, &p, &["path", "dist", "lo", "hi"])?;
                Dist::Uniform { lo, hi }
            } else {
                if lo <= 0.0 {
                    return Err(invalid(&field("lo"), lo, "must be > 0 for log-uniform"));
                }
                unknown_fields(t, &p, &["path", "dist", "lo", "hi"])?;
                Dist::LogUniform { lo, hi }
            }
        }
        "normal" => {
            let mean = required(take_f64(t, "mean", &field("mean"))?, &field("mean"))?;
            let sd = required(take_f64(t, "sd", &field("sd"))?, &field("sd"))?;
            if sd <= 0.0 || !(mean + 40.0 * sd).is_finite() || !(mean - 40.0 * sd).is_finite() {
                return Err(invalid(
                    &field("sd"),
                    sd,
                    "must be > 0, with mean +- 40 sd finite",
                ));
            }
            let lo = take_f64(t, "lo", &field("lo"))?;
            let hi = take_f64(t, "hi", &field("hi"))?;
            if let (Some(lo), Some(hi)) = (lo, hi)
                && hi <= lo
            {
                return Err(invalid(&field("hi"), hi, &format!("must be > lo = {lo}")));
            }
            unknown_fields(t, &p, &["path", "dist", "mean", "sd", "lo", "hi"])?;
            let d = Dist::Normal { mean, sd, lo, hi };
            let mass = d.truncated_mass();
            if mass < MIN_TRUNCATED_MASS {
                let (f, v) = match (lo, hi) {
                    (_, Some(hi)) => (field("hi"), hi),
                    (Some(lo), None) => (field("lo"), lo),
                    (None, None) => (field("sd"), sd),
                };
                return Err(invalid(
                    &f,
                    v,
                    &format!(
                        "[lo, hi] holds a fraction {mass:e} of N(mean, sd^2); at least {MIN_TRUNCATED_MASS} is required"
                    ),
                ));
            }
            d
        }
        "choice" => {
            let values = match t.remove("values") {
                None => {
                    return Err(SweepError::MissingField {
                        field: field("values"),
                    });
                }
                Some(Value::Array(a)) => a,
                Some(v) => return Err(wrong(&field("values"), "an array", &v)),
            };
            if values.is_empty() {
                return Err(SweepError::InvalidValue {
                    field: field("values"),
                    value: "[]".into(),
                    reason: "needs at least one value".into(),
                });
            }
            unknown_fields(t, &p, &["path", "dist", "values"])?;
            Dist::Choice { values }
        }
        other => {
            return Err(SweepError::InvalidValue {
                field: field("dist"),
                value: format!("\"{other}\""),
                reason: "expected one of: uniform, normal, log-uniform, choice".into(),
            });
        }
    };
    Ok(dist)
}

/// The base scenario: a built-in by name, or a file relative to `dir` (the
/// study file's folder). A bare word that is no built-in is a file if one
/// exists there.
fn load_base(base: &str, dir: &Path) -> Result<Scenario, ScenarioError> {
    let looks_like_path = base.contains('/') || base.contains('\\') || base.ends_with(".toml");
    if !looks_like_path && registry::get(base).is_some() {
        return registry::scenario(base);
    }
    let p = dir.join(base);
    if looks_like_path || p.is_file() {
        Scenario::from_file(&p)
    } else {
        registry::load(base)
    }
}

fn bad_path(field: String, path: &str, e: ScenarioError) -> SweepError {
    SweepError::BadPath {
        field,
        path: path.into(),
        reason: e.to_string(),
    }
}

impl Study {
    /// Read, parse and validate a study file; the base is resolved against
    /// the file's folder.
    pub fn from_file(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::Read {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Self::from_toml_str(&text, dir, &path.display().to_string())
    }

    /// Parse and validate a study document whose base is resolved against
    /// `dir`; `file` is what the outputs call the study file.
    pub fn from_toml_str(text: &str, dir: &Path, file: &str) -> Result<Self, SweepError> {
        let mut t: Table = toml::from_str(text).map_err(|e| SweepError::Parse {
            message: e.to_string().trim_end().to_string(),
        })?;
        let name = required(take_string(&mut t, "name", "name")?, "name")?;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
            || name.starts_with('.')
        {
            return Err(SweepError::InvalidValue {
                field: "name".into(),
                value: format!("\"{name}\""),
                reason: "use letters, digits, `_`, `-` or `.` (it names the output folder)".into(),
            });
        }
        let description = take_string(&mut t, "description", "description")?.unwrap_or_default();
        let base = required(take_string(&mut t, "base", "base")?, "base")?;
        let cases = required(take_u64(&mut t, "cases", "cases")?, "cases")?;
        check_cases(cases, "cases")?;
        let seed = required(take_u64(&mut t, "seed", "seed")?, "seed")?;
        let controllers = match t.remove("controllers") {
            None => None,
            Some(Value::Array(a)) => Some(a),
            Some(v) => return Err(wrong("controllers", "an array of controller names", &v)),
        };
        let sets_table = match t.remove("set") {
            None => Table::new(),
            Some(Value::Table(s)) => s,
            Some(v) => return Err(wrong("set", "a table of dotted paths", &v)),
        };
        let vary_list = match t.remove("vary") {
            None => Vec::new(),
            Some(Value::Array(a)) => a,
            Some(v) => return Err(wrong("vary", "an array of tables ([[vary]])", &v)),
        };
        unknown_fields(
            &t,
            "",
            &[
                "name",
                "description",
                "base",
                "cases",
                "seed",
                "controllers",
                "set",
                "vary",
            ],
        )?;

        let base_scenario = load_base(&base, dir).map_err(|source| SweepError::Base {
            base: base.clone(),
            source,
        })?;

        let controllers = match controllers {
            None => {
                let c = &base_scenario.controller;
                let label = match (c.variant, c.parts.is_empty()) {
                    (Some(v), true) => v.as_str().to_string(),
                    (None, true) => VariantName::default().as_str().to_string(),
                    _ => AS_WRITTEN.to_string(),
                };
                vec![ControllerChoice {
                    label,
                    variant: None,
                }]
            }
            Some(list) => {
                if list.is_empty() {
                    return Err(SweepError::InvalidValue {
                        field: "controllers".into(),
                        value: "[]".into(),
                        reason: "name at least one controller, or leave the field out".into(),
                    });
                }
                let mut out: Vec<ControllerChoice> = Vec::new();
                for (i, v) in list.iter().enumerate() {
                    let field = format!("controllers[{i}]");
                    let Value::String(name) = v else {
                        return Err(wrong(&field, "a controller name", v));
                    };
                    let variant =
                        name.parse::<VariantName>()
                            .map_err(|e| SweepError::BadController {
                                field: field.clone(),
                                name: name.clone(),
                                reason: match e {
                                    ScenarioError::Inconsistent { reason, .. } => reason,
                                    other => other.to_string(),
                                },
                            })?;
                    if out.iter().any(|c| c.variant == Some(variant)) {
                        return Err(SweepError::BadController {
                            field,
                            name: name.clone(),
                            reason: "named twice".into(),
                        });
                    }
                    out.push(ControllerChoice {
                        label: variant.as_str().to_string(),
                        variant: Some(variant),
                    });
                }
                out
            }
        };

        let mut sets = Vec::new();
        flatten_sets("", &sets_table, &mut sets);
        let mut vary = Vec::new();
        for (i, entry) in vary_list.into_iter().enumerate() {
            let Value::Table(mut e) = entry else {
                return Err(wrong(&format!("vary[{i}]"), "a table", &entry));
            };
            let field = format!("vary[{i}].path");
            let path = required(take_string(&mut e, "path", &field)?, &field)?;
            let dist = parse_dist(&mut e, i)?;
            vary.push(Vary {
                path: path.trim().to_string(),
                dist,
            });
        }
        // A path fixed or varied twice.
        let mut seen: Vec<(String, String)> = Vec::new();
        let places = sets
            .iter()
            .map(|(p, _)| (p.clone(), format!("set.\"{p}\"")))
            .chain(
                vary.iter()
                    .enumerate()
                    .map(|(i, v)| (v.path.clone(), format!("vary[{i}].path"))),
            );
        for (path, place) in places {
            if let Some((_, first)) = seen.iter().find(|(p, _)| *p == path) {
                return Err(SweepError::DuplicatePath {
                    field: place,
                    path,
                    first: first.clone(),
                });
            }
            seen.push((path, place));
        }
        let seeds_noise = !seen.iter().any(|(p, _)| p == "noise.seed");

        let study = Self {
            name,
            description,
            file: file.to_string(),
            base,
            base_scenario,
            cases,
            seed,
            controllers,
            sets,
            vary,
            seeds_noise,
        };
        study.check_paths()?;
        Ok(study)
    }

    /// Try every path on the base scenario under every controller: each
    /// `[set]` entry alone, each `[[vary]]` path with case 0's value (and
    /// every value of a `choice`), then case 0 whole.
    fn check_paths(&self) -> Result<(), SweepError> {
        let draw = self.draw(0);
        for c in &self.controllers {
            let base = self.controller_base(c);
            for (path, literal) in &self.sets {
                base.with_sets(&[format!("{path}={literal}")])
                    .map_err(|e| bad_path(format!("set.\"{path}\""), path, e))?;
            }
            let fixed = base
                .with_sets(&self.set_exprs())
                .map_err(|e| bad_path("set".into(), "[set]", e))?;
            for (i, (v, value)) in self.vary.iter().zip(&draw.values).enumerate() {
                if let Dist::Choice { values } = &v.dist {
                    // Every value (case 0's among them), each named.
                    for (j, value) in values.iter().enumerate() {
                        fixed
                            .with_sets(&[format!("{}={}", v.path, value_literal(value))])
                            .map_err(|e| bad_path(format!("vary[{i}].values[{j}]"), &v.path, e))?;
                    }
                } else {
                    fixed
                        .with_sets(&[format!("{}={}", v.path, value.literal())])
                        .map_err(|e| bad_path(format!("vary[{i}].path"), &v.path, e))?;
                }
            }
            self.case_scenario(&draw, c)
                .map_err(|e| SweepError::BadPath {
                    field: "vary".into(),
                    path: self
                        .vary
                        .iter()
                        .map(|v| v.path.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    reason: format!("case 0 under `{}`: {e}", c.label),
                })?;
        }
        Ok(())
    }

    /// This study with `cases` cases instead of the file's (the CLI's
    /// `--cases`: cases `0..cases` of the same sequence).
    pub fn with_cases(mut self, cases: u64) -> Result<Self, SweepError> {
        check_cases(cases, "--cases")?;
        self.cases = cases;
        Ok(self)
    }

    /// The study's name (the output folder `out/<name>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// One line saying what the study shows.
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The study file as given.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The base scenario as written in the file.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The base scenario, loaded.
    pub fn base_scenario(&self) -> &Scenario {
        &self.base_scenario
    }

    /// The number of cases.
    pub fn cases(&self) -> u64 {
        self.cases
    }

    /// The master seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The controllers every case runs under, in the file's order.
    pub fn controllers(&self) -> &[ControllerChoice] {
        &self.controllers
    }

    /// The fixed overrides `(path, TOML literal)`, in the order applied.
    pub fn sets(&self) -> &[(String, String)] {
        &self.sets
    }

    /// The varied paths, in the file's (and the draws') order.
    pub fn vary(&self) -> &[Vary] {
        &self.vary
    }

    /// Whether each case's `[noise]` is seeded from the case seed (true
    /// unless the study sets or varies `noise.seed` itself).
    pub fn seeds_noise(&self) -> bool {
        self.seeds_noise
    }

    /// The seed and values of case `index`.
    pub fn draw(&self, index: u64) -> CaseDraw {
        CaseDraw::new(self.seed, index, &self.vary)
    }

    fn controller_base(&self, c: &ControllerChoice) -> Scenario {
        match c.variant {
            Some(v) => self.base_scenario.clone().with_controller(v),
            None => self.base_scenario.clone(),
        }
    }

    fn set_exprs(&self) -> Vec<String> {
        self.sets.iter().map(|(p, l)| format!("{p}={l}")).collect()
    }

    /// The scenario of a case under controller `c`: the base, the
    /// controller put in, the `[set]` overrides, the drawn values, and the
    /// noise seed (module docs of [`cases`](super::cases)).
    pub fn case_scenario(
        &self,
        draw: &CaseDraw,
        c: &ControllerChoice,
    ) -> Result<Scenario, ScenarioError> {
        let mut exprs = self.set_exprs();
        exprs.extend(
            self.vary
                .iter()
                .zip(&draw.values)
                .map(|(v, x)| format!("{}={}", v.path, x.literal())),
        );
        let mut s = self.controller_base(c).with_sets(&exprs)?;
        if self.seeds_noise
            && let Some(n) = s.noise.as_mut()
        {
            n.seed = draw.noise_seed;
        }
        Ok(s)
    }

    /// Everything that fixes the study's results, as text: the name and
    /// description, the base scenario resolved, the case count, the seed,
    /// the controllers, the overrides and the distributions (every number
    /// exact). Two runs of equal texts give the same rows.
    pub fn canonical(&self) -> String {
        let mut s = String::from("sim sweep study, format 1\n");
        s.push_str(&format!("name = {:?}\n", self.name));
        s.push_str(&format!("description = {:?}\n", self.description));
        s.push_str(&format!("cases = {}\nseed = {}\n", self.cases, self.seed));
        let labels: Vec<&str> = self.controllers.iter().map(|c| c.label.as_str()).collect();
        s.push_str(&format!("controllers = {labels:?}\n"));
        for (p, l) in &self.sets {
            s.push_str(&format!("set {p} = {l}\n"));
        }
        for v in &self.vary {
            s.push_str(&format!("vary {} ~ {}\n", v.path, v.dist.describe()));
        }
        s.push_str(&format!("noise seeded per case = {}\n", self.seeds_noise));
        s.push_str("[base]\n");
        match self
            .base_scenario
            .resolved()
            .and_then(|r| r.to_toml_string())
        {
            Ok(t) => s.push_str(&t),
            // An unresolvable base: its cases are all invalid; the
            // unresolved form still identifies it.
            Err(_) => s.push_str(&format!("{:?}", self.base_scenario)),
        }
        s
    }

    /// A 128-bit FNV-1a hash of [`canonical`](Self::canonical), in hex: what
    /// a journal, a shard and a merge check to tell one study from another
    /// (not a cryptographic hash).
    pub fn hash(&self) -> String {
        format!("{:032x}", fnv1a_128(self.canonical().as_bytes()))
    }
}

fn check_cases(cases: u64, field: &str) -> Result<(), SweepError> {
    if cases == 0 || cases > MAX_CASES {
        return Err(SweepError::InvalidValue {
            field: field.into(),
            value: cases.to_string(),
            reason: format!("must be in 1..={MAX_CASES}"),
        });
    }
    Ok(())
}

/// FNV-1a with the 128-bit parameters.
fn fnv1a_128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u128::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    // Law: FNV-1a's 128-bit test vector holds.
    use super::*;

    #[test]
    fn fnv_vector() {
        assert_eq!(fnv1a_128(b""), 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d);
        assert_eq!(fnv1a_128(b"a"), 0xd228_cb69_6f1a_8caf_7891_2b70_4e4a_8964);
    }
}
