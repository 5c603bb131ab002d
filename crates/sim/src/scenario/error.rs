//! Why a scenario was refused.

/// Why a scenario was refused. Every variant names the offending field by its
/// dotted TOML path (e.g. `controller.nn1.k[0]`) where one exists.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The text is not valid TOML or does not match the scenario format
    /// (unknown key, wrong type, missing `kind`). The message from the TOML
    /// parser names the line and the key.
    #[error("invalid scenario TOML: {message}")]
    Parse {
        /// The parser's message (line, column, key).
        message: String,
    },
    /// A scenario file could not be read.
    #[error("cannot read scenario file `{path}`: {message}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// A name is neither a built-in scenario nor an existing file.
    #[error("unknown scenario `{name}`: not a built-in (known: {known}) and not a file")]
    UnknownScenario {
        /// The name given.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// A number is out of its admissible range (or not finite).
    #[error("invalid value `{field}` = {value}: {reason}")]
    InvalidValue {
        /// Dotted path of the field.
        field: String,
        /// The offending value.
        value: f64,
        /// What is required.
        reason: String,
    },
    /// A count (integer) is out of its admissible range.
    #[error("invalid count `{field}` = {value}: {reason}")]
    InvalidCount {
        /// Dotted path of the field.
        field: String,
        /// The offending value.
        value: u64,
        /// What is required.
        reason: String,
    },
    /// A vector has the wrong number of entries.
    #[error("`{field}` has {found} entries, expected {expected}")]
    WrongLength {
        /// Dotted path of the field.
        field: String,
        /// Required number of entries.
        expected: usize,
        /// Number given.
        found: usize,
    },
    /// Fields that are individually fine but do not fit together (joint sets
    /// that overlap, two exclusive options, an option the robot lacks).
    #[error("`{field}`: {reason}")]
    Inconsistent {
        /// Dotted path of the field.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// `sim.duration` is not a whole number of samples of `sim.ts`
    /// (within `1e-9` relative).
    #[error(
        "`sim.duration` = {duration} s is not a whole number of samples of `sim.ts` = {ts} s (duration / ts = {ratio})"
    )]
    DurationNotWhole {
        /// The duration (s).
        duration: f64,
        /// The sample period (s).
        ts: f64,
        /// `duration / ts`.
        ratio: f64,
    },
    /// The reference leaves the region the kinematics allow (e.g. comes
    /// closer to the cylindrical robot's axis than `min_radius`).
    #[error(
        "`{field}`: the reference reaches radius {radius} m at t = {t} s, outside the robot's workspace [{min_radius}, {max_radius}] m"
    )]
    PathOutsideWorkspace {
        /// Dotted path (`trajectory`).
        field: String,
        /// First sampled time at which the reference is outside (s).
        t: f64,
        /// The radius of the reference point there (m).
        radius: f64,
        /// Smallest radius the kinematics allow (m).
        min_radius: f64,
        /// Largest radius the kinematics allow (m).
        max_radius: f64,
    },
    /// The reference cannot be evaluated (the kinematics refuse a point, or a
    /// value is not finite).
    #[error("`{field}`: the reference fails at t = {t} s: {reason}")]
    BadReference {
        /// Dotted path (`trajectory`).
        field: String,
        /// Time of the failure (s).
        t: f64,
        /// Why.
        reason: String,
    },
    /// The sampled-data loop would be unstable: `Ts K_i / M_min,i >= 2`.
    #[error(
        "`{field}` = {k} (joint {joint}) with `sim.ts` = {ts} s and M_min,{joint} = {m_min}: Ts K / M_min = {ratio} >= 2, the sampled loop is unstable; use sim.ts < {max_ts} s or K < {max_k} (or set sim.allow_unstable_sampling = true)"
    )]
    UnstableSampling {
        /// Dotted path of the gain (e.g. `controller.nn1.k[1]`).
        field: String,
        /// The joint the gain acts on.
        joint: usize,
        /// The gain `K_i`.
        k: f64,
        /// The sample period (s).
        ts: f64,
        /// Lower bound `M_min,i` of the joint's mass matrix diagonal entry
        /// over all configurations (kg or kg m^2).
        m_min: f64,
        /// `Ts K_i / M_min,i`.
        ratio: f64,
        /// Largest stable sample period for this gain, `2 M_min / K_i` (s).
        max_ts: f64,
        /// Largest stable gain for this sample period, `2 M_min / Ts`.
        max_k: f64,
    },
    /// A `--set key=value` override is malformed or does not fit the document.
    #[error("--set `{expr}`: {reason}")]
    BadSet {
        /// The override as given.
        expr: String,
        /// What is wrong.
        reason: String,
    },
    /// Another crate's constructor refused the value (a check this crate does
    /// not duplicate); carries that crate's message.
    #[error("`{field}` refused: {message}")]
    Rejected {
        /// Dotted path of the section being built.
        field: String,
        /// The other crate's error message.
        message: String,
    },
}
