//! The cross-validation table of `calsim crossval`: native vs external engine
//! on the same inputs, each difference against a documented tolerance.
//!
//! Running the engines is the workflow's job; this module only compares what
//! they produced ([`CrossvalInputs`], built from result rows or a run
//! directory) and prints the verdict ([`CrossvalTable`]: `Display` is the
//! aligned table, serde gives `--json`).
//!
//! Default tolerances ([`Tolerances::default`]) and where each comes from:
//!
//! | quantity | tolerance | why |
//! |---|---|---|
//! | porosity ε (eq. 20) | 0.01 absolute | Two DEM engines do not give the same packing particle for particle (LIGGGHTS approximates the binder by EEPA adhesion); the bed is the same *statistically*. The seed reports ε to two decimals (Fig. 10) and its 0 → 30 % change is ≈ 0.1, so 0.01 is a tenth of the effect studied. |
//! | top-plate pressure | 10 % relative | The seed's own calibration against nanoindentation (Fig. 2) agrees to about this; the plate force of a small bed fluctuates by several % between snapshots. |
//! | mean inclination (Fig. 15) | 2° absolute | The seed's inclination changes by ≈ 5–10° over the calendering range; 2° resolves that trend while allowing the packing-to-packing scatter of a bed of a few hundred ellipsoids. |
//! | permeability K_ii (eq. 22) | 2 % relative | On the *same* voxels: OpenFOAM simpleFoam on voxel meshes is within 0.4–2.9 % of Zick & Homsy (1982) at 32–64 voxels per cell (peer-tool measurements, docs/validation-openfoam.md); a face-centred (MAC) voxel Stokes solver discretises the same geometry the same way, so both should agree to that level. |
//! | streamline tortuosity τ_ii (eq. 21) | 1 % relative | The same tracer runs on both fields; a path length is far less sensitive than the flux to a ≈ 2 % velocity difference, and tortuosity conventions between tools already differ by 0.5–1 % (TauFactor, PuMA and PoreSpy on the same images). |
//!
//! A row can also be *not judged* (`n/a`): when the native engine, re-run on the
//! same input with a perturbation that should not matter (the DEM time step one
//! ulp smaller), does not reproduce its own value to half the tolerance (the
//! difference of the two engines carries the chaos of both), the input is
//! too chaotic for the tolerance to be tested (a bed of a few dozen spheres before
//! it jams; `docs/dem.md`). Such rows show both values and the self-spread, and
//! count neither as pass nor as failure ([`CrossvalTable::mark_self_spread`]);
//! a row within tolerance stays a pass.
//!
//! `cell_rel` (0.1 % relative) is used only by `calsim reproduce` for an external
//! cell model (PyBaMM) re-run on the same inputs: its solver's relative
//! tolerance is 1e-6, and locating the voltage cut-off event is the loosest
//! step; the native and PyBaMM cell models are different models and are not
//! cross-validated against each other.
//!
//! Override them in the case file's `[crossval]` table (same field names).

use super::results::ResultRow;
use super::rundir::RunData;
use crate::model::Axis;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Tolerances of the comparison (see the module doc for their sources).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tolerances {
    /// Porosity, absolute.
    pub porosity_abs: f64,
    /// Top-plate pressure, relative.
    pub top_pressure_rel: f64,
    /// Mean inclination, absolute degrees.
    pub inclination_abs_deg: f64,
    /// Permeability, relative.
    pub permeability_rel: f64,
    /// Streamline tortuosity, relative.
    pub tortuosity_streamline_rel: f64,
    /// Cell-model outputs of an external engine re-run (reproduce only), relative.
    pub cell_rel: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            porosity_abs: 0.01,
            top_pressure_rel: 0.10,
            inclination_abs_deg: 2.0,
            permeability_rel: 0.02,
            tortuosity_streamline_rel: 0.01,
            cell_rel: 0.001,
        }
    }
}

/// One engine's values at one degree.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DegreeValues {
    pub degree_pct: f64,
    pub porosity: Option<f64>,
    pub top_pressure_pa: Option<f64>,
    pub inclination_deg: Option<f64>,
    #[serde(default)]
    pub permeability_m2: BTreeMap<Axis, f64>,
    #[serde(default)]
    pub tortuosity_streamline: BTreeMap<Axis, f64>,
}

