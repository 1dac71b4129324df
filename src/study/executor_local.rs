//! The local executor: every member of a study directory through `calsim run`'s
//! stage loop on this machine, independent members concurrently.
//!
//! Up to `jobs` members run at once (never more than there are members); each
//! runs inside its own rayon pool with its share of the cores, so the machine
//! is not oversubscribed. A member starts only when its estimated flow memory
//! (`study.json`, from the case's bed and voxel size) fits beside the members
//! already running, within 90 % of the memory available when the run starts; a
//! member that alone exceeds it runs alone. One member failing does not stop
//! the others; the run ends with an error naming every failed member.

use super::index::{Member, StudyDir, StudyIndex};
use crate::workflow::lock::RunLock;
use crate::workflow::run::{run, RunOptions, RunReport};
use crate::{Error, Result};
use std::sync::{Condvar, Mutex};

/// What one member's run gave.
#[derive(Debug)]
pub struct MemberOutcome {
    pub member: Member,
    pub result: Result<RunReport>,
}

/// Available memory (`MemAvailable` of `/proc/meminfo`), bytes.
pub fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// How many members run at once, and how many items (`--jobs`) each runs at once.
pub fn concurrency(jobs: usize, members: usize) -> (usize, usize) {
    let at_once = jobs.clamp(1, members.max(1));
    (at_once, (jobs / at_once).max(1))
}

/// Memory accounting shared by the workers.
struct Budget {
    /// Bytes reserved by running members, and how many run.
    state: Mutex<(f64, usize)>,
    freed: Condvar,
    limit: f64,
}

impl Budget {
    /// Wait until `need` bytes fit (or nothing else runs), then reserve them.
    fn reserve(&self, need: f64) {
        let Ok(mut s) = self.state.lock() else { return };
        while s.1 > 0 && s.0 + need > self.limit {
            s = match self.freed.wait(s) {
                Ok(s) => s,
                Err(_) => return,
            };
        }
        s.0 += need;
        s.1 += 1;
    }

    fn release(&self, need: f64) {
        if let Ok(mut s) = self.state.lock() {
            s.0 -= need;
            s.1 -= 1;
        }
        self.freed.notify_all();
    }
}

/// Run every member of `study` (see the module doc). `jobs` is the study's
/// `--jobs`: members at once times items per member.
pub fn run_local(
    study: &StudyDir,
    index: &StudyIndex,
    opts: &RunOptions,
    jobs: usize,
    on_done: &(dyn Fn(&MemberOutcome) + Sync),
) -> Result<Vec<MemberOutcome>> {
    let _lock = RunLock::acquire(&study.lock())?;
    let members = &index.members;
    let (at_once, item_jobs) = concurrency(jobs, members.len());
    let cores = rayon::current_num_threads().max(1);
    let threads = (cores / at_once).max(1);
    let member_opts = RunOptions {
        jobs: item_jobs,
        // Several progress bars at once would interleave: one line per member instead.
        quiet: opts.quiet || at_once > 1,
        ..opts.clone()
    };
    let budget = Budget {
        state: Mutex::new((0.0, 0)),
        freed: Condvar::new(),
        limit: 0.9 * available_memory_bytes().unwrap_or(f64::INFINITY),
    };
    let next = Mutex::new(0usize);
    let outcomes: Mutex<Vec<Option<MemberOutcome>>> =
        Mutex::new((0..members.len()).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..at_once {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                loop {
                    // Members start in index order; the lock keeps the memory wait in that order.
                    let (i, need) = {
                        let Ok(mut n) = next.lock() else { break };
                        if *n >= members.len() {
                            break;
                        }
                        let i = *n;
                        *n += 1;
                        let need = members[i].flow_memory_bytes.unwrap_or(0.0) * item_jobs as f64;
                        budget.reserve(need);
                        (i, need)
                    };
                    let rd = study.member(&members[i]);
                    let result = match &pool {
                        Ok(p) => p.install(|| run(&rd, &member_opts)),
                        Err(_) => run(&rd, &member_opts),
                    };
                    budget.release(need);
                    let outcome = MemberOutcome {
                        member: members[i].clone(),
                        result,
                    };
                    on_done(&outcome);
                    if let Ok(mut v) = outcomes.lock() {
                        v[i] = Some(outcome);
                    }
                }
            });
        }
    });
    let outcomes: Vec<MemberOutcome> = outcomes
        .into_inner()
        .map_err(|_| Error::stage("run", "a study worker panicked"))?
        .into_iter()
        .flatten()
        .collect();
    Ok(outcomes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jobs_split_between_members_and_items() {
        assert_eq!(concurrency(2, 4), (2, 1));
        assert_eq!(concurrency(4, 1), (1, 4));
        assert_eq!(concurrency(1, 3), (1, 1));
        assert_eq!(concurrency(6, 4), (4, 1));
    }

    #[test]
    fn memory_waits_for_running_members() {
        let b = Budget {
            state: Mutex::new((0.0, 0)),
            freed: Condvar::new(),
            limit: 10.0,
        };
        b.reserve(8.0);
        std::thread::scope(|s| {
            let h = s.spawn(|| {
                b.reserve(5.0); // waits until the first releases
                b.state.lock().unwrap().0
            });
            std::thread::sleep(std::time::Duration::from_millis(50));
            assert_eq!(b.state.lock().unwrap().1, 1, "the second must wait");
            b.release(8.0);
            assert_eq!(h.join().unwrap(), 5.0);
        });
        // A member larger than the whole budget still runs when nothing else does.
        b.release(5.0);
        b.reserve(50.0);
        assert_eq!(b.state.lock().unwrap().1, 1);
    }
}
