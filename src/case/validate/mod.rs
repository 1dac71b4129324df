//! Range and physics checks on a parsed case: errors (impossible) and warnings (doubtful).
//!
//! Errors: values out of their allowed range, particles that cannot fit the
//! box, degrees ≥ 100 %, ellipsoid aspect < 1, a bad case name. Warnings: a
//! timestep above the measured stability fraction of the Rayleigh time, a voxel
//! coarser than 1/8 of the smallest particle, a Reynolds number beyond creeping
//! flow. Each finding names the dotted field, the value and the allowed range.
//!
//! [`validate`] runs one check per table of the case file, in the file's order, and the
//! grid's memory after `[pore]`; one file each:
//! - `checker`: the list of findings and the range checks the tables share.
//! - `number`: [`fmt_num`], a number the way the user would write it.
//! - `name`: the case name ([`valid_name`]).
//! - `particles`: `[particles]`: sizes, shape and count.
//! - `domain`: `[box]`: side and height against the particles ([`RANDOM_CLOSE_PACKING`]).
//! - `calendering`: `[calendering]`: degrees and plate speed.
//! - `materials`: `[materials]`: the particle and plate materials.
//! - `contact`: `[contact]`: the EEPA contact law.
//! - `bonds`: `[bonds]`: binder bond stiffness, strength and formation.
//! - `dem`: `[dem]`: step, scales, settling; the timestep against [`rayleigh_time_s`].
//! - `pore`: `[pore]`: the voxel against the box and the particles, the bulk window.
//! - `memory`: the degree-0 pore grid against memory ([`grid_exceeds_this_machine`],
//!   [`estimated_flow_memory_bytes`]).
//! - `flow`: `[flow]`: directions and the physical ranges of the solve.
//! - `crossval`: `[crossval]`: the cross-validation tolerances.
//! - `cell`: `[cell]`, and its direction among the flow directions ([`cell_direction_problem`]).

mod bonds;
mod calendering;
mod cell;
mod checker;
mod contact;
mod crossval;
mod dem;
mod domain;
mod flow;
mod materials;
mod memory;
mod name;
mod number;
mod particles;
mod pore;

pub use cell::cell_direction_problem;
pub use dem::{rayleigh_time_s, RAYLEIGH_FRACTION};
pub use domain::RANDOM_CLOSE_PACKING;
pub use memory::{estimated_flow_memory_bytes, grid_exceeds_this_machine};
pub use name::valid_name;
pub use number::fmt_num;

use super::schema::Case;
use checker::Checker;

/// Whether a finding stops the case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One finding about one field.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    pub severity: Severity,
    /// Dotted path, e.g. `particles.count` or `calendering.degrees_pct[2]`.
    pub field: String,
    /// The value as the user would write it.
    pub value: String,
    pub message: String,
}

/// The checks [`validate`] runs, in file order of their sections. The memory check
/// follows `[pore]` because it runs only when no check before it found an error.
const CHECKS: [fn(&mut Checker, &Case); 13] = [
    name::check_name,
    particles::check_particles,
    domain::check_box,
    calendering::check_calendering,
    materials::check_materials,
    contact::check_contact,
    bonds::check_bonds,
    dem::check_dem,
    pore::check_pore,
    memory::check_grid_memory,
    flow::check_flow,
    crossval::check_crossval,
    cell::check_cell,
];

/// Check a parsed case. Findings are in file order of their sections (`CHECKS`).
pub fn validate(case: &Case) -> Vec<Finding> {
    let mut c = Checker::default();
    for check in CHECKS {
        check(&mut c, case);
    }
    c.findings
}
