//! The FMI 3.0 archive (FMI 3.0 §2.5 "FMU Distribution"): `modelDescription.xml` of
//! [`crate::xml3`], one shared library per platform tuple (`binaries/x86_64-linux/<id>.so`,
//! `binaries/aarch64-linux/<id>.so`, `binaries/x86_64-windows/<id>.dll`,
//! `binaries/x86_64-darwin/<id>.dylib`, `binaries/aarch64-darwin/<id>.dylib`: FMI 3.0 has one
//! folder per architecture, so the two macOS libraries stay two thin files),
//! `documentation/index.html` and `documentation/licenses/` as in the FMI 2.0 archive, written
//! by the same deterministic [`write_archive`].

use crate::docs::{index_html_for, Interface};
use crate::macho;
use crate::package::write_archive;
use crate::xml3::model_description;
use fmi2::model::ModelInfo;
use fmi2::variables::Variable;
use std::path::{Path, PathBuf};

/// A platform tuple of FMI 3.0 §2.5.1.4.1, and how its libraries look.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform3 {
    Aarch64Darwin,
    Aarch64Linux,
    X86_64Darwin,
    X86_64Linux,
    X86_64Windows,
}

/// ELF `e_machine` values.
const EM_X86_64: u16 = 62;
const EM_AARCH64: u16 = 183;
/// PE machine of x86_64.
const IMAGE_FILE_MACHINE_AMD64: u16 = 0x8664;
/// Mach-O CPU types.
const CPU_TYPE_X86_64: u32 = 0x0100_0007;
const CPU_TYPE_ARM64: u32 = 0x0100_000c;

impl Platform3 {
    pub const ALL: [Platform3; 5] = [
        Platform3::Aarch64Darwin,
        Platform3::Aarch64Linux,
        Platform3::X86_64Darwin,
        Platform3::X86_64Linux,
        Platform3::X86_64Windows,
    ];

    /// The platform tuple: the folder name under `binaries/`.
    pub fn name(self) -> &'static str {
        match self {
            Platform3::Aarch64Darwin => "aarch64-darwin",
            Platform3::Aarch64Linux => "aarch64-linux",
            Platform3::X86_64Darwin => "x86_64-darwin",
            Platform3::X86_64Linux => "x86_64-linux",
            Platform3::X86_64Windows => "x86_64-windows",
        }
    }

    pub fn parse(name: &str) -> Option<Platform3> {
        Platform3::ALL.into_iter().find(|p| p.name() == name)
    }

    fn extension(self) -> &'static str {
        match self {
            Platform3::Aarch64Darwin | Platform3::X86_64Darwin => "dylib",
            Platform3::Aarch64Linux | Platform3::X86_64Linux => "so",
            Platform3::X86_64Windows => "dll",
        }
    }

    /// The file cargo writes for the cdylib crate `package` on this platform.
    pub fn cargo_file_name(self, package: &str) -> String {
        match self {
            Platform3::X86_64Windows => format!("{package}.dll"),
            _ => format!("lib{package}.{}", self.extension()),
        }
    }

    /// Where the library of the model `model_identifier` lies in the archive.
    pub fn archive_path(self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{model_identifier}.{}",
            self.name(),
            self.extension()
        )
    }

    /// What a library of this platform is (format and architecture), for messages.
    fn expected(self) -> &'static str {
        match self {
            Platform3::Aarch64Darwin => "a Mach-O arm64 library",
            Platform3::Aarch64Linux => "an ELF aarch64 library",
            Platform3::X86_64Darwin => "a Mach-O x86_64 library",
            Platform3::X86_64Linux => "an ELF x86_64 library",
            Platform3::X86_64Windows => "a PE x86_64 library",
        }
    }

    /// Whether `data` is a library of this platform's format and architecture.
    fn looks_right(self, data: &[u8]) -> bool {
        let u16_at = |i: usize| data.get(i..i + 2).map(|b| u16::from_le_bytes([b[0], b[1]]));
        match self {
            Platform3::Aarch64Linux | Platform3::X86_64Linux => {
                let machine = if self == Platform3::X86_64Linux {
                    EM_X86_64
                } else {
                    EM_AARCH64
                };
                data.starts_with(b"\x7fELF") && u16_at(18) == Some(machine)
            }
            Platform3::X86_64Windows => {
                // The PE header's offset is at 0x3c; the machine follows "PE\0\0".
                let pe = data
                    .get(0x3c..0x40)
                    .map(|b| u32::from_le_bytes(b.try_into().unwrap()) as usize);
                data.starts_with(b"MZ")
                    && pe.is_some_and(|at| {
                        data.get(at..at + 4) == Some(b"PE\0\0")
                            && u16_at(at + 4) == Some(IMAGE_FILE_MACHINE_AMD64)
                    })
            }
            Platform3::Aarch64Darwin | Platform3::X86_64Darwin => {
                let cpu = if self == Platform3::X86_64Darwin {
                    CPU_TYPE_X86_64
                } else {
                    CPU_TYPE_ARM64
                };
                macho::architecture(data).is_some_and(|(t, _)| t == cpu)
            }
        }
    }
}

