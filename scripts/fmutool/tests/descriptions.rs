//! The committed `modelDescription/*.xml` are exactly what the declarations generate, and the
//! GUID in each is the one the shared library checks at `fmi2Instantiate`.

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

/// A released variable keeps its value reference: the committed list may only grow.
fn check_value_references(info: &ModelInfo) {
    let path = format!(
        "{}/../../modelDescription/{}.vrs",
        env!("CARGO_MANIFEST_DIR"),
        info.model_identifier
    );
    let text = std::fs::read_to_string(&path).expect("the committed value-reference list");
    let list = fmutool::vrs::parse(&text).unwrap();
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

#[test]
fn committed_controller_description_is_the_generated_one() {
    check(quadrotor_controller::fmu::info());
}

#[test]
fn committed_plant_description_is_the_generated_one() {
    check(quadrotor_plant::fmu::info());
}
