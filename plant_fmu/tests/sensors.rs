//! Measurement noise through the plant: on position, attitude and rates only, held over the
//! noise period, with the configured standard deviations.

mod common;

use common::{block_inputs, plant};
use quadrotor_plant::physics::{PlantOutputs, PlantParams};

#[test]
fn measurement_noise_on_position_attitude_and_rates_only() {
    let p = PlantParams {
        measurement_noise: true,
        ..PlantParams::default()
    };
    let mut noisy = plant(p.clone());
    let mut clean = plant(PlantParams::default());
    let n = 20_000;
    let mut sum2 = [0.0; 9];
    let mut prev: Option<PlantOutputs> = None;
    for i in 0..n {
        let inp = block_inputs(&p, i / 100);
        // 0.25 ms steps: four outputs per noise sample.
        noisy.step(&inp, 2.5e-4).unwrap();
        clean.step(&inp, 2.5e-4).unwrap();
        let (a, b) = (noisy.outputs(), clean.outputs());
        assert_eq!(a.vx.to_bits(), b.vx.to_bits());
        assert_eq!(a.vz.to_bits(), b.vz.to_bits());
        assert_eq!(a.x_true.to_bits(), b.x.to_bits());
        assert_eq!(a.d_x.to_bits(), b.d_x.to_bits());
        let e = [
            a.x - b.x,
            a.y - b.y,
            a.z - b.z,
            a.phi - b.phi,
            a.theta - b.theta,
            a.psi - b.psi,
            a.phi_dot - b.phi_dot,
            a.theta_dot - b.theta_dot,
            a.psi_dot - b.psi_dot,
        ];
        // Outputs at t = (i + 1)·0.25 ms: a new noise sample every fourth.
        if (i + 1) % 4 == 0 {
            for c in 0..9 {
                sum2[c] += e[c] * e[c];
            }
        } else if let Some(q) = prev {
            // Held within the 1 ms noise period (the true value moves a little).
            assert!(((a.x - a.x_true) - (q.x - q.x_true)).abs() < 1e-15);
        }
        prev = Some(a);
    }
    let stds = [p.position_noise_std, p.attitude_noise_std, p.rate_noise_std];
    for c in 0..9 {
        let s = (sum2[c] / (n / 4) as f64).sqrt();
        assert!((s / stds[c / 3] - 1.0).abs() < 0.05, "channel {c}: {s}");
    }
}

/// The accelerometer through the plant: in free flight it reads the thrust over the mass on
/// body z (gravity is not felt), whatever the attitude; its noise leaves every other output
/// bit-identical, and its bias adds per axis.
#[test]
fn the_accelerometer_reads_thrust_over_mass_and_disturbs_no_other_output() {
    let p = PlantParams::default();
    let mut clean = plant(p.clone());
    let mut noisy = plant(PlantParams {
        measurement_noise: true,
        accel_bias_x: 0.2,
        ..p.clone()
    });
    let mut noisy_no_accel = plant(PlantParams {
        measurement_noise: true,
        accel_noise_std: 0.0,
        ..p.clone()
    });
    for i in 0..2000 {
        let mut inp = block_inputs(&p, i / 10);
        inp.d_ext = [0.0; 3];
        clean.step(&inp, 1e-3).unwrap();
        noisy.step(&inp, 1e-3).unwrap();
        noisy_no_accel.step(&inp, 1e-3).unwrap();
        let (a, b, c) = (clean.outputs(), noisy.outputs(), noisy_no_accel.outputs());
        // Ideal rotors: the held u1 acts along body z; nothing else pushes the vehicle.
        let f = inp.u[0] / p.m;
        assert!(
            a.acc_x.abs() < 1e-9 && a.acc_y.abs() < 1e-9,
            "{} {}",
            a.acc_x,
            a.acc_y
        );
        assert!((a.acc_z - f).abs() < 1e-9 * f, "{} vs {f}", a.acc_z);
        // The accelerometer's noise has streams of its own.
        assert_eq!(b.x.to_bits(), c.x.to_bits());
        assert_eq!(b.phi_dot.to_bits(), c.phi_dot.to_bits());
        assert_eq!(c.acc_x.to_bits(), (a.acc_x).to_bits());
        assert!(
            (b.acc_x - a.acc_x - 0.2).abs() < 0.2,
            "{}",
            b.acc_x - a.acc_x
        );
    }
}