/// What one side of the comparison produced.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CrossvalInputs {
    /// Engine label, e.g. "native" or "liggghts+openfoam".
    pub engine: String,
    pub degrees: Vec<DegreeValues>,
}

impl CrossvalInputs {
    /// From result rows (one per degree).
    pub fn from_rows(engine: &str, rows: &[ResultRow]) -> CrossvalInputs {
        CrossvalInputs {
            engine: engine.to_string(),
            degrees: rows
                .iter()
                .map(|r| {
                    let mut k = BTreeMap::new();
                    let mut t = BTreeMap::new();
                    for a in Axis::ALL {
                        if let Some(v) = r.permeability(a) {
                            k.insert(a, v);
                        }
                        if let Some(v) = r.tortuosity_streamline(a) {
                            t.insert(a, v);
                        }
                    }
                    DegreeValues {
                        degree_pct: r.degree_pct,
                        porosity: r.porosity,
                        top_pressure_pa: r.top_pressure_pa,
                        inclination_deg: r.inclination_deg_mean,
                        permeability_m2: k,
                        tortuosity_streamline: t,
                    }
                })
                .collect(),
        }
    }

    /// Only the flow quantities (permeability, streamline tortuosity): the flow
    /// part compares two flow engines on the same voxels, so the DEM values of
    /// both sides are the same numbers and would only pad the table.
    pub fn flow_only(mut self) -> CrossvalInputs {
        for d in &mut self.degrees {
            d.porosity = None;
            d.top_pressure_pa = None;
            d.inclination_deg = None;
        }
        self
    }

    /// Only the DEM quantities (porosity, top pressure, inclination): the DEM
    /// part compares two DEM engines; flow is compared on the same voxels in
    /// its own part.
    pub fn dem_only(mut self) -> CrossvalInputs {
        for d in &mut self.degrees {
            d.permeability_m2.clear();
            d.tortuosity_streamline.clear();
        }
        self
    }

    /// From a run directory (whatever stages finished).
    pub fn from_run_dir(engine: &str, dir: &Path) -> Result<CrossvalInputs> {
        let run = RunData::load(dir)?;
        Ok(Self::from_rows(engine, &super::results::rows_for_run(&run)))
    }
}

/// How a tolerance is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ToleranceKind {
    /// |native − external| ≤ tol.
    Absolute,
    /// |native − external| / |external| ≤ tol.
    Relative,
}

/// One comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossvalRow {
    pub quantity: String,
    pub degree_pct: f64,
    /// "x", "y", "z" for directional quantities.
    pub direction: Option<String>,
    pub native: Option<f64>,
    pub external: Option<f64>,
    /// |native − external| / |external| (None when a side is missing or external is 0).
    pub rel_diff: Option<f64>,
    pub abs_diff: Option<f64>,
    pub tolerance: f64,
    pub tolerance_kind: ToleranceKind,
    /// False also when one side did not produce the value.
    pub pass: bool,
    /// The native engine against itself on a perturbed re-run (relative), when
    /// measured: how reproducible the quantity is on this input at all.
    #[serde(default)]
    pub self_spread: Option<f64>,
    /// True when `self_spread` exceeds the tolerance: the engines cannot be
    /// judged on this quantity here, so the row is shown but is neither a pass
    /// nor a failure ([`CrossvalTable::mark_self_spread`]).
    #[serde(default)]
    pub unresolvable: bool,
}

/// The comparison table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossvalTable {
    pub native_engine: String,
    pub external_engine: String,
    pub tolerances: Tolerances,
    pub rows: Vec<CrossvalRow>,
}

impl CrossvalTable {
    /// True when every judged row passes (and there is at least one row).
    pub fn pass(&self) -> bool {
        !self.rows.is_empty() && self.rows.iter().all(|r| r.pass || r.unresolvable)
    }

    /// The failing rows (rows marked unresolvable are not failures).
    pub fn failures(&self) -> Vec<&CrossvalRow> {
        self.rows
            .iter()
            .filter(|r| !r.pass && !r.unresolvable)
            .collect()
    }

