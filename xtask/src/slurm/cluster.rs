//! The one-node cluster: a private munged, slurmctld and slurmd started on
//! this machine from a `slurm.conf` in the state folder, and stopped again.
//!
//! Nothing of the machine's own configuration is used or changed: the
//! munge key, munged's socket, `slurm.conf`, Slurm's state and spool
//! folders and every log live in the state folder, the daemons listen on
//! ports picked free at start, and every Slurm command is run with
//! `SLURM_CONF` pointing at the folder's `slurm.conf`. A munged or Slurm the
//! machine runs for itself is left alone.
//!
//! The daemons run in the foreground (`-F`, `-D`) as children of this
//! process, so their ids are known without pid files; [`Cluster`]'s `Drop`
//! cancels the jobs still queued and stops them, on every way out
//! (failure, panic). Every process started for the cluster carries the
//! environment variable [`MARKER`] set to the state folder, and so does
//! every process Slurm starts from them (`slurmstepd`, the jobs); after the
//! daemons, whatever still carries it is stopped too. A run killed by a
//! signal runs no `Drop`: a watchdog, this program again in a process
//! group of its own, then stops the cluster ([`start_watchdog`]). The same
//! search finds a cluster an earlier run left behind (`--keep-running`)
//! and stops it before a new one starts.

use std::fs;
use std::io::Read;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use super::install::Tools;
use super::{Fail, quote};

/// The environment variable that marks the processes of a cluster, set to
/// its state folder.
pub(super) const MARKER: &str = "XTASK_SLURM_DIR";

/// How long the node may take to register with the controller.
const NODE_TIMEOUT: Duration = Duration::from_secs(30);

/// How long a stopped process may take to exit before it is killed.
const STOP_TIMEOUT: Duration = Duration::from_secs(5);

/// The longest path of a Unix socket (`sun_path` holds 108 bytes with the
/// final NUL).
const SOCKET_PATH_MAX: usize = 107;

/// The files of a cluster's state folder.
#[derive(Debug, Clone)]
pub(super) struct Layout {
    /// The state folder itself (absolute).
    pub(super) dir: PathBuf,
}

impl Layout {
    /// The folder for munged: its key, socket, seed, pid file and log.
    fn munge(&self) -> PathBuf {
        self.dir.join("munge")
    }
    /// munged's socket, which Slurm reaches through `AuthInfo`.
    fn socket(&self) -> PathBuf {
        self.munge().join("munge.socket")
    }
    /// The cluster's configuration.
    pub(super) fn conf(&self) -> PathBuf {
        self.dir.join("slurm.conf")
    }
    /// The daemons' logs.
    pub(super) fn logs(&self) -> PathBuf {
        self.dir.join("log")
    }
    /// One daemon's log.
    pub(super) fn log(&self, daemon: &str) -> PathBuf {
        self.logs().join(format!("{daemon}.log"))
    }
    /// The lock file that keeps two runs out of one folder.
    fn lock(&self) -> PathBuf {
        self.dir.join("lock")
    }
}

/// The values `slurm.conf` is written from.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Node {
    /// The machine's short host name, the node's name.
    pub(super) name: String,
    /// CPUs the node offers.
    pub(super) cpus: usize,
    /// Memory the node offers, MiB.
    pub(super) memory_mib: u64,
    /// slurmctld's port.
    pub(super) ctld_port: u16,
    /// slurmd's port.
    pub(super) slurmd_port: u16,
}

