//! Built-in scenarios, by name.
//!
//! Each is a TOML file in `crates/sim/scenarios/` compiled into the binary
//! (`include_str!`), so `sim run <name>` needs no file and the files double
//! as examples of the format. `paper` is `docs/paper-scenario.md` exactly (every
//! value a default); most others change one thing each (`paper-combined`
//! changes four at once).

use std::path::Path;

use crate::scenario::{Scenario, ScenarioError};

/// One built-in scenario.
#[derive(Debug, Clone, Copy)]
pub struct BuiltIn {
    /// Its name (`sim run <name>`).
    pub name: &'static str,
    /// The TOML source.
    pub toml: &'static str,
}

macro_rules! builtin {
    ($name:literal) => {
        BuiltIn {
            name: $name,
            toml: include_str!(concat!("../scenarios/", $name, ".toml")),
        }
    };
}

/// Every built-in scenario, `paper` first.
pub const BUILT_INS: &[BuiltIn] = &[
    builtin!("paper"),
    builtin!("paper-payload"),
    builtin!("paper-friction"),
    builtin!("paper-disturbance"),
    builtin!("paper-noise"),
    builtin!("paper-saturation"),
    builtin!("paper-continuous"),
    builtin!("paper-robust"),
    builtin!("paper-joint-basis"),
    builtin!("paper-1khz-unstable"),
    builtin!("two-link-demo"),
    builtin!("ur5e-joint"),
    builtin!("ur5e-circle"),
    builtin!("paper-long"),
    builtin!("paper-combined"),
    builtin!("drift-stress"),
];

/// The names of the built-in scenarios, in order.
pub fn names() -> Vec<&'static str> {
    BUILT_INS.iter().map(|b| b.name).collect()
}

/// The built-in scenario `name`, if there is one.
pub fn get(name: &str) -> Option<&'static BuiltIn> {
    BUILT_INS.iter().find(|b| b.name == name)
}

/// The built-in scenario `name`, parsed.
pub fn scenario(name: &str) -> Result<Scenario, ScenarioError> {
    let b = get(name).ok_or_else(|| unknown(name))?;
    Scenario::from_toml_str(b.toml)
}

fn unknown(name: &str) -> ScenarioError {
    ScenarioError::UnknownScenario {
        name: name.to_string(),
        known: names().join(", "),
    }
}

/// A built-in scenario by name, or a scenario file by path. Something that
/// looks like a path (contains a separator or ends in `.toml`) is always a
/// file; a bare word is a built-in, or else a file of that name.
pub fn load(name_or_path: &str) -> Result<Scenario, ScenarioError> {
    let looks_like_path = name_or_path.contains('/')
        || name_or_path.contains('\\')
        || name_or_path.ends_with(".toml");
    if !looks_like_path {
        if get(name_or_path).is_some() {
            return scenario(name_or_path);
        }
        if !Path::new(name_or_path).is_file() {
            return Err(unknown(name_or_path));
        }
    }
    Scenario::from_file(Path::new(name_or_path))
}
