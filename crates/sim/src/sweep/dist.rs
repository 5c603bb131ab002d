//! The distributions of `[[vary]]` entries and how a value is drawn.
//!
//! Every draw takes its randomness from the case's [`Rng`] and nothing
//! else, so a case's values depend on its seed alone:
//!
//! | `dist` | parameters | draw |
//! |---|---|---|
//! | `uniform` | `lo <= hi` | `lo + (hi - lo) u`, one uniform `u` in `[0, 1)`, kept in `[lo, hi]` |
//! | `normal` | `mean`, `sd > 0`, optional `lo`, `hi` | `mean + sd z`, `z` from [`Rng::normal`]; with bounds, by rejection (below) |
//! | `log-uniform` | `0 < lo <= hi` | `exp(ln lo + (ln hi - ln lo) u)`, one uniform, kept in `[lo, hi]` |
//! | `choice` | `values = [...]` (any TOML values) | `values[floor(n u)]`, one uniform: each value with probability `1/n` |
//!
//! A truncated normal (`lo` and/or `hi` given) is drawn by rejection:
//! normals are drawn until one falls in `[lo, hi]`, at most
//! [`MAX_REJECTIONS`] times; the study is refused unless the interval holds
//! at least [`MIN_TRUNCATED_MASS`] of the distribution, so running out of
//! tries has probability below `1e-40`, and if it ever happened the last
//! draw clamped to the interval is taken (deterministic either way).

use crate::rng::Rng;

/// Most normals drawn for one truncated-normal value.
pub const MAX_REJECTIONS: u32 = 100_000;

/// Least probability mass a truncated normal's `[lo, hi]` must hold.
pub const MIN_TRUNCATED_MASS: f64 = 1e-3;

/// One `[[vary]]` distribution (validated: finite parameters, ordered
/// bounds).
#[derive(Debug, Clone, PartialEq)]
pub enum Dist {
    /// Uniform on `[lo, hi]`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound (`>= lo`).
        hi: f64,
    },
    /// Normal `N(mean, sd^2)`, truncated to `[lo, hi]` where given.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (`> 0`).
        sd: f64,
        /// Lower truncation bound.
        lo: Option<f64>,
        /// Upper truncation bound.
        hi: Option<f64>,
    },
    /// `ln x` uniform on `[ln lo, ln hi]`.
    LogUniform {
        /// Lower bound (`> 0`).
        lo: f64,
        /// Upper bound (`>= lo`).
        hi: f64,
    },
    /// One of `values`, each with probability `1 / len`.
    Choice {
        /// The values (at least one).
        values: Vec<toml::Value>,
    },
}

/// A drawn value: a number, or one of a `choice`'s values.
#[derive(Debug, Clone, PartialEq)]
pub enum Sample {
    /// A number drawn from a continuous distribution.
    Number(f64),
    /// A `choice` value.
    Value(toml::Value),
}

impl Sample {
    /// The TOML literal that `--set path=<literal>` takes: a number in
    /// Rust's shortest round-trip form (with `.0` added where it would read
    /// as an integer, so it stays a float), other values as TOML writes them.
    pub fn literal(&self) -> String {
        match self {
            Self::Number(x) => float_literal(*x),
            Self::Value(v) => value_literal(v),
        }
    }

    /// The text of the value in a table cell: the literal, but a string
    /// without its quotes.
    pub fn cell(&self) -> String {
        match self {
            Self::Value(toml::Value::String(s)) => s.clone(),
            other => other.literal(),
        }
    }
}

/// `x` in Rust's shortest round-trip form, with `.0` appended when that form
/// has neither a point nor an exponent (so TOML reads a float back).
pub fn float_literal(x: f64) -> String {
    let s = format!("{x}");
    if x.is_finite() && s.bytes().all(|b| b.is_ascii_digit() || b == b'-') {
        format!("{s}.0")
    } else {
        s
    }
}

/// A TOML value as a literal (`"rk4"`, `[1, 2]`, `true`); floats as
/// [`float_literal`] writes them.
pub fn value_literal(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(x) => float_literal(*x),
        other => other.to_string(),
    }
}

/// `Phi(x)`, the standard normal distribution function.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

