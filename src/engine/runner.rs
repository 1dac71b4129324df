//! Running one external command: the only place calsim starts another program.
//!
//! [`run`] starts the program in its own process group, in a working
//! directory with extra environment, streams its stdout and stderr line by
//! line into a log file (and to a caller's callback, for progress parsing),
//! and waits for it under a timeout. On timeout, Ctrl-C or SIGTERM (recorded by
//! [`super::interrupt`]) the whole group gets SIGTERM, then SIGKILL after a grace period.
//! A non-zero exit becomes [`Error::Solver`] quoting the last [`TAIL_LINES`] lines of the
//! log and its path. The child also gets `PR_SET_PDEATHSIG` (SIGTERM, which an MPI launcher
//! forwards to its ranks) so a `kill -9` of calsim does not leave a solver running.
//!
//! It is blocking for the caller; inside it uses a small tokio runtime so the
//! two output pipes, the timeout and the interrupt are awaited together.

use crate::{Error, Result};
use std::collections::VecDeque;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};
use tokio::io::{AsyncBufReadExt, BufReader};

/// Lines of the log quoted in a failure message.
pub const TAIL_LINES: usize = 20;

/// Time between SIGTERM and SIGKILL when stopping a process group.
pub const KILL_GRACE: Duration = Duration::from_secs(3);

/// One external command to run.
#[derive(Debug, Clone)]
pub struct ExternalCommand {
    pub program: PathBuf,
    pub args: Vec<String>,
    /// Extra environment on top of calsim's own.
    pub env: Vec<(String, String)>,
    pub cwd: PathBuf,
    /// Log file receiving stdout and stderr (created with its parent directories).
    pub log: PathBuf,
    /// Kill the command after this long.
    pub timeout: Option<Duration>,
}

impl ExternalCommand {
    /// A command with no extra environment and no timeout.
    pub fn new(
        program: impl Into<PathBuf>,
        cwd: impl Into<PathBuf>,
        log: impl Into<PathBuf>,
    ) -> Self {
        ExternalCommand {
            program: program.into(),
            args: Vec::new(),
            env: Vec::new(),
            cwd: cwd.into(),
            log: log.into(),
            timeout: None,
        }
    }

    /// Append arguments.
    pub fn args<I, S>(mut self, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        self.args.extend(args.into_iter().map(Into::into));
        self
    }

    /// Add environment variables.
    pub fn envs(mut self, env: impl IntoIterator<Item = (String, String)>) -> Self {
        self.env.extend(env);
        self
    }

    /// Set the timeout.
    pub fn timeout(mut self, t: Duration) -> Self {
        self.timeout = Some(t);
        self
    }

    /// The command line as a user would type it (for messages and manifests).
    pub fn display(&self) -> String {
        let mut s = self.program.display().to_string();
        for a in &self.args {
            s.push(' ');
            if a.contains(' ') {
                s.push_str(&format!("'{a}'"));
            } else {
                s.push_str(a);
            }
        }
        s
    }
}

/// What a finished command did.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub wall_s: f64,
    pub log: PathBuf,
    /// The last lines of output (at most [`TAIL_LINES`]).
    pub tail: Vec<String>,
}

/// Run `cmd` to completion. `on_line` sees every output line (stdout and stderr).
pub fn run(cmd: &ExternalCommand, on_line: &mut (dyn FnMut(&str) + Send)) -> Result<RunOutcome> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| Error::stage("runner", format!("cannot start the async runtime: {e}")))?;
    rt.block_on(run_async(cmd, on_line))
}

enum Ending {
    Exited(std::process::ExitStatus),
    TimedOut,
    Interrupted,
}

