//! [`Checker`]: the findings of one validation and the range checks the tables share.

use super::{fmt_num, Finding, Severity};

/// The findings so far, in the order they were found.
#[derive(Default)]
pub(super) struct Checker {
    pub(super) findings: Vec<Finding>,
}

impl Checker {
    fn push(
        &mut self,
        severity: Severity,
        field: &str,
        value: impl ToString,
        message: impl Into<String>,
    ) {
        self.findings.push(Finding {
            severity,
            field: field.to_string(),
            value: value.to_string(),
            message: message.into(),
        });
    }

    pub(super) fn error(&mut self, field: &str, value: impl ToString, message: impl Into<String>) {
        self.push(Severity::Error, field, value, message);
    }

    pub(super) fn warn(&mut self, field: &str, value: impl ToString, message: impl Into<String>) {
        self.push(Severity::Warning, field, value, message);
    }

    /// `lo < v ≤ hi` (or `lo ≤ v` with `inclusive_lo`), finite.
    pub(super) fn range(
        &mut self,
        field: &str,
        v: f64,
        lo: f64,
        hi: f64,
        inclusive_lo: bool,
        unit: &str,
    ) {
        let ok_lo = if inclusive_lo { v >= lo } else { v > lo };
        if !v.is_finite() || !ok_lo || v > hi {
            let open = if inclusive_lo { "[" } else { "(" };
            self.error(
                field,
                fmt_num(v),
                format!("must be in {open}{}, {}]{unit}", fmt_num(lo), fmt_num(hi)),
            );
        }
    }

    pub(super) fn positive(&mut self, field: &str, v: f64, hi: f64, unit: &str) {
        self.range(field, v, 0.0, hi, false, unit);
    }

    /// Whether any finding so far is an error.
    pub(super) fn has_errors(&self) -> bool {
        self.findings.iter().any(|f| f.severity == Severity::Error)
    }
}
