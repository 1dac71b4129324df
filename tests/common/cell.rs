//! The cell-model comparisons shared by the native-vs-PyBaMM tests and the cell bench.
//!
//! - [`discharge_difference`]: how far two discharges are apart (the validation metrics).
//! - [`demo_cell_inputs`]: the cell inputs of the demo at 0 or 30 % (docs/cell.md).

use calsim::cell::CellInputs;
use calsim::model::CellResult;

/// Linear interpolation of (xs, ys) at x (xs increasing).
fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let k = xs.partition_point(|&v| v < x).clamp(1, xs.len() - 1);
    let (x0, x1) = (xs[k - 1], xs[k]);
    let w = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
    ys[k - 1] + w * (ys[k] - ys[k - 1])
}

/// (voltage RMS difference [V] over the common time span, capacity relative difference,
/// relative difference of the mean temperature rise above `ambient`), `b` the reference.
pub fn discharge_difference(a: &CellResult, b: &CellResult, ambient: f64) -> (f64, f64, f64) {
    let t_end = a.time_s.last().unwrap().min(*b.time_s.last().unwrap());
    let n = 400;
    let mut s = 0.0;
    for q in 0..n {
        let t = t_end * q as f64 / (n - 1) as f64;
        let d = interp(&a.time_s, &a.voltage_v, t) - interp(&b.time_s, &b.voltage_v, t);
        s += d * d;
    }
    let rms = (s / n as f64).sqrt();
    let cap = (a.capacity_ah - b.capacity_ah).abs() / b.capacity_ah;
    let rise = ((a.t_mean_max_c - ambient) - (b.t_mean_max_c - ambient)).abs()
        / (b.t_mean_max_c - ambient);
    (rms, cap, rise)
}

/// The demo's cell inputs at `degree` (0 or 30 %): porosity and streamline
/// tortuosity in z of the demo run (native engines), R = 5 µm, as in docs/cell.md.
pub fn demo_cell_inputs(degree: f64) -> CellInputs {
    let (eps, tau) = if degree == 0.0 {
        (0.4802, 1.1713)
    } else {
        (0.2860, 1.3284)
    };
    CellInputs {
        degree_pct: degree,
        porosity: eps,
        tortuosity_streamline: Some(tau),
        tortuosity_factor: None,
        thickness_scale: 1.0 - degree / 100.0,
        particle_radius_m: 5e-6,
        porosity_uncalendered: 0.4802,
    }
}
