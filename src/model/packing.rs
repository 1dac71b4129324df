//! One DEM snapshot: what both DEM engines produce and the pore stage consumes.
//!
//! A packing lives in a box periodic in x and y, between a fixed bottom plate
//! (z = `bottom_z_m`) and a top plate (z = `top_z_m`). Spheres that belong to a
//! rigid multi-sphere body carry the body's index; the body carries its centre
//! of mass and orientation.

use serde::{Deserialize, Serialize};

/// A sphere: a whole particle, or one sub-sphere of a rigid body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Engine's atom id (stable across snapshots of one run).
    pub id: u64,
    /// Index into [`Packing::bodies`] when the sphere is part of a clump.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<usize>,
    pub radius_m: f64,
    /// Centre; x and y are wrapped into `[0, box_m)`.
    pub position_m: [f64; 3],
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
}

impl Sphere {
    /// A sphere that belongs to no body, at rest.
    pub fn free(id: u64, position_m: [f64; 3], radius_m: f64) -> Self {
        Sphere {
            id,
            body: None,
            radius_m,
            position_m,
            velocity_m_s: [0.0; 3],
        }
    }
}

/// A rigid multi-sphere body (the 9-sphere ellipsoid).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Body {
    pub id: u64,
    /// Centre of mass, x and y wrapped into the box.
    pub centre_m: [f64; 3],
    /// Orientation quaternion, scalar first (w, x, y, z), body frame → lab frame.
    /// The clump's long (symmetry) axis is the body-frame x axis.
    pub quaternion: [f64; 4],
    #[serde(default)]
    pub velocity_m_s: [f64; 3],
    /// Ellipsoid semi-axes (long, short, short) the clump represents.
    pub semi_axes_m: [f64; 3],
}

impl Body {
    /// The long axis in the lab frame (unit vector): the rotated body x axis.
    pub fn long_axis(&self) -> [f64; 3] {
        let [w, x, y, z] = self.quaternion;
        let n = (w * w + x * x + y * y + z * z).sqrt();
        let (w, x, y, z) = (w / n, x / n, y / n, z / n);
        // First column of the rotation matrix of a unit quaternion.
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y + w * z),
            2.0 * (x * z - w * y),
        ]
    }

    /// Inclination of the long axis to the horizontal xy plane, degrees in [0, 90].
    pub fn inclination_deg(&self) -> f64 {
        let a = self.long_axis();
        let horizontal = (a[0] * a[0] + a[1] * a[1]).sqrt();
        a[2].abs().atan2(horizontal).to_degrees()
    }
}

/// A DEM snapshot at one calendering degree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    /// Calendering degree this snapshot was taken at (0 = settled bed).
    pub degree_pct: f64,
    /// Engine that produced it ("native" or "liggghts").
    pub engine: String,
    /// Box side lengths (x, y periodic; z is the domain height used by the engine).
    pub box_m: [f64; 3],
    /// z of the fixed bottom plate's surface.
    pub bottom_z_m: f64,
    /// z of the top plate's surface (the bed top at degree 0).
    pub top_z_m: f64,
    /// Simulated time of the snapshot.
    #[serde(default)]
    pub time_s: f64,
    /// Normal force on the top plate (positive = particles push the plate up).
    #[serde(default)]
    pub top_force_n: f64,
    /// Top-plate force over the box cross-section.
    #[serde(default)]
    pub top_pressure_pa: f64,
    /// Intact binder bonds (None when the engine has no bonds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bonds_intact: Option<u64>,
    /// Binder bonds broken so far (None when the engine has no bonds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bonds_broken: Option<u64>,
    pub spheres: Vec<Sphere>,
    #[serde(default)]
    pub bodies: Vec<Body>,
}

impl Packing {
    /// A bed of free spheres between a bottom plate at z = 0 and a top plate at
    /// `top_z_m`, at degree 0 with no plate load and no bonds: synthetic packings
    /// for tests, studies and image generators.
    pub fn of_spheres(engine: &str, box_m: [f64; 3], top_z_m: f64, spheres: Vec<Sphere>) -> Self {
        Packing {
            degree_pct: 0.0,
            engine: engine.into(),
            box_m,
            bottom_z_m: 0.0,
            top_z_m,
            time_s: 0.0,
            top_force_n: 0.0,
            top_pressure_pa: 0.0,
            bonds_intact: None,
            bonds_broken: None,
            spheres,
            bodies: vec![],
        }
    }

    /// Bed height between the plates.
    pub fn bed_height_m(&self) -> f64 {
        self.top_z_m - self.bottom_z_m
    }

    /// Mean inclination of the bodies' long axes to the xy plane (degrees), if any bodies.
    pub fn mean_inclination_deg(&self) -> Option<f64> {
        if self.bodies.is_empty() {
            return None;
        }
        let sum: f64 = self.bodies.iter().map(Body::inclination_deg).sum();
        Some(sum / self.bodies.len() as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(q: [f64; 4]) -> Body {
        Body {
            id: 1,
            centre_m: [0.0; 3],
            quaternion: q,
            velocity_m_s: [0.0; 3],
            semi_axes_m: [1.5, 1.0, 1.0],
        }
    }

    #[test]
    fn identity_body_lies_flat() {
        let b = body([1.0, 0.0, 0.0, 0.0]);
        assert_eq!(b.long_axis(), [1.0, 0.0, 0.0]);
        assert!(b.inclination_deg().abs() < 1e-12);
    }

    #[test]
    fn rotation_about_y_tilts_the_long_axis() {
        // 90° about y takes body x to lab -z.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let b = body([h, 0.0, h, 0.0]);
        let a = b.long_axis();
        assert!((a[2] + 1.0).abs() < 1e-12, "{a:?}");
        assert!((b.inclination_deg() - 90.0).abs() < 1e-9);
        // 30° about y: inclination 30°.
        let t = 30f64.to_radians() / 2.0;
        let b = body([t.cos(), 0.0, t.sin(), 0.0]);
        assert!((b.inclination_deg() - 30.0).abs() < 1e-9);
    }
}
