//! Paths inside a run directory (see DESIGN.md "Run directory").

use crate::model::Axis;
use std::path::{Path, PathBuf};

/// A run directory and the places of everything in it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDir {
    pub root: PathBuf,
}

/// A degree as it appears in paths and item names (its home is the model, which every
/// stage may use).
pub use crate::model::format_degree;

impl RunDir {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        RunDir { root: root.into() }
    }

    pub fn resolved_case(&self) -> PathBuf {
        self.root.join("case.resolved.toml")
    }
    pub fn plan(&self) -> PathBuf {
        self.root.join("plan.json")
    }
    pub fn lock(&self) -> PathBuf {
        self.root.join(".calsim.lock")
    }
    pub fn logs(&self) -> PathBuf {
        self.root.join("logs")
    }
    pub fn results(&self) -> PathBuf {
        self.root.join("results")
    }
    pub fn dem(&self) -> PathBuf {
        self.root.join("dem")
    }
    pub fn packing(&self, degree: f64) -> PathBuf {
        self.dem()
            .join(format!("packing-{}.json", format_degree(degree)))
    }
    pub fn pressure_csv(&self) -> PathBuf {
        self.dem().join("pressure.csv")
    }
    pub fn dem_info(&self) -> PathBuf {
        self.dem().join("dem.json")
    }
    pub fn liggghts_dir(&self) -> PathBuf {
        self.dem().join("liggghts")
    }
    pub fn pore(&self, degree: f64) -> PathBuf {
        self.root.join("pore").join(format_degree(degree))
    }
    pub fn flow(&self, degree: f64, axis: Axis) -> PathBuf {
        self.root
            .join("flow")
            .join(format_degree(degree))
            .join(axis.name())
    }
    pub fn cell(&self, degree: f64) -> PathBuf {
        self.root.join("cell").join(format_degree(degree))
    }
    /// Where `crossval` keeps the other engine's outputs.
    pub fn crossval(&self) -> PathBuf {
        self.root.join("crossval")
    }

    /// Does the directory look like a prepared run?
    pub fn is_prepared(&self) -> bool {
        self.resolved_case().is_file()
    }

    /// Path relative to the root, for messages.
    pub fn rel<'a>(&self, p: &'a Path) -> &'a Path {
        p.strip_prefix(&self.root).unwrap_or(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_name_their_directories() {
        let r = RunDir::new("/r");
        assert_eq!(r.flow(10.0, Axis::Z), PathBuf::from("/r/flow/10/z"));
        assert_eq!(r.packing(20.0), PathBuf::from("/r/dem/packing-20.json"));
    }
}
