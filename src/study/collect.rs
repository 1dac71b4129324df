//! `calsim collect STUDYDIR`: each member's own `results/` (as for one run),
//! then the study's `results/`: `results.csv` (one row per member and degree),
//! `summary.csv` and `summary.md` (mean, std, 95 % interval per property).

use super::aggregate::{self, SummaryRow};
use super::index::StudyDir;
use crate::{Error, Result};
use std::path::PathBuf;

/// What collecting a study wrote.
#[derive(Debug, Clone)]
pub struct StudyCollected {
    pub out_dir: PathBuf,
    pub results_csv: PathBuf,
    pub summary_csv: PathBuf,
    pub summary_md: PathBuf,
    /// Rows of the study's `results.csv`.
    pub rows: usize,
    pub summary: Vec<SummaryRow>,
    /// Per member: its directory and what it has not finished.
    pub missing: Vec<(String, Vec<String>)>,
    /// `STUDYDIR/report/`: the figures (PNG, SVG, CSV behind each).
    pub figures: Vec<PathBuf>,
}

/// Collect every member, then aggregate (see the module doc).
pub fn collect_study(study: &StudyDir) -> Result<StudyCollected> {
    let index = study.load()?;
    let mut inputs = Vec::new();
    let mut missing = Vec::new();
    for m in &index.members {
        let rd = study.member(m);
        // Members' stale items count as not finished, as in `calsim collect`.
        let stale = |d: &std::path::Path| {
            crate::workflow::status::stale_dirs(&crate::workflow::RunDir::new(d))
        };
        let info =
            crate::report::collect::collect_current(std::slice::from_ref(&rd.root), None, &stale)?;
        missing.push((m.dir.clone(), info.missing.clone()));
        inputs.push((m.clone(), info.results_csv));
    }
    let out = study.results();
    crate::io::output_path::check_dir("results directory", &out)?;
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let table = aggregate::read_members(&inputs)?;
    let results_csv = out.join("results.csv");
    aggregate::write_table(&results_csv, &table)?;
    let summary = aggregate::summarise(&table);
    let summary_csv = out.join("summary.csv");
    aggregate::write_summary_csv(&summary_csv, &summary)?;
    let summary_md = out.join("summary.md");
    let md = aggregate::summary_markdown(&index.name, &index.members, &summary, &missing);
    std::fs::write(&summary_md, md).map_err(|e| Error::io(&summary_md, e))?;

    // Figures with error bars, in report/.
    let mut cases: Vec<(String, bool)> = Vec::new();
    for m in &index.members {
        if cases.iter().all(|(c, _)| *c != m.case) {
            let case = crate::workflow::run::load_resolved(&study.member(m))?;
            let ellipsoid = case.particles.shape == crate::case::Shape::Ellipsoid;
            cases.push((m.case.clone(), ellipsoid));
        }
    }
    let at = |case: &str, property: &str| -> Vec<(f64, f64, Option<f64>, usize)> {
        summary
            .iter()
            .filter(|r| r.case == case && r.property == property)
            .filter_map(|r| {
                let d = r.degree_pct.parse::<f64>().ok()?;
                Some((d, r.summary.mean, r.summary.ci95_half, r.summary.n))
            })
            .collect()
    };
    let figs = crate::report::study_plots::study_figures(&cases, &at);
    let figures =
        crate::report::study_plots::draw_study_figures(&figs, &study.root.join("report"))?;
    Ok(StudyCollected {
        figures,
        out_dir: out,
        results_csv,
        summary_csv,
        summary_md,
        rows: table.rows.len(),
        summary,
        missing,
    })
}

/// A terminal table of the headline properties: mean ± 95 % half-width.
pub fn terminal_table(summary: &[SummaryRow]) -> String {
    const SHOWN: [(&str, &str); 4] = [
        ("porosity", "porosity"),
        ("permeability_xx_m2", "K_xx m²"),
        ("permeability_yy_m2", "K_yy m²"),
        ("permeability_zz_m2", "K_zz m²"),
    ];
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in summary {
        let k = (r.case.as_str(), r.degree_pct.as_str());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let mut s = format!("{:<16} {:>8} {:>3}", "case", "degree %", "n");
    for (_, label) in SHOWN {
        s.push_str(&format!(" {label:>24}"));
    }
    s.push('\n');
    for (case, deg) in keys {
        let find = |p: &str| {
            summary
                .iter()
                .find(|r| r.case == case && r.degree_pct == deg && r.property == p)
        };
        let n = find("porosity").map(|r| r.summary.n).unwrap_or(0);
        s.push_str(&format!("{case:<16} {deg:>8} {n:>3}"));
        for (p, _) in SHOWN {
            let c = find(p)
                .map(|r| match r.summary.ci95_half {
                    Some(h) => format!(
                        "{} ± {}",
                        aggregate::sig4(r.summary.mean),
                        aggregate::sig4(h)
                    ),
                    None => aggregate::sig4(r.summary.mean),
                })
                .unwrap_or_else(|| "–".into());
            s.push_str(&format!(" {c:>24}"));
        }
        s.push('\n');
    }
    s
}
