//! Puts the commit into `epicycle --version`: `EPICYCLE_VERSION` is the package version and
//! the commit it was built from, read with `git rev-parse` when the sources are a git checkout,
//! else taken from the `EPICYCLE_COMMIT` variable (for builds from a source archive), else
//! "commit unknown".

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(dir)
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    (out.status.success() && !text.trim().is_empty()).then(|| text.trim().to_string())
}

fn main() {
    let dir = std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR");
    let dir = Path::new(&dir);
    println!("cargo:rerun-if-env-changed=EPICYCLE_COMMIT");
    let commit = git(dir, &["rev-parse", "--short=10", "HEAD"]);
    if commit.is_some() {
        // Rebuild when HEAD moves: HEAD itself (checkout), the branch it names (commit), and
        // packed-refs (gc). The paths come from git, so worktrees work too. Only those that
        // exist: cargo reruns a build script on every build when a watched path is missing.
        let branch = git(dir, &["symbolic-ref", "-q", "HEAD"]);
        for path in ["HEAD", "packed-refs"].into_iter().chain(branch.as_deref()) {
            let args = ["rev-parse", "--path-format=absolute", "--git-path", path];
            if let Some(p) = git(dir, &args).filter(|p| Path::new(p).exists()) {
                println!("cargo:rerun-if-changed={p}");
            }
        }
    }
    let commit = commit
        .or_else(|| {
            std::env::var("EPICYCLE_COMMIT")
                .ok()
                .filter(|c| !c.is_empty())
        })
        .map_or_else(
            || "commit unknown: built outside a git checkout".to_string(),
            |c| format!("commit {c}"),
        );
    let version = std::env::var("CARGO_PKG_VERSION").expect("cargo sets CARGO_PKG_VERSION");
    println!("cargo:rustc-env=EPICYCLE_VERSION={version} ({commit})");
}