async fn run_async(
    cmd: &ExternalCommand,
    on_line: &mut (dyn FnMut(&str) + Send),
) -> Result<RunOutcome> {
    if let Some(parent) = cmd.log.parent() {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    let mut log = std::fs::File::create(&cmd.log).map_err(|e| Error::io(&cmd.log, e))?;
    writeln!(
        log,
        "# calsim: {}\n# cwd: {}",
        cmd.display(),
        cmd.cwd.display()
    )
    .map_err(|e| Error::io(&cmd.log, e))?;

    let mut command = tokio::process::Command::new(&cmd.program);
    command
        .args(&cmd.args)
        .current_dir(&cmd.cwd)
        .envs(cmd.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0)
        .kill_on_drop(true);
    // SAFETY: prctl is async-signal-safe; it only asks the kernel to kill the
    // child when calsim dies, and touches no memory of the parent.
    unsafe {
        command.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    // From here a signal stops this command rather than calsim (see `interrupt`).
    let _external = super::interrupt::ExternalGuard::new();
    if super::interrupt::requested().is_some() {
        return Err(Error::Interrupted);
    }
    let start = Instant::now();
    let mut child = command.spawn().map_err(|e| Error::Solver {
        command: cmd.display(),
        status: format!("could not start: {e}"),
        log: cmd.log.clone(),
        tail: String::new(),
    })?;
    let pgid = child.id().map(|p| p as i32);

    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<String>();
    if let Some(out) = child.stdout.take() {
        let tx = tx.clone();
        tokio::spawn(async move {
            let mut lines = BufReader::new(out).lines();
            while let Ok(Some(l)) = lines.next_line().await {
                let _ = tx.send(l);
            }
        });
    }
    if let Some(err) = child.stderr.take() {
        let tx = tx.clone();
        tokio::spawn(async move {
            let mut lines = BufReader::new(err).lines();
            while let Ok(Some(l)) = lines.next_line().await {
                let _ = tx.send(l);
            }
        });
    }
    drop(tx);

    let mut tail: VecDeque<String> = VecDeque::with_capacity(TAIL_LINES + 1);
    let mut handle_line = |line: String, log: &mut std::fs::File| {
        let _ = writeln!(log, "{line}");
        on_line(&line);
        if tail.len() == TAIL_LINES {
            tail.pop_front();
        }
        tail.push_back(line);
    };

    let deadline = cmd.timeout.map(|t| tokio::time::Instant::now() + t);
    let sleep_until_deadline = async {
        match deadline {
            Some(d) => tokio::time::sleep_until(d).await,
            None => std::future::pending::<()>().await,
        }
    };
    tokio::pin!(sleep_until_deadline);
    // The process-wide handler records the signal; a tokio handler would stay installed
    // and swallow every later Ctrl-C of the run.
    let interrupted = async {
        while super::interrupt::requested().is_none() {
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    };
    tokio::pin!(interrupted);

    let mut pipes_open = true;
    let ending = loop {
        tokio::select! {
            line = rx.recv(), if pipes_open => match line {
                Some(l) => handle_line(l, &mut log),
                None => pipes_open = false,
            },
            status = child.wait() => {
                let status = status.map_err(|e| Error::io(&cmd.program, e))?;
                break Ending::Exited(status);
            }
            _ = &mut sleep_until_deadline => break Ending::TimedOut,
            _ = &mut interrupted => break Ending::Interrupted,
        }
    };
    if !matches!(ending, Ending::Exited(_)) {
        if let Some(pg) = pgid {
            stop_group(pg, &mut child).await;
        }
    }
    // Drain what the pipes still hold (bounded: the group is gone or exited).
    while let Ok(Some(l)) = tokio::time::timeout(Duration::from_millis(500), rx.recv()).await {
        handle_line(l, &mut log);
    }
    let wall_s = start.elapsed().as_secs_f64();
    let _ = log.flush();
    let tail: Vec<String> = tail.into_iter().collect();
    let fail = |status: String| Error::Solver {
        command: cmd.display(),
        status,
        log: cmd.log.clone(),
        tail: tail.join("\n"),
    };
    match ending {
        Ending::Exited(s) if s.success() => Ok(RunOutcome {
            wall_s,
            log: cmd.log.clone(),
            tail,
        }),
        Ending::Exited(s) => Err(fail(match s.code() {
            Some(c) => format!("exit code {c}"),
            None => format!(
                "killed by signal {}",
                std::os::unix::process::ExitStatusExt::signal(&s).unwrap_or(0)
            ),
        })),
        Ending::TimedOut => Err(fail(format!(
            "timed out after {:.0} s and was stopped",
            cmd.timeout.map(|t| t.as_secs_f64()).unwrap_or(0.0)
        ))),
        Ending::Interrupted => Err(Error::Interrupted),
    }
}

/// SIGTERM the process group, wait up to [`KILL_GRACE`], then SIGKILL it.
async fn stop_group(pgid: i32, child: &mut tokio::process::Child) {
    // SAFETY: killpg only sends a signal to the group calsim created for the child.
    unsafe {
        libc::killpg(pgid, libc::SIGTERM);
    }
    if tokio::time::timeout(KILL_GRACE, child.wait())
        .await
        .is_err()
    {
        unsafe {
            libc::killpg(pgid, libc::SIGKILL);
        }
        let _ = child.wait().await;
    }
    // Grandchildren may outlive the leader: make sure the group is gone.
    unsafe {
        libc::killpg(pgid, libc::SIGKILL);
    }
}

/// The path of the log for `stage` and `item` in a run directory's `logs/`.
pub fn log_path(run_dir: &Path, stage: &str, item: &str) -> PathBuf {
    let item = item.replace(['/', ' '], "-");
    if item.is_empty() {
        run_dir.join("logs").join(format!("{stage}.log"))
    } else {
        run_dir.join("logs").join(format!("{stage}-{item}.log"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str, dir: &Path) -> ExternalCommand {
        ExternalCommand::new("/bin/sh", dir, dir.join("logs/test.log")).args(["-c", script])
    }

    #[test]
    fn success_streams_lines_to_log_and_callback() {
        let d = tempfile::tempdir().unwrap();
        let mut seen = Vec::new();
        let out = run(
            &sh("echo one; echo two 1>&2; echo three", d.path()),
            &mut |l| seen.push(l.to_string()),
        )
        .unwrap();
        assert_eq!(seen.len(), 3);
        let log = std::fs::read_to_string(&out.log).unwrap();
        assert!(log.contains("one") && log.contains("two") && log.contains("three"));
    }

    #[test]
    fn failure_quotes_the_log_tail() {
        let d = tempfile::tempdir().unwrap();
        let script = "for i in $(seq 1 30); do echo line$i; done; exit 7";
        let err = run(&sh(script, d.path()), &mut |_| {}).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("exit code 7"), "{msg}");
        assert!(msg.contains("line30") && msg.contains("line11"), "{msg}");
        assert!(!msg.contains("line10\n"), "only the last 20 lines: {msg}");
        assert!(msg.contains("test.log"), "{msg}");
        assert_eq!(err.exit_code(), 1);
    }

    #[test]
    fn timeout_kills_the_whole_group() {
        let d = tempfile::tempdir().unwrap();
        let pidfile = d.path().join("grandchild.pid");
        // The shell starts a grandchild sleeper in the same group and records its pid.
        let script = format!("sleep 60 & echo $! > {}; wait", pidfile.display());
        let start = Instant::now();
        let err = run(
            &sh(&script, d.path()).timeout(Duration::from_millis(500)),
            &mut |_| {},
        )
        .unwrap_err();
        assert!(err.to_string().contains("timed out"), "{err}");
        assert!(start.elapsed() < Duration::from_secs(10));
        let pid: i32 = std::fs::read_to_string(&pidfile)
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        // Give the kernel a moment to reap, then the grandchild must be gone.
        std::thread::sleep(Duration::from_millis(200));
        let alive = unsafe { libc::kill(pid, 0) } == 0
            && std::fs::read_to_string(format!("/proc/{pid}/stat"))
                .map(|s| !s.contains(") Z "))
                .unwrap_or(false);
        assert!(!alive, "grandchild {pid} survived the timeout");
    }

    #[test]
    fn missing_program_is_a_solver_error() {
        let d = tempfile::tempdir().unwrap();
        let cmd = ExternalCommand::new("/nonexistent/solver", d.path(), d.path().join("l.log"));
        let err = run(&cmd, &mut |_| {}).unwrap_err();
        assert!(err.to_string().contains("could not start"), "{err}");
    }
}
