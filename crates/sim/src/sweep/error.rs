//! Why a study file, a shard or a case count was refused.

use crate::scenario::ScenarioError;

/// Why a study was refused. Every variant names the offending field by its
/// place in the study file (`vary[2].hi`, `controllers[1]`, `set."sim.ts"`)
/// or the flag or environment variable a value came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The study file could not be read.
    #[error("cannot read study file `{path}`: {message}")]
    Read {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The text is not valid TOML (the parser's message names the line).
    #[error("invalid study TOML: {message}")]
    Parse {
        /// The parser's message.
        message: String,
    },
    /// A required field is absent.
    #[error("study field `{field}` is missing")]
    MissingField {
        /// The field.
        field: String,
    },
    /// A field the format does not know (a typo, or a parameter another
    /// distribution takes).
    #[error("unknown study field `{field}`{hint}")]
    UnknownField {
        /// The field.
        field: String,
        /// What is allowed there, as ` (expected one of: ...)`, or empty.
        hint: String,
    },
    /// A field has the wrong TOML type.
    #[error("study field `{field}` must be {expected}, found {found}")]
    WrongType {
        /// The field.
        field: String,
        /// The type required.
        expected: String,
        /// The type or value found.
        found: String,
    },
    /// A value is out of its admissible range.
    #[error("invalid study value `{field}` = {value}: {reason}")]
    InvalidValue {
        /// The field.
        field: String,
        /// The value, as written.
        value: String,
        /// What is required.
        reason: String,
    },
    /// A controller name that `VariantName` does not know, or one given twice.
    #[error("`{field}` = \"{name}\": {reason}")]
    BadController {
        /// The field (`controllers[1]`).
        field: String,
        /// The name given.
        name: String,
        /// Why it was refused.
        reason: String,
    },
    /// The same dotted path is fixed or varied twice.
    #[error("`{field}`: the path `{path}` is already set by `{first}`")]
    DuplicatePath {
        /// The second place the path appears.
        field: String,
        /// The path.
        path: String,
        /// The first place it appears.
        first: String,
    },
    /// The base scenario could not be loaded.
    #[error("`base` = \"{base}\": {source}")]
    Base {
        /// The base as written.
        base: String,
        /// Why the scenario was refused.
        source: ScenarioError,
    },
    /// A dotted path (or a value put there) does not fit the base scenario:
    /// an unknown key, an index out of range, a value of the wrong type.
    #[error("`{field}`: `{path}` does not apply to the base scenario: {reason}")]
    BadPath {
        /// The field that holds the path or the value (`vary[0].path`,
        /// `vary[1].values[2]`, `set."sim.ts"`).
        field: String,
        /// The dotted path.
        path: String,
        /// The scenario's refusal.
        reason: String,
    },
    /// A shard index or count is malformed or out of range.
    #[error("shard {what} `{value}` from {from}: {reason}")]
    BadShard {
        /// `index`, `count` or `K/N`.
        what: String,
        /// The value given.
        value: String,
        /// The flag or environment variable it came from.
        from: String,
        /// What is required.
        reason: String,
    },
    /// A shard index was found but not the shard count.
    #[error("shard index {index} from {from}, but no shard count: {missing}")]
    MissingShardCount {
        /// The index.
        index: u64,
        /// Where the index came from.
        from: String,
        /// What would give the count.
        missing: String,
    },
}