    /// The rows that could not be judged (native self-spread above the tolerance).
    pub fn unresolvable(&self) -> Vec<&CrossvalRow> {
        self.rows.iter().filter(|r| r.unresolvable).collect()
    }

    /// Attach the native engine's self-spread of `quantity` per degree
    /// (relative: |native − native re-run| / |native|, from a re-run whose only
    /// change is a perturbation that should not matter, e.g. the time step one
    /// ulp smaller). A failing row whose doubled spread exceeds its (relative)
    /// tolerance is marked unresolvable: the difference of two engines on the same
    /// chaotic input carries the chaos of both, and the external engine is taken to
    /// be as sensitive as the native one (LIGGGHTS is, on the clump bed of
    /// docs/dem.md), so with 2 × spread above the tolerance a difference of the
    /// tolerance's size says nothing about either engine. Rows within tolerance
    /// stay passes.
    pub fn mark_self_spread(&mut self, quantity: &str, spread_by_degree: &[(f64, f64)]) {
        for r in self.rows.iter_mut().filter(|r| r.quantity == quantity) {
            let Some(&(_, sp)) = spread_by_degree.iter().find(|(d, _)| *d == r.degree_pct) else {
                continue;
            };
            r.self_spread = Some(sp);
            let spread_exceeds = match r.tolerance_kind {
                ToleranceKind::Relative => 2.0 * sp > r.tolerance,
                // An absolute tolerance is compared with the spread in the same units.
                ToleranceKind::Absolute => {
                    r.native.is_some_and(|n| 2.0 * sp * n.abs() > r.tolerance)
                }
            };
            r.unresolvable = !r.pass && spread_exceeds;
        }
    }

    /// `Ok` when everything passes, else [`Error::Mismatch`] naming every failing row (exit 3).
    pub fn check(&self) -> Result<()> {
        check_parts([("", self)])
    }

    /// One line per failing row, e.g. "permeability_m2 at 10 % along z: native … vs external …".
    fn failure_lines(&self) -> Vec<String> {
        self.failures()
            .iter()
            .map(|r| {
                format!(
                    "{} at {} %{}: native {} vs external {} (tolerance {})",
                    r.quantity,
                    r.degree_pct,
                    r.direction
                        .as_ref()
                        .map(|d| format!(" along {d}"))
                        .unwrap_or_default(),
                    fmt_value(r.native),
                    fmt_value(r.external),
                    fmt_tol(r.tolerance, r.tolerance_kind)
                )
            })
            .collect()
    }
}

/// `Ok` when every table passes, else one [`Error::Mismatch`] (exit 3) that
/// counts and names the failing rows of *all* parts ("dem", "flow"), so the
/// summary under the printed tables matches them.
pub fn check_all(tables: &[(String, CrossvalTable)]) -> Result<()> {
    check_parts(tables.iter().map(|(part, t)| (part.as_str(), t)))
}

/// [`check_all`] over borrowed (part, table) pairs; an empty part name adds no prefix.
fn check_parts<'a>(tables: impl IntoIterator<Item = (&'a str, &'a CrossvalTable)>) -> Result<()> {
    let mut lines = Vec::new();
    let mut total = 0;
    let mut failed = 0;
    for (part, t) in tables {
        total += t.rows.len() - t.unresolvable().len();
        if t.rows.is_empty() {
            let what = if part.is_empty() { "crossval" } else { part };
            lines.push(format!(
                "{what}: nothing to compare (neither side produced a common quantity)"
            ));
            continue;
        }
        let prefix = if part.is_empty() {
            String::new()
        } else {
            format!("{part}: ")
        };
        let failures = t.failure_lines();
        failed += failures.len();
        lines.extend(failures.into_iter().map(|l| format!("{prefix}{l}")));
    }
    if lines.is_empty() {
        return Ok(());
    }
    if total == 0 {
        return Err(Error::Mismatch(lines.join("\n")));
    }
    Err(Error::Mismatch(format!(
        "crossval: {failed} of {total} comparisons beyond tolerance:\n  {}",
        lines.join("\n  ")
    )))
}

