//! Snapshot test: the committed reproduction (`docs/reproduction/`) is the
//! program's own earlier output, not independent evidence. This test only
//! says that `armcheck reproduce` still writes that same `report.md`; the
//! numbers in it are checked against the paper and against each other by
//! `tests/paper_experiment.rs`.
//!
//! To refresh it after a change that is meant to move the report, run
//!
//! ```text
//! ARMCHECK_BLESS=1 cargo test --release --test snapshot_reproduction
//! ```
//!
//! which rewrites `docs/reproduction/report.md` and the figures kept beside
//! it from this run; review the diff before committing it.

use std::path::Path;
use std::process::Command;

/// The committed snapshot.
const SNAPSHOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reproduction");

fn blessing() -> bool {
    std::env::var_os("ARMCHECK_BLESS").is_some_and(|v| v == "1")
}

#[test]
fn snapshot_reproduce_writes_the_committed_report() {
    let dir = std::env::temp_dir().join(format!("armcheck-snapshot-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_armcheck"))
        .args(["reproduce", "--out", dir.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fresh = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let snapshot = Path::new(SNAPSHOT);
    if blessing() {
        // The report and every committed figure that this run wrote again.
        for entry in std::fs::read_dir(snapshot).unwrap() {
            let name = entry.unwrap().file_name();
            let written = dir.join(&name);
            if written.is_file() {
                std::fs::copy(&written, snapshot.join(&name)).unwrap();
            }
        }
    } else {
        let committed = std::fs::read_to_string(snapshot.join("report.md")).unwrap();
        let first = committed
            .lines()
            .zip(fresh.lines())
            .position(|(a, b)| a != b)
            .map_or("their lengths".to_string(), |k| {
                format!(
                    "line {}:\n  committed: {}\n  now:       {}",
                    k + 1,
                    committed.lines().nth(k).unwrap_or(""),
                    fresh.lines().nth(k).unwrap_or("")
                )
            });
        assert!(
            committed == fresh,
            "docs/reproduction/report.md differs from this run at {first}\n(if the change is meant, refresh with ARMCHECK_BLESS=1; see this file's header)"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