/// Reads one platform's library and checks its format and architecture.
pub fn read_library3(platform: Platform3, file: &Path) -> Result<Vec<u8>, String> {
    let data = std::fs::read(file)
        .map_err(|e| format!("Cannot read the shared library {}: {e}.", file.display()))?;
    if !platform.looks_right(&data) {
        return Err(format!(
            "{} is not {} (it starts with {:02x?}), so it cannot be the {} library.",
            file.display(),
            platform.expected(),
            &data[..data.len().min(4)],
            platform.name()
        ));
    }
    Ok(data)
}

/// How the FMI 3.0 archive's documentation names the interface.
pub const FMI3_DOCS: Interface = Interface {
    standard: "FMI 3.0 Co-Simulation",
    token: "instantiation token",
    note: "<p class=\"meta\">This is the FMI 3.0 archive of the model. Its variables are those of the FMI 2.0 archive, with FMI 3.0 value references (Real: the same number, Integer and Enumeration: 100000 plus it, Boolean: 200000 plus it; the independent variable <code>time</code> is 300000) and types (Float64, Int32, Enumeration read and written with fmi3GetInt64/fmi3SetInt64, Boolean). Where the text below names an FMI 2.0 function, its FMI 3.0 counterpart applies: fmi3DoStep for fmi2DoStep, fmi3SetFloat64 for fmi2SetReal, fmi3EnterInitializationMode for fmi2SetupExperiment, and so on. The FMU has no event mode, no intermediate update and never returns early from fmi3DoStep.</p>\n",
    vr: fmi3_vr,
    types: ["Float64", "Int32", "Boolean"],
};

fn fmi3_vr(v: &Variable) -> u32 {
    fmi3::vr3(v)
}

/// Builds the FMI 3.0 archive at `out` from the model's table and its libraries.
pub fn write_fmu3(
    info: &ModelInfo,
    libraries: &[(Platform3, Vec<u8>)],
    out: &Path,
) -> Result<(), String> {
    if libraries.is_empty() {
        return Err(format!(
            "{} needs a shared library for at least one platform; none was given.",
            out.display()
        ));
    }
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        (
            "modelDescription.xml".into(),
            model_description(info).into_bytes(),
            0o644,
        ),
        (
            "documentation/index.html".into(),
            index_html_for(info, &FMI3_DOCS).into_bytes(),
            0o644,
        ),
    ];
    for (platform, data) in libraries {
        entries.push((
            platform.archive_path(info.model_identifier),
            data.clone(),
            0o755,
        ));
    }
    for (name, data) in licence_files(info.model_identifier) {
        entries.push((name, data, 0o644));
    }
    write_archive(entries, out)
}

