//! Writes a `.fmu` archive: `modelDescription.xml`, `binaries/linux64/<id>.so`,
//! `documentation/index.html` and `documentation/licenses/` (FMI 2.0.4, section 2.3). Archives are deterministic — entries in sorted order, every
//! timestamp 1980-01-01 00:00:00, fixed permissions — so two builds give byte-identical files.

use crate::docs::index_html;
use crate::xml::model_description;
use fmi2::model::ModelInfo;
use std::io::Write;
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// Builds the archive at `out` from the model's table and its compiled shared library.
pub fn write_fmu(info: &ModelInfo, shared_library: &Path, out: &Path) -> Result<(), String> {
    let binary = std::fs::read(shared_library).map_err(|e| {
        format!(
            "Cannot read the shared library {}: {e}.",
            shared_library.display()
        )
    })?;
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        (
            "modelDescription.xml".into(),
            model_description(info).into_bytes(),
            0o644,
        ),
        (
            format!("binaries/linux64/{}.so", info.model_identifier),
            binary,
            0o755,
        ),
        (
            "documentation/index.html".into(),
            index_html(info).into_bytes(),
            0o644,
        ),
    ];
    for (name, data) in crate::licenses::files(info.model_identifier) {
        entries.push((name, data, 0o644));
    }
    entries.sort_by(|a, b| a.0.cmp(&b.0));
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

    #[test]
    fn two_packagings_are_byte_identical() {
        let dir = std::env::temp_dir().join(format!("fmu-pack-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let so = dir.join("lib.so");
        std::fs::write(&so, b"\x7fELF not really a library").unwrap();
        let info = quadrotor_controller::fmu::info();
        let (a, b) = (dir.join("a/X.fmu"), dir.join("b/X.fmu"));
        write_fmu(info, &so, &a).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100)); // a different wall-clock second
        write_fmu(info, &so, &b).unwrap();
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
                "binaries/linux64/QuadrotorController.so",
                "documentation/index.html",
                "documentation/licenses/LICENSE-APACHE",
                "documentation/licenses/LICENSE-MIT",
                "documentation/licenses/LLVM-LICENSE.TXT",
                "documentation/licenses/license.txt",
                "modelDescription.xml"
            ]
        );
        for i in 0..zip.len() {
            let f = zip.by_index(i).unwrap();
            assert_eq!(f.last_modified(), Some(DateTime::default()));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_library_is_a_clear_error() {
        let err = write_fmu(
            quadrotor_controller::fmu::info(),
            Path::new("/nonexistent/lib.so"),
            Path::new("/tmp/never.fmu"),
        )
        .unwrap_err();
        assert!(err.contains("/nonexistent/lib.so"), "{err}");
    }
}
