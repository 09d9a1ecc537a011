//! Replays the committed corpus of the three FMI 3.0 fuzz targets (fuzz/, `src/harness3.rs`) on
//! the stable toolchain, as `fuzz_replay.rs` does for the FMI 2.0 ones: every file of
//! `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/` goes through the same target logic
//! that the libFuzzer binaries run.

#[path = "../../fuzz/src/harness3.rs"]
mod harness3;

use std::path::{Path, PathBuf};

fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut files = Vec::new();
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        files.extend(entries.flatten().map(|e| e.path()).filter(|p| p.is_file()));
    }
    files.sort();
    files
}

fn replay(target: &str) {
    let files = inputs(target);
    assert!(!files.is_empty(), "{target}: no corpus committed");
    for f in &files {
        let data = std::fs::read(f).unwrap();
        if let Err(p) = std::panic::catch_unwind(|| harness3::run_target3(target, &data)) {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{target}: {} fails: {msg}", f.display());
        }
    }
}

#[test]
fn fmi3_deserialize() {
    replay("fmi3_deserialize");
}

#[test]
fn fmi3_calls() {
    replay("fmi3_calls");
}

#[test]
fn fmi3_params() {
    replay("fmi3_params");
}

#[test]
fn every_target_is_replayed() {
    assert_eq!(
        harness3::TARGETS3,
        ["fmi3_deserialize", "fmi3_calls", "fmi3_params"]
    );
}

/// Writes the seed corpus (`cargo test -p closed_loop --test fuzz3_replay -- --ignored`); the
/// committed corpus is these seeds plus the minimized result of the campaign.
#[test]
#[ignore]
fn write_seed_corpus() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    for target in harness3::TARGETS3 {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir).unwrap();
        for (i, seed) in harness3::seed_corpus3(target).iter().enumerate() {
            std::fs::write(dir.join(format!("seed-{i:02}")), seed).unwrap();
        }
    }
}