impl Node {
    /// This machine: its short host name, the CPUs this process may use,
    /// 90% of its memory, and two ports free now.
    pub(super) fn this_machine() -> Result<Self, Fail> {
        let host = fs::read_to_string("/proc/sys/kernel/hostname")
            .map_err(|e| Fail::new(format!("cannot read the host name: {e}")))?;
        let name = host.trim().split('.').next().unwrap_or("").to_owned();
        if name.is_empty() {
            return Err(Fail::new("the machine has no host name"));
        }
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let meminfo = fs::read_to_string("/proc/meminfo")
            .map_err(|e| Fail::new(format!("cannot read /proc/meminfo: {e}")))?;
        let total_kib = meminfo
            .lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
            .ok_or_else(|| Fail::new("no MemTotal in /proc/meminfo"))?;
        // slurmd drains a node that has less memory than configured; what
        // it measures is a little below MemTotal.
        let memory_mib = total_kib / 1024 * 9 / 10;
        let (ctld_port, slurmd_port) = free_ports()?;
        Ok(Self {
            name,
            cpus,
            memory_mib,
            ctld_port,
            slurmd_port,
        })
    }
}

/// Two TCP ports nothing listens on now (the system picks them).
fn free_ports() -> Result<(u16, u16), Fail> {
    let bind = || {
        std::net::TcpListener::bind("0.0.0.0:0")
            .map_err(|e| Fail::new(format!("cannot find a free port: {e}")))
    };
    let (a, b) = (bind()?, bind()?);
    let port = |l: &std::net::TcpListener| {
        l.local_addr()
            .map(|a| a.port())
            .map_err(|e| Fail::new(format!("cannot find a free port: {e}")))
    };
    Ok((port(&a)?, port(&b)?))
}

/// `slurm.conf` for `node`, with every path under `layout`.
pub(super) fn slurm_conf(layout: &Layout, node: &Node) -> String {
    let d = layout.dir.display();
    let socket = layout.socket();
    let logs = layout.logs();
    let Node {
        name,
        cpus,
        memory_mib,
        ctld_port,
        slurmd_port,
    } = node;
    format!(
        "\
# A one-node cluster on this machine, written by `cargo xtask slurm`.
ClusterName=xtask
SlurmctldHost={name}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
# The daemons and the jobs run as root: no slurm user, no setuid.
SlurmUser=root
SlurmdUser=root
# munged of the state folder, not the system's.
AuthType=auth/munge
AuthInfo=socket={socket}
CredType=cred/munge
# Processes tracked by their parent ids, nothing bound: no cgroup needed.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# CPUs are the unit of allocation, so jobs share the node.
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
SwitchType=switch/none
# No accounting database: finished jobs stay visible to scontrol for an
# hour instead, and a job whose dependency fails is cancelled, not left
# pending.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=3600
DependencyParameters=kill_invalid_depend
MailProg=/bin/true
# A job that is cancelled or requeued gets SIGTERM, then SIGKILL 5 s later.
KillWait=5
ReturnToService=2
StateSaveLocation={d}/state
SlurmdSpoolDir={d}/spool
SlurmctldPidFile={d}/slurmctld.pid
SlurmdPidFile={d}/slurmd.pid
SlurmctldLogFile={logs}/slurmctld.log
SlurmdLogFile={logs}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName={name} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory={memory_mib} State=UNKNOWN
PartitionName=local Nodes={name} Default=YES MaxTime=INFINITE State=UP
",
        socket = socket.display(),
        logs = logs.display(),
    )
}

/// The state folder held by this run: the lock file holds this process's
/// id while it lives.
pub(super) struct Lock {
    /// The lock file.
    path: PathBuf,
}

impl Lock {
    /// Take the folder `layout.dir` (created if missing), or fail if a run
    /// that is still alive holds it.
    pub(super) fn take(layout: &Layout) -> Result<Self, Fail> {
        fs::create_dir_all(&layout.dir)
            .map_err(|e| Fail::new(format!("cannot create {}: {e}", layout.dir.display())))?;
        let path = layout.lock();
        for _ in 0..2 {
            match fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write;
                    let _ = writeln!(f, "{}", std::process::id());
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    if let Some(pid) = holder.filter(|&p| alive(p)) {
                        return Err(Fail::new(format!(
                            "another `cargo xtask slurm` (pid {pid}) is using {}",
                            layout.dir.display()
                        )));
                    }
                    // The run that held it is gone.
                    let _ = fs::remove_file(&path);
                }
                Err(e) => {
                    return Err(Fail::new(format!("cannot create {}: {e}", path.display())));
                }
            }
        }
        Err(Fail::new(format!("cannot take {}", path.display())))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// How often the watchdog looks whether the run it guards still lives.