impl Dist {
    /// The name in study files.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Uniform { .. } => "uniform",
            Self::Normal { .. } => "normal",
            Self::LogUniform { .. } => "log-uniform",
            Self::Choice { .. } => "choice",
        }
    }

    /// The distribution in one line, every number exact
    /// (`uniform(lo = 0.8, hi = 1.2)`).
    pub fn describe(&self) -> String {
        let f = |x: f64| format!("{x}");
        match self {
            Self::Uniform { lo, hi } => format!("uniform(lo = {}, hi = {})", f(*lo), f(*hi)),
            Self::LogUniform { lo, hi } => {
                format!("log-uniform(lo = {}, hi = {})", f(*lo), f(*hi))
            }
            Self::Normal { mean, sd, lo, hi } => {
                let mut s = format!("normal(mean = {}, sd = {}", f(*mean), f(*sd));
                if let Some(lo) = lo {
                    s.push_str(&format!(", lo = {}", f(*lo)));
                }
                if let Some(hi) = hi {
                    s.push_str(&format!(", hi = {}", f(*hi)));
                }
                s.push(')');
                s
            }
            Self::Choice { values } => format!(
                "choice([{}])",
                values
                    .iter()
                    .map(value_literal)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }

    /// The probability mass of a normal's truncation interval (1 without
    /// bounds; 1 for the other distributions).
    pub fn truncated_mass(&self) -> f64 {
        match *self {
            Self::Normal { mean, sd, lo, hi } => {
                let a = lo.map_or(f64::NEG_INFINITY, |lo| (lo - mean) / sd);
                let b = hi.map_or(f64::INFINITY, |hi| (hi - mean) / sd);
                if a > 0.0 {
                    // Both in the upper tail: 1 - Phi(a) - (1 - Phi(b)),
                    // without the cancellation.
                    phi(-a) - phi(-b)
                } else {
                    phi(b) - phi(a)
                }
            }
            _ => 1.0,
        }
    }

    /// Draw one value from `rng` (the module's table).
    pub fn sample(&self, rng: &mut Rng) -> Sample {
        match self {
            &Self::Uniform { lo, hi } => {
                let u = rng.uniform();
                Sample::Number((lo + (hi - lo) * u).clamp(lo, hi))
            }
            &Self::LogUniform { lo, hi } => {
                let u = rng.uniform();
                let (a, b) = (libm::log(lo), libm::log(hi));
                Sample::Number(libm::exp(a + (b - a) * u).clamp(lo, hi))
            }
            &Self::Normal { mean, sd, lo, hi } => {
                let (a, b) = (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY));
                let mut x = mean + sd * rng.normal();
                if lo.is_some() || hi.is_some() {
                    let mut tries = 1;
                    while !(a..=b).contains(&x) && tries < MAX_REJECTIONS {
                        x = mean + sd * rng.normal();
                        tries += 1;
                    }
                    x = x.clamp(a, b);
                }
                Sample::Number(x)
            }
            Self::Choice { values } => {
                let n = values.len();
                let i = ((rng.uniform() * n as f64) as usize).min(n.saturating_sub(1));
                Sample::Value(
                    values
                        .get(i)
                        .cloned()
                        .unwrap_or(toml::Value::Boolean(false)),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    // Law: a draw stays in its distribution's support, a number's literal
    // parses back to the same f64 (as a float), and the truncated mass of a
    // normal is that of its interval.
    use super::*;

    #[test]
    fn literals_round_trip() {
        for x in [1.0, -3.0, 0.1, 1e20, 1e-300, 123456.789, 5e-324, -0.0] {
            let s = float_literal(x);
            let t: toml::Table = toml::from_str(&format!("v = {s}")).unwrap();
            assert_eq!(
                t["v"].as_float().map(f64::to_bits),
                Some(x.to_bits()),
                "{s}"
            );
        }
        assert_eq!(float_literal(20.0), "20.0");
        assert_eq!(float_literal(0.25), "0.25");
    }

    #[test]
    fn draws_stay_in_their_support() {
        let mut rng = Rng::new(7);
        let dists = [
            Dist::Uniform { lo: -0.1, hi: 0.3 },
            Dist::LogUniform { lo: 1e-3, hi: 10.0 },
            Dist::Normal {
                mean: 1.0,
                sd: 0.5,
                lo: Some(0.9),
                hi: Some(1.1),
            },
        ];
        for d in &dists {
            let (lo, hi) = match *d {
                Dist::Uniform { lo, hi } | Dist::LogUniform { lo, hi } => (lo, hi),
                Dist::Normal { lo, hi, .. } => (lo.unwrap(), hi.unwrap()),
                Dist::Choice { .. } => unreachable!(),
            };
            for _ in 0..10_000 {
                let Sample::Number(x) = d.sample(&mut rng) else {
                    panic!("a number")
                };
                assert!((lo..=hi).contains(&x), "{d:?}: {x}");
            }
        }
        let c = Dist::Choice {
            values: vec![toml::Value::Integer(1), toml::Value::Integer(2)],
        };
        let ones = (0..10_000)
            .filter(|_| c.sample(&mut rng) == Sample::Value(toml::Value::Integer(1)))
            .count();
        assert!((4_500..5_500).contains(&ones), "{ones}");
    }

    #[test]
    fn truncated_mass_is_the_intervals() {
        let n = |lo, hi| Dist::Normal {
            mean: 0.0,
            sd: 1.0,
            lo,
            hi,
        };
        assert!((n(Some(-1.0), Some(1.0)).truncated_mass() - 0.682_689_492_137).abs() < 1e-9);
        assert_eq!(n(None, None).truncated_mass(), 1.0);
        let tail = n(Some(5.0), None).truncated_mass();
        assert!((tail - 2.866_515_718_8e-7).abs() < 1e-15, "{tail}");
    }
}
