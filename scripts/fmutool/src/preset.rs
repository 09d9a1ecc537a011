//! The model's preset configuration ([`fmi2::variables::Variable::preset`]) written out as a
//! parameter set of the Python tools (`scripts/quadsim/parameter_sets/NAME.json`), so that the
//! values live once, in the declarations, and the file is generated from them.

use fmi2::model::PresetText;
use fmi2::variables::{Kind, Type, Variable};
use fmi2::ModelInfo;
use std::fmt::Write;

fn json_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The preset value of one variable as JSON (enumerations by item name), or `None` when the
/// variable has no preset.
fn value(v: &Variable) -> Option<String> {
    let p = v.preset?;
    Some(match v.ty {
        Type::Real { .. } => format!("{p:?}"),
        Type::Integer { .. } => format!("{}", p as i32),
        Type::Boolean { .. } => format!("{}", p != 0.0),
        Type::Enumeration { ty, .. } => json_string(
            ty.item_name(p as i32)
                .unwrap_or_else(|| panic!("{}: preset {p} is no item of {}", v.name, ty.name)),
        ),
    })
}

/// The parameter set of `info`'s presets for the unit `unit` ("controller" or "plant"), as the
/// JSON text of `scripts/quadsim/parameter_sets/NAME.json`.
pub fn parameter_set(info: &ModelInfo, unit: &str, text: &PresetText) -> String {
    let mut params = Vec::new();
    for v in info.variables {
        if v.preset.is_some() {
            assert!(
                matches!(v.kind, Kind::FixedParameter | Kind::TunableParameter),
                "{}: only parameters have presets",
                v.name
            );
            params.push(format!(
                "    {}: {}",
                json_string(v.name),
                value(v).expect("has a preset")
            ));
        }
    }
    let choices: Vec<String> = text
        .choices
        .iter()
        .map(|(k, s)| format!("    {}: {}", json_string(k), json_string(s)))
        .collect();
    let other = if unit == "controller" {
        "plant"
    } else {
        "controller"
    };
    format!(
        "{{\n  \"name\": {},\n  \"title\": {},\n  \"generated\": {},\n  {}: {{\n{}\n  }},\n  {}: {{}},\n  \"choices\": {{\n{}\n  }}\n}}\n",
        json_string(text.name),
        json_string(text.title),
        json_string(&format!(
            "Written by `scripts/fmutool xml` from the {} FMU's declarations (each parameter's preset value); do not edit.",
            info.model_name
        )),
        json_string(unit),
        params.join(",\n"),
        json_string(other),
        choices.join(",\n"),
    )
}
