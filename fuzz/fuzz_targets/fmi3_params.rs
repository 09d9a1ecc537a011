//! Fuzz target `fmi3_params`; its logic and invariants are in src/harness3.rs.
#![no_main]

#[path = "../src/harness3.rs"]
mod harness3;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness3::run_target3("fmi3_params", data));
