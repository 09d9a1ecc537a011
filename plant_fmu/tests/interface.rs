//! What the FMU layer relies on: the output names, and the error messages for leaving the
//! model's validity range and for invalid step sizes, inputs, parameters and start times.

mod common;

use common::{hover, plant};
use quadrotor_plant::physics::{Plant, PlantInputs, PlantOutputs, PlantParams, OUTPUT_COUNT};

#[test]
fn leaving_the_validity_range_is_an_error() {
    let p = PlantParams::default();
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [p.m * p.g, 1.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    let err = (0..2000)
        .find_map(|_| pl.step(&inp, 1e-3).err())
        .expect("the roll angle never left the range");
    // φ = ½(l/Ix)u2 t² reaches π/2 at t = √(π Ix / (l u2)) = 0.5778 s.
    assert!(err.starts_with("At t = 0.577"), "{err}");
    assert!(err.contains("the roll angle phi = 1.57"), "{err}");
    assert!(
        err.ends_with("(90°) left the model's validity range |phi| < 90°."),
        "{err}"
    );

    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [p.m * p.g, 0.0, -1.0, 0.0],
        d_ext: [0.0; 3],
    };
    let err = (0..2000).find_map(|_| pl.step(&inp, 1e-3).err()).unwrap();
    assert!(
        err.contains("pitch angle theta = -1.57") && err.contains("|theta| < 90°"),
        "{err}"
    );

    // Overflow to a non-finite state names the states.
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [1e308, 0.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    let err = pl.step(&inp, 1e-3).unwrap_err();
    assert!(
        err.starts_with("At t = 0.0001 s the plant state became non-finite (vz = inf"),
        "{err}"
    );

    // Bad step sizes and inputs.
    let mut pl = plant(p.clone());
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = pl.step(&hover(&p), h).unwrap_err();
        assert!(e.contains("communication step size"), "{e}");
    }
    let e = pl
        .step(
            &PlantInputs {
                u: [f64::NAN, 0.0, 0.0, 0.0],
                d_ext: [0.0; 3],
            },
            1e-3,
        )
        .unwrap_err();
    assert_eq!(e, "At t = 0 s the input u1 = NaN is not finite.");
    let e = pl
        .step(
            &PlantInputs {
                u: [0.0; 4],
                d_ext: [0.0, f64::INFINITY, 0.0],
            },
            1e-3,
        )
        .unwrap_err();
    assert!(e.contains("d_ext_y = inf"), "{e}");
    assert_eq!(pl.time(), 0.0);
    // Invalid parameters and start times.
    assert!(Plant::new(
        PlantParams {
            m: -1.0,
            ..PlantParams::default()
        },
        0.0
    )
    .unwrap_err()
    .starts_with("Parameter m = -1 is invalid"));
    assert!(Plant::new(PlantParams::default(), f64::NAN).is_err());
}

#[test]
fn output_names_are_the_fmu_names() {
    assert_eq!(OUTPUT_COUNT, 40);
    assert_eq!(PlantOutputs::NAMES[0], "x");
    assert_eq!(PlantOutputs::NAMES[15], "d_x");
    assert_eq!(PlantOutputs::NAMES[28], "wind_z");
    assert_eq!(PlantOutputs::NAMES[29], "wind_acc_x");
    assert_eq!(PlantOutputs::NAMES[32], "rotor_thrust_1");
    assert_eq!(PlantOutputs::NAMES[36], "rotors_at_limit");
    assert_eq!(PlantOutputs::NAMES[37], "acc_x");
    assert_eq!(PlantOutputs::NAMES[39], "acc_z");
    let o = PlantOutputs {
        cable_tension: 7.0,
        ..PlantOutputs::default()
    };
    let i = PlantOutputs::NAMES
        .iter()
        .position(|&n| n == "cable_tension")
        .unwrap();
    assert_eq!(o.values()[i], 7.0);
}
