//! The result file of one cell-stage item, `RUNDIR/cell/<deg>/cell.json`: written
//! once an engine has run (the choice of engine is the workflow's,
//! `crate::workflow::engines::run_cell`), read back by `collect`.

use crate::model::CellResult;
use crate::{Error, Result};
use std::path::Path;

/// The result file of one degree.
pub const CELL_JSON: &str = "cell.json";

/// Write a [`CellResult`] as pretty JSON, atomically.
pub fn write_result(result: &CellResult, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    let text = serde_json::to_string_pretty(result)
        .map_err(|e| Error::stage("cell", format!("cannot encode the cell result: {e}")))?;
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Read a `cell.json` back (for `collect`).
pub fn read_result(path: &Path) -> Result<CellResult> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    serde_json::from_str(&text)
        .map_err(|e| Error::input(path, format!("not a calsim cell result: {e}")))
}
