//! `fmutool`: the packager of the two FMUs.
//!
//! ```text
//! fmutool xml [--check]                       write (or check) modelDescription/*.xml and
//!                                             their FMI 3.0 twins modelDescription/fmi3/*.xml,
//!                                             append new variables to modelDescription/*.vrs,
//!                                             and write (or check) the controller's preset as
//!                                             scripts/quadsim/parameter_sets/paper.json, and
//!                                             the generated blocks of README.md,
//!                                             ARCHITECTURE.md and docs/**/*.md (the
//!                                             algorithm list: fmutool::generated)
//! fmutool next-vr                            the free value references of each model and FMI
//!                                             base type: the next one above all taken ones and
//!                                             the gaps below it (from modelDescription/*.vrs and
//!                                             the declarations)
//! fmutool package --lib-dir PLATFORM=DIR... --out DIR
//!                                             build/fmu/<id>.fmu with each platform's library
//!                                             from DIR (cargo's file name: lib<crate>.so,
//!                                             <crate>.dll, lib<crate>.dylib); PLATFORM is
//!                                             linux64, win64 or darwin64, each given once, but
//!                                             darwin64 once per architecture (the dylibs become
//!                                             one universal file)
//! fmutool package3 --lib-dir TUPLE=DIR... --out DIR
//!                                             the FMI 3.0 archives, <DIR>/<id>.fmu, with the
//!                                             library of each platform tuple (x86_64-linux,
//!                                             aarch64-linux, x86_64-windows, x86_64-darwin,
//!                                             aarch64-darwin; each once) of the `_fmu3` crates
//! ```
//! Bad arguments: a one-line message and exit code 2.

use fmi2::ModelInfo;
use fmutool::package::{self, Platform};
use fmutool::package3::{self, Platform3};
use fmutool::{vrs, xml, xml3};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// (model, the cargo package of its shared library)
fn models() -> [(&'static ModelInfo, &'static str); 2] {
    [
        (
            quadrotor_controller::fmu::info(),
            "quadrotor_controller_fmu",
        ),
        (quadrotor_plant::fmu::info(), "quadrotor_plant_fmu"),
    ]
}

fn root() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    p.canonicalize().unwrap_or(p)
}

fn description_path(info: &ModelInfo) -> PathBuf {
    root()
        .join("modelDescription")
        .join(format!("{}.xml", info.model_identifier))
}

/// The FMI 3.0 description of the model: `modelDescription/fmi3/<id>.xml`.
fn description3_path(info: &ModelInfo) -> PathBuf {
    root()
        .join("modelDescription/fmi3")
        .join(format!("{}.xml", info.model_identifier))
}

/// A generated file: with `check`, whether `path` holds `want` (a line on stderr if not);
/// otherwise writes it (`Ok(true)`), or says why it could not (`Err`, the exit code).
fn generated(path: &Path, want: &str, check: bool) -> Result<bool, ExitCode> {
    if check {
        let fresh = std::fs::read_to_string(path).unwrap_or_default() == want;
        if !fresh {
            eprintln!("{} is out of date; run scripts/fmutool xml", path.display());
        }
        return Ok(fresh);
    }
    if let Err(e) = std::fs::write(path, want) {
        eprintln!("fmutool: cannot write {}: {e}", path.display());
        return Err(ExitCode::FAILURE);
    }
    println!("wrote {}", path.display());
    Ok(true)
}

/// The project's Markdown that may hold generated blocks: README.md, ARCHITECTURE.md and every
/// `.md` under docs/, sorted.
fn markdown_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    let root = root();
    let mut out = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    let mut docs = Vec::new();
    walk(&root.join("docs"), &mut docs);
    docs.sort();
    out.extend(docs);
    out
}

