//! The build script of the FMU libraries (`fmus/controller`, `fmus/plant` with the FMI 2.0
//! entry points, `fmus/controller3`, `fmus/plant3` with the FMI 3.0 ones; each Cargo.toml names
//! this file): the linker arguments that keep each library's exports to the FMI functions on the
//! platforms where the linker does not get them from rustc.
//!
//! - Windows (x86_64-pc-windows-gnu): rustc hands its list of exports to the linker as
//!   `-Wl,list.def`, which zig's linker cannot read (cargo-zigbuild drops it); without a list the
//!   MinGW linker exports every global symbol, hundreds of them from Rust's standard library. So
//!   this script writes a module-definition file naming the FMI functions, and zig's linker takes
//!   it as an input file.
//! - macOS: the library's install name is `@rpath/<file name>` rather than the path of the build
//!   folder, so the library does not depend on where it was built. (Exports: rustc's
//!   `-exported_symbols_list`, which ld64.lld follows; scripts/build-fmus links with it.)
//! - Linux: nothing to add; rustc's version script keeps only the FMI functions global.
//!
//! The list of functions is not written here: it is read from the one place that defines them,
//! the layer's export macro (`fmi2_export!` in `fmi2/src/export.rs`, or `fmi3_export!` in
//! `fmi3/src/export.rs` for a package whose name ends in `_fmu3`: every `extern "C" fn fmi2…`
//! or `fmi3…` in it), and must name the 34 functions of an FMI 2.0 co-simulation FMU or the 75
//! of `fmi3Functions.h`.

use std::collections::BTreeSet;
use std::env;
use std::fs;
use std::path::PathBuf;

/// FMI 2.0 co-simulation: 17 common functions, 8 for FMU states and derivatives, 9 of
/// co-simulation (FMI 2.0.4, sections 2.1 and 4.2).
const FMI2_CS_FUNCTION_COUNT: usize = 34;
/// FMI 3.0: every function of `fmi3Functions.h`, which an FMU exports whatever interfaces it
/// supports (FMI 3.0 §2.5).
const FMI3_FUNCTION_COUNT: usize = 75;

fn main() {
    let manifest_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let package = env::var("CARGO_PKG_NAME").expect("cargo sets it");
    let (layer, count) = if package.ends_with("_fmu3") {
        ("fmi3", FMI3_FUNCTION_COUNT)
    } else {
        ("fmi2", FMI2_CS_FUNCTION_COUNT)
    };
    let export_rs = manifest_dir.join(format!("../../{layer}/src/export.rs"));
    println!("cargo:rerun-if-changed={}", export_rs.display());
    let source = fs::read_to_string(&export_rs).unwrap_or_else(|e| {
        panic!(
            "Cannot read {}, which defines the FMI functions: {e}.",
            export_rs.display()
        )
    });
    let functions = exported_functions(&source, layer);
    if functions.len() != count {
        panic!(
            "{} defines {} distinct `extern \"C\" fn {layer}…` functions, but an {layer} FMU exports {count}: {}.",
            export_rs.display(),
            functions.len(),
            functions.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }

    let target_os = env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets it"));
    match target_os.as_str() {
        "windows" => {
            let mut def = String::from("EXPORTS\n");
            for f in &functions {
                def.push_str(&format!("    {f}\n"));
            }
            let path = out_dir.join("exports.def");
            fs::write(&path, def)
                .unwrap_or_else(|e| panic!("Cannot write {}: {e}.", path.display()));
            println!("cargo:rustc-cdylib-link-arg={}", path.display());
        }
        "macos" => {
            println!("cargo:rustc-cdylib-link-arg=-install_name");
            println!("cargo:rustc-cdylib-link-arg=@rpath/lib{package}.dylib");
        }
        _ => {}
    }
}

/// The names of the `extern "C" fn fmi2…` (or `fmi3…`: `layer`) items in `source`, sorted.
fn exported_functions(source: &str, layer: &str) -> BTreeSet<String> {
    const MARK: &str = "extern \"C\" fn ";
    source
        .match_indices(MARK)
        .map(|(i, _)| {
            source[i + MARK.len()..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect::<String>()
        })
        .filter(|name| name.starts_with(layer))
        .collect()
}
