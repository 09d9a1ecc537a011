//! Every attitude loop of `inner_loop` behind the state-of-the-art laws and the paper's, on a
//! real quadrotor in-process: first-order 20 ms rotors in 0–8 N, the flight test's sensor noise
//! with the accelerometer, the paper's Case 1 payload and white-noise wind from 10 s, the FMU's
//! start values otherwise (`case1_realistic`'s plant, 30 s). Every flight must stay inside the
//! scenarios' lost threshold (2 m) and track within 1 m RMS (3-D; `geometric`, with no
//! disturbance estimate and no integral, has the largest, 0.64 m, the others 0.32–0.40 m), and
//! `indi` must fly on its model of the rotors and on their telemetry alike. Printed: `cargo test -p closed_loop --test inner_loops -- --nocapture`.

use quadrotor_controller::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use quadrotor_controller::control::cascade::InnerLoop;
use quadrotor_controller::control::controller::{Controller, ControllerParams, ExternalReference};
use quadrotor_controller::control::signals::ActuatorFeedback;
use quadrotor_plant::physics::{PayloadModel, Plant, PlantParams, RotorModel, WindModel};

/// RMS of the 3-D tracking error after the disturbance onset (true position), m, and the largest
/// error, m.
fn fly(alg: Algorithm, inner: InnerLoop, feedback: ActuatorFeedback) -> (f64, f64) {
    let p = ControllerParams {
        inner_loop: inner,
        actuator_feedback: feedback,
        ..ControllerParams::default()
    };
    let laws = build_laws(alg, &AlgorithmParams::default(), &p).unwrap();
    let mut c = Controller::new(p, laws).unwrap();
    let mut plant = Plant::new(
        PlantParams {
            rotor_model: RotorModel::FirstOrder,
            measurement_noise: true,
            payload_model: PayloadModel::PaperCase1,
            wind_model: WindModel::PaperWhiteNoise,
            disturbance_onset: 10.0,
            seed: 3,
            ..PlantParams::default()
        },
        0.0,
    )
    .unwrap();
    let ext = ExternalReference::default();
    let (mut sum2, mut n, mut max_e) = (0.0, 0usize, 0.0_f64);
    let dt = p.dt;
    for k in 0..30_000 {
        let t = k as f64 * dt;
        let y = plant.outputs();
        let o = *c.sample(t, &closed_loop::measurement(&y), &ext);
        if t >= 10.0 {
            let e = [
                o.x_ref_used - y.x_true,
                o.y_ref_used - y.y_true,
                o.z_ref_used - y.z_true,
            ];
            let e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
            sum2 += e2;
            n += 1;
            max_e = max_e.max(e2.sqrt());
        }
        plant
            .step(&closed_loop::plant_inputs(&o, [0.0; 3]), dt)
            .unwrap_or_else(|e| panic!("{alg:?} {inner:?} {feedback:?}: {e}"));
    }
    ((sum2 / n as f64).sqrt(), max_e)
}

#[test]
fn every_inner_loop_flies_the_state_of_the_art_and_the_papers_law_on_real_rotors() {
    let mut lines = Vec::new();
    let (mut worst, mut worst_rms) = (0.0_f64, 0.0_f64);
    for inner in [InnerLoop::Cascaded, InnerLoop::Geometric, InnerLoop::Indi] {
        for alg in [
            Algorithm::EsoRbf,
            Algorithm::Geometric,
            Algorithm::L1,
            Algorithm::Indi,
        ] {
            let feedbacks: &[ActuatorFeedback] =
                if alg == Algorithm::Indi || inner == InnerLoop::Indi {
                    &[ActuatorFeedback::Model, ActuatorFeedback::Telemetry]
                } else {
                    &[ActuatorFeedback::Model]
                };
            for &fb in feedbacks {
                let (rms, max) = fly(alg, inner, fb);
                lines.push(format!(
                    "{:10} behind {:10} actuator {:9}: RMS |e| {rms:.4} m, max {max:.4} m after 10 s",
                    alg.name(),
                    inner.name(),
                    fb.name()
                ));
                worst = worst.max(max);
                worst_rms = worst_rms.max(rms);
            }
        }
    }
    println!("{}", lines.join("\n"));
    assert!(
        worst < 2.0 && worst_rms < 1.0,
        "largest error {worst} m, largest RMS {worst_rms} m"
    );
}
