//! The periodic x/y box: wrapping and minimum-image separations.
//!
//! x and y are periodic with side `side`; z is bounded by the plates. The minimum
//! image is valid because [`super::params::DemParams::validate`] requires the side to be
//! at least twice the longest contact distance.

use super::vec3::V3;

/// The periodic cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicBox {
    pub side: f64,
}

impl PeriodicBox {
    /// Wrap x and y into `[0, side)`.
    #[inline]
    pub fn wrap(&self, p: V3) -> V3 {
        [wrap1(p[0], self.side), wrap1(p[1], self.side), p[2]]
    }

    /// `a − b` with x and y reduced to the nearest periodic image.
    #[inline]
    pub fn separation(&self, a: V3, b: V3) -> V3 {
        let l = self.side;
        let mut d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        // Fast path (same result): well inside half a box the image shift is 0.
        for c in d.iter_mut().take(2) {
            if c.abs() >= 0.49 * l {
                *c -= l * (*c / l).round();
            }
        }
        d
    }
}

#[inline]
fn wrap1(x: f64, l: f64) -> f64 {
    // Fast path (same result as rem_euclid): already inside the box.
    if (0.0..l).contains(&x) {
        return x;
    }
    let w = x.rem_euclid(l);
    // rem_euclid can return l itself for tiny negative x.
    if w >= l {
        0.0
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_across_the_boundary() {
        let b = PeriodicBox { side: 50e-6 };
        let d = b.separation([1e-6, 49e-6, 3e-6], [49e-6, 1e-6, 1e-6]);
        assert!((d[0] - 2e-6).abs() < 1e-18 && (d[1] + 2e-6).abs() < 1e-18);
        assert!((d[2] - 2e-6).abs() < 1e-18);
        let w = b.wrap([-1e-6, 51e-6, -7.0]);
        assert!((w[0] - 49e-6).abs() < 1e-18 && (w[1] - 1e-6).abs() < 1e-18 && w[2] == -7.0);
        assert!(b.wrap([-1e-30, 0.0, 0.0])[0] < 50e-6);
    }
}
