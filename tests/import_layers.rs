//! The direction of module imports: no module reaches up into the layers that drive it.
//!
//! Every file under `src/` is cut into Rust tokens ([`lex`]: comments, doc comments,
//! strings and character literals are not code) and every path that names another
//! top-level module is collected: `crate::x` wherever it stands (`use` trees and their groups, code,
//! macro calls such as `format!`) and `super::` chains that climb to the crate root.
//! Each reference is then held against [`RULES`].
//!
//! The layers, from the bottom: `model` (the data every stage shares); the stage engines
//! (`dem`, `flow`, `pore`, `cell`, `metrics`, `io`); `engine` (adapters of the external
//! tools: LIGGGHTS, OpenFOAM, PyBaMM); `report` (reading, comparing and writing results);
//! `workflow` (running the stages of one run); `study` (many runs); `cli` (commands).
//! `case`, `figure` and `error` are shared by all of them.
//!
//! [`ALLOWED`] lists the known exceptions. It is empty; an entry that no longer matches an
//! import fails the test, so the list can only shrink.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The stage engines: they compute, and know nothing of who runs them.
const STAGES: &[&str] = &["dem", "flow", "pore", "cell", "metrics", "io", "model"];

/// `(importers, forbidden targets, why)`.
const RULES: &[(&[&str], &[&str], &str)] = &[
    (
        STAGES,
        &["workflow", "report", "study", "cli", "engine"],
        "a stage engine is called by the layers above it and never calls them",
    ),
    (
        &["model"],
        &[
            "case", "dem", "flow", "pore", "cell", "metrics", "io", "figure",
        ],
        "model is the data every stage shares; it depends on no stage",
    ),
    (
        &["io"],
        &["dem", "flow", "pore", "cell", "metrics"],
        "io reads and writes the formats of model data; the stages call it, not the reverse",
    ),
    (
        &["engine"],
        &["workflow", "report", "study", "cli"],
        "an external-tool adapter is run by the workflow and never drives it",
    ),
    (
        &["report"],
        &["workflow", "study", "cli"],
        "reports read what the workflow wrote; the workflow calls them",
    ),
    (
        &["workflow"],
        &["study", "cli"],
        "one run knows nothing of studies or commands",
    ),
    (&["study"], &["cli"], "a study is driven by its command"),
];

/// Known exceptions: `(file under src/, target module, why it is still there)`.
///
/// Empty since the last upward imports moved to their one home: the degree label
/// (`model::format_degree`, formerly reached by `engine` and `report` through `workflow`),
/// the cell engine dispatch (`workflow::engines::run_cell`, formerly `cell` calling
/// `engine::pybamm`), the traced streamline (`model::Streamline`, formerly `io` reaching
/// into `metrics`) and the solid-mask reader of `collect` (`io::image`, formerly through
/// `workflow`). Add an entry only with its reason and a plan to remove it.
const ALLOWED: &[(&str, &str, &str)] = &[];

/// One reference from a file to another top-level module.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Import {
    /// Path under `src/`, `/`-separated.
    file: String,
    /// The path as written, up to the module it names (`crate::workflow`).
    path: String,
    from: String,
    to: String,
}