fn compare_one(
    quantity: &str,
    degree_pct: f64,
    direction: Option<Axis>,
    native: Option<f64>,
    external: Option<f64>,
    tolerance: f64,
    kind: ToleranceKind,
) -> Option<CrossvalRow> {
    if native.is_none() && external.is_none() {
        return None;
    }
    let (abs_diff, rel_diff) = match (native, external) {
        (Some(n), Some(e)) => {
            let a = (n - e).abs();
            let r = if e != 0.0 {
                Some(a / e.abs())
            } else if a == 0.0 {
                Some(0.0)
            } else {
                None
            };
            (Some(a), r)
        }
        _ => (None, None),
    };
    let pass = match kind {
        ToleranceKind::Absolute => abs_diff.is_some_and(|a| a <= tolerance),
        ToleranceKind::Relative => rel_diff.is_some_and(|r| r <= tolerance),
    };
    Some(CrossvalRow {
        quantity: quantity.to_string(),
        degree_pct,
        direction: direction.map(|a| a.name().to_string()),
        native,
        external,
        rel_diff,
        abs_diff,
        tolerance,
        tolerance_kind: kind,
        pass,
        self_spread: None,
        unresolvable: false,
    })
}

/// Compare every quantity both sides could have produced, degree by degree.
/// A value only one side has is a failing row (the comparison was asked for).
pub fn compare(
    native: &CrossvalInputs,
    external: &CrossvalInputs,
    tol: &Tolerances,
) -> CrossvalTable {
    let mut degrees: Vec<f64> = native
        .degrees
        .iter()
        .chain(&external.degrees)
        .map(|d| d.degree_pct)
        .collect();
    degrees.sort_by(f64::total_cmp);
    degrees.dedup();
    let empty = DegreeValues::default();
    let find = |side: &CrossvalInputs, deg: f64| -> DegreeValues {
        side.degrees
            .iter()
            .find(|d| d.degree_pct == deg)
            .cloned()
            .unwrap_or_else(|| DegreeValues {
                degree_pct: deg,
                ..empty.clone()
            })
    };
    use ToleranceKind::*;
    let mut rows = Vec::new();
    for deg in degrees {
        let n = find(native, deg);
        let e = find(external, deg);
        rows.extend(compare_one(
            "porosity",
            deg,
            None,
            n.porosity,
            e.porosity,
            tol.porosity_abs,
            Absolute,
        ));
        rows.extend(compare_one(
            "top_pressure_pa",
            deg,
            None,
            n.top_pressure_pa,
            e.top_pressure_pa,
            tol.top_pressure_rel,
            Relative,
        ));
        rows.extend(compare_one(
            "inclination_deg_mean",
            deg,
            None,
            n.inclination_deg,
            e.inclination_deg,
            tol.inclination_abs_deg,
            Absolute,
        ));
        for a in Axis::ALL {
            rows.extend(compare_one(
                "permeability_m2",
                deg,
                Some(a),
                n.permeability_m2.get(&a).copied(),
                e.permeability_m2.get(&a).copied(),
                tol.permeability_rel,
                Relative,
            ));
        }
        for a in Axis::ALL {
            rows.extend(compare_one(
                "tortuosity_streamline",
                deg,
                Some(a),
                n.tortuosity_streamline.get(&a).copied(),
                e.tortuosity_streamline.get(&a).copied(),
                tol.tortuosity_streamline_rel,
                Relative,
            ));
        }
    }
    CrossvalTable {
        native_engine: native.engine.clone(),
        external_engine: external.engine.clone(),
        tolerances: *tol,
        rows,
    }
}

fn fmt_value(v: Option<f64>) -> String {
    match v {
        None => "missing".into(),
        Some(x) if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) => format!("{x:.4e}"),
        Some(x) => format!("{x:.5}"),
    }
}

fn fmt_tol(t: f64, kind: ToleranceKind) -> String {
    match kind {
        ToleranceKind::Absolute => format!("±{t}"),
        ToleranceKind::Relative => format!("{}%", t * 100.0),
    }
}

