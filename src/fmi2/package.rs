//! Writes a `.fmu` archive: `modelDescription.xml`, `binaries/linux64/<id>.so` and
//! `documentation/index.html`. Archives are deterministic — entries in sorted order, every
//! timestamp 1980-01-01 00:00:00, fixed permissions — so two builds give byte-identical files.

use super::docs::index_html;
use super::model::ModelInfo;
use super::xml::model_description;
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
