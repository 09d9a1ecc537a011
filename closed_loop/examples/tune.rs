//! The baselines' tuning procedure: each algorithm's main gains on a grid, flown on the
//! paper's Case 1 *without* disturbance (so no baseline is tuned on the test disturbances),
//! scored by the RMSE of the position error summed over the three axes after the first 5 s.
//! The best grid point of each algorithm is printed; the defaults in the FMU are frozen from it.
//!
//! `cargo run --release --example tune`

use quadrotor_controller::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use quadrotor_controller::control::controller::{Controller, ControllerParams, ExternalReference};
use quadrotor_controller::control::trajectory::Trajectory;
use quadrotor_plant::physics::{Plant, PlantParams};

const DT: f64 = 1e-3;

/// Score of one configuration: Σ_axes RMSE after 5 s on undisturbed Case 1 (60 s), or infinity
/// if the flight fails.
fn score(algorithm: Algorithm, laws: &AlgorithmParams) -> f64 {
    let cp = ControllerParams {
        trajectory: Trajectory::Case1,
        ..ControllerParams::preset()
    };
    let Ok(l) = build_laws(algorithm, laws, &cp) else {
        return f64::INFINITY;
    };
    let mut c = Controller::new(cp, l).unwrap();
    let plant = PlantParams {
        measurement_noise: true,
        ..PlantParams::default()
    };
    let mut p = Plant::new(plant, 0.0).unwrap();
    let mut s = [0.0; 3];
    let mut n = 0.0;
    for k in 0..60_000 {
        let t = k as f64 * DT;
        let y = p.outputs();
        let m = closed_loop::measurement(&y);
        let o = *c.sample(t, &m, &ExternalReference::default());
        if t >= 5.0 {
            let e = [
                o.x_ref_used - y.x_true,
                o.y_ref_used - y.y_true,
                o.z_ref_used - y.z_true,
            ];
            for i in 0..3 {
                s[i] += e[i] * e[i];
            }
            n += 1.0;
        }
        let u = closed_loop::plant_inputs(&o, [0.0; 3]);
        if p.step(&u, DT).is_err() {
            return f64::INFINITY;
        }
    }
    s.iter().map(|v| (v / n).sqrt()).sum()
}

fn best<T: Copy + std::fmt::Debug>(
    algorithm: Algorithm,
    grid: Vec<T>,
    apply: impl Fn(&mut AlgorithmParams, T),
) {
    let default = score(algorithm, &AlgorithmParams::preset());
    let mut results: Vec<(f64, T)> = grid
        .into_iter()
        .map(|g| {
            let mut p = AlgorithmParams::preset();
            apply(&mut p, g);
            (score(algorithm, &p), g)
        })
        .collect();
    results.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!(
        "{:8} default score {default:.5} m; best {:.5} m at {:?}; runner-up {:.5} m at {:?}",
        algorithm.name(),
        results[0].0,
        results[0].1,
        results[1].0,
        results[1].1
    );
}

fn main() {
    let ws = [1.0, 1.5, 2.0, 2.236, 3.0, 4.0, 6.0, 8.0];
    best(Algorithm::Ladrc, ws.to_vec(), |p, w| p.ladrc.omega_c = w);
    let mut g = Vec::new();
    for lambda in [1.5, 2.5, 4.0, 6.0] {
        for k in [2.0, 3.0, 5.0] {
            for eta in [4.0, 8.0, 12.0, 20.0] {
                for phi in [0.25, 0.5, 1.0, 2.0] {
                    g.push((lambda, k, eta, phi));
                }
            }
        }
    }
    best(Algorithm::Smc, g, |p, (l, k, e, f)| {
        p.smc.smc_lambda = l;
        p.smc.smc_k = k;
        p.smc.smc_eta = e;
        p.smc.smc_phi = f;
    });
    let mut g = Vec::new();
    for beta in [0.4, 0.75, 1.5, 3.0] {
        for k in [2.5, 5.0, 10.0, 20.0] {
            for w in [15.0, 30.0, 60.0] {
                g.push((beta, k, w));
            }
        }
    }
    best(Algorithm::Mftsmc, g, |p, (b, k, w)| {
        p.mftsmc.mftsmc_beta = b;
        p.mftsmc.mftsmc_k = k;
        p.mftsmc.mftsmc_filter_omega = w;
    });
    let mut g = Vec::new();
    for c1 in [1.0, 2.0, 3.0, 5.0] {
        for c2 in [2.0, 3.0, 5.0, 8.0] {
            for gamma in [2.0, 5.0, 10.0] {
                g.push((c1, c2, gamma));
            }
        }
    }
    best(Algorithm::Adfoc, g, |p, (c1, c2, gamma)| {
        p.adfoc.adfoc_c1 = c1;
        p.adfoc.adfoc_c2 = c2;
        p.adfoc.adfoc_gamma = gamma;
    });
    println!(
        "eso_rbf  (not tuned: the paper's gains) score {:.5} m",
        score(Algorithm::EsoRbf, &AlgorithmParams::preset())
    );
}
