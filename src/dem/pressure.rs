//! The top-plate pressure at a calendering degree, one definition for both DEM engines.
//!
//! The instantaneous plate force of a small bed jumps by ±5–10 % from step to step
//! (force chains form and break), so the pressure reported at a degree is the mean of
//! the top-plate pressure history over the strain window `[s − w, s]` ending at the
//! snapshot strain `s = degree / 100`, with `w` = [`DEGREE_PRESSURE_WINDOW`] (1 %
//! strain, the width of a ±0.5 % window). The window ends at the snapshot because the
//! packing is the state at `s` and the last degree has no travel after it. The native
//! engine ([`super::calender`]) and the LIGGGHTS engine
//! (`engine::liggghts::collect`) both set `Packing::top_pressure_pa` with
//! [`degree_pressure`]; `docs/dem.md` states the same.

/// Width of the strain window (fraction of the settled bed height) that the pressure
/// at a degree is averaged over.
pub const DEGREE_PRESSURE_WINDOW: f64 = 0.01;

/// Mean pressure of the `(strain, pressure_pa)` samples with strain in
/// `(s − w, s]`, `s = degree_pct / 100`, `w` = [`DEGREE_PRESSURE_WINDOW`]; `None` when
/// no sample lies in the window (degree 0: the plate has not moved yet).
pub fn degree_pressure(
    samples: impl IntoIterator<Item = (f64, f64)>,
    degree_pct: f64,
) -> Option<f64> {
    let s = degree_pct / 100.0;
    // Strain is computed from plate positions: allow for round-off at the end point.
    let hi = s + 1e-9;
    let lo = s - DEGREE_PRESSURE_WINDOW;
    let (sum, n) = samples
        .into_iter()
        .filter(|(e, _)| *e > lo && *e <= hi)
        .fold((0.0, 0usize), |(a, n), (_, p)| (a + p, n + 1));
    (n > 0).then(|| sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear ramp p = 1e9·strain sampled every 0.1 % strain: the window (0.29, 0.30]
    /// holds 0.291 … 0.300, mean 0.2955 → 2.955e8 Pa.
    #[test]
    fn mean_over_the_window_ending_at_the_snapshot() {
        let h: Vec<(f64, f64)> = (1..=300)
            .map(|i| (i as f64 * 1e-3, i as f64 * 1e6))
            .collect();
        let p = degree_pressure(h.iter().copied(), 30.0).unwrap();
        assert!((p / 2.955e8 - 1.0).abs() < 1e-12, "{p}");
        // Samples past the snapshot strain are not used.
        let p10 = degree_pressure(h.iter().copied(), 10.0).unwrap();
        assert!((p10 / 0.955e8 - 1.0).abs() < 1e-12, "{p10}");
        assert_eq!(degree_pressure(h.iter().copied(), 0.0), None);
    }
}
