//! `documentation/licenses/` of each FMU (FMI 2.0.4, section 2.3: the optional directory for
//! licences, with `license.{txt,html}` as its entry point): the project's licence texts and
//! what each FMU's shared library contains from others, with their licences.

/// The project's MIT licence (the repository's `LICENSE-MIT`).
pub const LICENSE_MIT: &str = include_str!("../../../LICENSE-MIT");
/// The Apache License 2.0 (the repository's `LICENSE-APACHE`).
pub const LICENSE_APACHE: &str = include_str!("../../../LICENSE-APACHE");
/// LLVM's licence (Apache 2.0 with LLVM exceptions), under which zig ships libunwind.
pub const LLVM_LICENSE: &str = include_str!("../licenses/llvm-libunwind-LICENSE.TXT");
/// The mingw-w64 runtime's licence (ZPL 2.1, as shipped by ziglang): the Windows library's
/// start-up code and CRT glue.
pub const MINGW_W64_LICENSE: &str = include_str!("../licenses/mingw-w64-COPYING.TXT");
/// Zig's licence (MIT), under which zig ships its compiler-rt, linked into the Windows library.
pub const ZIG_LICENSE: &str = include_str!("../licenses/zig-LICENSE.TXT");

/// A third-party component compiled or linked into an FMU's shared library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Component {
    pub name: &'static str,
    /// The version; empty where it is the toolchain's.
    pub version: &'static str,
    /// SPDX expression, as the component declares it.
    pub license: &'static str,
}

const fn c(name: &'static str, version: &'static str, license: &'static str) -> Component {
    Component {
        name,
        version,
        license,
    }
}

/// The crates.io crates in the controller's library (`cargo tree -p quadrotor_controller_fmu
/// -e normal,no-proc-macro`, the project's own crates left out; checked by a test).
pub const CONTROLLER_CRATES: &[Component] = &[
    c("approx", "0.5.1", "Apache-2.0"),
    c("bytemuck", "1.25.2", "Zlib OR Apache-2.0 OR MIT"),
    c("libc", "0.2.191", "MIT OR Apache-2.0"),
    c("libm", "0.2.16", "MIT"),
    c("matrixmultiply", "0.3.11", "MIT/Apache-2.0"),
    c("nalgebra", "0.35.0", "Apache-2.0"),
    c("num-complex", "0.4.6", "MIT OR Apache-2.0"),
    c("num-integer", "0.1.47", "MIT OR Apache-2.0"),
    c("num-rational", "0.4.2", "MIT OR Apache-2.0"),
    c("num-traits", "0.2.19", "MIT OR Apache-2.0"),
    c("rawpointer", "0.2.1", "MIT/Apache-2.0"),
    c("safe_arch", "1.2.0", "Zlib OR Apache-2.0 OR MIT"),
    c("simba", "0.10.2", "Apache-2.0"),
    c("typenum", "1.20.1", "MIT OR Apache-2.0"),
    c("wide", "1.7.1", "Zlib OR Apache-2.0 OR MIT"),
];

/// The crates.io crates in the plant's library (as [`CONTROLLER_CRATES`]).
pub const PLANT_CRATES: &[Component] = &[
    c("libc", "0.2.191", "MIT OR Apache-2.0"),
    c("libm", "0.2.16", "MIT"),
];

/// What the toolchain puts into the libraries (scripts/build-fmus): Rust's standard library into
/// each; into the Linux and Windows ones, which zig links (cargo-zigbuild), zig's unwinder; into
/// the Windows one also zig's compiler-rt and the mingw-w64 runtime's start-up code. The macOS
/// library is linked by rust-lld from Rust's objects alone and unwinds with the system's unwinder.
pub const TOOLCHAIN: &[Component] = &[
    c(
        "Rust standard library (core, alloc, std)",
        "",
        "MIT OR Apache-2.0",
    ),
    c(
        "LLVM libunwind, as shipped by ziglang (linux64, win64)",
        "0.17.1",
        "Apache-2.0 WITH LLVM-exception",
    ),
    c(
        "zig compiler-rt, as shipped by ziglang (win64)",
        "0.17.1",
        "MIT",
    ),
    c(
        "mingw-w64 runtime, as shipped by ziglang (win64)",
        "0.17.1",
        "ZPL-2.1",
    ),
];

/// The cargo package of each model's shared library and its crates.io crates.
pub fn crates_of(model_identifier: &str) -> Option<(&'static str, &'static [Component])> {
    match model_identifier {
        "QuadrotorController" => Some(("quadrotor_controller_fmu", CONTROLLER_CRATES)),
        "QuadrotorPlant" => Some(("quadrotor_plant_fmu", PLANT_CRATES)),
        _ => None,
    }
}

