//! A solved creeping-flow field on a voxel grid, as both flow engines deliver it.
//!
//! Staggered (MAC) layout: velocities live on cell faces, normal to the face;
//! pressure lives in cells. For axis `a` the face array has `n_a + 1` faces
//! along `a` (face `i` is the low-`a` face of cell `i`; face `n_a` is the high
//! face of the last cell). On a periodic axis face `n_a` equals face `0`.
//! Cells are indexed x fastest (see [`crate::model::VoxelGrid`]).

use super::Axis;
use serde::{Deserialize, Serialize};

/// How the flow was driven.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum FlowBoundary {
    /// Periodic in the flow direction, driven by a uniform body force per volume
    /// (equivalent to a mean pressure gradient `G`, Pa/m).
    Periodic { pressure_gradient_pa_m: f64 },
    /// Non-periodic in the flow direction: reservoirs at both ends, uniform inlet
    /// velocity, fixed outlet pressure. The pressure drop is measured between two
    /// interior planes `measured_length_m` apart.
    InletOutlet {
        inlet_velocity_m_s: f64,
        reservoir_voxels: usize,
        pressure_drop_pa: f64,
        measured_length_m: f64,
    },
}

/// Face velocities and cell pressures of one solved direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlowField {
    pub direction: Axis,
    /// Cells along x, y, z (including reservoirs, if any).
    pub shape: [usize; 3],
    pub voxel_size_m: f64,
    pub viscosity_pa_s: f64,
    /// Which axes are periodic.
    pub periodic: [bool; 3],
    /// Fluid cells (after removal of non-percolating pores), x fastest.
    pub fluid: Vec<bool>,
    /// Face-normal velocities per axis (m/s); see the module doc for the layout.
    pub face_velocity_m_s: [Vec<f64>; 3],
    /// Cell pressures (Pa), kinematic pressure times density for OpenFOAM.
    pub pressure_pa: Vec<f64>,
    pub boundary: FlowBoundary,
}

impl FlowField {
    /// The same velocity on every face of an all-fluid box periodic on every axis, zero
    /// pressure, voxel 1 µm, viscosity 1e-3 Pa s: the field the metrics' analytic checks
    /// start from (they then set the faces, the walls or the boundary they need).
    pub fn uniform(
        shape: [usize; 3],
        velocity_m_s: [f64; 3],
        direction: Axis,
        boundary: FlowBoundary,
    ) -> FlowField {
        let face_velocity_m_s = std::array::from_fn(|a| {
            let mut s = shape;
            s[a] += 1;
            vec![velocity_m_s[a]; s[0] * s[1] * s[2]]
        });
        let n = shape.iter().product();
        FlowField {
            direction,
            shape,
            voxel_size_m: 1e-6,
            viscosity_pa_s: 1e-3,
            periodic: [true; 3],
            fluid: vec![true; n],
            face_velocity_m_s,
            pressure_pa: vec![0.0; n],
            boundary,
        }
    }

    /// Number of faces along each axis of the face array for `axis`.
    pub fn face_shape(&self, axis: Axis) -> [usize; 3] {
        let mut s = self.shape;
        s[axis.index()] += 1;
        s
    }

    /// Linear index of face (i, j, k) in the face array of `axis`.
    #[inline]
    pub fn face_index(&self, axis: Axis, i: usize, j: usize, k: usize) -> usize {
        let s = self.face_shape(axis);
        i + s[0] * (j + s[1] * k)
    }

    /// Linear index of cell (i, j, k).
    #[inline]
    pub fn cell_index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.shape[0] * (j + self.shape[1] * k)
    }

    /// Cell-centred velocity: the mean of the two face velocities along each axis.
    pub fn cell_velocity(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        let mut u = [0.0; 3];
        for axis in Axis::ALL {
            let a = axis.index();
            let mut hi = [i, j, k];
            hi[a] += 1;
            let lo = self.face_index(axis, i, j, k);
            let up = self.face_index(axis, hi[0], hi[1], hi[2]);
            u[a] = 0.5 * (self.face_velocity_m_s[a][lo] + self.face_velocity_m_s[a][up]);
        }
        u
    }

    /// Superficial velocity along the flow direction: total flux through the
    /// faces of the flow direction, averaged over all face layers, divided by the
    /// full cross-section (pore and solid).
    pub fn superficial_velocity_m_s(&self) -> f64 {
        let a = self.direction.index();
        let v = &self.face_velocity_m_s[a];
        let layers = self.shape[a] + 1;
        let total: f64 = v.iter().sum();
        let faces_per_layer = (v.len() / layers) as f64;
        total / (layers as f64 * faces_per_layer)
    }
}
