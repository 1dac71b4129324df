//! One `calsim run` (or `calsim prepare`) per run directory at a time.
//!
//! The lock is a file `RUNDIR/.calsim.lock` holding the owner's pid and host. It comes into
//! being whole: the owner writes a temp file beside it and hard-links it to the lock name,
//! which fails when the name exists (no overwrite, atomic on local file systems and NFS), so
//! two runs started at the same instant cannot both take it and none reads a half-written
//! lock. A lock whose process no longer exists (calsim was killed) is stale: it is moved
//! aside with an atomic rename, which only one taker wins, and taken over, so an interrupted
//! run resumes on the next call. A process that exists but belongs to another user (`kill`
//! says EPERM) is alive; a lock from another host cannot be checked and counts as held.

use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Held while a run works in a directory; released on drop.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

/// Whether `pid` names a process on this host: `kill(pid, 0)` succeeds, or fails only with
/// EPERM (it exists but is another user's).
pub(crate) fn process_alive(pid: i32) -> bool {
    if pid <= 0 {
        return false;
    }
    // SAFETY: signal 0 only checks for existence and permission.
    if unsafe { libc::kill(pid, 0) } == 0 {
        return true;
    }
    std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// This host's name (empty when unknown).
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_default()
}

/// Who holds a lock, as its file says: `pid host`.
#[derive(Debug, Clone, PartialEq)]
struct Holder {
    pid: i32,
    host: String,
}

impl Holder {
    fn parse(text: &str) -> Option<Holder> {
        let mut words = text.split_whitespace();
        let pid = words.next()?.parse().ok()?;
        Some(Holder {
            pid,
            host: words.next().unwrap_or("").to_string(),
        })
    }

    /// Held unless the holder is provably gone: a pid of this host that no longer exists.
    /// A file that names no pid can only be a lock from an older calsim (this one writes
    /// the lock whole), so it is stale.
    fn is_alive(holder: &Option<Holder>) -> bool {
        match holder {
            None => false,
            Some(h) if !h.host.is_empty() && h.host != host_name() => true,
            Some(h) => process_alive(h.pid),
        }
    }
}

fn read_holder(path: &Path) -> Option<Holder> {
    Holder::parse(&std::fs::read_to_string(path).ok()?)
}

impl RunLock {
    /// Take the lock at `path` or say who holds it (exit 2).
    pub fn acquire(path: &Path) -> Result<RunLock> {
        let me = std::process::id() as i32;
        let tmp = sibling(path, &format!("tmp-{me}"));
        {
            let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
            writeln!(f, "{me} {}", host_name())
                .and_then(|_| f.sync_all())
                .map_err(|e| Error::io(&tmp, e))?;
        }
        let result = Self::link_or_take_over(path, &tmp, me);
        let _ = std::fs::remove_file(&tmp);
        result
    }

    fn link_or_take_over(path: &Path, tmp: &Path, me: i32) -> Result<RunLock> {
        for _ in 0..4 {
            match std::fs::hard_link(tmp, path) {
                Ok(()) => {
                    return Ok(RunLock {
                        path: path.to_path_buf(),
                    })
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(Error::io(path, e)),
            }
            let holder = read_holder(path);
            if Holder::is_alive(&holder) && holder.as_ref().map(|h| h.pid) != Some(me) {
                return Err(locked(path, holder.as_ref()));
            }
            // Stale. Move it aside under a name of our own: of several takers only one
            // rename succeeds, and the winner checks that what it moved is still stale
            // (another taker may have put a fresh lock there since we read it).
            let aside = sibling(path, &format!("stale-{me}"));
            if std::fs::rename(path, &aside).is_ok() {
                let moved = read_holder(&aside);
                if Holder::is_alive(&moved) && moved.as_ref().map(|h| h.pid) != Some(me) {
                    // A live lock: put it back (no overwrite) and say who holds it.
                    let _ = std::fs::hard_link(&aside, path);
                    let _ = std::fs::remove_file(&aside);
                    return Err(locked(path, moved.as_ref()));
                }
                let _ = std::fs::remove_file(&aside);
            }
        }
        Err(Error::Locked(format!(
            "cannot take the lock {}: other calsim processes keep taking it; try again",
            path.display()
        )))
    }

    /// Whether a live process holds the lock at `path` (`Some(message)`) — for commands such
    /// as `prepare --force` that must not change a directory under a running run.
    pub fn held_by_other(path: &Path) -> Option<Error> {
        let holder = read_holder(path)?;
        let alive = Holder::is_alive(&Some(holder.clone()));
        (alive && holder.pid != std::process::id() as i32).then(|| locked(path, Some(&holder)))
    }
}

/// `RUNDIR/.calsim.lock` → `RUNDIR/.calsim.lock.<tag>`.
fn sibling(path: &Path, tag: &str) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{tag}"));
    path.with_file_name(name)
}

