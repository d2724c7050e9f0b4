//! Finds the benchmark files and pairs domains with problems (shared by tests and examples).
#![allow(dead_code)] // Each user needs only part of it.

use epicycle_lang::{ast::Ast, parse_file, SourceMap};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// One domain/problem pair to ground.
pub struct Pair {
    /// `fond/<domain>` or `contingent/<domain>/<variant>`.
    pub family: String,
    /// The domain file.
    pub domain: PathBuf,
    /// The problem file.
    pub problem: PathBuf,
}

/// The whole benchmark collection vendored in `benchmarks/suites/` (see `SOURCES.md` there),
/// unpacked from its archives into `benchmarks/suites/unpacked/` on first use. Panics when the
/// archives are missing or `tar` cannot unpack them: the tests need them, and a skip would hide it.
pub fn benchmarks_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let suites = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/suites");
        let suites = suites.canonicalize().unwrap_or(suites);
        let out = suites.join("unpacked");
        for name in ["fond", "contingent"] {
            unpack(&suites.join(format!("{name}.tar.xz")), &out, name);
        }
        out
    })
    .clone()
}

/// Size and FNV-1a 64 of an archive's bytes, as `benchmarks/bench_suites.py` writes them.
fn stamp(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    format!("{} {h:016x}", bytes.len())
}

/// Unpacks `archive` (holding the folder `name`) into `out/name` unless the stamp beside it
/// says it is already there. Unpacks beside and renames into place, so that concurrent test
/// processes see either nothing or a complete folder.
fn unpack(archive: &Path, out: &Path, name: &str) {
    let bytes = std::fs::read(archive)
        .unwrap_or_else(|e| panic!("{}: {e} (the vendored benchmarks)", archive.display()));
    let want = stamp(&bytes);
    let stamp_file = out.join(format!("{name}.stamp"));
    let target = out.join(name);
    let current = std::fs::read_to_string(&stamp_file).unwrap_or_default();
    if target.is_dir() && current.trim() == want {
        return;
    }
    eprintln!("unpacking {} into {}", archive.display(), out.display());
    let tmp = out.join(format!(".tmp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).expect("create the unpack folder");
    let status = std::process::Command::new("tar")
        .arg("-xJf")
        .arg(archive)
        .arg("-C")
        .arg(&tmp)
        .status()
        .expect("run tar (needed to unpack the vendored benchmarks)");
    assert!(status.success(), "tar -xJf {} failed", archive.display());
    let _ = std::fs::remove_dir_all(&target);
    // A concurrent process may have renamed its complete copy in first: keep that one.
    let _ = std::fs::rename(tmp.join(name), &target);
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::write(&stamp_file, format!("{want}\n")).expect("write the unpack stamp");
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
