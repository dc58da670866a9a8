//! Records the git commit the program is built from (`SHIPLAND_SOURCE_REVISION`, read by `provenance`), where git
//! and a repository are at hand; otherwise nothing, and the build goes on (a source tarball has no git).

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=SHIPLAND_SOURCE_REVISION");
    if let Ok(rev) = std::env::var("SHIPLAND_SOURCE_REVISION") {
        println!("cargo:rustc-env=SHIPLAND_SOURCE_REVISION={rev}");
        return;
    }
    let Some(rev) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    // rebuild when HEAD moves: HEAD itself (a branch switch), the branch's ref, and packed refs
    // (a path that does not exist would make cargo run this script on every build: only existing ones)
    let watch = |path: Option<String>| {
        if let Some(p) = path.filter(|p| std::path::Path::new(p).exists()) {
            println!("cargo:rerun-if-changed={p}");
        }
    };
    watch(git(&["rev-parse", "--git-path", "HEAD"]));
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watch(git(&["rev-parse", "--git-path", &branch]));
    }
    watch(git(&["rev-parse", "--git-path", "packed-refs"]));
    println!("cargo:rustc-env=SHIPLAND_SOURCE_REVISION={rev}");
}