/// `documentation/licenses/license.txt`, the entry point.
pub fn license_txt(model_identifier: &str) -> String {
    let mut o = format!(
        "{model_identifier}.fmu\n{}\n\nLicensed under either of\n  - the Apache License, Version 2.0 (LICENSE-APACHE), or\n  - the MIT licence (LICENSE-MIT),\nat your option. Both files are in this directory; SPDX: {}.\n\nThe shared libraries binaries/linux64/{model_identifier}.so, binaries/win64/{model_identifier}.dll\nand binaries/darwin64/{model_identifier}.dylib also contain the following third-party components\n(in every library unless platforms are named), each under its own licence (an expression with\nOR lets you choose; the texts of MIT and Apache-2.0 are the two files above, the LLVM exceptions\nare in LLVM-LICENSE.TXT, Zig's MIT notice is ZIG-LICENSE.TXT, the mingw-w64 runtime's ZPL 2.1\nis MINGW-W64-COPYING.TXT):\n\n",
        crate::xml::COPYRIGHT,
        crate::xml::LICENSE_SPDX,
    );
    let crates = crates_of(model_identifier).map_or(&[][..], |(_, c)| c);
    for comp in TOOLCHAIN.iter().chain(crates) {
        let name = if comp.version.is_empty() {
            comp.name.to_string()
        } else {
            format!("{} {}", comp.name, comp.version)
        };
        o.push_str(&format!("  - {name:<48} {}\n", comp.license));
    }
    o
}

/// The files of `documentation/licenses/`: (path in the archive, content).
pub fn files(model_identifier: &str) -> Vec<(String, Vec<u8>)> {
    vec![
        (
            "documentation/licenses/license.txt".into(),
            license_txt(model_identifier).into_bytes(),
        ),
        (
            "documentation/licenses/LICENSE-MIT".into(),
            LICENSE_MIT.as_bytes().to_vec(),
        ),
        (
            "documentation/licenses/LICENSE-APACHE".into(),
            LICENSE_APACHE.as_bytes().to_vec(),
        ),
        (
            "documentation/licenses/LLVM-LICENSE.TXT".into(),
            LLVM_LICENSE.as_bytes().to_vec(),
        ),
        (
            "documentation/licenses/MINGW-W64-COPYING.TXT".into(),
            MINGW_W64_LICENSE.as_bytes().to_vec(),
        ),
        (
            "documentation/licenses/ZIG-LICENSE.TXT".into(),
            ZIG_LICENSE.as_bytes().to_vec(),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    /// `cargo tree` of a library crate: the crates.io packages compiled into it (no proc
    /// macros, no build or dev dependencies, not the workspace's own crates).
    fn cargo_tree(package: &str) -> BTreeSet<(String, String, String)> {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = std::process::Command::new(cargo)
            .args([
                "tree",
                "--offline",
                "--locked",
                "-p",
                package,
                "-e",
                "normal,no-proc-macro",
                "--prefix",
                "none",
                "--format",
                "{p}\t{l}",
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("cargo tree runs");
        assert!(
            out.status.success(),
            "cargo tree failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout)
            .unwrap()
            .lines()
            .filter(|l| !l.contains(" (/")) // the workspace's own crates: a path
            .map(|l| {
                let (p, lic) = l.split_once('\t').unwrap();
                let mut it = p.split(' ');
                let name = it.next().unwrap().to_string();
                let version = it.next().unwrap().trim_start_matches('v').to_string();
                (name, version, lic.trim_end_matches(" (*)").to_string())
            })
            .collect()
    }

    #[test]
    fn the_listed_crates_are_the_ones_compiled_into_each_library() {
        for id in ["QuadrotorController", "QuadrotorPlant"] {
            let (package, listed) = crates_of(id).unwrap();
            let listed: BTreeSet<_> = listed
                .iter()
                .map(|c| (c.name.into(), c.version.into(), c.license.into()))
                .collect();
            assert_eq!(listed, cargo_tree(package), "{id} ({package})");
            // The FMI 3.0 library of the same model contains the same crates.
            let package3 = format!("{package}3");
            assert_eq!(listed, cargo_tree(&package3), "{id} ({package3})");
        }
    }

    #[test]
    fn the_entry_point_names_the_licences_and_every_component() {
        let t = license_txt("QuadrotorController");
        assert!(t.contains("MIT OR Apache-2.0"), "{t}");
        assert!(t.contains("The quadrotor-fmu authors"), "{t}");
        for comp in TOOLCHAIN.iter().chain(CONTROLLER_CRATES) {
            assert!(t.contains(comp.name) && t.contains(comp.license), "{t}");
        }
        let names: Vec<String> = files("QuadrotorPlant").into_iter().map(|f| f.0).collect();
        for f in [
            "LICENSE-MIT",
            "LICENSE-APACHE",
            "LLVM-LICENSE.TXT",
            "ZIG-LICENSE.TXT",
            "MINGW-W64-COPYING.TXT",
        ] {
            assert!(t.contains(f), "license.txt does not mention {f}");
            assert!(names.contains(&format!("documentation/licenses/{f}")));
        }
        assert!(LICENSE_MIT.contains("Copyright (c) 2026 The quadrotor-fmu authors"));
        assert!(
            LICENSE_APACHE.contains("Apache License") && LICENSE_APACHE.contains("Version 2.0")
        );
        assert!(LLVM_LICENSE.contains("LLVM Exceptions"));
        assert!(ZIG_LICENSE.contains("Copyright (c) Zig contributors"));
        assert!(MINGW_W64_LICENSE.contains("Zope Public License (ZPL) Version 2.1"));
    }
}