fn usage(msg: &str) -> ExitCode {
    eprintln!(
        "fmutool: {msg} (usage: fmutool xml [--check] | fmutool next-vr | fmutool package --lib-dir PLATFORM=DIR... --out DIR | fmutool package3 --lib-dir TUPLE=DIR... --out DIR)"
    );
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("xml") => {
            let check = match args.get(1).map(String::as_str) {
                None => false,
                Some("--check") => true,
                Some(other) => return usage(&format!("unknown option {other}")),
            };
            let mut stale = false;
            for (info, _) in models() {
                let path = description_path(info);
                match generated(&path, &xml::model_description(info), check) {
                    Ok(fresh) => stale |= !fresh,
                    Err(code) => return code,
                }
                // The FMI 3.0 description of the same declarations.
                match generated(
                    &description3_path(info),
                    &xml3::model_description(info),
                    check,
                ) {
                    Ok(fresh) => stale |= !fresh,
                    Err(code) => return code,
                }
                // The released value references: appended to, never rewritten.
                let list_path = path.with_extension("vrs");
                let text = std::fs::read_to_string(&list_path)
                    .unwrap_or_else(|_| vrs::header(info.model_identifier));
                let grown = match vrs::append_new(&text, info.variables) {
                    Ok(g) => g,
                    Err(e) => {
                        eprintln!("fmutool: {}: {e}", list_path.display());
                        return ExitCode::FAILURE;
                    }
                };
                if !check && grown != text {
                    if let Err(e) = std::fs::write(&list_path, &grown) {
                        eprintln!("fmutool: cannot write {}: {e}", list_path.display());
                        return ExitCode::FAILURE;
                    }
                    println!("appended new variables to {}", list_path.display());
                }
                let list = vrs::parse(if check { &text } else { &grown }).unwrap_or_default();
                for v in vrs::violations(&list, info.variables) {
                    eprintln!("{}: {v}", list_path.display());
                    stale = true;
                }
            }
            // The controller's preset (the paper's configuration) as a parameter set.
            let preset = quadrotor_controller::fmu::PRESET;
            let set_path = root()
                .join("scripts/quadsim/parameter_sets")
                .join(format!("{}.json", preset.name));
            let want = fmutool::preset::parameter_set(
                quadrotor_controller::fmu::info(),
                "controller",
                &preset,
            );
            match generated(&set_path, &want, check) {
                Ok(fresh) => stale |= !fresh,
                Err(code) => return code,
            }
            // The Markdown's generated blocks (files with none are left alone).
            let blocks = match fmutool::generated::blocks(quadrotor_controller::fmu::info()) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("fmutool: {e}");
                    return ExitCode::FAILURE;
                }
            };
            for path in markdown_files() {
                let Ok(text) = std::fs::read_to_string(&path) else {
                    continue;
                };
                if !fmutool::generated::has_blocks(&text) {
                    continue;
                }
                let want = match fmutool::generated::fill(&text, &blocks) {
                    Ok(w) => w,
                    Err(e) => {
                        eprintln!("fmutool: {}: {e}", path.display());
                        return ExitCode::FAILURE;
                    }
                };
                if !check && want == text {
                    continue;
                }
                match generated(&path, &want, check) {
                    Ok(fresh) => stale |= !fresh,
                    Err(code) => return code,
                }
            }
            if stale {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            }
        }
        Some("next-vr") => {
            if let Some(other) = args.get(1) {
                return usage(&format!("next-vr takes no options, got {other}"));
            }
            for (info, _) in models() {
                let list_path = description_path(info).with_extension("vrs");
                let list = match std::fs::read_to_string(&list_path)
                    .map_err(|e| e.to_string())
                    .and_then(|text| vrs::parse(&text))
                {
                    Ok(list) => list,
                    Err(e) => {
                        eprintln!("fmutool: {}: {e}", list_path.display());
                        return ExitCode::FAILURE;
                    }
                };
                println!(
                    "{} (value references not in {} nor declared; each base type has its own):",
                    info.model_identifier,
                    list_path
                        .strip_prefix(root())
                        .unwrap_or(&list_path)
                        .display()
                );
                print!("{}", vrs::free_text(&vrs::free(&list, info.variables)));
            }
            ExitCode::SUCCESS
        }
        Some("package") => {
            let mut lib_dirs: Vec<(Platform, PathBuf)> = Vec::new();
            let mut out = None;
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--lib-dir" => {
                        let Some(value) = it.next() else {
                            return usage("--lib-dir needs PLATFORM=DIR");
                        };
                        match value.split_once('=') {
                            Some((p, dir)) if !dir.is_empty() => match Platform::parse(p) {
                                Some(p) => lib_dirs.push((p, PathBuf::from(dir))),
                                None => {
                                    return usage(&format!(
                                        "--lib-dir {value}: {p} is not a platform (darwin64, linux64, win64)"
                                    ))
                                }
                            },
                            _ => {
                                return usage(&format!(
                                    "--lib-dir {value} is not PLATFORM=DIR"
                                ))
                            }
                        }
                    }
                    "--out" => out = it.next().map(PathBuf::from),
                    other => return usage(&format!("unknown option {other}")),
                }
            }
            let Some(out) = out.filter(|_| !lib_dirs.is_empty()) else {
                return usage("package needs --lib-dir and --out");
            };
            for p in [Platform::Linux64, Platform::Win64] {
                if lib_dirs.iter().filter(|(q, _)| *q == p).count() > 1 {
                    return usage(&format!("--lib-dir {} is given more than once", p.name()));
                }
            }
            for (info, package) in models() {
                let mut libraries = Vec::new();
                for platform in Platform::ALL {
                    let files: Vec<PathBuf> = lib_dirs
                        .iter()
                        .filter(|(p, _)| *p == platform)
                        .map(|(_, dir)| dir.join(platform.cargo_file_name(package)))
                        .collect();
                    if files.is_empty() {
                        continue;
                    }
                    match package::read_library(platform, &files) {
                        Ok(data) => libraries.push((platform, data)),
                        Err(e) => {
                            eprintln!("fmutool: {e}");
                            return ExitCode::FAILURE;
                        }
                    }
                }
                let fmu = out.join(format!("{}.fmu", info.model_identifier));
                if let Err(e) = package::write_fmu(info, &libraries, &fmu) {
                    eprintln!("fmutool: {e}");
                    return ExitCode::FAILURE;
                }
                println!("wrote {}", fmu.display());
            }
            ExitCode::SUCCESS
        }
        Some("package3") => {
            let mut lib_dirs: Vec<(Platform3, PathBuf)> = Vec::new();
            let mut out = None;
            let mut it = args[1..].iter();
            while let Some(a) = it.next() {
                match a.as_str() {
                    "--lib-dir" => {
                        let Some(value) = it.next() else {
                            return usage("--lib-dir needs PLATFORM=DIR");
                        };
                        let names: Vec<&str> = Platform3::ALL.iter().map(|p| p.name()).collect();
                        match value.split_once('=') {
                            Some((p, dir)) if !dir.is_empty() => match Platform3::parse(p) {
                                Some(p) if lib_dirs.iter().any(|(q, _)| *q == p) => {
                                    return usage(&format!(
                                        "--lib-dir {} is given more than once",
                                        p.name()
                                    ))
                                }
                                Some(p) => lib_dirs.push((p, PathBuf::from(dir))),
                                None => {
                                    return usage(&format!(
                                    "--lib-dir {value}: {p} is not an FMI 3.0 platform tuple ({})",
                                    names.join(", ")
                                ))
                                }
                            },
                            _ => return usage(&format!("--lib-dir {value} is not PLATFORM=DIR")),
                        }
                    }
                    "--out" => out = it.next().map(PathBuf::from),
                    other => return usage(&format!("unknown option {other}")),
                }
            }
            let Some(out) = out.filter(|_| !lib_dirs.is_empty()) else {
                return usage("package3 needs --lib-dir and --out");
            };
            for (info, package) in models() {
                let libraries = match package3::libraries_of(&lib_dirs, &format!("{package}3")) {
                    Ok(l) => l,
                    Err(e) => {
                        eprintln!("fmutool: {e}");
                        return ExitCode::FAILURE;
                    }
                };
                let fmu = out.join(format!("{}.fmu", info.model_identifier));
                if let Err(e) = package3::write_fmu3(info, &libraries, &fmu) {
                    eprintln!("fmutool: {e}");
                    return ExitCode::FAILURE;
                }
                println!("wrote {}", fmu.display());
            }
            ExitCode::SUCCESS
        }
        Some(other) => usage(&format!("unknown command {other}")),
        None => usage("no command given"),
    }
}