const WATCH_PERIOD: Duration = Duration::from_millis(200);

/// The process id the lock file of `layout` names, if it names one.
fn lock_holder(layout: &Layout) -> Option<u32> {
    fs::read_to_string(layout.lock())
        .ok()
        .and_then(|s| s.trim().parse().ok())
}

/// Start this run's watchdog: this program again (`slurm --watch PID`), in
/// a process group of its own so that the terminal's Ctrl-C, which ends
/// this process before any `Drop` runs, does not reach it. It waits for
/// this process to end; if the lock is then still this process's (the run
/// was killed, not finished), it stops the cluster. Not waited for: once
/// this process has ended normally it ends within [`WATCH_PERIOD`].
pub(super) fn start_watchdog(layout: &Layout) -> Result<(), Fail> {
    use std::os::unix::process::CommandExt;
    let exe = std::env::current_exe()
        .map_err(|e| Fail::new(format!("cannot find this program's path: {e}")))?;
    let log_path = layout.dir.join("watchdog.log");
    let log = fs::File::create(&log_path)
        .map_err(|e| Fail::new(format!("cannot create {}: {e}", log_path.display())))?;
    Command::new(exe)
        .args(["slurm", "--watch", &std::process::id().to_string()])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .process_group(0)
        .spawn()
        .map_err(|e| Fail::new(format!("cannot start the watchdog: {e}")))?;
    Ok(())
}

/// `--watch PID`: the watchdog's loop (see [`start_watchdog`]).
pub(super) fn watch(layout: &Layout, pid: u32) {
    while alive(pid) {
        if lock_holder(layout) != Some(pid) {
            return;
        }
        std::thread::sleep(WATCH_PERIOD);
    }
    if lock_holder(layout) == Some(pid) {
        eprintln!("the run {pid} ended without stopping its cluster");
        stop_leftovers(&layout.dir, "its processes");
        let _ = fs::remove_file(layout.lock());
    }
}

/// A daemon started by this run.
struct Daemon {
    /// Its program's name, for messages.
    name: &'static str,
    /// The running process.
    child: Child,
}

/// The running cluster; dropping it stops everything it started, unless
/// [`Cluster::keep_running`] was called.
pub(super) struct Cluster {
    /// The state folder.
    pub(super) layout: Layout,
    /// The programs.
    pub(super) tools: Tools,
    /// munged, slurmctld, slurmd, in the order they started.
    daemons: Vec<Daemon>,
    /// The jobs submitted, cancelled at the end if still queued.
    jobs: Vec<String>,
    /// Whether to leave the daemons running at the end.
    keep: bool,
}

impl Cluster {
    /// Write the munge key and `slurm.conf` into the (cleared) state
    /// folder, start munged, slurmctld and slurmd, and wait until the node
    /// is idle.
    pub(super) fn start(layout: Layout, tools: Tools, node: &Node) -> Result<Self, Fail> {
        let mut cluster = Self {
            layout,
            tools,
            daemons: Vec::new(),
            jobs: Vec::new(),
            keep: false,
        };
        cluster.start_munged()?;
        let conf = slurm_conf(&cluster.layout, node);
        let conf_path = cluster.layout.conf();
        fs::write(&conf_path, conf)
            .map_err(|e| Fail::new(format!("cannot write {}: {e}", conf_path.display())))?;
        for dir in ["state", "spool"] {
            let path = cluster.layout.dir.join(dir);
            fs::create_dir_all(&path)
                .map_err(|e| Fail::new(format!("cannot create {}: {e}", path.display())))?;
        }
        let conf_arg = conf_path.display().to_string();
        cluster.spawn("slurmctld", &["-D", "-f", &conf_arg])?;
        cluster.spawn("slurmd", &["-D", "-f", &conf_arg, "-N", &node.name])?;
        cluster.wait_idle(&node.name)?;
        Ok(cluster)
    }

