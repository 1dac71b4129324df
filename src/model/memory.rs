//! How much memory a voxel grid needs, and whether this machine has it: the budget the
//! case validation (`calsim prepare`), the start of `calsim run` and the pore stage check
//! before any grid is allocated.
//!
//! - [`FLOW_BYTES_PER_VOXEL`]: peak memory of the native Stokes solve per voxel.
//! - [`physical_memory_bytes`]: this machine's memory (`/proc/meminfo`).
//! - [`GridTooLarge`] and [`check_grid_voxels`]: the refusal, with the numbers its message
//!   needs and the voxel size that would fit.

/// Peak memory of the native Stokes solve per voxel of the pore grid: 3.43 GiB for a
/// 256³ image at 50 % porosity (docs/performance.md, "256³ in under 5 minutes"), ≈ 220 B.
pub const FLOW_BYTES_PER_VOXEL: f64 = 220.0;

/// Bytes in a GiB, for messages.
pub const GIB: f64 = (1u64 << 30) as f64;

/// No machine holds a grid beyond this many voxels (2³⁸ ≈ 2.7e11: 60 TiB for the flow solve),
/// so a case asking for more is refused wherever it is prepared.
pub const MAX_GRID_VOXELS: f64 = 274_877_906_944.0;

/// Physical memory from `/proc/meminfo` (`MemTotal`); `None` where it cannot be read.
pub fn physical_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A grid whose flow solve needs more memory than there is.
#[derive(Debug, Clone, PartialEq)]
pub struct GridTooLarge {
    pub voxels: f64,
    /// Bytes the native flow solve would need.
    pub need_bytes: f64,
    /// Bytes available: this machine's memory, or what [`MAX_GRID_VOXELS`] stands for.
    pub have_bytes: f64,
    /// The voxel size (same unit as the one given) at which the grid needs half of `have_bytes`.
    pub fitting_voxel_size: f64,
}

impl GridTooLarge {
    /// `about 2.70e10 voxels: the native flow solve would need about 5531 GiB, more than
    /// this machine's 23 GiB; use voxel_size_um ≥ 0.35 µm`.
    pub fn describe(&self, whose: &str) -> String {
        format!(
            "about {:.2e} voxels: the native flow solve would need about {} GiB, more than {whose} {} GiB; use voxel_size_um ≥ {} µm",
            self.voxels,
            fmt_gib(self.need_bytes),
            fmt_gib(self.have_bytes),
            fmt_ceil(self.fitting_voxel_size)
        )
    }
}

/// Bytes as whole GiB, or as a power of ten beyond 100000 GiB.
fn fmt_gib(bytes: f64) -> String {
    let g = bytes / GIB;
    if g < 1e5 {
        format!("{g:.0}")
    } else {
        format!("{g:.1e}")
    }
}

/// Round a voxel size up to two significant digits, so that the size suggested fits.
fn fmt_ceil(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return format!("{v}");
    }
    let scale = 10f64.powi(1 - v.log10().floor() as i32);
    let r = (v * scale).ceil() / scale;
    // Print without float noise (0.35, not 0.35000000000000003).
    let digits = (-(r.log10().floor() as i32) + 1).max(0) as usize;
    format!("{r:.digits$}")
}

/// Check a grid of `voxels` (at `voxel_size`, any unit) against `have_bytes`; the error
/// carries the voxel size at which it would need half of them.
pub fn check_grid_voxels(
    voxels: f64,
    voxel_size: f64,
    have_bytes: f64,
) -> Result<(), GridTooLarge> {
    let need = voxels * FLOW_BYTES_PER_VOXEL;
    if voxels.is_finite() && need <= have_bytes {
        return Ok(());
    }
    // Voxels scale as h⁻³: the size at which the grid needs half the memory.
    let fitting = voxel_size * (need / (0.5 * have_bytes)).cbrt();
    Err(GridTooLarge {
        voxels,
        need_bytes: need,
        have_bytes,
        fitting_voxel_size: fitting,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_over_the_budget_is_refused_with_a_size_that_fits() {
        assert!(check_grid_voxels(1e6, 1.0, 1e9).is_ok());
        let e = check_grid_voxels(1e9, 1.0, 1e9).unwrap_err();
        // 220 GB needed, half of 1 GB wanted: h grows by (440)^(1/3) ≈ 7.6.
        assert!((e.fitting_voxel_size - 440f64.cbrt()).abs() < 1e-9);
        assert!(check_grid_voxels(check_voxels_at(e.fitting_voxel_size), 1.0, 1e9).is_ok());
        assert!(e
            .describe("this machine's")
            .contains("use voxel_size_um ≥ 7.7 µm"));
        assert!(check_grid_voxels(f64::INFINITY, 1.0, 1e9).is_err());
    }

    /// Voxels of the 1e9-voxel grid above at voxel size `h` (scaling as h⁻³).
    fn check_voxels_at(h: f64) -> f64 {
        1e9 / h.powi(3)
    }

    #[test]
    fn suggested_sizes_are_rounded_up_without_float_noise() {
        assert_eq!(fmt_ceil(0.3412), "0.35");
        assert_eq!(fmt_ceil(7.61), "7.7");
        assert_eq!(fmt_ceil(12.01), "13");
    }
}
