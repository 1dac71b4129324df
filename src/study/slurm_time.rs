//! Slurm's time strings: a task's `--time` (`[slurm] time`, `--slurm-args --time`) and a
//! partition's limit as `sinfo -o %l` prints it.
//!
//! - [`SlurmTime`]: a time in seconds, no limit, or not set (`n/a`); whether a request
//!   exceeds a limit ([`SlurmTime::exceeds`]); shown as sinfo shows it.
//! - [`parse_slurm_time`]: the forms Slurm's `time_str2secs` (src/common/parse_time.c at
//!   slurm-22-05-8-1) reads — `MM`, `MM:SS`, `HH:MM:SS`, `D-HH`, `D-HH:MM`, `D-HH:MM:SS`,
//!   `infinite` / `unlimited` / `-1` — and sinfo's `n/a`.
//! - [`TIME_FORMS`]: those forms, for messages.

/// A Slurm time limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlurmTime {
    /// Whole seconds.
    Seconds(u64),
    /// `infinite`, `unlimited` or `-1`: no limit.
    Infinite,
    /// sinfo's `n/a`: the partition has none set (not a value a job may ask for).
    NotSet,
}

impl SlurmTime {
    /// Whether a task asking for `self` exceeds a partition limit of `limit` (`None`: cannot
    /// be told, e.g. the limit is not set).
    pub fn exceeds(self, limit: SlurmTime) -> Option<bool> {
        match (self, limit) {
            (SlurmTime::NotSet, _) | (_, SlurmTime::NotSet) => None,
            (_, SlurmTime::Infinite) => Some(false),
            (SlurmTime::Infinite, SlurmTime::Seconds(_)) => Some(true),
            // Slurm keeps limits in whole minutes and rounds a request's seconds up
            // (time_str2mins), so 10:30 asks for 11 minutes.
            (SlurmTime::Seconds(a), SlurmTime::Seconds(b)) => Some(a.div_ceil(60) > b.div_ceil(60)),
        }
    }
}

/// As sinfo prints a limit: `HH:MM:SS`, `D-HH:MM:SS`, `infinite`, `n/a`.
impl std::fmt::Display for SlurmTime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            SlurmTime::Seconds(s) => {
                let (d, h, m, s) = (s / 86_400, s / 3600 % 24, s / 60 % 60, s % 60);
                if d > 0 {
                    write!(f, "{d}-{h:02}:{m:02}:{s:02}")
                } else {
                    write!(f, "{h:02}:{m:02}:{s:02}")
                }
            }
            SlurmTime::Infinite => f.write_str("infinite"),
            SlurmTime::NotSet => f.write_str("n/a"),
        }
    }
}

/// The forms [`parse_slurm_time`] accepts, as the fix of a message names them.
pub const TIME_FORMS: &str =
    "MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (e.g. \"02:00:00\", \"1-12\"), or \"infinite\"";

/// A Slurm time string; `None` when Slurm would not read it either. Like Slurm, the fields
/// are not range-checked (`90` is 90 minutes, `1:75` one minute and 75 seconds).
pub fn parse_slurm_time(text: &str) -> Option<SlurmTime> {
    let s = text.trim();
    if ["infinite", "unlimited", "-1"]
        .iter()
        .any(|w| s.eq_ignore_ascii_case(w))
    {
        return Some(SlurmTime::Infinite);
    }
    if s.eq_ignore_ascii_case("n/a") {
        return Some(SlurmTime::NotSet);
    }
    let (days, rest) = match s.split_once('-') {
        Some((d, r)) => (Some(number(d)?), r),
        None => (None, s),
    };
    let parts = rest.split(':').map(number).collect::<Option<Vec<u64>>>()?;
    let (d, h, m, sec) = match (days, parts.as_slice()) {
        (None, [m]) => (0, 0, *m, 0),
        (None, [m, s]) => (0, 0, *m, *s),
        (None, [h, m, s]) => (0, *h, *m, *s),
        (Some(d), [h]) => (d, *h, 0, 0),
        (Some(d), [h, m]) => (d, *h, *m, 0),
        (Some(d), [h, m, s]) => (d, *h, *m, *s),
        _ => return None,
    };
    let secs = d
        .checked_mul(86_400)?
        .checked_add(h.checked_mul(3600)?)?
        .checked_add(m.checked_mul(60)?)?
        .checked_add(sec)?;
    Some(SlurmTime::Seconds(secs))
}