    /// Write a fresh munge key and start munged on the folder's socket.
    fn start_munged(&mut self) -> Result<(), Fail> {
        let dir = self.layout.munge();
        let socket = self.layout.socket();
        if socket.as_os_str().len() > SOCKET_PATH_MAX {
            return Err(Fail::new(format!(
                "munged's socket path {} is longer than a Unix socket allows \
                 ({SOCKET_PATH_MAX} bytes): use a shorter CARGO_TARGET_DIR",
                socket.display()
            )));
        }
        fs::create_dir_all(&dir)
            .map_err(|e| Fail::new(format!("cannot create {}: {e}", dir.display())))?;
        // munged refuses a socket folder others cannot enter and a key
        // others can read or write.
        set_mode(&dir, 0o755)?;
        let key = dir.join("munge.key");
        let mut bytes = [0u8; 128];
        fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut bytes))
            .map_err(|e| Fail::new(format!("cannot read /dev/urandom: {e}")))?;
        fs::write(&key, bytes)
            .map_err(|e| Fail::new(format!("cannot write {}: {e}", key.display())))?;
        set_mode(&key, 0o400)?;
        let arg = |flag: &str, file: &str| format!("--{flag}={}", dir.join(file).display());
        self.spawn(
            "munged",
            &[
                "--foreground",
                "--force",
                &arg("key-file", "munge.key"),
                &format!("--socket={}", socket.display()),
                &arg("pid-file", "munged.pid"),
                &arg("seed-file", "munged.seed"),
                &arg("log-file", "munged.log"),
            ],
        )?;
        let start = Instant::now();
        while !socket.exists() {
            self.check_daemons()?;
            if start.elapsed() > Duration::from_secs(10) {
                return Err(self.fail("munged did not create its socket in 10 s"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        Ok(())
    }

    /// Start the daemon `name` with `args` in the background, its output
    /// (stdout and stderr) in `log/NAME.out`.
    fn spawn(&mut self, name: &'static str, args: &[&str]) -> Result<(), Fail> {
        let logs = self.layout.logs();
        fs::create_dir_all(&logs)
            .map_err(|e| Fail::new(format!("cannot create {}: {e}", logs.display())))?;
        let out_path = logs.join(format!("{name}.out"));
        let out = fs::File::create(&out_path)
            .map_err(|e| Fail::new(format!("cannot create {}: {e}", out_path.display())))?;
        let err = out
            .try_clone()
            .map_err(|e| Fail::new(format!("cannot open {}: {e}", out_path.display())))?;
        let mut cmd = Command::new(self.tools.get(name));
        cmd.args(args)
            .stdin(Stdio::null())
            .stdout(out)
            .stderr(err)
            .current_dir(&self.layout.dir);
        self.environment(&mut cmd);
        let child = cmd
            .spawn()
            .map_err(|e| self.fail(format!("cannot start {name}: {e}")))?;
        self.daemons.push(Daemon { name, child });
        Ok(())
    }

    /// Set up `cmd`'s environment for this cluster: `SLURM_CONF`, the
    /// [`MARKER`], and none of the caller's `SLURM_*` or `SBATCH_*`
    /// variables (inside an allocation of another cluster they would
    /// select its jobs, or a shard).
    pub(super) fn environment(&self, cmd: &mut Command) {
        for (key, _) in std::env::vars_os() {
            let key = key.to_string_lossy();
            if key.starts_with("SLURM_") || key.starts_with("SBATCH_") {
                cmd.env_remove(&*key);
            }
        }
        cmd.env("SLURM_CONF", self.layout.conf())
            .env(MARKER, &self.layout.dir);
    }

    /// A Slurm client command (`sbatch`, `squeue`, ...) for this cluster.
    pub(super) fn command(&self, tool: &str) -> Command {
        let mut cmd = Command::new(self.tools.get(tool));
        self.environment(&mut cmd);
        cmd.stdin(Stdio::null());
        cmd
    }

    /// Run the client `tool` with `args`; its standard output, or a failure
    /// with its standard error.
    pub(super) fn query(&self, tool: &str, args: &[&str]) -> Result<String, String> {
        let out = self
            .command(tool)
            .args(args)
            .output()
            .map_err(|e| format!("cannot run {tool}: {e}"))?;
        if out.status.success() {
            Ok(String::from_utf8_lossy(&out.stdout).into_owned())
        } else {
            Err(format!(
                "`{tool} {}` failed ({}): {}",
                args.join(" "),
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            ))
        }
    }

    /// Remember a submitted job, to cancel it if the run ends before it.
    pub(super) fn submitted(&mut self, job: &str) {
        self.jobs.push(job.to_owned());
    }

    /// Fail if one of the daemons has exited.
    pub(super) fn check_daemons(&mut self) -> Result<(), Fail> {
        for i in 0..self.daemons.len() {
            let d = &mut self.daemons[i];
            if let Ok(Some(status)) = d.child.try_wait() {
                let name = d.name;
                return Err(self.fail(format!("{name} exited ({status})")));
            }
        }
        Ok(())
    }

    /// Wait until `sinfo` shows the node idle.
    fn wait_idle(&mut self, node: &str) -> Result<(), Fail> {
        let start = Instant::now();
        loop {
            self.check_daemons()?;
            // `%T`: the node's state, with `*` if it does not respond.
            let last = match self.query("sinfo", &["-h", "-N", "-n", node, "-o", "%T"]) {
                Ok(state) if state.trim() == "idle" => return Ok(()),
                Ok(state) => format!("state `{}`", state.trim()),
                Err(e) => e,
            };
            if start.elapsed() > NODE_TIMEOUT {
                return Err(self.fail(format!(
                    "the node did not become idle in {} s (last: {last})",
                    NODE_TIMEOUT.as_secs()
                )));
            }
            std::thread::sleep(Duration::from_millis(200));
        }
    }

    /// A failure `msg` with the tails of the daemons' logs.
    pub(super) fn fail(&self, msg: impl Into<String>) -> Fail {
        let mut fail = Fail::new(msg);
        let logs = self.layout.logs();
        for name in ["munged", "slurmctld", "slurmd"] {
            fail = fail
                .with_tail(
                    &format!("{name}'s output"),
                    &logs.join(format!("{name}.out")),
                )
                .with_tail(&format!("{name}'s log"), &self.layout.log(name));
        }
        fail
    }

    /// Leave the daemons running when this value is dropped, and say how to
    /// use and stop them.
    pub(super) fn keep_running(&mut self) {
        self.keep = true;
        let conf = self.layout.conf();
        eprintln!(
            "== the cluster keeps running (munged {}, slurmctld {}, slurmd {}):\n   \
             export SLURM_CONF={}\n   stop it with `cargo xtask slurm --stop`",
            self.pid("munged"),
            self.pid("slurmctld"),
            self.pid("slurmd"),
            quote(&conf.display().to_string()),
        );
    }

    /// The process id of the daemon `name`, or `-`.
    fn pid(&self, name: &str) -> String {
        self.daemons
            .iter()
            .find(|d| d.name == name)
            .map_or_else(|| "-".to_owned(), |d| d.child.id().to_string())
    }

    /// Cancel the jobs still queued, stop the daemons (newest first), then
    /// whatever else of the cluster still runs.
    fn stop(&mut self) {
        // Only a live controller answers; a client asking a dead one would
        // wait for its timeouts.
        let controller_up = self
            .daemons
            .iter_mut()
            .any(|d| d.name == "slurmctld" && matches!(d.child.try_wait(), Ok(None)));
        if !self.jobs.is_empty() && controller_up {
            let queued = self
                .query("squeue", &["-h", "-o", "%i"])
                .unwrap_or_default();
            if !queued.trim().is_empty() {
                eprintln!("== cancelling the jobs still queued");
                let mut args: Vec<&str> = vec!["--quiet"];
                args.extend(self.jobs.iter().map(String::as_str));
                let _ = self.query("scancel", &args);
                let start = Instant::now();
                while start.elapsed() < Duration::from_secs(10)
                    && self
                        .query("squeue", &["-h", "-o", "%i"])
                        .is_ok_and(|q| !q.trim().is_empty())
                {
                    std::thread::sleep(Duration::from_millis(200));
                }
            }
        }
        while let Some(mut d) = self.daemons.pop() {
            stop_child(d.name, &mut d.child);
        }
        stop_leftovers(&self.layout.dir, "processes of the cluster");
        // A finished slurmstepd has detached from slurmd, so the system's
        // init reaps it, not this process: give init a moment, so that
        // nothing of the cluster is listed once the run ends.
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(3) && !zombies("slurmstepd").is_empty() {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if !self.keep {
            self.stop();
        }
    }
}

/// Set the permission bits of `path` to `mode`.
fn set_mode(path: &Path, mode: u32) -> Result<(), Fail> {
    fs::set_permissions(path, fs::Permissions::from_mode(mode))
        .map_err(|e| Fail::new(format!("cannot chmod {}: {e}", path.display())))
}

/// Stop a cluster an earlier run left running in the state folder, and
/// empty the folder but for the lock file.
pub(super) fn reset(layout: &Layout) -> Result<(), Fail> {
    stop_leftovers(&layout.dir, "a cluster an earlier run left running");
    clear(layout)
}

/// Empty the state folder but for the lock file.
fn clear(layout: &Layout) -> Result<(), Fail> {
    let lock = layout.lock();
    let entries = fs::read_dir(&layout.dir)
        .map_err(|e| Fail::new(format!("cannot read {}: {e}", layout.dir.display())))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if path == lock {
            continue;
        }
        let removed = if entry.file_type().is_ok_and(|t| t.is_dir()) {
            fs::remove_dir_all(&path)
        } else {
            fs::remove_file(&path)
        };
        removed.map_err(|e| Fail::new(format!("cannot remove {}: {e}", path.display())))?;
    }
    Ok(())
}

/// Send `signal` (`TERM`, `KILL`) to `pids`, through the shell's `kill`
/// (the standard library sends only SIGKILL, to its own children).
fn signal(pids: &[u32], signal: &str) {
    if pids.is_empty() {
        return;
    }
    let _ = Command::new("sh")
        .arg("-c")
        .arg(format!("kill -s {signal} \"$@\" 2>/dev/null"))
        .arg("sh")
        .args(pids.iter().map(u32::to_string))
        .status();
}

/// Stop the child `name`: SIGTERM, then SIGKILL if it has not exited
/// after [`STOP_TIMEOUT`]; always reaped.
fn stop_child(name: &str, child: &mut Child) {
    if let Ok(Some(_)) = child.try_wait() {
        return;
    }
    signal(&[child.id()], "TERM");
    let start = Instant::now();
    while start.elapsed() < STOP_TIMEOUT {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    eprintln!(
        "   {name} did not stop in {} s: killed",
        STOP_TIMEOUT.as_secs()
    );
    let _ = child.kill();
    let _ = child.wait();
}

/// Whether the process `pid` exists and is not a zombie.
fn alive(pid: u32) -> bool {
    fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
        // The state is the first field after the command's closing paren.
        stat.rsplit_once(')')
            .and_then(|(_, rest)| rest.split_whitespace().next())
            .is_some_and(|state| state != "Z" && state != "X")
    })
}

/// The live processes, other than this one, whose environment carries
/// [`MARKER`] set to `dir`.
pub(super) fn marked(dir: &Path) -> Vec<u32> {
    let needle = format!("{MARKER}={}", dir.display()).into_bytes();
    let me = std::process::id();
    let Ok(entries) = fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut pids: Vec<u32> = entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| pid != me)
        .filter(|&pid| {
            fs::read(format!("/proc/{pid}/environ"))
                .is_ok_and(|env| env.split(|&b| b == 0).any(|var| var == needle.as_slice()))
        })
        .filter(|&pid| alive(pid))
        .collect();
    pids.sort_unstable();
    pids
}

