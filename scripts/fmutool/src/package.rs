//! Writes a `.fmu` archive: `modelDescription.xml`, one shared library per platform
//! (`binaries/linux64/<id>.so`, `binaries/win64/<id>.dll`, `binaries/darwin64/<id>.dylib`),
//! `documentation/index.html` and `documentation/licenses/` (FMI 2.0.4, section 2.3). Archives are
//! deterministic — entries in sorted order, every timestamp 1980-01-01 00:00:00, fixed
//! permissions — so two builds give byte-identical files.

use crate::docs::index_html;
use crate::macho;
use crate::xml::model_description;
use fmi2::model::ModelInfo;
use std::io::Write;
use std::path::{Path, PathBuf};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// A platform folder under `binaries/` (FMI 2.0.4, section 2.3), and how its libraries look.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Platform {
    /// macOS: a Mach-O `.dylib`; one universal file for x86_64 and arm64.
    Darwin64,
    /// Linux: an ELF `.so`.
    Linux64,
    /// Windows: a PE `.dll`.
    Win64,
}

impl Platform {
    pub const ALL: [Platform; 3] = [Platform::Darwin64, Platform::Linux64, Platform::Win64];

    /// The folder name under `binaries/`.
    pub fn name(self) -> &'static str {
        match self {
            Platform::Darwin64 => "darwin64",
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
        }
    }

    pub fn parse(name: &str) -> Option<Platform> {
        Platform::ALL.into_iter().find(|p| p.name() == name)
    }

    fn extension(self) -> &'static str {
        match self {
            Platform::Darwin64 => "dylib",
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
        }
    }

    /// The file cargo writes for the cdylib crate `package` on this platform.
    pub fn cargo_file_name(self, package: &str) -> String {
        match self {
            Platform::Win64 => format!("{package}.dll"),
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

    /// Whether `data` starts like a library of this platform (ELF, PE, or Mach-O, thin or
    /// universal).
    fn looks_right(self, data: &[u8]) -> bool {
        match self {
            Platform::Linux64 => data.starts_with(b"\x7fELF"),
            Platform::Win64 => data.starts_with(b"MZ"),
            Platform::Darwin64 => macho::architecture(data).is_some() || macho::is_universal(data),
        }
    }

    fn format(self) -> &'static str {
        match self {
            Platform::Darwin64 => "Mach-O",
            Platform::Linux64 => "ELF",
            Platform::Win64 => "PE",
        }
    }
}

