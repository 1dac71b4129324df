//! The ranges of a flow solve's physical inputs calsim accepts: voxel size, viscosity,
//! density and Reynolds number.
//!
//! The solvers work in lattice units and scale to SI at the end: the drive velocity is
//! U = Re μ / (ρ L), the pressure gradient and the permeability follow with h² (seed
//! eq. 22), and the hydraulic tortuosity sums |u| = √(u·u). Far outside these ranges those
//! products over- or underflow `f64` and the results turn into NaN, infinity or 0 while the
//! solve itself converged. At every corner of the ranges the scaled velocities stay between
//! about 1e-25 and 1e17 m/s, far from both limits; the ranges still span every porous
//! medium imaged (sub-nanometre to metre voxels) and every liquid or gas.

/// A closed interval `[lo, hi]` of one input, with its unit for messages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalRange {
    pub lo: f64,
    pub hi: f64,
    /// Unit as printed after a value (`" m"`, `" Pa·s"`, or `""`).
    pub unit: &'static str,
}

impl PhysicalRange {
    /// `v` is finite and within `[lo, hi]`.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v >= self.lo && v <= self.hi
    }

    /// `[1e-10, 1] m`.
    pub fn describe(&self) -> String {
        format!("[{}, {}]{}", short(self.lo), short(self.hi), self.unit)
    }
}

/// `1e-10`, `0.001`, `1000`, `1e5`: plain between 1e-3 and 1e4, else in exponent form.
fn short(v: f64) -> String {
    if (1e-3..1e4).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Voxel edge (m).
pub const VOXEL_SIZE_M: PhysicalRange = PhysicalRange {
    lo: 1e-10,
    hi: 1.0,
    unit: " m",
};

/// Dynamic viscosity of the fluid (Pa·s).
pub const VISCOSITY_PA_S: PhysicalRange = PhysicalRange {
    lo: 1e-8,
    hi: 1e3,
    unit: " Pa·s",
};

/// Density of the fluid (kg/m³).
pub const DENSITY_KG_M3: PhysicalRange = PhysicalRange {
    lo: 1e-3,
    hi: 1e5,
    unit: " kg/m³",
};

/// Reynolds number of the drive (creeping flow well below 0.1; up to 10 with a warning).
pub const REYNOLDS: PhysicalRange = PhysicalRange {
    lo: 1e-9,
    hi: 10.0,
    unit: "",
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_hold_their_ends_and_refuse_non_finite_values() {
        assert!(VOXEL_SIZE_M.contains(1e-6) && VOXEL_SIZE_M.contains(1.0));
        assert!(!VOXEL_SIZE_M.contains(1e300) && !VOXEL_SIZE_M.contains(1e-300));
        assert!(!DENSITY_KG_M3.contains(f64::NAN) && !VISCOSITY_PA_S.contains(f64::INFINITY));
        assert_eq!(VOXEL_SIZE_M.describe(), "[1e-10, 1] m");
        assert_eq!(DENSITY_KG_M3.describe(), "[0.001, 1e5] kg/m³");
    }
}
