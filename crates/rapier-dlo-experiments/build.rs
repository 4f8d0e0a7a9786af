//! Records the code revision the harness (and the Python package, which builds with this same
//! script) is built from, so that every benchmark output can say where it came from:
//! `RAPIER_DLO_REVISION` at build time if set (a build from a source archive), else the git
//! commit with `-modified` when tracked files differ from it, else `unknown`.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    println!("cargo:rerun-if-env-changed=RAPIER_DLO_REVISION");
    // Any change to the sources or to what git holds re-reads the revision. The paths are the
    // repository's, whichever of its packages this script builds.
    let root = git(&["rev-parse", "--show-toplevel"])
        .or_else(|| std::env::var("CARGO_MANIFEST_DIR").ok())
        .unwrap_or_default();
    for path in ["crates", "scenes", "Cargo.toml", "Cargo.lock"] {
        let path = Path::new(&root).join(path);
        if path.exists() {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
    if let Some(dir) = git(&["rev-parse", "--git-dir"]) {
        for file in ["HEAD", "index", "refs", "packed-refs"] {
            let path = Path::new(&dir).join(file);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    let revision = std::env::var("RAPIER_DLO_REVISION")
        .ok()
        .filter(|r| !r.is_empty())
        .or_else(|| {
            let commit = git(&["rev-parse", "HEAD"])?;
            // Without optional locks git does not rewrite its index, which would re-run this.
            let modified = git(&[
                "--no-optional-locks",
                "status",
                "--porcelain",
                "--untracked-files=no",
            ])?;
            Some(if modified.is_empty() {
                commit
            } else {
                format!("{commit}-modified")
            })
        })
        .unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=RAPIER_DLO_REVISION={revision}");
}
