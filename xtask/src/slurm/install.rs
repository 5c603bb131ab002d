//! Finding Slurm's and munge's programs, and installing them from Debian's
//! packages when one is missing.
//!
//! The smallest set of packages that gives every program the test runs is
//! `slurmctld slurmd slurm-client munge` without the recommended ones (8
//! packages with their libraries on Debian 12, against 43 for the
//! `slurm-wlm` metapackage). The packages' scripts would start the system's
//! services; a `policy-rc.d` that forbids it is put in place for the
//! install when the machine has none, so the only daemons that run are the
//! ones this test starts and stops.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use super::Fail;

/// The programs the test runs; each is looked up in `PATH`, then in the
/// system's `sbin` folders (which a user's `PATH` may lack).
pub(super) const TOOLS: &[&str] = &[
    "munged",
    "slurmctld",
    "slurmd",
    "sbatch",
    "squeue",
    "scontrol",
    "sinfo",
    "scancel",
];

/// The Debian packages that provide [`TOOLS`].
const PACKAGES: &[&str] = &["slurmctld", "slurmd", "slurm-client", "munge"];

/// Where `invoke-rc.d` looks for the policy that decides whether a package's
/// scripts may start its service.
const POLICY_RC_D: &str = "/usr/sbin/policy-rc.d";

/// The absolute paths of [`TOOLS`], in that order.
#[derive(Debug, Clone)]
pub(super) struct Tools {
    /// One path per entry of [`TOOLS`].
    paths: Vec<PathBuf>,
}

impl Tools {
    /// The path of `name`, one of [`TOOLS`].
    pub(super) fn get(&self, name: &str) -> &Path {
        let i = TOOLS
            .iter()
            .position(|t| *t == name)
            .unwrap_or_else(|| panic!("`{name}` is not one of the tools"));
        &self.paths[i]
    }
}

/// The path of the program `name`: the first executable file of that name
/// in `PATH` or in the system's `sbin` and `bin` folders.
fn find(name: &str) -> Option<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let path = std::env::var_os("PATH").unwrap_or_default();
    let extra = ["/usr/sbin", "/sbin", "/usr/bin", "/bin"].map(PathBuf::from);
    std::env::split_paths(&path)
        .chain(extra)
        .map(|dir| dir.join(name))
        .find(|p| {
            p.metadata()
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
}

/// Every tool's path, or the names of those missing.
fn find_all() -> Result<Tools, Vec<&'static str>> {
    let found: Vec<Option<PathBuf>> = TOOLS.iter().map(|t| find(t)).collect();
    let missing: Vec<&str> = TOOLS
        .iter()
        .zip(&found)
        .filter(|(_, p)| p.is_none())
        .map(|(t, _)| *t)
        .collect();
    if missing.is_empty() {
        Ok(Tools {
            paths: found.into_iter().flatten().collect(),
        })
    } else {
        Err(missing)
    }
}

/// Whether this process runs as root (the real user id, from
/// `/proc/self/status`).
pub(super) fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find_map(|l| l.strip_prefix("Uid:"))
                .and_then(|ids| ids.split_whitespace().next().map(|id| id == "0"))
        })
        .unwrap_or(false)
}

/// The tools, installed first with `apt-get` if one is missing; apt's
/// output goes to `log`, and its tail is shown if it fails.
pub(super) fn ensure(log: &Path) -> Result<Tools, Fail> {
    let missing = match find_all() {
        Ok(tools) => return Ok(tools),
        Err(missing) => missing,
    };
    let packages = PACKAGES.join(" ");
    if find("apt-get").is_none() {
        return Err(Fail::new(format!(
            "{} not found and no apt-get here: install Slurm and munge \
             (Debian: {packages}) and run again",
            missing.join(", ")
        )));
    }
    if !is_root() {
        return Err(Fail::new(format!(
            "{} not found; installing them needs root: \
             apt-get install --no-install-recommends {packages}",
            missing.join(", ")
        )));
    }
    eprintln!(
        "== {} missing: apt-get update; apt-get install -y --no-install-recommends {packages} \
         (output in {})",
        missing.join(", "),
        log.display()
    );
    let start = Instant::now();
    let policy = PolicyGuard::install();
    let update = apt(&["update"], log)?;
    if !update {
        return Err(Fail::new("apt-get update failed").with_tail("apt-get", log));
    }
    let mut args = vec!["install", "-y", "--no-install-recommends"];
    args.extend(PACKAGES);
    if !apt(&args, log)? {
        return Err(Fail::new("apt-get install failed").with_tail("apt-get", log));
    }
    drop(policy);
    eprintln!("   installed in {:.1} s", start.elapsed().as_secs_f64());
    find_all().map_err(|missing| {
        Fail::new(format!(
            "{} still not found after installing {packages}",
            missing.join(", ")
        ))
    })
}

/// Run `apt-get -q ARGS` without questions, appending its output to `log`;
/// whether it succeeded.
fn apt(args: &[&str], log: &Path) -> Result<bool, Fail> {
    let file = || {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(log)
            .map_err(|e| Fail::new(format!("cannot open {}: {e}", log.display())))
    };
    let status = Command::new("apt-get")
        .arg("-q")
        .args(args)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .stdin(Stdio::null())
        .stdout(file()?)
        .stderr(file()?)
        .status()
        .map_err(|e| Fail::new(format!("cannot run apt-get: {e}")))?;
    Ok(status.success())
}

/// A `policy-rc.d` that forbids packages to start services, in place while
/// it lives, if the machine had none.
struct PolicyGuard {
    /// Whether this guard wrote the file (and so removes it).
    written: bool,
}

impl PolicyGuard {
    /// Write the policy unless one exists.
    fn install() -> Self {
        use std::os::unix::fs::PermissionsExt;
        let path = Path::new(POLICY_RC_D);
        if path.exists() {
            return Self { written: false };
        }
        // Exit status 101: "action forbidden by policy" (invoke-rc.d(8)).
        let written = std::fs::write(path, "#!/bin/sh\nexit 101\n").is_ok()
            && std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).is_ok();
        Self { written }
    }
}

impl Drop for PolicyGuard {
    fn drop(&mut self) {
        if self.written {
            let _ = std::fs::remove_file(POLICY_RC_D);
        }
    }
}

/// The version Slurm reports (`slurmd -V`: `slurm-wlm 22.05.8`; unlike the
/// client commands, the daemons print it without a configuration).
pub(super) fn version(tools: &Tools) -> String {
    Command::new(tools.get("slurmd"))
        .arg("-V")
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .filter(|v| !v.is_empty())
        .unwrap_or_else(|| "Slurm (version unknown)".to_owned())
}