/// One field: ASCII digits only (no sign, no space, not empty).
fn number(s: &str) -> Option<u64> {
    if s.is_empty() || !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn secs(s: &str) -> Option<u64> {
        match parse_slurm_time(s) {
            Some(SlurmTime::Seconds(n)) => Some(n),
            _ => None,
        }
    }

    #[test]
    fn each_form_of_slurm_time() {
        assert_eq!(secs("30"), Some(30 * 60), "MM");
        assert_eq!(secs("90"), Some(90 * 60), "minutes are not range-checked");
        assert_eq!(secs("5:30"), Some(5 * 60 + 30), "MM:SS");
        assert_eq!(secs("02:00:00"), Some(2 * 3600), "HH:MM:SS");
        assert_eq!(secs("1:75"), Some(60 + 75));
        assert_eq!(secs("2-12"), Some(2 * 86_400 + 12 * 3600), "D-HH");
        assert_eq!(secs("1-02:03"), Some(86_400 + 2 * 3600 + 3 * 60), "D-HH:MM");
        assert_eq!(
            secs("1-02:03:04"),
            Some(86_400 + 2 * 3600 + 3 * 60 + 4),
            "D-HH:MM:SS"
        );
        assert_eq!(secs(" 0 "), Some(0));
        for inf in ["infinite", "UNLIMITED", "Infinite", "-1"] {
            assert_eq!(parse_slurm_time(inf), Some(SlurmTime::Infinite), "{inf}");
        }
        assert_eq!(parse_slurm_time("n/a"), Some(SlurmTime::NotSet));
    }

    #[test]
    fn bad_slurm_times() {
        for bad in [
            "",
            "2h",
            "1:2:3:4",
            "1-2:3:4:5",
            "-5",
            "1--2",
            "1-",
            "-",
            ":30",
            "30:",
            "1:-2",
            "+5",
            "1.5",
            "1 2",
            "two",
            "1-2-3",
            "99999999999999999999",
            "999999999999999-00",
        ] {
            assert_eq!(parse_slurm_time(bad), None, "{bad:?}");
        }
    }

    #[test]
    fn a_request_against_a_limit() {
        let t = |s: &str| parse_slurm_time(s).unwrap();
        assert_eq!(t("2-00:00:00").exceeds(t("1-00:00:00")), Some(true));
        assert_eq!(t("1-00:00:00").exceeds(t("1-00:00:00")), Some(false));
        assert_eq!(t("23:59:59").exceeds(t("1-00:00:00")), Some(false));
        assert_eq!(
            t("30:30").exceeds(t("30")),
            Some(true),
            "rounded up to 31 minutes"
        );
        assert_eq!(t("29:30").exceeds(t("30")), Some(false));
        assert_eq!(t("infinite").exceeds(t("7-00:00:00")), Some(true));
        assert_eq!(t("infinite").exceeds(t("UNLIMITED")), Some(false));
        assert_eq!(t("100-00").exceeds(t("infinite")), Some(false));
        assert_eq!(t("10").exceeds(t("n/a")), None);
    }

    #[test]
    fn shown_as_sinfo_shows_it() {
        for s in ["1-00:00:00", "00:30:00", "12-03:04:05", "infinite", "n/a"] {
            assert_eq!(parse_slurm_time(s).unwrap().to_string(), s);
        }
        assert_eq!(parse_slurm_time("2-12").unwrap().to_string(), "2-12:00:00");
        assert_eq!(parse_slurm_time("90").unwrap().to_string(), "01:30:00");
    }
}
