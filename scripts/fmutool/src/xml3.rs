//! The FMI 3.0 `modelDescription.xml` (FMI 3.0 §2.4, `fmi3ModelDescription.xsd`), generated
//! from the same declarations as the FMI 2.0 one ([`crate::xml`]): the same names, units,
//! ranges, start values, enumerations and descriptions. What FMI 3.0 defines differently:
//!
//! - value references are unique across all variables (§2.4.7.4): the FMI 3.0 number of each
//!   declaration is `fmi3::vr3` (Real: the same, Integer/Enumeration: 100000 +, Boolean:
//!   200000 +), and the independent variable `time` is declared with `fmi3::TIME_VR` (§2.4.7.4);
//! - the types are `Float64`, `Int32`, `Enumeration` (with `EnumerationType`, §2.4.4) and
//!   `Boolean`, each a variable element of its own;
//! - `<ModelStructure>` lists `<Output>` and `<InitialUnknown>` by value reference (§2.4.8);
//! - `instantiationToken` takes the place of the GUID (the same value: the declaration's hash,
//!   which `fmi3InstantiateCoSimulation` checks);
//! - the co-simulation capabilities (§4.4): no event mode, no intermediate update, no early
//!   return, fixed-size variables only.

use crate::xml::{escape, real, used_units, AUTHOR, COPYRIGHT, LICENSE, UNITS};
use fmi2::logging::{Category, LOG_ALL};
use fmi2::model::ModelInfo;
use fmi2::variables::{BaseType, Type, Variable};
use fmi3::{vr3, TIME_VR};
use std::fmt::Write;

/// `generationTool` attribute.
pub const GENERATION_TOOL: &str = concat!(
    "quadrotor-fmu ",
    env!("CARGO_PKG_VERSION"),
    " (Rust FMI 3.0 co-simulation layer)"
);

/// What each log category is for, in FMI 3.0's status names.
fn category_description(c: Category) -> &'static str {
    match c {
        Category::Events => {
            "Notices from the model (limits and projections activating, initialization details)."
        }
        Category::StatusWarning => "Messages of calls that return fmi3Warning.",
        Category::StatusDiscard => "Messages of calls that return fmi3Discard.",
        Category::StatusError => {
            "Messages of calls that return fmi3Error (always with the values involved)."
        }
        Category::StatusFatal => "Messages of calls that return fmi3Fatal.",
    }
}

fn variable_xml(out: &mut String, v: &Variable) {
    let is_real = v.base_type() == BaseType::Real;
    let element = fmi3::fmi3_type(v).element();
    let _ = write!(
        out,
        "    <{element} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        escape(v.name),
        vr3(v),
        escape(v.description),
        v.kind.causality(),
        v.kind.variability(is_real)
    );
    if let Some(init) = v.kind.initial() {
        let _ = write!(out, " initial=\"{init}\"");
    }
    let start = v.kind.has_start();
    match v.ty {
        Type::Real {
            start: s,
            unit,
            min,
            max,
        } => {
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
            let _ = write!(out, " declaredType=\"{}\"", escape(ty.name));
            if start {
                let _ = write!(out, " start=\"{s}\"");
            }
        }
        Type::Boolean { start: s } => {
            if start {
                let _ = write!(out, " start=\"{s}\"");
            }
        }
    }
    out.push_str("/>\n");
}

