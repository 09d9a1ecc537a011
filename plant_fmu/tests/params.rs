//! The plant parameters: the paper's Table 1 defaults, validation messages that name the
//! parameter and its value, the model-selection enumerations, and persistence.

use fmi2::persist::{Persist, StateReader, StateWriter};
use quadrotor_plant::physics::{Frame, PayloadModel, PlantParams, RotorModel, WindModel};

#[test]
fn defaults_are_the_papers_table_1_and_valid() {
    let p = PlantParams::default();
    assert_eq!((p.m, p.g, p.l), (1.2, 9.8, 0.16));
    assert_eq!((p.Ix, p.Iy, p.Iz), (1.7e-2, 1.7e-2, 2.8e-2));
    assert_eq!(p.payload_model, PayloadModel::None);
    assert_eq!(p.wind_model, WindModel::None);
    assert_eq!(p.rotor_model, RotorModel::Ideal);
    assert!(!p.measurement_noise && !p.disturbance_as_force);
    assert_eq!(p.push_count, 0);
    p.validate().unwrap();
    // The defaults of the switched-off models are valid when switched on, too.
    let on = PlantParams {
        payload_model: PayloadModel::Pendulum,
        wind_model: WindModel::Dryden,
        rotor_model: RotorModel::FirstOrder,
        measurement_noise: true,
        push_count: 5,
        ..PlantParams::default()
    };
    on.validate().unwrap();
    // The documented cable frequency.
    assert!((on.cable_axial_frequency() - 152.75).abs() < 0.1);
}

#[test]
fn enum_indices_round_trip() {
    for e in PayloadModel::ALL {
        assert_eq!(PayloadModel::from_index(e.index()), Some(e));
        assert!(!e.name().is_empty() && !e.description().is_empty());
    }
    for e in WindModel::ALL {
        assert_eq!(WindModel::from_index(e.index()), Some(e));
    }
    for e in RotorModel::ALL {
        assert_eq!(RotorModel::from_index(e.index()), Some(e));
    }
    assert_eq!(PayloadModel::None.index(), 1);
    assert_eq!(PayloadModel::Pendulum.index(), 4);
    assert_eq!(WindModel::PaperWhiteNoise.name(), "paper_white_noise");
    assert_eq!(WindModel::Constant.index(), 4);
    assert_eq!(RotorModel::FirstOrder.index(), 2);
    assert_eq!((Frame::Plus.index(), Frame::X.index()), (1, 2));
    assert_eq!((Frame::Plus.name(), Frame::X.name()), ("plus", "x"));
    assert_eq!(PlantParams::default().frame, Frame::Plus);
    assert_eq!(PayloadModel::from_index(0), None);
    assert_eq!(WindModel::from_index(5), None);
    assert_eq!(RotorModel::from_index(-1), None);
}

fn rejected(p: PlantParams, name: &str, value: &str) {
    let e = p.validate().expect_err("invalid parameter accepted");
    let head = format!("Parameter {name} = {value} is invalid: ");
    assert!(
        e.starts_with(&head),
        "message {e:?} does not start with {head:?}"
    );
    assert!(e.ends_with('.'), "not a full sentence: {e:?}");
}