/// The top-level modules of the crate: `src/NAME.rs` and `src/NAME/`.
fn top_modules(src: &Path) -> BTreeSet<String> {
    std::fs::read_dir(src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter_map(|p| {
            let name = p.file_stem()?.to_str()?.to_string();
            let is_module = p.is_dir() || p.extension().is_some_and(|e| e == "rs");
            (is_module && name != "lib" && name != "main").then_some(name)
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file: `src/a/b.rs` and `src/a/b/mod.rs` are `[a, b]`; `lib.rs`
/// and `main.rs` are the root (`[]`).
fn module_path(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if parts.is_empty() && (stem == "lib" || stem == "main") {
        return parts;
    }
    if stem != "mod" {
        parts.push(stem.to_string());
    }
    parts
}

/// A token of Rust source, as far as paths need it.
#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Punct(char),
    /// A bracketed group: its opening bracket and what is inside.
    Group(char, Vec<Tok>),
}

/// Cut Rust source into [`Tok`]s, skipping white space, comments (line, nested block,
/// doc), string, raw-string, byte and character literals, numbers and lifetimes.
/// A hand-written lexer rather than a parser crate: a new dependency shared with the
/// proc macros would change their build and rebuild every dependency, for a scan that
/// needs only to tell code from comments and strings.
fn lex(src: &str) -> Vec<Tok> {
    let c: Vec<char> = src.chars().collect();
    let mut stack: Vec<(char, Vec<Tok>)> = vec![(' ', Vec::new())];
    let mut i = 0;
    // Index just past a quoted literal whose opening quote is at `i`.
    let skip_quoted = |mut i: usize, quote: char| {
        i += 1;
        while i < c.len() && c[i] != quote {
            i += if c[i] == '\\' { 2 } else { 1 };
        }
        i + 1
    };
    while i < c.len() {
        let ch = c[i];
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            i = skip_quoted(i, '"');
        } else if ch == '\'' {
            if c.get(i + 1) == Some(&'\\') {
                i = skip_quoted(i, '\'');
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3; // 'x'
            } else {
                i += 1; // a lifetime: its name follows as an identifier
            }
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let raw = matches!(word.as_str(), "r" | "br" | "cr");
            let quoted = matches!(word.as_str(), "b" | "c");
            let hashes = c[i..].iter().take_while(|&&h| h == '#').count();
            if raw && c.get(i + hashes) == Some(&'"') {
                // r#"…"#: the closing quote is followed by as many #.
                i += hashes + 1;
                while i < c.len()
                    && !(c[i] == '"' && (1..=hashes).all(|k| c.get(i + k) == Some(&'#')))
                {
                    i += 1;
                }
                i += 1 + hashes;
            } else if quoted && c.get(i) == Some(&'"') {
                i = skip_quoted(i, '"');
            } else if word == "b" && c.get(i) == Some(&'\'') {
                i = skip_quoted(i, '\'');
            } else {
                stack.last_mut().unwrap().1.push(Tok::Ident(word));
            }
        } else if ch.is_ascii_digit() {
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
        } else if matches!(ch, '(' | '[' | '{') {
            stack.push((ch, Vec::new()));
            i += 1;
        } else if matches!(ch, ')' | ']' | '}') {
            let (open, inner) = stack.pop().unwrap();
            assert!(!stack.is_empty(), "unbalanced {ch}");
            stack.last_mut().unwrap().1.push(Tok::Group(open, inner));
            i += 1;
        } else {
            stack.last_mut().unwrap().1.push(Tok::Punct(ch));
            i += 1;
        }
    }
    assert_eq!(stack.len(), 1, "unclosed bracket");
    stack.pop().unwrap().1
}

/// Collects the references of one file.
struct Scanner<'a> {
    tops: &'a BTreeSet<String>,
    /// The file's module path plus the inline modules (`mod tests { … }`) we are inside.
    module: Vec<String>,
    /// `(path as written, target module)`.
    found: Vec<(String, String)>,
}

/// `::` at `toks[i..i + 2]`.
fn is_path_sep(toks: &[Tok], i: usize) -> bool {
    toks.get(i) == Some(&Tok::Punct(':')) && toks.get(i + 1) == Some(&Tok::Punct(':'))
}

fn is_ident(t: Option<&Tok>, word: &str) -> bool {
    matches!(t, Some(Tok::Ident(w)) if w == word)
}

/// The first name of each item of a `{a::x, b, c::{y, z}}` group (`self` and `*` name none).
fn group_heads(inner: &[Tok]) -> Vec<String> {
    let mut heads = Vec::new();
    let mut at_start = true;
    for t in inner {
        match t {
            Tok::Punct(',') => at_start = true,
            Tok::Ident(id) if at_start => {
                if id != "self" {
                    heads.push(id.clone());
                }
                at_start = false;
            }
            _ => at_start = false,
        }
    }
    heads
}

impl Scanner<'_> {
    fn record(&mut self, prefix: &str, name: &str) {
        if self.tops.contains(name) {
            self.found
                .push((format!("{prefix}::{name}"), name.to_string()));
        }
    }

    /// What a path prefix leads to after the `::` at `toks[j]`: one name, or the heads of
    /// a `{…}` group.
    fn names_after(&mut self, toks: &[Tok], j: usize, prefix: &str) {
        match toks.get(j + 2) {
            Some(Tok::Ident(name)) => self.record(prefix, name),
            Some(Tok::Group('{', inner)) => {
                for h in group_heads(inner) {
                    self.record(prefix, &h);
                }
            }
            _ => {}
        }
    }

    fn scan(&mut self, toks: &[Tok]) {
        let mut i = 0;
        while i < toks.len() {
            match &toks[i] {
                // An inline module: `super` inside it climbs one level more.
                Tok::Ident(id) if id == "mod" => {
                    if let (Some(Tok::Ident(name)), Some(Tok::Group('{', inner))) =
                        (toks.get(i + 1), toks.get(i + 2))
                    {
                        self.module.push(name.clone());
                        self.scan(inner);
                        self.module.pop();
                        i += 3;
                        continue;
                    }
                }
                // `crate::name` (a `pub(crate)` visibility has no `::` and is passed over).
                Tok::Ident(id) if id == "crate" && is_path_sep(toks, i + 1) => {
                    self.names_after(toks, i + 1, "crate");
                }
                // `super::super::name`: out of the file's top-level module only when the
                // chain climbs to the crate root.
                Tok::Ident(id) if id == "super" && is_path_sep(toks, i + 1) => {
                    let mut ups = 1;
                    let mut j = i + 1;
                    while is_ident(toks.get(j + 2), "super") && is_path_sep(toks, j + 3) {
                        ups += 1;
                        j += 3;
                    }
                    if ups >= self.module.len() {
                        let prefix = vec!["super"; ups].join("::");
                        self.names_after(toks, j, &prefix);
                    }
                    i = j;
                }
                Tok::Group(_, inner) => self.scan(inner),
                _ => {}
            }
            i += 1;
        }
    }
}

