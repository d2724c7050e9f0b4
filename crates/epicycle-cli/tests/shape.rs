//! The workspace's shape: crates depend only on crates below them, and no file or function
//! outgrows what one reads in a sitting. Both read the repository, not the binary.
//!
//! The layers are the crate map of `docs/architecture.md` ("Crates and their layering"). A normal or build
//! dependency must point to a strictly lower layer. A dev-dependency may also point to the same
//! layer (the planner's tests parse PDDL with `epicycle-lang`, a peer), never above: a test of
//! a library must not need the CLI, Python or the simulator above it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod common;
mod shape_lines;

/// Each workspace crate's layer; a crate missing here fails the test, so a new crate is placed
/// on purpose.
const LAYERS: &[(&str, u8)] = &[
    ("epicycle-task", 0),
    ("epicycle-coord", 0),
    ("epicycle-lang", 1),
    ("epicycle-plan", 1),
    ("epicycle-exec", 2),
    ("epicycle-check", 2),
    ("epicycle-sim", 3),
    ("epicycle-cli", 4),
    ("epicycle-py", 4),
];

/// No `.rs` or `.py` file longer than this.
const MAX_FILE_LINES: usize = 600;
/// No function longer than this (from its `fn`/`def` line to its last line).
const MAX_FUNCTION_LINES: usize = 120;

fn layer(name: &str) -> Option<u8> {
    LAYERS.iter().find(|(n, _)| *n == name).map(|(_, l)| *l)
}

/// (crate, dependency, kind) for every dependency edge between workspace crates, from
/// `cargo metadata`. `kind` is `normal`, `dev` or `build`.
fn workspace_edges() -> Vec<(String, String, String)> {
    let out = std::process::Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(common::root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).expect("metadata is JSON");
    let members: Vec<String> = meta["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .map(|p| p["name"].as_str().expect("name").to_string())
        .collect();
    let mut edges = Vec::new();
    for package in meta["packages"].as_array().expect("packages") {
        let name = package["name"].as_str().expect("name");
        for dep in package["dependencies"].as_array().expect("dependencies") {
            let dep_name = dep["name"].as_str().expect("dependency name");
            if members.iter().any(|m| m == dep_name) {
                let kind = dep["kind"].as_str().unwrap_or("normal").to_string();
                edges.push((name.to_string(), dep_name.to_string(), kind));
            }
        }
    }
    edges
}

/// The edges that break the layering rule, each with the reason.
fn layering_violations(edges: &[(String, String, String)]) -> Vec<String> {
    let mut bad = Vec::new();
    for (from, to, kind) in edges {
        let (Some(a), Some(b)) = (layer(from), layer(to)) else {
            bad.push(format!(
                "{from} -> {to}: a crate without a layer (add it to LAYERS and docs/architecture.md)"
            ));
            continue;
        };
        let allowed = if kind == "dev" { b <= a } else { b < a };
        if !allowed {
            bad.push(format!(
                "{from} (layer {a}) -> {to} (layer {b}), a {kind} dependency: {}",
                if kind == "dev" {
                    "a dev-dependency may not point above its crate's layer"
                } else {
                    "a dependency must point to a lower layer"
                }
            ));
        }
    }
    bad
}

#[test]
fn crates_depend_only_on_crates_below_them() {
    let edges = workspace_edges();
    // The metadata was read: the CLI's own edges are there.
    assert!(edges
        .iter()
        .any(|(f, t, k)| f == "epicycle-cli" && t == "epicycle-plan" && k == "normal"));
    for (from, _, _) in &edges {
        assert!(layer(from).is_some(), "{from} has no layer in LAYERS");
    }
    let bad = layering_violations(&edges);
    assert!(
        bad.is_empty(),
        "layering violations:\n  {}",
        bad.join("\n  ")
    );
}

#[test]
fn the_layering_rule_rejects_an_upward_edge() {
    let edge = |f: &str, t: &str, k: &str| (f.to_string(), t.to_string(), k.to_string());
    assert_eq!(
        layering_violations(&[edge("epicycle-plan", "epicycle-exec", "normal")]).len(),
        1
    );
    // Peers: a dev-dependency may, a normal one may not.
    assert!(layering_violations(&[edge("epicycle-plan", "epicycle-lang", "dev")]).is_empty());
    assert_eq!(
        layering_violations(&[edge("epicycle-plan", "epicycle-lang", "normal")]).len(),
        1
    );
    assert_eq!(
        layering_violations(&[edge("epicycle-exec", "epicycle-cli", "dev")]).len(),
        1
    );
    assert_eq!(
        layering_violations(&[edge("epicycle-new", "epicycle-task", "normal")]).len(),
        1
    );
}

/// Every `.rs` and `.py` file of the repository, outside build output and virtual
/// environments.
fn source_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() {
            let skip = name.starts_with('.') || name == "target" || name == "node_modules";
            if !skip {
                source_files(&path, out);
            }
        } else if name.ends_with(".rs") || name.ends_with(".py") {
            out.push(path);
        }
    }
}

#[test]
fn no_file_or_function_is_too_long() {
    let root = common::root().canonicalize().expect("root");
    let mut files = Vec::new();
    source_files(&root, &mut files);
    files.sort();
    assert!(files.len() > 100, "found only {} source files", files.len());
    let mut long_files = BTreeMap::new();
    let mut long_functions = Vec::new();
    for path in &files {
        let text = std::fs::read_to_string(path).expect("readable source");
        let shown = path
            .strip_prefix(&root)
            .unwrap_or(path)
            .display()
            .to_string();
        let lines = text.lines().count();
        if lines > MAX_FILE_LINES {
            long_files.insert(shown.clone(), lines);
        }
        let functions = if shown.ends_with(".rs") {
            shape_lines::rust_functions(&text)
        } else {
            shape_lines::python_functions(&text)
        };
        for f in functions {
            if f.lines > MAX_FUNCTION_LINES {
                long_functions.push(format!("{shown}:{} {} ({} lines)", f.line, f.name, f.lines));
            }
        }
    }
    let mut report = String::new();
    for (file, lines) in &long_files {
        report.push_str(&format!(
            "\n  file {file}: {lines} lines (limit {MAX_FILE_LINES})"
        ));
    }
    for f in &long_functions {
        report.push_str(&format!("\n  function {f} (limit {MAX_FUNCTION_LINES})"));
    }
    assert!(
        report.is_empty(),
        "split these by responsibility (STYLE.md, \"Habits\"):{report}"
    );
}
