//! The packager's library: everything that is needed to *ship* an FMU but not to *run* it, so
//! none of it is in the FMUs' shared libraries.
//!
//! - [`xml`]: `modelDescription.xml` from a model's declarations.
//! - [`xml3`]: the FMI 3.0 `modelDescription.xml` from the same declarations.
//! - [`docs`]: `documentation/index.html`: the model's equations and conventions, the variable
//!   table, the paper's equations and the decisions on its misprints (from `docs/*.md`).
//! - [`licenses`]: `documentation/licenses/`, the licence texts and the third-party components.
//! - [`package`]: the deterministic `.fmu` archive, with a shared library per platform.
//! - [`package3`]: the FMI 3.0 archive, with a shared library per platform tuple.
//! - [`macho`]: the universal (x86_64 + arm64) macOS library from one file per architecture.
//! - [`vrs`]: the released value references, a list that may only grow.
//! - [`generated`]: the blocks of the project's Markdown written from the declarations (the
//!   algorithm list).

pub mod docs;
pub mod generated;
pub mod licenses;
pub mod macho;
pub mod package;
pub mod package3;
pub mod preset;
pub mod vrs;
pub mod xml;
pub mod xml3;