/// Every reference of `source` (a file at module path `module`) to a top-level module:
/// `(path as written, target module)`.
fn scan_source(
    source: &str,
    module: Vec<String>,
    tops: &BTreeSet<String>,
) -> Vec<(String, String)> {
    let mut s = Scanner {
        tops,
        module,
        found: Vec::new(),
    };
    s.scan(&lex(source));
    s.found
}

/// Every reference between two different top-level modules in `src/`.
fn scan_crate() -> Vec<Import> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let tops = top_modules(&src);
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut out = BTreeSet::new();
    for f in files {
        let rel = f.strip_prefix(&src).unwrap();
        let module = module_path(rel);
        let Some(from) = module.first().cloned() else {
            continue; // lib.rs and main.rs sit above every module
        };
        let text = std::fs::read_to_string(&f).unwrap();
        let name = rel.to_string_lossy().replace('\\', "/");
        for (path, to) in scan_source(&text, module, &tops) {
            if to != from {
                out.insert(Import {
                    file: name.clone(),
                    path,
                    from: from.clone(),
                    to,
                });
            }
        }
    }
    out.into_iter().collect()
}

/// The rule an import breaks, if any.
fn broken_rule(i: &Import) -> Option<&'static str> {
    RULES
        .iter()
        .find(|(from, to, _)| from.contains(&i.from.as_str()) && to.contains(&i.to.as_str()))
        .map(|r| r.2)
}

#[test]
fn no_module_imports_up_the_layers() {
    let imports = scan_crate();
    let mut broken = Vec::new();
    let mut used = BTreeSet::new();
    for i in &imports {
        let Some(why) = broken_rule(i) else { continue };
        match ALLOWED
            .iter()
            .position(|(file, to, _)| *file == i.file && *to == i.to)
        {
            Some(k) => {
                used.insert(k);
            }
            None => broken.push(format!(
                "src/{}: {} -> {} via `{}` ({why})",
                i.file, i.from, i.to, i.path
            )),
        }
    }
    assert!(
        broken.is_empty(),
        "imports up the layers; move the concept to its one home (a lower module) \
         instead:\n{}",
        broken.join("\n")
    );
    let stale: Vec<_> = ALLOWED
        .iter()
        .enumerate()
        .filter(|(k, _)| !used.contains(k))
        .map(|(_, (file, to, _))| format!("src/{file} -> {to}"))
        .collect();
    assert!(
        stale.is_empty(),
        "ALLOWED lists imports that are gone; remove them: {stale:?}"
    );
}

#[test]
fn the_scan_sees_the_downward_imports_that_exist() {
    // A scan that found nothing would pass the rule check vacuously.
    let pairs: BTreeSet<(String, String)> =
        scan_crate().into_iter().map(|i| (i.from, i.to)).collect();
    for (from, to) in [
        ("workflow", "report"),
        ("workflow", "dem"),
        ("report", "io"),
        ("engine", "cell"),
        ("cli", "workflow"),
        ("flow", "model"),
    ] {
        assert!(
            pairs.contains(&(from.to_string(), to.to_string())),
            "{from} -> {to} not found; found {pairs:?}"
        );
    }
}

#[test]
fn the_scan_reads_every_form_of_a_path_and_skips_comments_and_strings() {
    let tops: BTreeSet<String> = ["a", "b", "c", "d", "e", "f", "g", "own", "h"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let source = r##"
        use crate::{a::x, b, c::{y, z as w}};
        use super::super::h::Thing;
        // crate::e::in_a_comment()
        /* a block /* nested */ crate::e::in_a_block_comment */
        /// [`crate::e`] in a doc comment
        fn f<'l>(s: &'l str) -> char {
            let _ = crate::d::value();
            let _ = format!("{}", crate::f::name());
            let _ = "crate::e::in_a_string \" still in it";
            let _ = r#"crate::e::in a raw string with a " quote"#;
            let _ = b"crate::e";
            let _ = ['{', '"', '\'', b'}'];
            let _ = super::sibling();
            '}'
        }
        mod tests {
            use super::*;
            fn t() { crate::g::check(); }
        }
    "##;
    // The file is `own/sub.rs`: one `super` stays in `own`, two reach the root.
    let mut found: Vec<String> = scan_source(source, vec!["own".into(), "sub".into()], &tops)
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    found.sort();
    found.dedup();
    assert_eq!(found, ["a", "b", "c", "d", "f", "g", "h"]);
}

#[test]
fn a_forbidden_import_is_reported_with_its_rule() {
    let upward = Import {
        file: "io/vtk.rs".into(),
        path: "crate::metrics".into(),
        from: "io".into(),
        to: "metrics".into(),
    };
    assert!(broken_rule(&upward).is_some());
    let downward = Import {
        from: "workflow".into(),
        to: "report".into(),
        ..upward.clone()
    };
    assert_eq!(broken_rule(&downward), None);
    let engine_up = Import {
        from: "engine".into(),
        to: "workflow".into(),
        ..upward
    };
    assert!(broken_rule(&engine_up).is_some());
}
