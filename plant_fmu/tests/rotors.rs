//! The actuator models through the plant: ideal rotors, and first-order rotors with lag and
//! thrust limits.

mod common;

use common::plant;
use quadrotor_plant::physics::dynamics::F1;
use quadrotor_plant::physics::{PlantInputs, PlantParams, RotorModel};

#[test]
fn ideal_rotors_achieve_the_request() {
    let p = PlantParams::default();
    let mut pl = plant(p);
    let inp = PlantInputs {
        u: [11.0, 0.1, -0.2, 0.03],
        d_ext: [0.0; 3],
    };
    pl.set_inputs(&inp).unwrap();
    let o = pl.outputs();
    assert_eq!([o.u1_actual, o.u2_actual, o.u3_actual, o.u4_actual], inp.u);
    pl.step(&inp, 1e-3).unwrap();
    let o = pl.outputs();
    assert_eq!([o.u1_actual, o.u2_actual, o.u3_actual, o.u4_actual], inp.u);
}

#[test]
fn first_order_rotors_lag_and_saturate() {
    let p = PlantParams {
        rotor_model: RotorModel::FirstOrder,
        ..PlantParams::default()
    };
    let tau = p.motor_time_constant;
    let hover_u1 = p.m * p.g;
    // Starts trimmed for hover.
    let mut pl = plant(p.clone());
    assert!((pl.outputs().u1_actual - hover_u1).abs() < 1e-12);
    // A 2 N step in u1 and small moments: exact first-order responses.
    let req = [hover_u1 + 2.0, 0.05, -0.04, 0.002];
    let inp = PlantInputs {
        u: req,
        d_ext: [0.0; 3],
    };
    for _ in 0..100 {
        pl.step(&inp, 1e-3).unwrap();
        let t = pl.time();
        let e = 1.0 - (-t / tau).exp();
        let o = pl.outputs();
        let got = [o.u1_actual, o.u2_actual, o.u3_actual, o.u4_actual];
        let want = [hover_u1 + 2.0 * e, req[1] * e, req[2] * e, req[3] * e];
        for i in 0..4 {
            assert!(
                (got[i] - want[i]).abs() < 1e-10,
                "t={t} u{}: {} vs {}",
                i + 1,
                got[i],
                want[i]
            );
        }
    }
    // Saturation is visible in the achieved thrust: 4 × 8 N at most.
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [100.0, 0.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    for _ in 0..500 {
        pl.step(&inp, 1e-3).unwrap();
        assert!(pl.outputs().u1_actual <= 32.0 + 1e-12);
    }
    assert!((pl.outputs().u1_actual - 32.0).abs() < 1e-6);
    // A roll request beyond what the rotors can give at this thrust is clipped:
    // u1 = 4 N, u2 = 5 N would need f2 = −1.5 N.
    // (A fast motor, so that the rotors settle before the vehicle rolls over.)
    let mut pl = plant(PlantParams {
        motor_time_constant: 0.005,
        ..p.clone()
    });
    let inp = PlantInputs {
        u: [4.0, 5.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    for _ in 0..100 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let o = pl.outputs();
    // f1 = f3 = 1, f2 = −1.5 → 0, f4 = 3.5: u1 = 5.5, u2 = 3.5, and a yaw torque
    // u4 = k_yaw(1 − 0 + 1 − 3.5) appears that nobody asked for.
    assert!((o.u1_actual - 5.5).abs() < 1e-6, "{o:?}");
    assert!((o.u2_actual - 3.5).abs() < 1e-6, "{o:?}");
    assert!(
        (o.u4_actual + 1.5 * p.rotor_yaw_coefficient).abs() < 1e-6,
        "{o:?}"
    );
    assert!(pl.state()[F1..F1 + 4]
        .iter()
        .all(|&f| (0.0..=8.0).contains(&f)));
}
