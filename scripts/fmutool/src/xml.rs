//! `modelDescription.xml`, generated from a model's [`ModelInfo`]: units, enumeration types,
//! log categories, default experiment, variables and `<ModelStructure>`, and a GUID derived from
//! all of it (it changes whenever the interface changes).

use fmi2::logging::{Category, LOG_ALL};
use fmi2::model::ModelInfo;
use fmi2::variables::{BaseType, Search, Type, Variable, TUNING_TOOL};

/// The GUID written into the description: the runtime's own, computed from the same
/// declarations (see [`fmi2::guid`]), so the binary and its XML agree by construction.
pub use fmi2::guid;
use std::fmt::Write;

/// `generationTool` attribute.
pub const GENERATION_TOOL: &str = concat!(
    "quadrotor-fmu ",
    env!("CARGO_PKG_VERSION"),
    " (Rust FMI 2.0 co-simulation layer)"
);

/// `author` attribute of both models.
pub const AUTHOR: &str = "The quadrotor-fmu authors";
/// `copyright` attribute of both models.
pub const COPYRIGHT: &str = "Copyright (c) 2026 The quadrotor-fmu authors";
/// The licence as an SPDX expression: the workspace's `license` (Cargo.toml).
pub const LICENSE_SPDX: &str = env!("CARGO_PKG_LICENSE");
/// `license` attribute of both models: the SPDX expression and where the texts are.
pub const LICENSE: &str = concat!(
    env!("CARGO_PKG_LICENSE"),
    " (either licence at your option; the texts are in documentation/licenses/)"
);

/// Escapes text for an XML attribute value.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A Real in xs:double form that reads back to the same bits ("1.2", "1e-10", "8000.0").
pub fn real(v: f64) -> String {
    format!("{v:?}")
}