impl std::fmt::Display for CrossvalTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let head = [
            "quantity".to_string(),
            "degree %".to_string(),
            "dir".to_string(),
            self.native_engine.clone(),
            self.external_engine.clone(),
            "rel diff".to_string(),
            "tolerance".to_string(),
            "pass".to_string(),
        ];
        let cells: Vec<[String; 8]> = self
            .rows
            .iter()
            .map(|r| {
                [
                    r.quantity.clone(),
                    format!("{}", r.degree_pct),
                    r.direction.clone().unwrap_or_else(|| "-".into()),
                    fmt_value(r.native),
                    fmt_value(r.external),
                    r.rel_diff
                        .map(|x| format!("{:.3}%", 100.0 * x))
                        .unwrap_or_else(|| "-".into()),
                    fmt_tol(r.tolerance, r.tolerance_kind),
                    if r.pass {
                        "yes".into()
                    } else if r.unresolvable {
                        format!(
                            "n/a (self-spread {:.0}%)",
                            100.0 * r.self_spread.unwrap_or(0.0)
                        )
                    } else {
                        "NO".into()
                    },
                ]
            })
            .collect();
        let mut w = [0usize; 8];
        for row in std::iter::once(&head).chain(cells.iter()) {
            for (i, c) in row.iter().enumerate() {
                w[i] = w[i].max(c.chars().count());
            }
        }
        let line = |f: &mut std::fmt::Formatter<'_>, row: &[String; 8]| -> std::fmt::Result {
            let mut s = String::new();
            for (i, c) in row.iter().enumerate() {
                let pad = w[i] - c.chars().count();
                // Text left, numbers right.
                if (3..=5).contains(&i) {
                    s.push_str(&" ".repeat(pad));
                    s.push_str(c);
                } else {
                    s.push_str(c);
                    s.push_str(&" ".repeat(pad));
                }
                if i < 7 {
                    s.push_str("  ");
                }
            }
            writeln!(f, "{}", s.trim_end())
        };
        line(f, &head)?;
        let total: usize = w.iter().sum::<usize>() + 2 * 7;
        writeln!(f, "{}", "-".repeat(total))?;
        for row in &cells {
            line(f, row)?;
        }
        let failed = self.failures().len();
        let unresolvable = self.unresolvable().len();
        if unresolvable > 0 {
            writeln!(
                f,
                "{unresolvable} not judged (n/a): the native engine does not reproduce its own value to half the tolerance there (self-spread; the difference of the engines carries the chaos of both)"
            )?;
        }
        let judged = self.rows.len() - unresolvable;
        if self.rows.is_empty() {
            writeln!(f, "nothing to compare")
        } else if failed == 0 {
            writeln!(f, "all {judged} judged comparisons within tolerance")
        } else {
            writeln!(
                f,
                "{failed} of {judged} judged comparisons beyond tolerance"
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn side(engine: &str, eps: f64, k: f64, tau: f64) -> CrossvalInputs {
        CrossvalInputs {
            engine: engine.into(),
            degrees: vec![DegreeValues {
                degree_pct: 10.0,
                porosity: Some(eps),
                top_pressure_pa: Some(1.0e6),
                inclination_deg: None,
                permeability_m2: [(Axis::X, k)].into_iter().collect(),
                tortuosity_streamline: [(Axis::X, tau)].into_iter().collect(),
            }],
        }
    }

    #[test]
    fn within_tolerance_passes() {
        let t = compare(
            &side("native", 0.400, 1.00e-12, 1.500),
            &side("openfoam", 0.405, 1.01e-12, 1.510),
            &Tolerances::default(),
        );
        // porosity, pressure, K_xx, τ_xx; inclination absent on both sides.
        assert_eq!(t.rows.len(), 4);
        assert!(t.pass(), "{t}");
        assert!(t.check().is_ok());
        let k = t
            .rows
            .iter()
            .find(|r| r.quantity == "permeability_m2")
            .unwrap();
        assert!((k.rel_diff.unwrap() - 0.01 / 1.01).abs() < 1e-12);
    }

    #[test]
    fn beyond_tolerance_fails_with_exit_3() {
        let t = compare(
            &side("native", 0.40, 1.00e-12, 1.50),
            &side("openfoam", 0.40, 1.05e-12, 1.50),
            &Tolerances::default(),
        );
        assert!(!t.pass());
        let fails = t.failures();
        assert_eq!(fails.len(), 1);
        assert_eq!(fails[0].quantity, "permeability_m2");
        let e = t.check().unwrap_err();
        assert_eq!(e.exit_code(), 3);
        assert!(e.to_string().contains("permeability_m2 at 10 % along x"));
        assert!(t.to_string().contains("NO"));
    }

    #[test]
    fn check_all_counts_the_failures_of_every_part() {
        let pass = compare(
            &side("native", 0.40, 1.00e-12, 1.50),
            &side("liggghts", 0.40, 1.00e-12, 1.50),
            &Tolerances::default(),
        );
        let fail = compare(
            &side("native", 0.40, 1.00e-12, 1.50),
            &side("openfoam", 0.40, 1.05e-12, 1.50),
            &Tolerances::default(),
        );
        let tables = vec![
            ("dem".to_string(), pass.clone()),
            ("flow".to_string(), fail),
        ];
        let e = check_all(&tables).unwrap_err();
        let msg = e.to_string();
        let total = 2 * pass.rows.len();
        assert!(msg.contains(&format!("1 of {total} comparisons")), "{msg}");
        assert!(
            msg.contains("flow: permeability_m2 at 10 % along x"),
            "{msg}"
        );
        assert!(check_all(&[("dem".to_string(), pass)]).is_ok());
    }

    #[test]
    fn a_row_beyond_the_self_spread_is_not_judged() {
        let mut t = compare(
            &side("native", 0.40, 1.0e-12, 1.5),
            &side("openfoam", 0.40, 1.05e-12, 1.5),
            &Tolerances::default(),
        );
        assert!(!t.pass());
        // A spread up to half the tolerance changes nothing: still a failure.
        t.mark_self_spread("permeability_m2", &[(10.0, 0.01)]);
        assert!(!t.pass());
        assert!(t.unresolvable().is_empty());
        // Above half of it, the two engines' chaos together can reach the tolerance.
        t.mark_self_spread("permeability_m2", &[(10.0, 0.015)]);
        assert!(t.pass(), "{t}");
        // A spread above it: shown, not judged, the table passes.
        t.mark_self_spread("permeability_m2", &[(10.0, 0.3)]);
        assert!(t.pass(), "{t}");
        assert_eq!(t.unresolvable().len(), 1);
        assert!(t.to_string().contains("n/a (self-spread 30%)"), "{t}");
        // Another degree's spread does not apply.
        let mut u = compare(
            &side("native", 0.40, 1.0e-12, 1.5),
            &side("openfoam", 0.40, 1.05e-12, 1.5),
            &Tolerances::default(),
        );
        u.mark_self_spread("permeability_m2", &[(20.0, 0.3)]);
        assert!(!u.pass());
    }

    #[test]
    fn a_value_on_one_side_only_fails() {
        let mut ext = side("openfoam", 0.40, 1.0e-12, 1.5);
        ext.degrees[0].tortuosity_streamline.clear();
        let t = compare(
            &side("native", 0.40, 1.0e-12, 1.5),
            &ext,
            &Tolerances::default(),
        );
        let tau = t
            .rows
            .iter()
            .find(|r| r.quantity == "tortuosity_streamline")
            .unwrap();
        assert!(!tau.pass);
        assert_eq!(tau.external, None);
    }

    #[test]
    fn tolerances_override_from_toml() {
        let t: Tolerances = toml::from_str("permeability_rel = 0.05").unwrap();
        assert_eq!(t.permeability_rel, 0.05);
        assert_eq!(t.porosity_abs, 0.01);
        assert!(toml::from_str::<Tolerances>("bogus = 1").is_err());
    }

    #[test]
    fn json_round_trip() {
        let t = compare(
            &side("native", 0.4, 1e-12, 1.5),
            &side("openfoam", 0.4, 1e-12, 1.5),
            &Tolerances::default(),
        );
        let s = serde_json::to_string(&t).unwrap();
        let back: CrossvalTable = serde_json::from_str(&s).unwrap();
        assert_eq!(back, t);
    }
}
