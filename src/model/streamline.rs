//! One traced streamline: the path a tracer particle took through a solved flow
//! field. The tracer (`crate::metrics::tracer`) produces it; the VTK writer
//! (`crate::io::vtk`) and the reports read it.

/// One traced streamline, in the field's frame (metres from the low corner of the
/// solve grid, reservoirs included; coordinates are unwrapped across periodic
/// boundaries, so a line that crossed a periodic side continues outside the box).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Streamline {
    /// Points along the exact (Pollock) trajectory: the seed, then
    /// `TracerParams::samples_per_cell` points per cell crossed.
    pub points_m: Vec<[f64; 3]>,
    /// Velocity magnitude (m/s) of the MAC interpolation at each point.
    pub speed_m_s: Vec<f64>,
    /// Flux of the seed's face (m/s); the subset is drawn flux-weighted, so this is
    /// informational.
    pub weight: f64,
    /// Arc length (m).
    pub length_m: f64,
    /// Arc length over the porous length L_0 (seed eq. 21 for this one line); NaN
    /// when the line stalled.
    pub tortuosity: f64,
    /// True when the particle stalled before travelling L_0 (the path so far is kept).
    pub stalled: bool,
}