/// `documentation/licenses/` of the FMI 3.0 archive: the FMI 2.0 archive's files, with the
/// libraries named by their FMI 3.0 paths in `license.txt` (the components are the same: the
/// FMI 3.0 library links the same crates, and zig links the Linux ones of both architectures).
pub fn licence_files(model_identifier: &str) -> Vec<(String, Vec<u8>)> {
    let id = model_identifier;
    crate::licenses::files(id)
        .into_iter()
        .map(|(name, data)| {
            if !name.ends_with("/license.txt") {
                return (name, data);
            }
            let text = String::from_utf8_lossy(&data)
                .replace(
                    &format!("binaries/linux64/{id}.so, binaries/win64/{id}.dll\nand binaries/darwin64/{id}.dylib"),
                    &format!("binaries/x86_64-linux/{id}.so, binaries/aarch64-linux/{id}.so,\nbinaries/x86_64-windows/{id}.dll, binaries/x86_64-darwin/{id}.dylib and\nbinaries/aarch64-darwin/{id}.dylib"),
                )
                .replace("(linux64, win64)", "(x86_64-linux, aarch64-linux, x86_64-windows)")
                .replace("(win64)", "(x86_64-windows)");
            (name, text.into_bytes())
        })
        .collect()
}

/// The libraries of one model: each `(platform, dir)` with cargo's file name of `package`.
pub fn libraries_of(
    lib_dirs: &[(Platform3, PathBuf)],
    package: &str,
) -> Result<Vec<(Platform3, Vec<u8>)>, String> {
    lib_dirs
        .iter()
        .map(|(p, dir)| {
            Ok((
                *p,
                read_library3(*p, &dir.join(p.cargo_file_name(package)))?,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn elf(machine: u16) -> Vec<u8> {
        let mut d = b"\x7fELF".to_vec();
        d.resize(18, 0);
        d.extend(machine.to_le_bytes());
        d.resize(64, 0);
        d
    }

    #[test]
    fn each_tuple_takes_its_architecture_only() {
        let dir = std::env::temp_dir().join(format!("fmu3-pack-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let arm = dir.join("arm.so");
        let x86 = dir.join("x86.so");
        std::fs::write(&arm, elf(EM_AARCH64)).unwrap();
        std::fs::write(&x86, elf(EM_X86_64)).unwrap();
        assert!(read_library3(Platform3::Aarch64Linux, &arm).is_ok());
        assert!(read_library3(Platform3::X86_64Linux, &x86).is_ok());
        let e = read_library3(Platform3::X86_64Linux, &arm).unwrap_err();
        assert!(
            e.contains("is not an ELF x86_64 library") && e.contains("x86_64-linux"),
            "{e}"
        );
        let info = quadrotor_plant::fmu::info();
        let libs = vec![
            (Platform3::Aarch64Linux, std::fs::read(&arm).unwrap()),
            (Platform3::X86_64Linux, std::fs::read(&x86).unwrap()),
        ];
        let (a, b) = (dir.join("a/P.fmu"), dir.join("b/P.fmu"));
        write_fmu3(info, &libs, &a).unwrap();
        write_fmu3(info, &libs, &b).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&a).unwrap()).unwrap();
        let names: Vec<String> = (0..zip.len())
            .map(|i| zip.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        assert!(names.contains(&"binaries/aarch64-linux/QuadrotorPlant.so".to_string()));
        assert!(names.contains(&"documentation/licenses/license.txt".to_string()));
        let mut html = String::new();
        std::io::Read::read_to_string(
            &mut zip.by_name("documentation/index.html").unwrap(),
            &mut html,
        )
        .unwrap();
        assert!(html.contains("FMI 3.0 Co-Simulation") && html.contains("instantiation token"));
        let mut licence = String::new();
        std::io::Read::read_to_string(
            &mut zip.by_name("documentation/licenses/license.txt").unwrap(),
            &mut licence,
        )
        .unwrap();
        for old in ["linux64", "win64", "darwin64"] {
            assert!(!licence.contains(old), "{old} in {licence}");
        }
        assert!(
            licence.contains("binaries/aarch64-linux/QuadrotorPlant.so"),
            "{licence}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
