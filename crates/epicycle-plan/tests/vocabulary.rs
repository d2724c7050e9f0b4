//! The docs' tables say what `epicycle_plan::vocab` defines: every exit code in
//! `docs/exit-codes.md`, every outcome with its exit code in `docs/answers.md`, and the Python
//! enums' words and codes in `docs/python.md` and `docs/unified-planning.md`.

use epicycle_plan::vocab::{ExitCode, Limit, OutcomeKind};
use epicycle_plan::Guarantee;
use std::collections::BTreeSet;
use std::path::Path;

fn doc(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs")
        .join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The cells of every table row of `text` (header and separator rows included), trimmed.
fn rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .filter(|l| l.trim_start().starts_with('|'))
        .map(|l| {
            let inner = l.trim().trim_start_matches('|').trim_end_matches('|');
            inner.split('|').map(|c| c.trim().to_string()).collect()
        })
        .collect()
}

/// The rows of the table that follows `heading` (up to the next heading).
fn section_rows(text: &str, heading: &str) -> Vec<Vec<String>> {
    let start = text
        .find(heading)
        .unwrap_or_else(|| panic!("no section {heading:?}"));
    let rest = &text[start + heading.len()..];
    let end = rest.find("\n#").unwrap_or(rest.len());
    rows(&rest[..end])
}

/// The text between the first pair of backquotes of `cell`, if any.
fn quoted(cell: &str) -> Option<&str> {
    let start = cell.find('`')? + 1;
    let len = cell[start..].find('`')?;
    Some(&cell[start..start + len])
}

#[test]
fn exit_codes_md_lists_every_exit_code_once() {
    let documented: Vec<u8> = rows(&doc("exit-codes.md"))
        .iter()
        .filter_map(|r| r.first()?.parse().ok())
        .collect();
    let unique: BTreeSet<u8> = documented.iter().copied().collect();
    assert_eq!(
        unique.len(),
        documented.len(),
        "a code twice: {documented:?}"
    );
    let defined: BTreeSet<u8> = ExitCode::ALL.iter().map(|e| e.code()).collect();
    assert_eq!(
        unique, defined,
        "docs/exit-codes.md against vocab::ExitCode"
    );
}

#[test]
fn answers_md_gives_every_outcome_its_exit_code() {
    let text = doc("answers.md");
    let table = section_rows(&text, "## The answers of `solve`");
    let mut seen = BTreeSet::new();
    let mut guarantees = BTreeSet::new();
    for row in &table {
        let Some(summary) = row.first().and_then(|c| quoted(c)) else {
            continue;
        };
        let mut words = summary.split_whitespace();
        let Some(Ok(kind)) = words.next().map(str::parse::<OutcomeKind>) else {
            continue;
        };
        let exit: u8 = row[1].parse().unwrap_or_else(|_| panic!("exit of {row:?}"));
        assert_eq!(exit, kind.exit_code().code(), "answers.md row {row:?}");
        if kind == OutcomeKind::Solved {
            let g: Guarantee = words
                .next()
                .and_then(|w| w.parse().ok())
                .unwrap_or_else(|| panic!("a guarantee after `solved` in {row:?}"));
            guarantees.insert(g.name());
        }
        seen.insert(kind.name());
    }
    let all: BTreeSet<&str> = OutcomeKind::NAMES.iter().copied().collect();
    assert_eq!(seen, all, "answers.md's outcomes");
    let all: BTreeSet<&str> = Guarantee::NAMES.iter().copied().collect();
    assert_eq!(guarantees, all, "answers.md's `solved` guarantees");
}

/// The `(member, word, code)` rows of the python.md table under `heading`.
fn python_table(heading: &str) -> Vec<(String, String, Option<u8>)> {
    section_rows(&doc("python.md"), heading)
        .iter()
        .filter_map(|row| {
            let member = quoted(&row[0])?.to_string();
            let word = row.get(1).and_then(|c| quoted(c)).unwrap_or("").to_string();
            let code = row.get(2).and_then(|c| c.parse().ok());
            Some((member, word, code))
        })
        .collect()
}

fn member(class: &str, word: &str) -> String {
    format!("{class}.{}", word.to_uppercase().replace('-', "_"))
}

#[test]
fn python_md_lists_the_enums_as_defined() {
    let outcomes: Vec<_> = OutcomeKind::ALL
        .iter()
        .map(|k| {
            (
                member("Outcome", k.name()),
                k.name().to_string(),
                Some(k.exit_code().code()),
            )
        })
        .collect();
    assert_eq!(python_table("### `epicycle.Outcome`"), outcomes);
    let guarantees: Vec<_> = Guarantee::ALL
        .iter()
        .map(|g| (member("Guarantee", g.name()), g.name().to_string(), None))
        .collect();
    assert_eq!(python_table("### `epicycle.Guarantee`"), guarantees);
    let limits: Vec<_> = Limit::ALL
        .iter()
        .map(|l| (member("Limit", l.name()), l.name().to_string(), None))
        .collect();
    assert_eq!(python_table("### `epicycle.Limit`"), limits);
    let codes: Vec<_> = ExitCode::ALL
        .iter()
        .map(|e| {
            (
                member("ExitCode", e.name()),
                e.name().to_string(),
                Some(e.code()),
            )
        })
        .collect();
    assert_eq!(python_table("### `epicycle.ExitCode`"), codes);
}

#[test]
fn unified_planning_md_maps_our_words() {
    let table = section_rows(&doc("unified-planning.md"), "## Statuses");
    let mut mapped = BTreeSet::new();
    for row in &table {
        if let Ok(kind) = row[0].parse::<OutcomeKind>() {
            mapped.insert(kind);
        }
    }
    // Cancelled raises KeyboardInterrupt instead (its row says so in words).
    let expected: BTreeSet<OutcomeKind> = OutcomeKind::ALL
        .iter()
        .copied()
        .filter(|k| *k != OutcomeKind::Cancelled)
        .collect();
    assert_eq!(mapped, expected, "unified-planning.md's status table");
    assert!(
        !table.iter().any(|r| r[0] == "memory-limit"),
        "unified-planning.md still says memory-limit for an outcome"
    );
}
