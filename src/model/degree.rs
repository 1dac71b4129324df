//! The calendering degree as written in paths, item names and decks.
//!
//! One spelling for every place that names a degree (run directory, LIGGGHTS
//! snapshots, PyBaMM scripts and logs, reports), so that a label written by one
//! stage is found again by the others.

/// A degree as it appears in paths and item names: `10` for 10.0, `12.5` for 12.5.
pub fn format_degree(d: f64) -> String {
    if d.fract() == 0.0 && d.abs() < 1e15 {
        format!("{}", d as i64)
    } else {
        format!("{d}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_format_without_trailing_zeros() {
        assert_eq!(format_degree(0.0), "0");
        assert_eq!(format_degree(10.0), "10");
        assert_eq!(format_degree(30.0), "30");
        assert_eq!(format_degree(12.5), "12.5");
    }
}
