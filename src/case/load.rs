//! Reading a case file: TOML syntax, schema version, serde, then validation —
//! each failure an [`Error::Case`] naming the file, line, field and fix.

use super::schema::{Case, SCHEMA_VERSION};
use super::spans::{line_of, line_of_path, path_at};
use super::validate::{validate, Finding, Severity};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// A case that parsed and validated, with its doubtful points.
#[derive(Debug, Clone)]
pub struct LoadedCase {
    pub case: Case,
    /// Warnings, already formatted as `file:line: field = value: message`.
    pub warnings: Vec<String>,
    /// The file's text as read.
    pub text: String,
    pub path: PathBuf,
}

/// Largest case file read: the longest preset with every comment is about 10 KiB, and a
/// size table of a thousand rows stays under 100 KiB.
pub const MAX_CASE_FILE_BYTES: u64 = 1 << 20;

/// Read, parse and validate a case file (a regular file of at most
/// [`MAX_CASE_FILE_BYTES`]; a FIFO or device is refused before it is opened).
pub fn load_case(path: &Path) -> Result<LoadedCase> {
    let bytes =
        crate::io::user_file::read_user_file_limited(path, "case file", MAX_CASE_FILE_BYTES)?;
    let text = String::from_utf8(bytes).map_err(|_| Error::Case {
        file: path.to_path_buf(),
        line: None,
        field: String::new(),
        value: None,
        message: "is not UTF-8 text: a case file is TOML".into(),
    })?;
    parse_case(&text, path)
}

/// Parse and validate case text; `path` is used in messages only.
pub fn parse_case(text: &str, path: &Path) -> Result<LoadedCase> {
    let err =
        |line: Option<usize>, field: &str, value: Option<String>, message: String| Error::Case {
            file: path.to_path_buf(),
            line,
            field: field.to_string(),
            value,
            message,
        };
    if text.trim().is_empty() {
        return Err(err(
            None,
            "",
            None,
            "the file is empty: a case needs at least `schema = 1`, `name` and a [particles] table (`calsim init DIR` writes a complete one)".into(),
        ));
    }
    // 1. TOML syntax.
    let table: toml::Table = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        err(
            line,
            "",
            None,
            format!("not valid TOML: {}", e.message().trim()),
        )
    })?;
    if table.is_empty() {
        return Err(err(
            None,
            "",
            None,
            "the file is empty (no keys): a case needs at least `schema = 1`, `name` and a [particles] table (`calsim init DIR` writes a complete one)".into(),
        ));
    }
    // 2. Schema version first, so an old or new file gets a clear message.
    match table.get("schema") {
        None => {
            return Err(err(
                None,
                "schema",
                None,
                format!(
                    "missing: the first line of a case file must be `schema = {SCHEMA_VERSION}`"
                ),
            ))
        }
        Some(toml::Value::Integer(v)) if *v == SCHEMA_VERSION as i64 => {}
        Some(v) => {
            return Err(err(
                line_of_path(text, "schema"),
                "schema",
                Some(v.to_string()),
                format!("this calsim reads schema version {SCHEMA_VERSION} only"),
            ))
        }
    }
    // 3. Types, unknown and missing keys.
    let case: Case = toml::from_str(text).map_err(|e| {
        let span = e.span();
        let line = span.as_ref().map(|s| line_of(text, s.start));
        // A key missing from the top level comes with the whole document as its span,
        // which would name the document's first key as the table it is missing from.
        let whole_document = span
            .as_ref()
            .is_some_and(|s| s.start == 0 && s.end >= text.trim_end().len());
        let mut field = span
            .as_ref()
            .filter(|_| !whole_document)
            .and_then(|s| path_at(text, s))
            .unwrap_or_default();
        if e.message().trim_start().starts_with("missing field") {
            field = table_holding_missing_key(&table, &field);
        }
        let (message, value) = explain_serde(e.message(), &mut field);
        err(line, &field, value, message)
    })?;
    let mut case = case;
    // The voxel a case does not set is chosen from its particles (`resolution::default_voxel_um`).
    let sets_voxel = table
        .get("pore")
        .and_then(|p| p.as_table())
        .is_some_and(|p| p.contains_key("voxel_size_um"));
    if !sets_voxel {
        if let Some(v) = super::resolution::default_voxel_um(&case) {
            case.pore.voxel_size_um = v;
        }
    }
    // 4. Ranges and physics.
    let findings = validate(&case);
    let fmt = |f: &Finding| {
        err(
            line_of_finding(text, f),
            &f.field,
            value_of(f),
            f.message.clone(),
        )
        .to_string()
    };
    let errors: Vec<&Finding> = findings
        .iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    if let Some(first) = errors.first() {
        let line = line_of_finding(text, first);
        let mut message = first.message.clone();
        if errors.len() > 1 {
            let rest: Vec<String> = errors[1..].iter().map(|f| fmt(f)).collect();
            message = format!("{message}\n{}", rest.join("\n"));
        }
        return Err(err(line, &first.field, value_of(first), message));
    }
    let warnings = findings
        .iter()
        .filter(|f| f.severity == Severity::Warning)
        .map(|f| format!("warning: {}", fmt(f)))
        .collect();
    Ok(LoadedCase {
        case,
        warnings,
        text: text.to_string(),
        path: path.to_path_buf(),
    })
}

/// The table a missing key is missing from. Its span may land on a plain key: for the top
/// level toml gives an empty span at the start of the document, which lies on the first
/// key when no comment comes before it (`schema = 1` alone would read `schema.name`). A
/// `field` that names a value other than a table is cut to the table holding it.
fn table_holding_missing_key(doc: &toml::Table, field: &str) -> String {
    let mut table = doc;
    let mut held = Vec::new();
    for part in field.split('.').filter(|p| !p.is_empty()) {
        match table.get(part) {
            Some(toml::Value::Table(inner)) => {
                table = inner;
                held.push(part);
            }
            Some(_) => return held.join("."),
            None => break,
        }
    }
    field.to_string()
}

