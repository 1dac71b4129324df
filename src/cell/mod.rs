//! The cell-model stage (seed section 2.7, Figs. 16–17): a constant-current
//! discharge of a 10 A h pouch cell (by default) with a two-node surface / mean
//! thermal model, the cathode coupled to the calendered microstructure.
//!
//! - [`inputs`]: [`CellInputs`] per degree and the coupling [`inputs::couple`] (eq. 23–25,
//!   conserved active-material loading).
//! - [`params`]: the Chen2020 parameter set as data and functions.
//! - [`pouch`]: the cell format (the default 10 A h pouch) and its two-node surface / mean thermal model.
//! - [`native`]: the native DFN and SPMe ([`native::run`]).
//! - [`table`]: `results/cell.csv` ([`write_cell_csv`]).
//! - [`stage`]: the result file of one degree (`cell/<deg>/cell.json`: [`write_result`], [`read_result`]).
//! - [`plots`]: the discharge / DoD / temperature figures ([`draw_cell_figures`]).
//!
//! The PyBaMM engine is [`crate::engine::pybamm`]; both produce [`crate::model::CellResult`].

pub mod inputs;
pub mod native;
pub mod params;
pub mod plots;
pub mod pouch;
pub mod stage;
pub mod table;

pub use inputs::{CathodeBase, CellInputs};
pub use plots::{draw_cell_figures, CellRun};
pub use stage::{read_result, write_result};
pub use table::write_cell_csv;