/// SI base-unit exponents (kg, m, s, rad) of every unit the models use. A unit not in this
/// table fails the model-description test, so no variable can carry an undeclared unit.
/// `"1"` ([`fmi2::variables::DIMENSIONLESS`]) is the unit of a pure number: its `<BaseUnit/>`
/// has every exponent zero (the schema's default for each).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("1", [0, 0, 0, 0]),
    ("1/kg", [-1, 0, 0, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("1/s2", [0, 0, -2, 0]),
    ("N", [1, 1, -2, 0]),
    ("N.kg", [2, 1, -2, 0]),
    ("N.m", [1, 2, -2, 0]),
    ("N.s/m", [1, 0, -1, 0]),
    ("N.s2/m2", [1, -1, 0, 0]),
    ("N/m", [1, 0, -2, 0]),
    ("kg", [1, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("m", [0, 1, 0, 0]),
    ("m/s", [0, 1, -1, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("rad/s2", [0, 0, -2, 1]),
    ("s", [0, 0, 1, 0]),
];

fn unit_exponents(unit: &str) -> Option<[i32; 4]> {
    UNITS.iter().find(|(n, _)| *n == unit).map(|(_, e)| *e)
}

/// The units used by a model, sorted, each checked against [`UNITS`].
pub fn used_units(info: &ModelInfo) -> Result<Vec<&'static str>, String> {
    let mut units: Vec<&'static str> = info.variables.iter().filter_map(|v| v.unit()).collect();
    units.sort_unstable();
    units.dedup();
    for u in &units {
        if unit_exponents(u).is_none() {
            return Err(format!("The unit \"{u}\" is not in the unit table."));
        }
    }
    Ok(units)
}

fn variable_xml(out: &mut String, v: &Variable, index: usize) {
    let is_real = v.base_type() == BaseType::Real;
    let _ = write!(
        out,
        "    <!-- index {index} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name),
        v.vr,
        escape(v.description),
        v.kind.causality(),
        v.kind.variability(is_real)
    );
    if let Some(init) = v.kind.initial() {
        let _ = write!(out, " initial=\"{init}\"");
    }
    out.push_str(">\n      ");
    let start = v.kind.has_start();
    match v.ty {
        Type::Real {
            start: s,
            unit,
            min,
            max,
        } => {
            out.push_str("<Real");
            if !unit.is_empty() {
                let _ = write!(out, " unit=\"{}\"", escape(unit));
            }
            if let Some(m) = min {
                let _ = write!(out, " min=\"{}\"", real(m));
            }
            if let Some(m) = max {
                let _ = write!(out, " max=\"{}\"", real(m));
            }
            if start {
                let _ = write!(out, " start=\"{}\"", real(s));
            }
        }
        Type::Integer { start: s, min, max } => {
            out.push_str("<Integer");
            if let Some(m) = min {
                let _ = write!(out, " min=\"{m}\"");
            }
            if let Some(m) = max {
                let _ = write!(out, " max=\"{m}\"");
            }
            if start {
                let _ = write!(out, " start=\"{s}\"");
            }
        }
        Type::Enumeration { ty, start: s } => {
            let _ = write!(out, "<Enumeration declaredType=\"{}\"", escape(ty.name));
            if start {
                let _ = write!(out, " start=\"{s}\"");
            }
        }
        Type::Boolean { start: s } => {
            out.push_str("<Boolean");
            if start {
                let _ = write!(out, " start=\"{s}\"");
            }
        }
    }
    out.push_str("/>\n");
    tuning_xml(out, v);
    out.push_str("    </ScalarVariable>\n");
}

/// A tuned parameter's box as its annotation: `<Tuning group low high log/>` for a Real,
/// `<Tuning group choices/>` (the item names in item order, space-separated) for an
/// Enumeration, in the `<Tool>` [`TUNING_TOOL`].
/// The item groups of an Enumeration as one `<ItemGroups>` element of `<ItemGroup item group/>`
/// (the schema allows one element per `<Tool>`, so a variable carries a tuning box or item
/// groups, not both).
fn tuning_xml(out: &mut String, v: &Variable) {
    if v.tuning.is_none() && v.item_groups.is_empty() {
        return;
    }
    assert!(
        v.tuning.is_none() || v.item_groups.is_empty(),
        "{}: a variable carries a tuning box or item groups, not both",
        v.name
    );
    let _ = write!(
        out,
        "      <Annotations>\n        <Tool name=\"{}\">\n",
        escape(TUNING_TOOL)
    );
    let Some(t) = v.tuning else {
        out.push_str("          <ItemGroups>\n");
        for (item, group) in v.item_groups {
            let _ = writeln!(
                out,
                "            <ItemGroup item=\"{}\" group=\"{}\"/>",
                escape(item),
                escape(group)
            );
        }
        out.push_str("          </ItemGroups>\n        </Tool>\n      </Annotations>\n");
        return;
    };
    let _ = write!(out, "          <Tuning group=\"{}\"", escape(t.group));
    match (t.search, v.ty) {
        (Search::Range { low, high, log }, _) => {
            let _ = write!(
                out,
                " low=\"{}\" high=\"{}\" log=\"{log}\"",
                real(low),
                real(high)
            );
        }
        (Search::Items, Type::Enumeration { ty, .. }) => {
            let mut items = ty.items.to_vec();
            items.sort_by_key(|(_, value, _)| *value);
            let names: Vec<&str> = items.iter().map(|(n, _, _)| *n).collect();
            let _ = write!(out, " choices=\"{}\"", escape(&names.join(" ")));
        }
        (Search::Items, _) => {}
    }
    out.push_str("/>\n        </Tool>\n      </Annotations>\n");
}

fn render(info: &ModelInfo, guid: &str) -> String {
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = write!(
        o,
        "<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"{}\"\n  guid=\"{}\"\n  description=\"{}\"\n  author=\"{}\"\n  version=\"{}\"\n  copyright=\"{}\"\n  license=\"{}\"\n  generationTool=\"{}\"\n  variableNamingConvention=\"flat\"\n  numberOfEventIndicators=\"0\">\n",
        escape(info.model_name),
        guid,
        escape(info.description),
        escape(AUTHOR),
        escape(info.version),
        escape(COPYRIGHT),
        escape(LICENSE),
        escape(GENERATION_TOOL),
    );
    let _ = writeln!(
        o,
        "  <CoSimulation\n    modelIdentifier=\"{}\"\n    needsExecutionTool=\"false\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    canInterpolateInputs=\"false\"\n    maxOutputDerivativeOrder=\"0\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\"\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"false\"/>",
        escape(info.model_identifier)
    );
    let units = used_units(info).unwrap_or_else(|e| panic!("{e}"));
    if !units.is_empty() {
        o.push_str("  <UnitDefinitions>\n");
        for u in units {
            let e = unit_exponents(u).expect("checked");
            let _ = write!(o, "    <Unit name=\"{}\">\n      <BaseUnit", escape(u));
            for (name, exp) in ["kg", "m", "s", "rad"].iter().zip(e) {
                if exp != 0 {
                    let _ = write!(o, " {name}=\"{exp}\"");
                }
            }
            o.push_str("/>\n    </Unit>\n");
        }
        o.push_str("  </UnitDefinitions>\n");
    }
    if !info.enum_types.is_empty() {
        o.push_str("  <TypeDefinitions>\n");
        for t in info.enum_types {
            let _ = writeln!(
                o,
                "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
                escape(t.name),
                escape(t.description)
            );
            for (name, value, desc) in t.items {
                let _ = writeln!(
                    o,
                    "        <Item name=\"{}\" value=\"{value}\" description=\"{}\"/>",
                    escape(name),
                    escape(desc)
                );
            }
            o.push_str("      </Enumeration>\n    </SimpleType>\n");
        }
        o.push_str("  </TypeDefinitions>\n");
    }
    o.push_str("  <LogCategories>\n");
    for c in Category::ALL {
        let _ = writeln!(
            o,
            "    <Category name=\"{}\" description=\"{}\"/>",
            c.name(),
            escape(c.description())
        );
    }
    let _ = writeln!(
        o,
        "    <Category name=\"{LOG_ALL}\" description=\"All of the categories above.\"/>"
    );
    o.push_str("  </LogCategories>\n");
    let d = info.default_experiment;
    let _ = writeln!(
        o,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        real(d.start_time),
        real(d.stop_time),
        real(d.step_size)
    );
    o.push_str("  <ModelVariables>\n");
    for (i, v) in info.variables.iter().enumerate() {
        variable_xml(&mut o, v, i + 1);
    }
    o.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    let outputs: Vec<usize> = (0..info.variables.len())
        .filter(|&i| info.variables[i].kind.is_output())
        .collect();
    if !outputs.is_empty() {
        // No output depends directly on an input at the same communication point (inputs act
        // only through fmi2DoStep), hence the empty dependency lists.
        o.push_str("    <Outputs>\n");
        for i in &outputs {
            let _ = writeln!(o, "      <Unknown index=\"{}\" dependencies=\"\"/>", i + 1);
        }
        o.push_str("    </Outputs>\n");
    }
    let initial: Vec<usize> = (0..info.variables.len())
        .filter(|&i| info.variables[i].kind.is_initial_unknown())
        .collect();
    if !initial.is_empty() {
        o.push_str("    <InitialUnknowns>\n");
        for i in &initial {
            let _ = writeln!(o, "      <Unknown index=\"{}\"/>", i + 1);
        }
        o.push_str("    </InitialUnknowns>\n");
    }
    o.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    o
}

/// The complete `modelDescription.xml`.
pub fn model_description(info: &ModelInfo) -> String {
    render(info, &guid(info))
}