/// Reads one platform's library. `files` holds one file; for darwin64 it may hold one file per
/// architecture, which become one universal file.
pub fn read_library(platform: Platform, files: &[PathBuf]) -> Result<Vec<u8>, String> {
    let mut read = Vec::with_capacity(files.len());
    for f in files {
        let data = std::fs::read(f)
            .map_err(|e| format!("Cannot read the shared library {}: {e}.", f.display()))?;
        if !platform.looks_right(&data) {
            return Err(format!(
                "{} is not a {} file (it starts with {:02x?}), so it cannot be the {} library.",
                f.display(),
                platform.format(),
                &data[..data.len().min(4)],
                platform.name()
            ));
        }
        read.push((f.display().to_string(), data));
    }
    match (platform, read.len()) {
        (_, 0) => Err(format!(
            "No shared library was given for {}.",
            platform.name()
        )),
        (_, 1) => Ok(read.pop().unwrap().1),
        (Platform::Darwin64, _) => macho::universal(&read),
        _ => Err(format!(
            "{} takes one shared library, but {} were given: {}.",
            platform.name(),
            read.len(),
            read.iter()
                .map(|r| r.0.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// Builds the archive at `out` from the model's table and its compiled shared libraries, one per
/// platform.
pub fn write_fmu(
    info: &ModelInfo,
    libraries: &[(Platform, Vec<u8>)],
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
            index_html(info).into_bytes(),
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
    for (name, data) in crate::licenses::files(info.model_identifier) {
        entries.push((name, data, 0o644));
    }
    write_archive(entries, out)
}

/// Writes the deterministic archive of `entries` (name, data, Unix permissions) at `out`:
/// sorted, each name once, every timestamp 1980-01-01 00:00:00.
pub fn write_archive(mut entries: Vec<(String, Vec<u8>, u32)>, out: &Path) -> Result<(), String> {
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    if let Some(w) = entries.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(format!(
            "{} would hold {} twice: give each platform's library once.",
            out.display(),
            w[0].0
        ));
    }
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("Cannot create the folder {}: {e}.", dir.display()))?;
    }
    let tmp = out.with_extension("fmu.tmp");
    let file = std::fs::File::create(&tmp)
        .map_err(|e| format!("Cannot create {}: {e}.", tmp.display()))?;
    let mut zip = ZipWriter::new(file);
    for (name, data, mode) in entries {
        let opts = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(mode);
        zip.start_file(name.as_str(), opts)
            .and_then(|_| zip.write_all(&data).map_err(Into::into))
            .map_err(|e| format!("Cannot write {name} into {}: {e}.", tmp.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("Cannot finish {}: {e}.", tmp.display()))?;
    std::fs::rename(&tmp, out)
        .map_err(|e| format!("Cannot move {} into place: {e}.", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thin_macho(cpu_type: u32) -> Vec<u8> {
        let mut d = Vec::new();
        for w in [0xfeed_facf_u32, cpu_type, 0, 6] {
            d.extend(w.to_le_bytes());
        }
        d
    }

    #[test]
    fn two_packagings_are_byte_identical() {
        let dir = std::env::temp_dir().join(format!("fmu-pack-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let files = [
            ("lib.so", b"\x7fELF not really a library".to_vec()),
            ("lib.dll", b"MZ not really a library".to_vec()),
            ("x86_64.dylib", thin_macho(0x0100_0007)),
            ("arm64.dylib", thin_macho(0x0100_000c)),
        ];
        for (name, data) in &files {
            std::fs::write(dir.join(name), data).unwrap();
        }
        let libraries = || {
            vec![
                (
                    Platform::Linux64,
                    read_library(Platform::Linux64, &[dir.join("lib.so")]).unwrap(),
                ),
                (
                    Platform::Win64,
                    read_library(Platform::Win64, &[dir.join("lib.dll")]).unwrap(),
                ),
                (
                    Platform::Darwin64,
                    read_library(
                        Platform::Darwin64,
                        &[dir.join("x86_64.dylib"), dir.join("arm64.dylib")],
                    )
                    .unwrap(),
                ),
            ]
        };
        let info = quadrotor_controller::fmu::info();
        let (a, b) = (dir.join("a/X.fmu"), dir.join("b/X.fmu"));
        write_fmu(info, &libraries(), &a).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100)); // a different wall-clock second
        write_fmu(info, &libraries(), &b).unwrap();
        let (da, db) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
        assert_eq!(da, db);
        // Entries sorted, with the fixed timestamp.
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&a).unwrap()).unwrap();
        let names: Vec<String> = (0..zip.len())
            .map(|i| zip.by_index(i).unwrap().name().unwrap().to_string())
            .collect();
        let mut sorted = names.clone();
        sorted.sort();
        assert_eq!(names, sorted);
        assert_eq!(
            names,
            [
                "binaries/darwin64/QuadrotorController.dylib",
                "binaries/linux64/QuadrotorController.so",
                "binaries/win64/QuadrotorController.dll",
                "documentation/index.html",
                "documentation/licenses/LICENSE-APACHE",
                "documentation/licenses/LICENSE-MIT",
                "documentation/licenses/LLVM-LICENSE.TXT",
                "documentation/licenses/MINGW-W64-COPYING.TXT",
                "documentation/licenses/ZIG-LICENSE.TXT",
                "documentation/licenses/license.txt",
                "modelDescription.xml"
            ]
        );
        for i in 0..zip.len() {
            let f = zip.by_index(i).unwrap();
            assert_eq!(f.last_modified(), Some(DateTime::default()));
        }
        let mut dylib = Vec::new();
        std::io::Read::read_to_end(
            &mut zip
                .by_name("binaries/darwin64/QuadrotorController.dylib")
                .unwrap(),
            &mut dylib,
        )
        .unwrap();
        assert!(macho::is_universal(&dylib));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_or_wrong_library_is_a_clear_error() {
        let err =
            read_library(Platform::Linux64, &[PathBuf::from("/nonexistent/lib.so")]).unwrap_err();
        assert!(err.contains("/nonexistent/lib.so"), "{err}");
        let dir = std::env::temp_dir().join(format!("fmu-pack-wrong-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let so = dir.join("lib.so");
        std::fs::write(&so, b"\x7fELF not really a library").unwrap();
        let err = read_library(Platform::Win64, std::slice::from_ref(&so)).unwrap_err();
        assert!(
            err.contains("is not a PE file") && err.contains("win64"),
            "{err}"
        );
        let err = read_library(Platform::Linux64, &[so.clone(), so.clone()]).unwrap_err();
        assert!(
            err.contains("linux64 takes one shared library, but 2"),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
        let err = write_fmu(
            quadrotor_controller::fmu::info(),
            &[],
            Path::new("/tmp/never.fmu"),
        )
        .unwrap_err();
        assert!(err.contains("at least one platform"), "{err}");
    }

    #[test]
    fn platforms_name_their_files() {
        assert_eq!(
            Platform::Win64.cargo_file_name("quadrotor_plant_fmu"),
            "quadrotor_plant_fmu.dll"
        );
        assert_eq!(
            Platform::Darwin64.cargo_file_name("quadrotor_plant_fmu"),
            "libquadrotor_plant_fmu.dylib"
        );
        assert_eq!(
            Platform::Linux64.archive_path("QuadrotorPlant"),
            "binaries/linux64/QuadrotorPlant.so"
        );
        for p in Platform::ALL {
            assert_eq!(Platform::parse(p.name()), Some(p));
        }
        assert_eq!(Platform::parse("linux32"), None);
    }
}
