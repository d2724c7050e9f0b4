//! Finds the benchmark files and pairs domains with problems (shared by tests and examples).
#![allow(dead_code)] // Each user needs only part of it.

use epicycle_lang::{ast::Ast, parse_file, SourceMap};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One domain/problem pair to ground.
pub struct Pair {
    /// `fond/<domain>` or `contingent/<domain>/<variant>`.
    pub family: String,
    /// The domain file.
    pub domain: PathBuf,
    /// The problem file.
    pub problem: PathBuf,
}

/// Returns `shared/benchmarks` beside the repository, if present.
pub fn benchmarks_dir() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/benchmarks");
    dir.is_dir().then(|| dir.canonicalize().unwrap_or(dir))
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out);
        } else {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let ext_ok =
                [".pddl", ".ppddl"].iter().any(|e| name.ends_with(e)) || name.starts_with("pfile");
            if ext_ok {
                out.push(p);
            }
        }
    }
}

/// Every PDDL file under `root`.
pub fn all_files(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    walk(root, &mut out);
    out
}

/// The FOND pairs of `fond/manifest.tsv`.
pub fn fond_pairs(root: &Path) -> Vec<Pair> {
    let text = std::fs::read_to_string(root.join("fond/manifest.tsv")).unwrap_or_default();
    text.lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            (f.len() >= 4).then(|| Pair {
                family: format!("fond/{}", f[0]),
                domain: root.join("fond").join(f[2]),
                problem: root.join("fond").join(f[3]),
            })
        })
        .collect()
}

enum Kind {
    Domain(String),
    Problem(Option<String>),
    Other,
}

fn kind(path: &Path) -> Kind {
    let mut sources = SourceMap::new();
    match parse_file(&mut sources, path).0 {
        Some(Ast::Domain(d)) => Kind::Domain(d.name.map(|n| n.text).unwrap_or_default()),
        Some(Ast::Problem(p)) if p.goal.is_some() => Kind::Problem(p.domain.map(|n| n.text)),
        _ => Kind::Other,
    }
}

/// The contingent pairs: each problem with the domain files of its directory (or the nearest
/// ancestor that has some), preferring those whose name the problem names.
pub fn contingent_pairs(root: &Path) -> Vec<Pair> {
    let base = root.join("contingent");
    let files = all_files(&base);
    let mut domains: BTreeMap<PathBuf, Vec<(PathBuf, String)>> = BTreeMap::new();
    let mut problems = Vec::new();
    for f in files {
        match kind(&f) {
            Kind::Domain(name) => domains
                .entry(f.parent().unwrap().to_path_buf())
                .or_default()
                .push((f, name)),
            Kind::Problem(dom) => problems.push((f, dom)),
            Kind::Other => {}
        }
    }
    let mut out = Vec::new();
    for (p, dom) in problems {
        let mut dir = p.parent().map(Path::to_path_buf);
        while let Some(d) = dir {
            if let Some(cands) = domains.get(&d) {
                let matching: Vec<&(PathBuf, String)> = cands
                    .iter()
                    .filter(|(_, n)| Some(n) == dom.as_ref())
                    .collect();
                let mut chosen: Vec<&(PathBuf, String)> = if matching.is_empty() {
                    cands.iter().collect()
                } else {
                    matching
                };
                // `new-p5.pddl` goes with `new-d.pddl`, `p5.pddl` with `d.pddl`.
                let is_new = |f: &Path| {
                    f.file_name()
                        .is_some_and(|n| n.to_string_lossy().starts_with("new-"))
                };
                if chosen.iter().any(|(d, _)| is_new(d) == is_new(&p)) {
                    chosen.retain(|(d, _)| is_new(d) == is_new(&p));
                }
                let rel = p.strip_prefix(&base).unwrap_or(&p);
                let family: Vec<String> = rel
                    .iter()
                    .take(2)
                    .map(|s| s.to_string_lossy().into_owned())
                    .collect();
                for (df, _) in chosen {
                    out.push(Pair {
                        family: format!("contingent/{}", family.join("/")),
                        domain: df.clone(),
                        problem: p.clone(),
                    });
                }
                break;
            }
            if d == base {
                break;
            }
            dir = d.parent().map(Path::to_path_buf);
        }
    }
    out
}