/// The line of a finding's field; of its list when an element has no own span; of its
/// table when the key is not written (a default that conflicts with another key).
fn line_of_finding(text: &str, f: &Finding) -> Option<usize> {
    line_of_path(text, &f.field)
        .or_else(|| line_of_path(text, &field_base(&f.field)))
        .or_else(|| {
            let (table, _) = f.field.rsplit_once('.')?;
            line_of_path(text, table)
        })
}

/// The finding's value for the message (none when the check gave none).
fn value_of(f: &Finding) -> Option<String> {
    (!f.value.is_empty()).then(|| f.value.clone())
}

/// `a.b[3]` → `a.b` (for locating a list's line when an element has no own span).
fn field_base(field: &str) -> String {
    match field.find('[') {
        Some(i) => field[..i].to_string(),
        None => field.to_string(),
    }
}

/// Turn serde's wording into calsim's: `(message, value)`; may refine `field`.
fn explain_serde(raw: &str, field: &mut String) -> (String, Option<String>) {
    let raw = raw.trim();
    if let Some(rest) = raw.strip_prefix("unknown field `") {
        let name = rest.split('`').next().unwrap_or("");
        let allowed = rest
            .split_once("expected ")
            .map(|(_, a)| a.trim_end_matches('.').to_string())
            .unwrap_or_default();
        let table = field
            .rsplit_once('.')
            .map(|(t, _)| t.to_string())
            .unwrap_or_default();
        *field = if table.is_empty() {
            name.to_string()
        } else {
            format!("{table}.{name}")
        };
        // When the span is the key itself, `field` already ends in the name.
        if field.ends_with(&format!("{name}.{name}")) {
            *field = field.trim_end_matches(&format!(".{name}")).to_string();
        }
        let msg = if allowed.is_empty() {
            "unknown key (check the spelling; `calsim init DIR` writes every allowed key)"
                .to_string()
        } else {
            format!("unknown key; allowed here: {allowed}")
        };
        return (msg, None);
    }
    if let Some(rest) = raw.strip_prefix("missing field `") {
        let name = rest.split('`').next().unwrap_or("");
        *field = if field.is_empty() {
            name.to_string()
        } else {
            format!("{field}.{name}")
        };
        return (
            "missing required key (`calsim init DIR` writes a complete case file)".into(),
            None,
        );
    }
    if let Some(rest) = raw.strip_prefix("invalid value: integer `") {
        let value = rest.split('`').next().unwrap_or("").to_string();
        if rest.contains("expected usize")
            || rest.contains("expected u64")
            || rest.contains("expected u32")
        {
            let what = if value.starts_with('-') {
                "must be a positive integer"
            } else {
                "is too large"
            };
            return (what.into(), Some(value));
        }
        return (raw.to_string(), Some(value));
    }
    if let Some(rest) = raw.strip_prefix("invalid type: ") {
        // "string \"abc\", expected f64" / "floating point `1.5`, expected usize"
        let (got, expected) = rest.split_once(", expected ").unwrap_or((rest, ""));
        // The value is quoted in backticks (numbers) or written as a string literal.
        let value = match (got.find('`'), got.rfind('`')) {
            (Some(a), Some(b)) if b > a => got[a + 1..b].to_string(),
            _ => got
                .split_once(' ')
                .map(|(_, v)| v.to_string())
                .unwrap_or_else(|| got.to_string()),
        };
        let want = match expected.trim_end_matches('.') {
            "f64" | "f32" => "must be a number".to_string(),
            "usize" | "u64" | "u32" => "must be a positive integer".to_string(),
            "a boolean" | "bool" => "must be true or false".to_string(),
            "a string" => "must be a string in double quotes".to_string(),
            "a sequence" => "must be a list in square brackets".to_string(),
            other if other.starts_with("struct ") => {
                "must be a table: write it as a [section] with its keys (`calsim init DIR` writes every key)".to_string()
            }
            other => format!("has the wrong type: expected {other}"),
        };
        return (want, Some(value));
    }
    if raw.contains("did not match any variant of untagged enum DiameterSpec") {
        return (
            "must be a number (µm), a { min, max } table, or a list of [diameter_um, volume_fraction] pairs".into(),
            None,
        );
    }
    if let Some(rest) = raw.strip_prefix("unknown variant `") {
        let value = rest.split('`').next().unwrap_or("").to_string();
        let allowed = rest
            .split_once("expected ")
            .map(|(_, a)| a.to_string())
            .unwrap_or_default();
        return (
            format!("not an allowed value; expected {allowed}"),
            Some(format!("\"{value}\"")),
        );
    }
    (raw.to_string(), None)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error_of(text: &str) -> String {
        parse_case(text, Path::new("c.toml"))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn a_missing_key_names_the_table_it_is_missing_from() {
        for text in [
            "schema = 1\n",
            "schema = 1\nseed = 3\n",
            "schema = 1\n[box]\nside_um = 50\n",
        ] {
            let e = error_of(text);
            assert!(e.contains(": name: missing required key"), "{text:?}: {e}");
        }
        let e = error_of("schema = 1\nname = \"x\"\n");
        assert!(e.contains(": particles: missing required key"), "{e}");
        let e = error_of(
            "schema = 1\nname = \"x\"\n[particles]\nshape = \"sphere\"\ndiameter_um = 5\n",
        );
        assert!(e.contains("particles.count: missing required key"), "{e}");
    }
}
