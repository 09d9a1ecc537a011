//! The controller flying the plant. This crate holds what needs both models at once: the
//! in-process closed-loop tests (`tests/`), the benchmark of both FMUs' steps through the C ABI
//! (`benches/fmu_step.rs`) and the baselines' grid search (`examples/tune.rs`). Neither model
//! crate depends on the other; this one depends on both.
