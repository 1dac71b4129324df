//! `[cell]`: the cell-model block, and its direction among the flow directions.

use super::checker::Checker;
use crate::case::schema::Case;

/// Why `engine` cannot run on `case`'s cell direction: the cell model reads the tortuosity
/// of `cell.direction`, which only a direction in `flow.directions` has. `None` when fine
/// (or when no cell model runs). `calsim run --cell` asks this again for its engine.
pub fn cell_direction_problem(
    case: &Case,
    engine: crate::case::cell::CellEngine,
) -> Option<String> {
    let d = case.cell.direction;
    (engine != crate::case::cell::CellEngine::None && !case.flow.directions.contains(&d)).then(|| {
        format!(
            "is not among flow.directions ({}): the cell model needs that direction's tortuosity; add \"{d}\" to flow.directions or set cell.direction to one of them",
            case.flow
                .directions
                .iter()
                .map(|a| format!("\"{a}\""))
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// `[cell]`: the block's own checks, then its direction against `flow.directions`.
pub(super) fn check_cell(c: &mut Checker, case: &Case) {
    for (field, message) in case.cell.validate() {
        c.error(&field, "", message);
    }
    if let Some(message) = cell_direction_problem(case, case.cell.engine) {
        c.error(
            "cell.direction",
            format!("\"{}\"", case.cell.direction),
            message,
        );
    }
}
