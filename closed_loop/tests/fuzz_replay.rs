//! Replays the fuzz corpus and every past crash input of the six fuzz targets (fuzz/)
//! on the stable toolchain: every file of `fuzz/corpus/<target>/` and `fuzz/regressions/<target>/`
//! goes through the same target logic (`fuzz/src/harness.rs`) that the libFuzzer binaries run,
//! so a fixed crash stays fixed without nightly or AddressSanitizer.

#[path = "../../fuzz/src/harness.rs"]
mod harness;

use std::path::{Path, PathBuf};

fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut files = Vec::new();
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for e in entries.flatten() {
            if e.path().is_file() {
                files.push(e.path());
            }
        }
    }
    files.sort();
    files
}

fn replay(target: &str) {
    let files = inputs(target);
    assert!(!files.is_empty(), "{target}: no corpus committed");
    for f in &files {
        let data = std::fs::read(f).unwrap();
        let r = std::panic::catch_unwind(|| harness::run_target(target, &data));
        if let Err(p) = r {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{target}: {} fails: {msg}", f.display());
        }
    }
}

macro_rules! targets {
    ($($name:ident),*) => {
        $(
            #[test]
            fn $name() {
                replay(stringify!($name));
            }
        )*
        #[test]
        fn every_target_is_replayed() {
            assert_eq!(harness::TARGETS, [$(stringify!($name)),*]);
        }
    };
}

targets!(
    deserialize_controller,
    deserialize_plant,
    calls_controller,
    calls_plant,
    params_controller,
    params_plant
);

/// Writes the seed corpus (`cargo test -p closed_loop --test fuzz_replay -- --ignored`); the
/// committed corpus is these seeds plus the minimized result of the campaign.
#[test]
#[ignore]
fn write_seed_corpus() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus");
    for target in harness::TARGETS {
        let dir = root.join(target);
        std::fs::create_dir_all(&dir).unwrap();
        for (i, seed) in harness::seed_corpus(target).iter().enumerate() {
            std::fs::write(dir.join(format!("seed-{i:02}")), seed).unwrap();
        }
    }
}

/// Replays one input: `FUZZ_TARGET=params_plant FUZZ_INPUT=path [FUZZ_TRACE=1] cargo test -p
/// closed_loop --test fuzz_replay one_input -- --ignored --nocapture` (triage of a new finding).
#[test]
#[ignore]
fn one_input() {
    let target = std::env::var("FUZZ_TARGET").expect("FUZZ_TARGET names the target");
    let path = std::env::var("FUZZ_INPUT").expect("FUZZ_INPUT is the input file");
    let data = std::fs::read(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let t0 = std::time::Instant::now();
    harness::run_target(&target, &data);
    println!("{target} {path}: {:.3} s", t0.elapsed().as_secs_f64());
}
