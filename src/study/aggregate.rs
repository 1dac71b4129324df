//! The study's tables over its members: `results.csv` (every member's rows with
//! `realisation` and `seed` appended), `summary.csv` and `summary.md` (mean,
//! standard deviation and 95 % Student-t interval per case, degree and property).
//!
//! The members' `results.csv` are read generically: every column whose values
//! all parse as numbers is summarised, so columns added to the per-run table
//! flow through without changes here.

use super::index::Member;
use super::stats::Summary;
use crate::{Error, Result};
use std::path::Path;

/// Columns that identify a row rather than measure something.
const KEY_COLUMNS: [&str; 4] = ["case", "degree_pct", "realisation", "seed"];

/// Every member's rows, one table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl StudyTable {
    fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// One summarised property of one case at one degree.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    pub case: String,
    pub degree_pct: String,
    pub property: String,
    pub summary: Summary,
}

fn csv_err(path: &Path, e: csv::Error) -> Error {
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        other => Error::input(path, format!("cannot read as CSV: {other:?}")),
    }
}

/// Read the members' `results.csv` (`(member, path)`) into one table.
pub fn read_members(members: &[(Member, std::path::PathBuf)]) -> Result<StudyTable> {
    let mut table = StudyTable::default();
    let mut member_cols: Vec<String> = Vec::new();
    let mut per_member = Vec::new();
    for (m, path) in members {
        let mut r = csv::Reader::from_path(path).map_err(|e| csv_err(path, e))?;
        let header: Vec<String> = r
            .headers()
            .map_err(|e| csv_err(path, e))?
            .iter()
            .map(str::to_string)
            .collect();
        for h in &header {
            if !member_cols.contains(h) {
                member_cols.push(h.clone());
            }
        }
        let mut rows = Vec::new();
        for rec in r.records() {
            let rec = rec.map_err(|e| csv_err(path, e))?;
            rows.push(rec.iter().map(str::to_string).collect::<Vec<String>>());
        }
        per_member.push((m, header, rows));
    }
    table.header = member_cols.clone();
    table.header.push("realisation".into());
    table.header.push("seed".into());
    for (m, header, rows) in per_member {
        for row in rows {
            let mut out: Vec<String> = member_cols
                .iter()
                .map(|c| {
                    header
                        .iter()
                        .position(|h| h == c)
                        .and_then(|i| row.get(i).cloned())
                        .unwrap_or_default()
                })
                .collect();
            out.push(m.realisation.to_string());
            out.push(m.seed.to_string());
            table.rows.push(out);
        }
    }
    Ok(table)
}

/// Write the table as CSV.
pub fn write_table(path: &Path, table: &StudyTable) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(&table.header)
        .map_err(|e| csv_err(path, e))?;
    for r in &table.rows {
        w.write_record(r).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// Columns every non-blank value of which is a number (and at least one is).
fn numeric_columns(table: &StudyTable) -> Vec<usize> {
    (0..table.header.len())
        .filter(|&c| !KEY_COLUMNS.contains(&table.header[c].as_str()))
        .filter(|&c| {
            let vals: Vec<&str> = table
                .rows
                .iter()
                .filter_map(|r| r.get(c).map(|s| s.trim()))
                .filter(|s| !s.is_empty())
                .collect();
            !vals.is_empty() && vals.iter().all(|v| v.parse::<f64>().is_ok())
        })
        .collect()
}

/// Summaries per (case, degree) in first-seen order, and per numeric property in column order.
pub fn summarise(table: &StudyTable) -> Vec<SummaryRow> {
    let (Some(ci), Some(di)) = (table.col("case"), table.col("degree_pct")) else {
        return Vec::new();
    };
    let mut groups: Vec<(String, String)> = Vec::new();
    for r in &table.rows {
        let key = (r[ci].clone(), r[di].clone());
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    let cols = numeric_columns(table);
    let mut out = Vec::new();
    for (case, degree) in groups {
        let rows: Vec<&Vec<String>> = table
            .rows
            .iter()
            .filter(|r| r[ci] == case && r[di] == degree)
            .collect();
        for &c in &cols {
            let vals: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.get(c).and_then(|s| s.trim().parse::<f64>().ok()))
                .collect();
            if let Some(summary) = Summary::of(&vals) {
                out.push(SummaryRow {
                    case: case.clone(),
                    degree_pct: degree.clone(),
                    property: table.header[c].clone(),
                    summary,
                });
            }
        }
    }
    out
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// `summary.csv`: one row per case, degree and property.
pub fn write_summary_csv(path: &Path, rows: &[SummaryRow]) -> Result<()> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    let header = [
        "case",
        "degree_pct",
        "property",
        "n",
        "mean",
        "std",
        "ci95_low",
        "ci95_high",
        "ci95_half",
    ];
    w.write_record(header).map_err(|e| csv_err(path, e))?;
    for r in rows {
        let s = &r.summary;
        let (lo, hi) = s.ci95().map_or((None, None), |(l, h)| (Some(l), Some(h)));
        w.write_record([
            r.case.clone(),
            r.degree_pct.clone(),
            r.property.clone(),
            s.n.to_string(),
            s.mean.to_string(),
            opt(s.std),
            opt(lo),
            opt(hi),
            opt(s.ci95_half),
        ])
        .map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| Error::io(path, e))
}

/// A number with four significant digits, plain or in exponent form.
pub fn sig4(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        format!("{:.4}", x)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.3e}")
    }
}