fn render(info: &ModelInfo, token: &str) -> String {
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = write!(
        o,
        "<fmiModelDescription\n  fmiVersion=\"3.0\"\n  modelName=\"{}\"\n  instantiationToken=\"{}\"\n  description=\"{}\"\n  author=\"{}\"\n  version=\"{}\"\n  copyright=\"{}\"\n  license=\"{}\"\n  generationTool=\"{}\"\n  variableNamingConvention=\"flat\">\n",
        escape(info.model_name),
        token,
        escape(info.description),
        escape(AUTHOR),
        escape(info.version),
        escape(COPYRIGHT),
        escape(LICENSE),
        escape(GENERATION_TOOL),
    );
    let _ = writeln!(
        o,
        "  <CoSimulation\n    modelIdentifier=\"{}\"\n    needsExecutionTool=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canGetAndSetFMUState=\"true\"\n    canSerializeFMUState=\"true\"\n    providesDirectionalDerivatives=\"false\"\n    providesAdjointDerivatives=\"false\"\n    providesPerElementDependencies=\"false\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    maxOutputDerivativeOrder=\"0\"\n    providesIntermediateUpdate=\"false\"\n    mightReturnEarlyFromDoStep=\"false\"\n    canReturnEarlyAfterIntermediateUpdate=\"false\"\n    hasEventMode=\"false\"\n    providesEvaluateDiscreteStates=\"false\"/>",
        escape(info.model_identifier)
    );
    let units = used_units(info).unwrap_or_else(|e| panic!("{e}"));
    if !units.is_empty() {
        o.push_str("  <UnitDefinitions>\n");
        for u in units {
            let e = UNITS
                .iter()
                .find(|(n, _)| *n == u)
                .map(|(_, e)| *e)
                .expect("checked by used_units");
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
                "    <EnumerationType name=\"{}\" description=\"{}\">",
                escape(t.name),
                escape(t.description)
            );
            for (name, value, desc) in t.items {
                let _ = writeln!(
                    o,
                    "      <Item name=\"{}\" value=\"{value}\" description=\"{}\"/>",
                    escape(name),
                    escape(desc)
                );
            }
            o.push_str("    </EnumerationType>\n");
        }
        o.push_str("  </TypeDefinitions>\n");
    }
    o.push_str("  <LogCategories>\n");
    for c in Category::ALL {
        let _ = writeln!(
            o,
            "    <Category name=\"{}\" description=\"{}\"/>",
            c.name(),
            escape(category_description(c))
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
    let _ = writeln!(
        o,
        "    <Float64 name=\"{}\" valueReference=\"{TIME_VR}\" description=\"Simulation time.\" causality=\"independent\" variability=\"continuous\"/>",
        fmi3::variables::TIME_NAME
    );
    for v in info.variables {
        variable_xml(&mut o, v);
    }
    o.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    // No output depends directly on an input at the same communication point (inputs act only
    // through fmi3DoStep), hence the empty dependency lists.
    for v in info.variables.iter().filter(|v| v.kind.is_output()) {
        let _ = writeln!(
            o,
            "    <Output valueReference=\"{}\" dependencies=\"\"/>",
            vr3(v)
        );
    }
    for v in info
        .variables
        .iter()
        .filter(|v| v.kind.is_initial_unknown())
    {
        let _ = writeln!(o, "    <InitialUnknown valueReference=\"{}\"/>", vr3(v));
    }
    o.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    o
}

/// The complete FMI 3.0 `modelDescription.xml`.
pub fn model_description(info: &ModelInfo) -> String {
    render(info, &fmi2::guid(info))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_unique_and_time_is_declared() {
        for info in [
            quadrotor_controller::fmu::info(),
            quadrotor_plant::fmu::info(),
        ] {
            let xml = model_description(info);
            let mut seen = std::collections::BTreeSet::new();
            for part in xml.split("valueReference=\"").skip(1) {
                let vr: u32 = part[..part.find('"').unwrap()].parse().unwrap();
                // Outputs and initial unknowns name their variables again in ModelStructure.
                seen.insert(vr);
            }
            assert_eq!(seen.len(), info.variables.len() + 1, "{}", info.model_name);
            assert!(xml.contains("causality=\"independent\""));
            assert!(xml.contains(&format!("instantiationToken=\"{}\"", fmi2::guid(info))));
            // Every real keeps its FMI 2.0 value reference.
            for v in info
                .variables
                .iter()
                .filter(|v| v.base_type() == BaseType::Real)
            {
                assert_eq!(vr3(v), v.vr);
            }
        }
    }
}
