//! Fuzz target `params_plant`; its logic and invariants are in src/harness.rs.
#![no_main]

#[path = "../src/harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run_target("params_plant", data));
