//! Whether a Slurm task's CPUs can fit on a node at all, asked of `sinfo` before the executor
//! submits. Slurm accepts a task of more CPUs than any node of its partition has and keeps it
//! pending for ever (reason `PartitionConfig`, measured on Slurm 22.05), so calsim refuses
//! such a study up front (exit 2) instead of submitting it and cancelling it afterwards.
//!
//! - [`check_cpus_fit`]: the check; it passes when `sinfo` is missing or fails, or the
//!   partition or its nodes are unknown to it: the executor still cancels a task Slurm will
//!   never start ([`super::slurm_queue::NEVER_STARTS`]).
//! - [`parse_sinfo_cpus`]: the most CPUs of a node in a partition, from `sinfo -h -o "%P|%c"`.
//! - [`extra_option`], [`partition`]: what `--slurm-args` and `[slurm]` ask for.

use super::index::{SlurmSettings, StudyDir, StudyIndex};
use crate::engine::tools::which;
use crate::{Error, Result};
use std::process::Command;

/// The value `--slurm-args` gives sbatch's option `--LONG` / `-S` (`--long=V`, `--long V`,
/// `-S V`, `-SV`); the last one wins, as for sbatch, whose command line puts them after the
/// `[slurm]` table's.
pub fn extra_option<'a>(extra: Option<&'a str>, long: &str, short: char) -> Option<&'a str> {
    let words: Vec<&str> = extra?.split_whitespace().collect();
    let (long_flag, long_eq, short_flag) = (
        format!("--{long}"),
        format!("--{long}="),
        format!("-{short}"),
    );
    let mut found = None;
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        if let Some(v) = w.strip_prefix(&long_eq) {
            found = Some(v);
        } else if w == long_flag || w == short_flag {
            if let Some(v) = words.get(i + 1) {
                found = Some(*v);
                i += 1;
            }
        } else if !w.starts_with("--") {
            if let Some(v) = w.strip_prefix(&short_flag).filter(|v| !v.is_empty()) {
                found = Some(v);
            }
        }
        i += 1;
    }
    found
}

/// The partition (or comma-separated partitions) the tasks go to; `None`: the cluster's default.
pub fn partition<'a>(settings: &'a SlurmSettings, extra: Option<&'a str>) -> Option<&'a str> {
    extra_option(extra, "partition", 'p').or(settings.partition.as_deref())
}

/// The most CPUs of a node in `partition` (a comma-separated list: any of them; `None`: the
/// default partition, which sinfo marks with `*`), from lines of `sinfo -h -o "%P|%c"`.
/// `None` when sinfo lists no such partition or prints a count it does not know exactly
/// (`2+`).
pub fn parse_sinfo_cpus(text: &str, partition: Option<&str>) -> Option<u32> {
    let mut most: Option<u32> = None;
    for line in text.lines() {
        let Some((part, cpus)) = line.trim().split_once('|') else {
            continue;
        };
        let name = part.trim_end_matches('*');
        let chosen = match partition {
            Some(list) => list.split(',').any(|p| p.trim() == name),
            None => part.ends_with('*'),
        };
        if chosen {
            let n = cpus.trim().parse::<u32>().ok()?;
            most = Some(most.map_or(n, |m| m.max(n)));
        }
    }
    most
}

/// Refuse (exit 2) a study whose tasks ask for more CPUs than the largest node of their
/// partition has. Passes whenever that cannot be known.
pub fn check_cpus_fit(study: &StudyDir, index: &StudyIndex, extra: Option<&str>) -> Result<()> {
    let (cpus, field) = match extra_option(extra, "cpus-per-task", 'c') {
        Some(v) => match v.parse::<u32>() {
            Ok(n) => (n, format!("--slurm-args --cpus-per-task={v}")),
            // sbatch itself rejects what is not a number.
            Err(_) => return Ok(()),
        },
        None => match index.slurm.cpus_per_task {
            Some(n) => (
                n,
                format!(
                    "{}: slurm.cpus_per_task = {n} (the [slurm] table of {})",
                    study.index().display(),
                    index.source
                ),
            ),
            None => return Ok(()),
        },
    };
    if cpus <= 1 || which("sinfo").is_none() {
        return Ok(());
    }
    let Ok(out) = Command::new("sinfo").args(["-h", "-o", "%P|%c"]).output() else {
        return Ok(());
    };
    if !out.status.success() {
        return Ok(());
    }
    let part = partition(&index.slurm, extra);
    let Some(most) = parse_sinfo_cpus(&String::from_utf8_lossy(&out.stdout), part) else {
        return Ok(());
    };
    if cpus <= most {
        return Ok(());
    }
    let where_ = match part {
        Some(p) => format!("partition {p}"),
        None => "the default partition".into(),
    };
    Err(Error::Usage(format!(
        "{field}, but the largest node of {where_} has {most} CPUs (sinfo): Slurm would accept the tasks and never start them (PartitionConfig). Set it to at most {most}, or choose a partition with larger nodes ([slurm] partition)"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_from_slurm_args() {
        fn c(e: &str) -> Option<&str> {
            extra_option(Some(e), "cpus-per-task", 'c')
        }
        assert_eq!(c("--qos=x --cpus-per-task=4"), Some("4"));
        assert_eq!(c("--cpus-per-task 4 -c 2"), Some("2"), "the last wins");
        assert_eq!(c("-c3 --nice=5"), Some("3"));
        assert_eq!(c("--constraint=avx --comment=x"), None);
        assert_eq!(c("-c"), None, "no value");
        assert_eq!(extra_option(None, "partition", 'p'), None);
        let s = SlurmSettings {
            partition: Some("short".into()),
            ..Default::default()
        };
        assert_eq!(partition(&s, Some("-p long")), Some("long"));
        assert_eq!(partition(&s, Some("--hold")), Some("short"));
    }

    #[test]
    fn largest_node_of_a_partition() {
        let text = "debug*|2\nbig|64\nbig|32\nodd|8+\n";
        assert_eq!(parse_sinfo_cpus(text, None), Some(2), "the default");
        assert_eq!(parse_sinfo_cpus(text, Some("big")), Some(64));
        assert_eq!(parse_sinfo_cpus(text, Some("debug,big")), Some(64));
        assert_eq!(parse_sinfo_cpus(text, Some("debug")), Some(2));
        assert_eq!(parse_sinfo_cpus(text, Some("nope")), None);
        assert_eq!(parse_sinfo_cpus(text, Some("odd")), None, "not exact");
        assert_eq!(parse_sinfo_cpus("", None), None);
    }
}
