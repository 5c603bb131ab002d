//! `cargo xtask`: project automation (filled by later issues).
fn main() {
    eprintln!("cargo xtask: no commands yet");
    std::process::exit(2);
}
