//! Whether a Slurm task fits its partition at all, asked of `sinfo` before the executor
//! submits. Slurm accepts a task of more CPUs than any node of its partition has, or of a
//! longer time than the partition's limit, and keeps it pending for ever (reasons
//! `PartitionConfig` and `PartitionTimeLimit`, measured on Slurm 22.05 without
//! `EnforcePartLimits`), so calsim refuses such a study up front (exit 2) instead of
//! submitting it and cancelling it afterwards.
//!
//! - [`check_cpus_fit`], [`check_time_fits`]: the checks; each passes when `sinfo` is missing
//!   or fails, or the partition, its nodes or the times are unknown to it or do not parse:
//!   the executor still cancels a task Slurm will never start
//!   ([`super::slurm_queue::NEVER_STARTS`]).
//! - [`parse_sinfo_cpus`]: the most CPUs of a node in a partition, from `sinfo -h -o "%P|%c"`.
//! - [`parse_sinfo_time_limit`]: the longest time limit of the partitions asked for, from
//!   `sinfo -h -o "%P|%l"` (the time forms are [`super::slurm_time`]'s).
//! - [`extra_option`], [`partition`]: what `--slurm-args` and `[slurm]` ask for.

use super::index::{SlurmSettings, StudyDir, StudyIndex};
use super::slurm_time::{parse_slurm_time, SlurmTime};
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
    for cpus in partition_values(text, partition) {
        let n = cpus.parse::<u32>().ok()?;
        most = Some(most.map_or(n, |m| m.max(n)));
    }
    most
}

/// The longest time limit of `partition` (a comma-separated list: a task may run in any of
/// them; `None`: the default partition), from lines of `sinfo -h -o "%P|%l"`. `None` when
/// sinfo lists no such partition or prints a limit that does not parse.
pub fn parse_sinfo_time_limit(text: &str, partition: Option<&str>) -> Option<SlurmTime> {
    let mut longest: Option<SlurmTime> = None;
    for limit in partition_values(text, partition) {
        let t = parse_slurm_time(limit)?;
        longest = Some(match (longest, t) {
            (Some(SlurmTime::Seconds(a)), SlurmTime::Seconds(b)) => SlurmTime::Seconds(a.max(b)),
            // No limit, or one not set, on any of them: the task is not held by time.
            (Some(SlurmTime::Seconds(_)) | None, other) => other,
            (Some(kept), _) => kept,
        });
    }
    longest
}

/// The value after `|` on each `PARTITION|VALUE` line of sinfo whose partition is chosen:
/// one of the comma-separated `partition`, or the default (marked `*`) when `None`.
fn partition_values<'a>(
    text: &'a str,
    partition: Option<&'a str>,
) -> impl Iterator<Item = &'a str> + 'a {
    text.lines().filter_map(move |line| {
        let (part, value) = line.trim().split_once('|')?;
        let name = part.trim_end_matches('*');
        let chosen = match partition {
            Some(list) => list.split(',').any(|p| p.trim() == name),
            None => part.ends_with('*'),
        };
        chosen.then(|| value.trim())
    })
}

