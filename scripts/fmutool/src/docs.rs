//! `documentation/index.html`: every variable with causality, variability, unit, start, range
//! and description, generated from the same table as the model description.

use crate::xml::{escape, guid, real};
use fmi2::model::ModelInfo;
use fmi2::variables::{BaseType, Type};
use std::fmt::Write;

pub fn index_html(info: &ModelInfo) -> String {
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n<style>body{{font-family:sans-serif;max-width:75em;margin:2em auto;}}table{{border-collapse:collapse;}}td,th{{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left;vertical-align:top;}}th{{background:#eee;}}code{{font-size:95%;}}</style>\n</head>\n<body>\n<h1>{name}</h1>\n<p>{desc}</p>\n<p>FMI 2.0 Co-Simulation, modelIdentifier <code>{id}</code>, version {ver}, GUID <code>{guid}</code>.</p>\n{doc}\n",
        name = escape(info.model_name),
        desc = escape(info.description),
        id = escape(info.model_identifier),
        ver = escape(info.version),
        guid = guid(info),
        doc = info.documentation,
    );
    let d = info.default_experiment;
    let _ = writeln!(
        o,
        "<p>Default experiment: start {} s, stop {} s, communication step {} s.</p>",
        real(d.start_time),
        real(d.stop_time),
        real(d.step_size)
    );
    o.push_str("<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>\n");
    for v in info.variables {
        let is_real = v.base_type() == BaseType::Real;
        let (ty, unit, start, range) = match v.ty {
            Type::Real {
                start,
                unit,
                min,
                max,
            } => (
                "Real".to_string(),
                unit.to_string(),
                real(start),
                range(min.map(real), max.map(real)),
            ),
            Type::Integer { start, min, max } => (
                "Integer".into(),
                String::new(),
                start.to_string(),
                range(min.map(|x| x.to_string()), max.map(|x| x.to_string())),
            ),
            Type::Enumeration { ty, start } => (
                format!("Enumeration {}", ty.name),
                String::new(),
                format!("{start} ({})", ty.item_name(start).unwrap_or("?")),
                ty.items
                    .iter()
                    .map(|(n, val, _)| format!("{val} = {n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            Type::Boolean { start } => (
                "Boolean".into(),
                String::new(),
                start.to_string(),
                String::new(),
            ),
        };
        let start = if v.kind.has_start() {
            start
        } else {
            "(calculated)".into()
        };
        let _ = writeln!(
            o,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name),
            v.vr,
            escape(&ty),
            v.kind.causality(),
            v.kind.variability(is_real),
            escape(&unit),
            escape(&start),
            escape(&range),
            escape(v.description)
        );
    }
    o.push_str("</table>\n");
    if !info.enum_types.is_empty() {
        o.push_str("<h2>Enumerations</h2>\n");
        for t in info.enum_types {
            let _ = writeln!(
                o,
                "<h3>{}</h3>\n<p>{}</p>\n<ul>",
                escape(t.name),
                escape(t.description)
            );
            for (n, val, d) in t.items {
                let _ = writeln!(
                    o,
                    "<li><code>{val}</code> {}: {}</li>",
                    escape(n),
                    escape(d)
                );
            }
            o.push_str("</ul>\n");
        }
    }
    o.push_str("</body>\n</html>\n");
    o
}

fn range(min: Option<String>, max: Option<String>) -> String {
    match (min, max) {
        (None, None) => String::new(),
        (a, b) => format!(
            "[{}, {}]",
            a.unwrap_or_else(|| "-inf".into()),
            b.unwrap_or_else(|| "inf".into())
        ),
    }
}