#[test]
fn bad_parameters_are_rejected_with_name_and_value() {
    let d = PlantParams::default;
    rejected(PlantParams { m: -1.0, ..d() }, "m", "-1");
    rejected(PlantParams { m: 0.0, ..d() }, "m", "0");
    rejected(PlantParams { m: f64::NAN, ..d() }, "m", "NaN");
    rejected(PlantParams { g: -9.8, ..d() }, "g", "-9.8");
    rejected(PlantParams { l: 0.0, ..d() }, "l", "0");
    rejected(PlantParams { Ix: 0.0, ..d() }, "Ix", "0");
    rejected(PlantParams { Iy: -1e-2, ..d() }, "Iy", "-0.01");
    rejected(
        PlantParams {
            Iz: f64::INFINITY,
            ..d()
        },
        "Iz",
        "inf",
    );
    rejected(
        PlantParams {
            z0: f64::NAN,
            ..d()
        },
        "z0",
        "NaN",
    );
    rejected(PlantParams { phi0: 1.6, ..d() }, "phi0", "1.6");
    rejected(
        PlantParams {
            theta0: -2.0,
            ..d()
        },
        "theta0",
        "-2",
    );
    rejected(
        PlantParams {
            solver_step: 0.0,
            ..d()
        },
        "solver_step",
        "0",
    );
    rejected(
        PlantParams {
            solver_step: -1e-4,
            ..d()
        },
        "solver_step",
        "-0.0001",
    );
    rejected(
        PlantParams {
            solver_step: 0.5,
            ..d()
        },
        "solver_step",
        "0.5",
    );
    rejected(
        PlantParams {
            disturbance_onset: f64::NAN,
            ..d()
        },
        "disturbance_onset",
        "NaN",
    );
    rejected(
        PlantParams {
            cable_length: 0.0,
            ..d()
        },
        "cable_length",
        "0",
    );
    rejected(
        PlantParams {
            cable_length: -0.5,
            ..d()
        },
        "cable_length",
        "-0.5",
    );
    rejected(
        PlantParams {
            payload_mass: 0.0,
            ..d()
        },
        "payload_mass",
        "0",
    );
    rejected(
        PlantParams {
            cable_stiffness: -1.0,
            ..d()
        },
        "cable_stiffness",
        "-1",
    );
    rejected(
        PlantParams {
            cable_damping: -0.1,
            ..d()
        },
        "cable_damping",
        "-0.1",
    );
    rejected(
        PlantParams {
            push_count: -1,
            ..d()
        },
        "push_count",
        "-1",
    );
    rejected(
        PlantParams {
            push_count: 1_000_000,
            ..d()
        },
        "push_count",
        "1000000",
    );
    rejected(
        PlantParams {
            push_duration: 0.0,
            ..d()
        },
        "push_duration",
        "0",
    );
    rejected(
        PlantParams {
            push_window: -1.0,
            ..d()
        },
        "push_window",
        "-1",
    );
    rejected(
        PlantParams {
            wind_amplitude: -5.0,
            ..d()
        },
        "wind_amplitude",
        "-5",
    );
    rejected(
        PlantParams {
            wind_hold_period: 0.0,
            ..d()
        },
        "wind_hold_period",
        "0",
    );
    rejected(
        PlantParams {
            wind_mean_y: f64::NAN,
            ..d()
        },
        "wind_mean_y",
        "NaN",
    );
    rejected(
        PlantParams {
            turbulence_sigma: -0.4,
            ..d()
        },
        "turbulence_sigma",
        "-0.4",
    );
    rejected(
        PlantParams {
            turbulence_length: 0.0,
            ..d()
        },
        "turbulence_length",
        "0",
    );
    rejected(
        PlantParams {
            turbulence_period: 0.0,
            ..d()
        },
        "turbulence_period",
        "0",
    );
    rejected(
        PlantParams {
            drag_linear: -0.25,
            ..d()
        },
        "drag_linear",
        "-0.25",
    );
    rejected(
        PlantParams {
            drag_quadratic: -0.03,
            ..d()
        },
        "drag_quadratic",
        "-0.03",
    );
    rejected(
        PlantParams {
            motor_time_constant: 0.0,
            ..d()
        },
        "motor_time_constant",
        "0",
    );
    rejected(
        PlantParams {
            motor_time_constant_down: -0.01,
            ..d()
        },
        "motor_time_constant_down",
        "-0.01",
    );
    rejected(
        PlantParams {
            rotor_yaw_coefficient: 0.0,
            ..d()
        },
        "rotor_yaw_coefficient",
        "0",
    );
    rejected(
        PlantParams {
            rotor_thrust_min: 9.0,
            rotor_thrust_max: 8.0,
            ..d()
        },
        "rotor_thrust_min",
        "9",
    );
    rejected(
        PlantParams {
            position_noise_std: -1.0,
            ..d()
        },
        "position_noise_std",
        "-1",
    );
    rejected(
        PlantParams {
            rate_noise_std: f64::NAN,
            ..d()
        },
        "rate_noise_std",
        "NaN",
    );
    rejected(
        PlantParams {
            noise_period: 0.0,
            ..d()
        },
        "noise_period",
        "0",
    );
    // Step-size limits only when the stiff part is on.
    let coarse = PlantParams {
        solver_step: 0.01,
        ..d()
    };
    coarse.validate().unwrap();
    rejected(
        PlantParams {
            payload_model: PayloadModel::Pendulum,
            ..coarse.clone()
        },
        "solver_step",
        "0.01",
    );
    rejected(
        PlantParams {
            rotor_model: RotorModel::FirstOrder,
            motor_time_constant: 0.005,
            ..coarse.clone()
        },
        "solver_step",
        "0.01",
    );
    // The falling thrust's constant bounds the step too, when it is set.
    let e = PlantParams {
        rotor_model: RotorModel::FirstOrder,
        motor_time_constant: 0.02,
        motor_time_constant_down: 0.005,
        ..coarse
    }
    .validate()
    .unwrap_err();
    assert!(e.contains("motor_time_constant_down = 0.005"), "{e}");
    // The example message of the brief, verbatim.
    assert_eq!(
        PlantParams { m: -1.0, ..d() }.validate().unwrap_err(),
        "Parameter m = -1 is invalid: the mass must be positive and finite."
    );
}

