//! The committed `modelDescription/*.xml` are exactly what the declarations generate, and the
//! GUID in each is the one the shared library checks at `fmi2Instantiate`; the same for the FMI
//! 3.0 descriptions in `modelDescription/fmi3/`.

use fmi2::ModelInfo;

fn check(info: &ModelInfo) {
    let path = format!(
        "{}/../../modelDescription/{}.xml",
        env!("CARGO_MANIFEST_DIR"),
        info.model_identifier
    );
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fmutool::xml::model_description(info),
        "{path} differs from what the code generates: run `cargo run -p fmutool -- xml`"
    );
    assert!(committed.contains(&format!("guid=\"{}\"", fmi2::guid(info))));
}

/// The committed value-reference list of `info`'s model: its path and its entries.
fn committed_vrs(info: &ModelInfo) -> (String, Vec<fmutool::vrs::Entry>) {
    let path = format!(
        "{}/../../modelDescription/{}.vrs",
        env!("CARGO_MANIFEST_DIR"),
        info.model_identifier
    );
    let text = std::fs::read_to_string(&path).expect("the committed value-reference list");
    let list = fmutool::vrs::parse(&text).unwrap();
    (path, list)
}

/// A released variable keeps its value reference: the committed list may only grow.
fn check_value_references(info: &ModelInfo) {
    let (path, list) = committed_vrs(info);
    assert!(list.len() >= 89, "{path} lost entries");
    let errs = fmutool::vrs::violations(&list, info.variables);
    assert!(errs.is_empty(), "{path}:\n{}", errs.join("\n"));
}

#[test]
fn controller_value_references_are_stable() {
    check_value_references(quadrotor_controller::fmu::info());
}

#[test]
fn plant_value_references_are_stable() {
    check_value_references(quadrotor_plant::fmu::info());
}

/// `fmutool next-vr`'s free value references are free: none is listed (released or retired)
/// or declared by the model.
fn check_free_value_references(info: &ModelInfo) {
    let (path, list) = committed_vrs(info);
    for f in fmutool::vrs::free(&list, info.variables) {
        let is_free = |vr: u32| vr >= f.next || f.gaps.iter().any(|&(a, b)| a <= vr && vr <= b);
        for e in list.iter().filter(|e| e.base == f.base) {
            assert!(!is_free(e.vr), "{path}: {} {} is taken", e.base, e.vr);
        }
        for v in info
            .variables
            .iter()
            .filter(|v| v.base_type().name() == f.base)
        {
            assert!(
                !is_free(v.vr),
                "{}: {} {} is declared",
                info.model_identifier,
                f.base,
                v.vr
            );
        }
    }
}

#[test]
fn free_value_references_are_free() {
    check_free_value_references(quadrotor_controller::fmu::info());
    check_free_value_references(quadrotor_plant::fmu::info());
}

#[test]
fn committed_controller_description_is_the_generated_one() {
    check(quadrotor_controller::fmu::info());
}

#[test]
fn committed_plant_description_is_the_generated_one() {
    check(quadrotor_plant::fmu::info());
}

/// Every Real carries a unit, a physical one or `"1"` (dimensionless, by declaration), and the
/// committed XML defines every unit it references (FMI 2.0: a `unit` attribute names a
/// `<Unit>` of `<UnitDefinitions>`), each once and each used.
fn check_units(info: &ModelInfo) {
    use fmi2::variables::{BaseType, DIMENSIONLESS};
    let reals: Vec<_> = info
        .variables
        .iter()
        .filter(|v| v.base_type() == BaseType::Real)
        .collect();
    for v in &reals {
        assert!(
            v.unit().is_some(),
            "{}: the Real {} has no unit; declare it, or DIMENSIONLESS",
            info.model_identifier,
            v.name
        );
    }
    assert!(reals.iter().any(|v| v.unit() == Some(DIMENSIONLESS)));
    let xml = fmutool::xml::model_description(info);
    let attr = |line: &str, name: &str| -> Option<String> {
        let key = format!(" {name}=\"");
        let at = line.find(&key)? + key.len();
        Some(line[at..at + line[at..].find('"')?].to_string())
    };
    let defined: Vec<String> = xml
        .lines()
        .filter(|l| l.trim_start().starts_with("<Unit "))
        .filter_map(|l| attr(l, "name"))
        .collect();
    let mut sorted = defined.clone();
    sorted.dedup();
    assert_eq!(sorted, defined, "a unit is defined twice");
    let referenced: Vec<String> = xml
        .lines()
        .filter(|l| l.trim_start().starts_with("<Real"))
        .map(|l| {
            attr(l, "unit").unwrap_or_else(|| {
                panic!("{}: a <Real> without a unit: {l}", info.model_identifier)
            })
        })
        .collect();
    assert_eq!(referenced.len(), reals.len());
    for u in &referenced {
        assert!(defined.contains(u), "the unit {u} is not defined");
    }
    for u in &defined {
        assert!(referenced.contains(u), "the unit {u} is defined but unused");
    }
    // The dimensionless unit has every base-unit exponent zero.
    assert!(xml.contains("<Unit name=\"1\">\n      <BaseUnit/>\n    </Unit>"));
}

#[test]
fn every_controller_real_has_a_declared_unit() {
    check_units(quadrotor_controller::fmu::info());
}

#[test]
fn every_plant_real_has_a_declared_unit() {
    check_units(quadrotor_plant::fmu::info());
}

/// The committed FMI 3.0 descriptions (`modelDescription/fmi3/*.xml`) are what the same
/// declarations generate, with the instantiation token the library checks.
fn check3(info: &ModelInfo) {
    let path = format!(
        "{}/../../modelDescription/fmi3/{}.xml",
        env!("CARGO_MANIFEST_DIR"),
        info.model_identifier
    );
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == fmutool::xml3::model_description(info),
        "{path} differs from what the code generates: run `cargo run -p fmutool -- xml`"
    );
    assert!(committed.contains(&format!("instantiationToken=\"{}\"", fmi2::guid(info))));
}

#[test]
fn committed_fmi3_descriptions_are_the_generated_ones() {
    check3(quadrotor_controller::fmu::info());
    check3(quadrotor_plant::fmu::info());
}
