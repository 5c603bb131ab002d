//! Placeholder bench (filled by the sim issue).
fn main() {}