#[test]
fn params_persist_round_trip_and_reject_bad_enum() {
    let p = PlantParams {
        m: 1.3,
        seed: -7,
        payload_model: PayloadModel::PaperCase2,
        wind_model: WindModel::Dryden,
        rotor_model: RotorModel::FirstOrder,
        frame: Frame::X,
        motor_time_constant_down: 0.03,
        measurement_noise: true,
        ..PlantParams::default()
    };
    let mut w = StateWriter::new();
    p.save(&mut w);
    let bytes = w.into_bytes();
    let mut q = PlantParams::default();
    let mut r = StateReader::new(&bytes);
    q.load(&mut r).unwrap();
    r.finish().unwrap();
    assert_eq!(p, q);

    // A corrupt enumeration index is refused with the parameter's name.
    let mut w = StateWriter::new();
    PayloadModel::None.save(&mut w);
    let mut bytes = w.into_bytes();
    bytes[0] = 9;
    let mut e = PayloadModel::None;
    let err = e.load(&mut StateReader::new(&bytes)).unwrap_err();
    assert!(
        err.0.contains("payload_model") && err.0.contains('9'),
        "{err}"
    );
}

#[test]
fn rotor_efficiency_and_fault_parameters_are_checked() {
    let d = PlantParams::default;
    let p = d();
    assert_eq!(p.rotor_efficiencies(), [1.0; 4]);
    assert_eq!(
        (p.fault_rotor, p.fault_efficiency, p.fault_onset),
        (0, 0.7, 0.0)
    );
    rejected(
        PlantParams {
            rotor_efficiency_1: -0.1,
            ..d()
        },
        "rotor_efficiency_1",
        "-0.1",
    );
    rejected(
        PlantParams {
            rotor_efficiency_3: 1.6,
            ..d()
        },
        "rotor_efficiency_3",
        "1.6",
    );
    rejected(
        PlantParams {
            rotor_efficiency_4: f64::NAN,
            ..d()
        },
        "rotor_efficiency_4",
        "NaN",
    );
    rejected(
        PlantParams {
            fault_rotor: 5,
            ..d()
        },
        "fault_rotor",
        "5",
    );
    rejected(
        PlantParams {
            fault_rotor: -1,
            ..d()
        },
        "fault_rotor",
        "-1",
    );
    rejected(
        PlantParams {
            fault_efficiency: 1.2,
            ..d()
        },
        "fault_efficiency",
        "1.2",
    );
    rejected(
        PlantParams {
            fault_onset: f64::INFINITY,
            ..d()
        },
        "fault_onset",
        "inf",
    );
    // The extremes are valid: a dead rotor, a 50 % better one, a fault before the start.
    PlantParams {
        rotor_efficiency_2: 0.0,
        rotor_efficiency_3: 1.5,
        fault_rotor: 4,
        fault_efficiency: 0.0,
        fault_onset: -5.0,
        ..d()
    }
    .validate()
    .unwrap();
}
