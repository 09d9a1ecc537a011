//! The packager's library: everything that is needed to *ship* an FMU but not to *run* it, so
//! none of it is in the FMUs' shared libraries.
//!
//! - [`xml`]: `modelDescription.xml` from a model's declarations.
//! - [`docs`]: `documentation/index.html`, the variable table as HTML.
//! - [`package`]: the deterministic `.fmu` archive.
//! - [`vrs`]: the released value references, a list that may only grow.

pub mod docs;
pub mod package;
pub mod vrs;
pub mod xml;