/// The processes named `name` that have exited but are not reaped yet.
fn zombies(name: &str) -> Vec<u32> {
    let Ok(entries) = fs::read_dir("/proc") else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|&pid| {
            fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|stat| {
                let named = stat
                    .split_once('(')
                    .and_then(|(_, rest)| rest.rsplit_once(')'))
                    .is_some_and(|(comm, _)| comm == name);
                named && !alive(pid)
            })
        })
        .collect()
}

/// The program name of process `pid` (`/proc/PID/comm`).
fn comm(pid: u32) -> String {
    fs::read_to_string(format!("/proc/{pid}/comm"))
        .map(|s| s.trim().to_owned())
        .unwrap_or_else(|_| "?".to_owned())
}

/// Stop every process marked with `dir` (SIGTERM, then SIGKILL after
/// [`STOP_TIMEOUT`]), saying which (`what` names them); whether any was
/// found.
pub(super) fn stop_leftovers(dir: &Path, what: &str) -> bool {
    let pids = marked(dir);
    if pids.is_empty() {
        return false;
    }
    let names: Vec<String> = pids.iter().map(|&p| format!("{} {p}", comm(p))).collect();
    eprintln!("== stopping {what}: {}", names.join(", "));
    signal(&pids, "TERM");
    let start = Instant::now();
    while start.elapsed() < STOP_TIMEOUT {
        if pids.iter().all(|&p| !alive(p)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let left: Vec<u32> = pids.into_iter().filter(|&p| alive(p)).collect();
    eprintln!("   killing {left:?}");
    signal(&left, "KILL");
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slurm_conf_names_the_node_and_keeps_every_path_in_the_folder() {
        let layout = Layout {
            dir: PathBuf::from("/x/target/slurm"),
        };
        let node = Node {
            name: "box".to_owned(),
            cpus: 2,
            memory_mib: 1000,
            ctld_port: 40001,
            slurmd_port: 40002,
        };
        let conf = slurm_conf(&layout, &node);
        for line in [
            "SlurmctldHost=box(127.0.0.1)",
            "NodeName=box NodeAddr=127.0.0.1 CPUs=2 RealMemory=1000 State=UNKNOWN",
            "SlurmctldPort=40001",
            "SlurmdPort=40002",
            "AuthInfo=socket=/x/target/slurm/munge/munge.socket",
            "SelectTypeParameters=CR_CPU",
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
        ] {
            assert!(conf.lines().any(|l| l == line), "no `{line}` in\n{conf}");
        }
        for line in conf
            .lines()
            .filter(|l| l.contains('/') && !l.starts_with('#'))
        {
            let (_, value) = line.split_once('=').unwrap();
            let path = value.trim_start_matches("socket=");
            assert!(
                !path.starts_with('/')
                    || path.starts_with("/x/target/slurm/")
                    || path == "/bin/true",
                "{line}"
            );
        }
    }

    #[test]
    fn this_process_is_alive_and_a_missing_one_is_not() {
        assert!(alive(std::process::id()));
        assert!(!alive(u32::MAX));
    }
}
