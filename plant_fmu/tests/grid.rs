//! The absolute time grid: how time is split into communication steps does not change the
//! trajectory (bit for bit when the steps land on the grid), and off-grid steps rejoin it.

mod common;

use common::{all_models, block_inputs, hover, out_bits, plant};
use quadrotor_plant::physics::dynamics::NX;
use quadrotor_plant::physics::{PayloadModel, Plant, PlantParams, RotorModel, WindModel};

/// 1 ms steps, 10 ms steps and a mix of grid-landing steps agree bit for bit at every
/// 10 ms point (states and outputs), over 2 s.
fn assert_split_invariant(label: &str, p: PlantParams, start: f64) {
    let mut a = Plant::new(p.clone(), start).unwrap();
    let mut b = a.clone();
    let mut c = a.clone();
    let pattern = [0.3e-3, 0.7e-3, 2.5e-3, 1.5e-3, 5.0e-3];
    for n in 0..200 {
        let inp = block_inputs(&p, n);
        for _ in 0..10 {
            a.step(&inp, 1e-3).unwrap();
        }
        b.step(&inp, 1e-2).unwrap();
        for h in pattern {
            c.step(&inp, h).unwrap();
        }
        for (other, what) in [(&b, "10 ms"), (&c, "mixed")] {
            assert_eq!(
                a.time().to_bits(),
                other.time().to_bits(),
                "{label}/{what}: time"
            );
            assert_eq!(a.grid_index(), other.grid_index());
            let (sa, so) = (a.state().map(f64::to_bits), other.state().map(f64::to_bits));
            assert_eq!(sa, so, "{label}/{what}: state differs at block {n}");
            assert_eq!(
                a.dryden_state(),
                other.dryden_state(),
                "{label}/{what}: Dryden state"
            );
            assert_eq!(
                out_bits(&a.outputs()),
                out_bits(&other.outputs()),
                "{label}/{what}: outputs differ at block {n}"
            );
        }
    }
}

#[test]
fn communication_step_invariance_for_every_model() {
    let d = PlantParams::default;
    let configs: Vec<(&str, PlantParams)> = vec![
        ("paper model", d()),
        (
            "paper_case1",
            PlantParams {
                payload_model: PayloadModel::PaperCase1,
                disturbance_onset: 0.5,
                ..d()
            },
        ),
        (
            "paper_case2 as force",
            PlantParams {
                payload_model: PayloadModel::PaperCase2,
                disturbance_onset: 0.5,
                disturbance_as_force: true,
                ..d()
            },
        ),
        (
            "paper_white_noise",
            PlantParams {
                wind_model: WindModel::PaperWhiteNoise,
                disturbance_onset: 0.35,
                ..d()
            },
        ),
        (
            "paper_white_noise, hold off the solver grid",
            PlantParams {
                wind_model: WindModel::PaperWhiteNoise,
                disturbance_onset: 0.123_45,
                wind_hold_period: 0.0123,
                ..d()
            },
        ),
        (
            "dryden",
            PlantParams {
                wind_model: WindModel::Dryden,
                ..d()
            },
        ),
        (
            "dryden, period off the solver grid",
            PlantParams {
                wind_model: WindModel::Dryden,
                turbulence_period: 2.5e-4,
                ..d()
            },
        ),
        (
            "constant wind",
            PlantParams {
                wind_model: WindModel::Constant,
                ..d()
            },
        ),
        (
            "pendulum with pushes",
            PlantParams {
                payload_model: PayloadModel::Pendulum,
                push_count: 4,
                disturbance_onset: 0.2,
                push_window: 1.5,
                ..d()
            },
        ),
        (
            "pushes on the body",
            PlantParams {
                push_count: 4,
                disturbance_onset: 0.2,
                push_window: 1.5,
                ..d()
            },
        ),
        (
            "first-order rotors",
            PlantParams {
                rotor_model: RotorModel::FirstOrder,
                ..d()
            },
        ),
        (
            "saturating rotors",
            PlantParams {
                rotor_model: RotorModel::FirstOrder,
                rotor_thrust_max: 3.0,
                ..d()
            },
        ),
        (
            "measurement noise",
            PlantParams {
                measurement_noise: true,
                ..d()
            },
        ),
    ];
    for (label, p) in configs {
        assert_split_invariant(label, p, 0.0);
    }
    // Everything at once, from a start time off the round numbers.
    assert_split_invariant("all models, start 12.345 s", all_models(12.345), 12.345);
}

#[test]
fn off_grid_steps_stay_close_and_rejoin_the_grid() {
    let p = PlantParams::default();
    let mut a = plant(p.clone());
    let mut b = plant(p.clone());
    for n in 0..50 {
        let inp = block_inputs(&p, n);
        a.step(&inp, 1e-2).unwrap();
        // 40 steps of 0.25 ms: 2.5 substeps each, every other one ends off the grid.
        for _ in 0..40 {
            b.step(&inp, 2.5e-4).unwrap();
        }
        assert_eq!(a.time().to_bits(), b.time().to_bits(), "back on the grid");
        assert_eq!(a.grid_index(), b.grid_index());
        for i in 0..NX {
            assert!(
                (a.state()[i] - b.state()[i]).abs() <= 1e-10 * a.state()[i].abs().max(1e-2),
                "state {i}"
            );
        }
    }
    // An importer that accumulates its time still lands on the grid.
    let mut c = plant(p.clone());
    let mut t = 0.0;
    for _ in 0..1000 {
        c.step(&hover(&p), 0.001).unwrap();
        t += 0.001;
    }
    assert!((c.time() - t).abs() < 1e-12 && c.time() == 1.0 && c.grid_index() == 10_000);
}
