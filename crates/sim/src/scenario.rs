//! Placeholder: filled by the sim issue.