/// The output of `sinfo -h -o FORMAT`; `None` when sinfo is not on PATH or fails.
fn sinfo(format: &str) -> Option<String> {
    which("sinfo")?;
    let out = Command::new("sinfo")
        .args(["-h", "-o", format])
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// "partition P" or "the default partition", for messages.
fn partition_words(part: Option<&str>) -> String {
    match part {
        Some(p) => format!("partition {p}"),
        None => "the default partition".into(),
    }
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
    if cpus <= 1 {
        return Ok(());
    }
    let Some(text) = sinfo("%P|%c") else {
        return Ok(());
    };
    let part = partition(&index.slurm, extra);
    let Some(most) = parse_sinfo_cpus(&text, part) else {
        return Ok(());
    };
    if cpus <= most {
        return Ok(());
    }
    let where_ = partition_words(part);
    Err(Error::Usage(format!(
        "{field}, but the largest node of {where_} has {most} CPUs (sinfo): Slurm would accept the tasks and never start them (PartitionConfig). Set it to at most {most}, or choose a partition with larger nodes ([slurm] partition)"
    )))
}

/// Refuse (exit 2) a study whose tasks ask for a longer time than their partition's limit
/// (`[slurm] time`, or `--time` / `-t` in `--slurm-args`, which sbatch takes last). Passes
/// whenever that cannot be known.
pub fn check_time_fits(study: &StudyDir, index: &StudyIndex, extra: Option<&str>) -> Result<()> {
    check_time_against(study, index, extra, || sinfo("%P|%l"))
}

/// [`check_time_fits`] against the lines `sinfo -h -o "%P|%l"` prints (`None`: no answer),
/// asked only when the tasks ask for a time.
fn check_time_against(
    study: &StudyDir,
    index: &StudyIndex,
    extra: Option<&str>,
    sinfo_lines: impl FnOnce() -> Option<String>,
) -> Result<()> {
    let (asked, field, fix) = match extra_option(extra, "time", 't') {
        Some(v) => (
            v,
            format!("--slurm-args --time={v}"),
            "lower --time in --slurm-args",
        ),
        None => match &index.slurm.time {
            Some(t) => (
                t.as_str(),
                format!(
                    "{}: slurm.time = {t:?} (the [slurm] table of {})",
                    study.index().display(),
                    index.source
                ),
                "lower [slurm] time in the study file and prepare the study again",
            ),
            None => return Ok(()),
        },
    };
    // What does not parse, sbatch itself rejects (and a study file's is refused when loaded).
    let Some(requested) = parse_slurm_time(asked) else {
        return Ok(());
    };
    let part = partition(&index.slurm, extra);
    let Some(limit) = sinfo_lines().and_then(|t| parse_sinfo_time_limit(&t, part)) else {
        return Ok(());
    };
    if requested.exceeds(limit) != Some(true) {
        return Ok(());
    }
    let where_ = partition_words(part);
    Err(Error::Usage(format!(
        "{field}, but {where_} allows at most {limit} (sinfo): Slurm would accept the tasks and never start them (PartitionTimeLimit). Ask for at most {limit} ({fix}), or choose a partition with a longer limit ([slurm] partition)"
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

    #[test]
    fn longest_time_limit_of_a_partition() {
        let text = "debug*|1-00:00:00\nlong|7-00:00:00\nlong|2-00:00:00\nfree|infinite\nunset|n/a\nodd|soon\n";
        let t = |s: &str| parse_slurm_time(s).unwrap();
        assert_eq!(parse_sinfo_time_limit(text, None), Some(t("1-00")));
        assert_eq!(parse_sinfo_time_limit(text, Some("long")), Some(t("7-00")));
        assert_eq!(
            parse_sinfo_time_limit(text, Some("debug,long")),
            Some(t("7-00")),
            "any of them"
        );
        assert_eq!(
            parse_sinfo_time_limit(text, Some("free,debug")),
            Some(SlurmTime::Infinite)
        );
        assert_eq!(
            parse_sinfo_time_limit(text, Some("debug,unset")),
            Some(SlurmTime::NotSet)
        );
        assert_eq!(parse_sinfo_time_limit(text, Some("odd")), None);
        assert_eq!(parse_sinfo_time_limit(text, Some("nope")), None);
        assert_eq!(parse_sinfo_time_limit("", None), None);
    }

    fn study_asking(time: Option<&str>, partition: Option<&str>) -> (StudyDir, StudyIndex) {
        let index = StudyIndex {
            format: super::super::index::FORMAT.into(),
            study_schema: super::super::index::STUDY_SCHEMA,
            name: "s".into(),
            calsim_version: String::new(),
            source: "s.toml".into(),
            members: Vec::new(),
            slurm: SlurmSettings {
                time: time.map(str::to_string),
                partition: partition.map(str::to_string),
                ..Default::default()
            },
        };
        (StudyDir::new("study"), index)
    }

    #[test]
    fn a_time_above_the_partition_limit_is_refused() {
        let sinfo = "debug*|1-00:00:00\nlong|7-00:00:00\nfree|infinite\n";
        let given = |t: &str| {
            let t = t.to_string();
            move || Some(t)
        };
        let (d, i) = study_asking(Some("2-00:00:00"), None);
        let e = check_time_against(&d, &i, None, given(sinfo)).unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let m = e.to_string();
        for part in [
            "slurm.time = \"2-00:00:00\"",
            "s.toml",
            "study.json",
            "the default partition allows at most 1-00:00:00",
            "PartitionTimeLimit",
            "lower [slurm] time",
        ] {
            assert!(m.contains(part), "{part}: {m}");
        }
        // --slurm-args wins over the table, both ways.
        let e = check_time_against(&d, &i, Some("--qos=x -t infinite"), given(sinfo)).unwrap_err();
        assert!(
            e.to_string().contains("--slurm-args --time=infinite")
                && e.to_string().contains("lower --time in --slurm-args"),
            "{e}"
        );
        assert!(check_time_against(&d, &i, Some("--time=23:59:59"), given(sinfo)).is_ok());
        // Within the limit, another partition's, or not to be known: passes.
        let (d, i) = study_asking(Some("1-00:00:00"), None);
        assert!(check_time_against(&d, &i, None, given(sinfo)).is_ok());
        let (d, i) = study_asking(Some("2-00:00:00"), Some("long"));
        assert!(check_time_against(&d, &i, None, given(sinfo)).is_ok());
        let e = check_time_against(&d, &i, Some("-p debug"), given(sinfo)).unwrap_err();
        assert!(e.to_string().contains("partition debug allows"), "{e}");
        let (d, i) = study_asking(Some("100-00"), Some("free"));
        assert!(check_time_against(&d, &i, None, given(sinfo)).is_ok());
        let (d, i) = study_asking(Some("2-00:00:00"), Some("nope"));
        assert!(check_time_against(&d, &i, None, given(sinfo)).is_ok());
        let (d, i) = study_asking(Some("2-00:00:00"), None);
        assert!(
            check_time_against(&d, &i, None, || None).is_ok(),
            "no sinfo"
        );
        assert!(check_time_against(&d, &i, None, given("debug*|soon\n")).is_ok());
        let (d, i) = study_asking(Some("two days"), None);
        assert!(check_time_against(&d, &i, None, given(sinfo)).is_ok());
        let (d, i) = study_asking(None, None);
        let not_asked = || -> Option<String> { unreachable!("no time asked: sinfo is not run") };
        assert!(check_time_against(&d, &i, None, not_asked).is_ok());
    }
}