fn locked(path: &Path, holder: Option<&Holder>) -> Error {
    let who = match holder {
        Some(h) if !h.host.is_empty() && h.host != host_name() => {
            format!("pid {} on host {}", h.pid, h.host)
        }
        Some(h) => format!("pid {}", h.pid),
        None => "unknown pid".to_string(),
    };
    Error::Locked(format!(
        "{} is in use by another calsim ({who}); wait for it to finish, or stop it first (if that process is gone for good, delete {})",
        path.parent().unwrap_or(path).display(),
        path.display()
    ))
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pid that exists and is not this process: the parent (the test harness or shell).
    fn other_live_pid() -> i32 {
        // SAFETY: getppid has no preconditions.
        unsafe { libc::getppid() }
    }

    #[test]
    fn second_lock_is_refused_and_released_on_drop() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(".calsim.lock");
        let a = RunLock::acquire(&p).unwrap();
        let held = std::fs::read_to_string(&p).unwrap();
        assert_eq!(
            Holder::parse(&held).map(|h| h.pid),
            Some(std::process::id() as i32)
        );
        drop(a);
        assert!(!p.exists());
        let pid = other_live_pid();
        std::fs::write(&p, format!("{pid} {}\n", host_name())).unwrap();
        let err = RunLock::acquire(&p).unwrap_err();
        assert!(
            err.to_string()
                .contains(&format!("in use by another calsim (pid {pid})")),
            "{err}"
        );
        assert_eq!(err.exit_code(), 2);
        assert!(RunLock::held_by_other(&p).is_some());
        std::fs::remove_file(&p).unwrap();
        let b = RunLock::acquire(&p).unwrap();
        drop(b);
        assert!(!p.exists());
        // No temp or aside files are left behind.
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_process_of_another_user_holds_its_lock() {
        // pid 1 exists on every Linux system; as a normal user kill(1, 0) says EPERM.
        assert!(process_alive(1));
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(".calsim.lock");
        std::fs::write(&p, "1\n").unwrap();
        assert!(RunLock::acquire(&p).is_err());
    }

    #[test]
    fn stale_and_empty_locks_are_taken_over() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(".calsim.lock");
        // A pid far above pid_max cannot be alive; an empty file names no holder.
        for stale in ["2147483000\n", ""] {
            std::fs::write(&p, stale).unwrap();
            let l = RunLock::acquire(&p).unwrap();
            let held = std::fs::read_to_string(&p).unwrap();
            assert_eq!(
                Holder::parse(&held).map(|h| h.pid),
                Some(std::process::id() as i32)
            );
            drop(l);
        }
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_lock_from_another_host_counts_as_held() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(".calsim.lock");
        std::fs::write(&p, "2147483000 some-other-node\n").unwrap();
        let err = RunLock::acquire(&p).unwrap_err().to_string();
        assert!(err.contains("on host some-other-node"), "{err}");
    }
}
