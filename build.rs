//! Records the git commit being built as `HAUV_GIT_COMMIT`, and whether tracked files had
//! uncommitted changes as `HAUV_GIT_DIRTY` (read by `app::provenance`). Without
//! git or outside a checkout nothing is set and the build goes on.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (out.status.success() && !s.is_empty()).then_some(s)
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    // rebuild when HEAD moves: HEAD itself (a checkout), the branch it names (a commit), packed refs
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        let common = git(&["rev-parse", "--git-common-dir"]).unwrap_or_else(|| dir.clone());
        let mut watch = vec![format!("{dir}/HEAD"), format!("{common}/packed-refs")];
        if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
            watch.push(format!("{common}/{r}"));
        }
        for p in watch.iter().filter(|p| std::path::Path::new(p).exists()) {
            println!("cargo:rerun-if-changed={p}");
        }
    }
    if let Some(c) = git(&["rev-parse", "HEAD"]).filter(|c| c.len() == 40 && c.chars().all(|c| c.is_ascii_hexdigit())) {
        println!("cargo:rustc-env=HAUV_GIT_COMMIT={c}");
        // uncommitted changes to tracked files: re-checked whenever a source, manifest or shipped
        // input changes (cargo watches these folders recursively)
        for p in ["src", "Cargo.toml", "Cargo.lock", "scenarios", "params", "assets"] {
            println!("cargo:rerun-if-changed={p}");
        }
        let dirty = Command::new("git")
            .args(["status", "--porcelain", "--untracked-files=no"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| !o.stdout.is_empty());
        if let Some(d) = dirty {
            println!("cargo:rustc-env=HAUV_GIT_DIRTY={d}");
        }
    }
}
