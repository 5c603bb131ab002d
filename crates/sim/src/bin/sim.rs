//! The `sim` command-line tool (filled by the sim issue).
fn main() {
    eprintln!("sim: not built yet");
    std::process::exit(2);
}
