//! The case name, which names the run directory.

use super::checker::Checker;
use crate::case::schema::Case;

/// Is `name` safe as a run-directory name (no path separators, no `..`)?
pub fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

/// `name`: safe as a run-directory name.
pub(super) fn check_name(c: &mut Checker, case: &Case) {
    if !valid_name(&case.name) {
        c.error(
            "name",
            format!("{:?}", case.name),
            "must be 1–100 characters of letters, digits, '-', '_' or '.', not starting with '.' (it names the run directory)",
        );
    }
}