/// "mean ± half (n)" or "mean (n = 1)".
pub fn cell(s: &Summary) -> String {
    match s.ci95_half {
        Some(h) => format!("{} ± {} (n = {})", sig4(s.mean), sig4(h), s.n),
        None => format!("{} (n = {})", sig4(s.mean), s.n),
    }
}

/// `summary.md`: per case, a table of property × degree with mean ± 95 % half-width.
pub fn summary_markdown(
    name: &str,
    members: &[Member],
    rows: &[SummaryRow],
    member_notes: &[(String, Vec<String>)],
) -> String {
    let mut s = format!("# Study {name}\n\n");
    s.push_str(&format!(
        "{} member run(s). Each cell: mean ± half-width of the 95 % Student-t interval of the mean over realisations (n = realisations with a value; no interval for n = 1).\n\n",
        members.len()
    ));
    let mut cases: Vec<&str> = Vec::new();
    for m in members {
        if !cases.contains(&m.case.as_str()) {
            cases.push(&m.case);
        }
    }
    for case in cases {
        let seeds: Vec<String> = members
            .iter()
            .filter(|m| m.case == case)
            .map(|m| m.seed.to_string())
            .collect();
        s.push_str(&format!("## {case} (seeds {})\n\n", seeds.join(", ")));
        let mine: Vec<&SummaryRow> = rows.iter().filter(|r| r.case == case).collect();
        let mut degrees: Vec<&str> = Vec::new();
        let mut props: Vec<&str> = Vec::new();
        for r in &mine {
            if !degrees.contains(&r.degree_pct.as_str()) {
                degrees.push(&r.degree_pct);
            }
            if !props.contains(&r.property.as_str()) {
                props.push(&r.property);
            }
        }
        if mine.is_empty() {
            s.push_str("No finished results yet.\n\n");
            continue;
        }
        s.push_str("| property |");
        for d in &degrees {
            s.push_str(&format!(" {d} % |"));
        }
        s.push_str("\n|---|");
        for _ in &degrees {
            s.push_str("---|");
        }
        s.push('\n');
        for p in props {
            s.push_str(&format!("| {p} |"));
            for d in &degrees {
                let c = mine
                    .iter()
                    .find(|r| r.property == p && r.degree_pct == *d)
                    .map(|r| cell(&r.summary))
                    .unwrap_or_default();
                s.push_str(&format!(" {c} |"));
            }
            s.push('\n');
        }
        s.push('\n');
    }
    s.push_str("## Members\n\n");
    for (dir, notes) in member_notes {
        s.push_str(&format!(
            "- `{dir}`: its own tables, warnings and figures are in `{dir}/results/summary.md`"
        ));
        if notes.is_empty() {
            s.push('\n');
        } else {
            s.push_str(&format!("; not finished: {}\n", notes.join(", ")));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numeric_columns_are_summarised_per_case_and_degree() {
        let table = StudyTable {
            header: [
                "case",
                "degree_pct",
                "flow_engine",
                "porosity",
                "k",
                "realisation",
                "seed",
            ]
            .map(String::from)
            .to_vec(),
            rows: vec![
                ["a", "0", "native", "0.4", "", "1", "1"]
                    .map(String::from)
                    .to_vec(),
                ["a", "0", "native", "0.5", "2e-13", "2", "2"]
                    .map(String::from)
                    .to_vec(),
                ["a", "10", "native", "0.3", "1e-13", "1", "1"]
                    .map(String::from)
                    .to_vec(),
            ],
        };
        let rows = summarise(&table);
        let props: Vec<(&str, &str)> = rows
            .iter()
            .map(|r| (r.degree_pct.as_str(), r.property.as_str()))
            .collect();
        assert_eq!(
            props,
            [
                ("0", "porosity"),
                ("0", "k"),
                ("10", "porosity"),
                ("10", "k")
            ]
        );
        assert_eq!(rows[0].summary.n, 2);
        assert!((rows[0].summary.mean - 0.45).abs() < 1e-12);
        assert!(rows[0].summary.ci95_half.unwrap().is_finite());
        assert_eq!(rows[1].summary.n, 1); // the blank cell is not a value
    }
}
