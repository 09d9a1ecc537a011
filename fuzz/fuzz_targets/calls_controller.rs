//! Fuzz target `calls_controller`; its logic and invariants are in src/harness.rs.
#![no_main]

#[path = "../src/harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run_target("calls_controller", data));
