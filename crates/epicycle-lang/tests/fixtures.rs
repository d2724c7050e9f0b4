//! Fixture files: every invalid input has a snapshot of its rendered diagnostics, every valid
//! input a snapshot of its ground task.

use epicycle_lang::{load_bytes, render, render_json, Loaded};
use epicycle_task::{Condition, Literal, Task};
use std::fmt::Write;
use std::path::{Path, PathBuf};

fn fixtures(kind: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
}

/// Loads a file holding both the domain and the problem; diagnostics name it `kind/file`.
fn load_fixture(name: &str, bytes: &[u8]) -> Result<Loaded, String> {
    load_bytes(bytes, name, bytes, name).map_err(|e| {
        // Each file is read twice (as domain and as problem): show each diagnostic once.
        let mut seen = Vec::new();
        let mut out = String::new();
        for d in &e.diagnostics {
            let r = render(d, &e.sources);
            if !seen.contains(&r) {
                out.push_str(&r);
                seen.push(r);
            }
        }
        out
    })
}

fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

#[test]
fn invalid_fixtures_give_their_diagnostics() {
    for path in fixtures("invalid") {
        let name = format!("invalid/{}", path.file_name().unwrap().to_string_lossy());
        let bytes = std::fs::read(&path).unwrap();
        match load_fixture(&name, &bytes) {
            Ok(_) => panic!("{name} loaded without errors"),
            Err(rendered) => insta::assert_snapshot!(format!("invalid-{}", stem(&path)), rendered),
        }
    }
}

#[test]
fn deeply_nested_parentheses_give_an_error() {
    let text = "(".repeat(100_000) + &")".repeat(100_000);
    let rendered = load_fixture("nested.pddl", text.as_bytes()).err().unwrap();
    // The source line is 200 000 characters long: keep the header only.
    let head = rendered;
    insta::assert_snapshot!("invalid-nested-100000", head);
}

#[test]
fn unclosed_nesting_at_end_of_file_gives_an_error() {
    let text = "(define (domain d) ".to_string() + &"(and ".repeat(100_000);
    assert!(load_fixture("open.pddl", text.as_bytes()).is_err());
}

#[test]
fn diagnostics_have_a_json_form() {
    let bytes = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/invalid/unknown-predicate.pddl"),
    )
    .unwrap();
    let e = load_bytes(
        &bytes,
        "invalid/unknown-predicate.pddl",
        &bytes,
        "invalid/unknown-predicate.pddl",
    )
    .unwrap_err();
    let json: serde_json::Value =
        serde_json::from_str(&render_json(&e.diagnostics[..1], &e.sources)).unwrap();
    assert_eq!(json[0]["code"], "E0203");
    assert_eq!(json[0]["name"], "unknown-predicate");
    assert_eq!(json[0]["severity"], "error");
    assert_eq!(json[0]["line"], 6);
    assert_eq!(json[0]["column"], 19);
    assert!(json[0]["help"].is_string());
}

fn condition(task: &Task, c: &Condition) -> String {
    let d: Vec<String> = c
        .disjuncts
        .iter()
        .map(|conj| {
            let l: Vec<String> = conj
                .literals
                .iter()
                .map(|&l| task.literal_name(l))
                .collect();
            format!("[{}]", l.join(" "))
        })
        .collect();
    d.join(" | ")
}

fn literals(task: &Task, ls: &[Literal]) -> String {
    ls.iter()
        .map(|&l| task.literal_name(l))
        .collect::<Vec<_>>()
        .join(" ")
}

fn dump(l: &Loaded) -> String {
    let t = &l.task;
    let mut s = String::new();
    writeln!(
        s,
        "task {} (partial observability: {})",
        t.name, t.partial_observability
    )
    .unwrap();
    for f in &t.fluents {
        let id = t.fluent_by_name(&f.name).unwrap();
        writeln!(
            s,
            "fluent {} = {}{}",
            f.name,
            t.initial.truth(id),
            if t.is_non_inertial(id) {
                " non-inertial"
            } else {
                ""
            }
        )
        .unwrap();
    }
    for a in &t.actions {
        writeln!(
            s,
            "action {} pre {} observes [{}] resources {:?}",
            a.name,
            condition(t, &a.precondition),
            a.observes
                .iter()
                .map(|&f| t.fluents[f.index()].name.clone())
                .collect::<Vec<_>>()
                .join(" "),
            a.resources
        )
        .unwrap();
        for (i, o) in a.outcomes.iter().enumerate() {
            for e in &o.effects {
                writeln!(
                    s,
                    "  outcome {i}: when [{}] then {}",
                    literals(t, &e.condition),
                    literals(t, &e.literals)
                )
                .unwrap();
            }
        }
    }
    for r in &t.rules {
        writeln!(
            s,
            "rule {} when [{}] then {}",
            r.name,
            literals(t, &r.condition),
            literals(t, &r.literals)
        )
        .unwrap();
    }
    for e in &t.events {
        writeln!(
            s,
            "event {} pre {} outcomes {}",
            e.name,
            condition(t, &e.precondition),
            e.outcomes.len()
        )
        .unwrap();
    }
    for c in &t.clauses {
        writeln!(
            s,
            "clause {:?} {} validity {:?}",
            c.kind,
            literals(t, &c.literals),
            c.validity.map(|v| t.fluents[v.index()].name.clone())
        )
        .unwrap();
    }
    writeln!(s, "goal {}", condition(t, &t.goal)).unwrap();
    writeln!(s, "hidden {:?}", l.model.hidden).unwrap();
    for d in &l.diagnostics {
        s.push_str(&render(d, &l.sources));
    }
    s
}

#[test]
fn valid_fixtures_ground_to_their_tasks() {
    for path in fixtures("valid") {
        let name = format!("valid/{}", path.file_name().unwrap().to_string_lossy());
        let bytes = std::fs::read(&path).unwrap();
        let loaded = load_bytes(&bytes, &name, &bytes, &name)
            .unwrap_or_else(|e| panic!("{name}:\n{}", e.render()));
        insta::assert_snapshot!(format!("valid-{}", stem(&path)), dump(&loaded));
    }
}
