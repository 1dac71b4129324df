//! `[calendering]`: the compression degrees and the plate speed.

use super::checker::Checker;
use super::fmt_num;
use crate::case::schema::Case;

/// `[calendering]`: degrees (non-empty, in range, ascending), then the plate speed.
pub(super) fn check_calendering(c: &mut Checker, case: &Case) {
    let degrees = &case.calendering.degrees_pct;
    if degrees.is_empty() {
        c.error(
            "calendering.degrees_pct",
            "[]",
            "needs at least one degree (e.g. [0, 10, 20, 30])",
        );
    }
    for (i, d) in degrees.iter().enumerate() {
        if !d.is_finite() || *d < 0.0 || *d >= 100.0 {
            c.error(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "must be in [0, 100) % of the settled bed height",
            );
        } else if *d > 80.0 {
            c.warn(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "compression beyond 80 % is far outside calendering practice (seed: up to 30 %)",
            );
        }
        if i > 0 && *d <= degrees[i - 1] {
            c.error(
                &format!("calendering.degrees_pct[{i}]"),
                fmt_num(*d),
                "degrees must be strictly ascending",
            );
        }
    }
    c.positive(
        "calendering.plate_speed_m_s",
        case.calendering.plate_speed_m_s,
        100.0,
        " m/s",
    );
}
