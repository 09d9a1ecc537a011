//! The controller flying the plant in-process (no FMI): every algorithm on the paper's Case 1
//! and Case 2 with the paper's disturbances, and the two discretisations of the adaptive law
//! (errata 10). Figures are printed (`cargo test --test closed_loop -- --nocapture`).

use quadrotor_controller::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use quadrotor_controller::control::controller::{Controller, ControllerParams, ExternalReference};
use quadrotor_controller::control::eso_rbf::Adaptation;
use quadrotor_controller::control::trajectory::Trajectory;
use quadrotor_plant::physics::{PayloadModel, Plant, PlantParams, WindModel};

const DT: f64 = 1e-3;

struct Flight {
    /// Tracking error per sample, [x, y, z], m.
    errors: Vec<[f64; 3]>,
    u1: Vec<f64>,
    /// Samples with Ĝ on a projection bound, per axis.
    on_bound: [usize; 3],
}

fn fly(
    algorithm: Algorithm,
    laws: &AlgorithmParams,
    trajectory: Trajectory,
    plant: PlantParams,
    seconds: f64,
) -> Flight {
    let cp = ControllerParams {
        trajectory,
        ..ControllerParams::preset()
    };
    let mut c = Controller::new(cp, build_laws(algorithm, laws, &cp).unwrap()).unwrap();
    let mut p = Plant::new(plant, 0.0).unwrap();
    let n = libm::round(seconds / DT) as usize;
    let mut f = Flight {
        errors: Vec::with_capacity(n),
        u1: Vec::with_capacity(n),
        on_bound: [0; 3],
    };
    let (lo, hi) = (laws.eso_rbf.g_hat_min, laws.eso_rbf.g_hat_max);
    for k in 0..n {
        let t = k as f64 * DT;
        let y = p.outputs();
        let m = closed_loop::measurement(&y);
        let o = *c.sample(t, &m, &ExternalReference::default());
        f.errors.push([
            o.x_ref_used - y.x_true,
            o.y_ref_used - y.y_true,
            o.z_ref_used - y.z_true,
        ]);
        f.u1.push(o.u1);
        for (i, g) in [o.g_hat_x, o.g_hat_y, o.g_hat_z].into_iter().enumerate() {
            if g <= lo * (1.0 + 1e-9) || g >= hi * (1.0 - 1e-9) {
                f.on_bound[i] += 1;
            }
        }
        let u = closed_loop::plant_inputs(&o, [0.0; 3]);
        p.step(&u, DT)
            .unwrap_or_else(|e| panic!("{algorithm:?} {trajectory:?}: {e}"));
    }
    f
}

fn rmse(e: &[[f64; 3]], from: usize) -> [f64; 3] {
    let n = (e.len() - from) as f64;
    let mut s = [0.0; 3];
    for r in &e[from..] {
        for i in 0..3 {
            s[i] += r[i] * r[i];
        }
    }
    s.map(|v| (v / n).sqrt())
}

fn max_abs(e: &[[f64; 3]], from: usize) -> f64 {
    e[from..]
        .iter()
        .flat_map(|r| r.iter())
        .fold(0.0, |a, v| a.max(v.abs()))
}

fn std(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
}

/// The paper's scenario: its payload signals and white-noise wind from the onset.
fn disturbed(payload: PayloadModel, onset: f64) -> PlantParams {
    PlantParams {
        payload_model: payload,
        wind_model: WindModel::PaperWhiteNoise,
        disturbance_onset: onset,
        ..PlantParams::default()
    }
}

#[test]
fn every_algorithm_flies_case1_and_case2_with_bounded_error() {
    let laws = AlgorithmParams::preset();
    for alg in Algorithm::ALL {
        for (traj, payload, onset) in [
            (Trajectory::Case1, PayloadModel::PaperCase1, 20.0),
            (Trajectory::Case2, PayloadModel::PaperCase2, 25.0),
        ] {
            let f = fly(alg, &laws, traj, disturbed(payload, onset), 60.0);
            let whole = rmse(&f.errors, 0);
            let after = rmse(&f.errors, (onset / DT) as usize);
            let worst = max_abs(&f.errors, 5000);
            println!(
                "{:8} {:6} RMSE whole [{:.4} {:.4} {:.4}] m, after onset [{:.4} {:.4} {:.4}] m, max |e| after 5 s {:.3} m",
                alg.name(),
                traj.name(),
                whole[0],
                whole[1],
                whole[2],
                after[0],
                after[1],
                after[2],
                worst
            );
            // Sanity bounds: the paper's method within 0.5 m of the reference after the first
            // 5 s (a sanity bound, not the paper's numbers); every law within 1 m, half the 2 m at which the tools call
            // a flight lost. (pid, the paper-class PID without a disturbance estimate, measures
            // 0.74 m in Case 1: the 5 m/s^2 wind over its kp = 7 1/s^2.)
            let bound = if alg == Algorithm::EsoRbf { 0.5 } else { 1.0 };
            assert!(
                worst < bound,
                "{} {}: max error {worst}",
                alg.name(),
                traj.name()
            );
        }
    }
}

/// Errata 10: the explicit update of (22) with γ = 1000 at 1 kHz rings in z; the semi-implicit
/// one does not. Measured here on the real plant: std of u1 at undisturbed hover and in Case 1,
/// and the share of samples Ĝ sits on its projection bounds.
#[test]
fn semi_implicit_adaptation_removes_the_explicit_limit_cycle() {
    let mut figures = Vec::new();
    for adaptation in [Adaptation::Explicit, Adaptation::SemiImplicit] {
        let mut laws = AlgorithmParams::preset();
        laws.eso_rbf.adaptation = adaptation;
        let hover_plant = PlantParams {
            z0: 1.0,
            ..PlantParams::default()
        };
        let hover = fly(
            Algorithm::EsoRbf,
            &laws,
            Trajectory::Hover,
            hover_plant,
            10.0,
        );
        let case1 = fly(
            Algorithm::EsoRbf,
            &laws,
            Trajectory::Case1,
            disturbed(PayloadModel::PaperCase1, 20.0),
            60.0,
        );
        let share = |f: &Flight| f.on_bound.map(|n| n as f64 / f.u1.len() as f64);
        let (sh, sc) = (std(&hover.u1[2000..]), std(&case1.u1[20000..]));
        println!(
            "{:13} std(u1) hover {sh:.4} N, Case 1 after onset {sc:.4} N; G-hat on bounds hover {:?}, Case 1 {:?}",
            adaptation.name(),
            share(&hover),
            share(&case1)
        );
        figures.push((sh, sc));
    }
    let (explicit, semi) = (figures[0], figures[1]);
    assert!(
        explicit.0 > 1.0,
        "the explicit update should ring at hover: {explicit:?}"
    );
    assert!(
        semi.0 < 1e-3,
        "the semi-implicit update should be quiet at hover: {semi:?}"
    );
    assert!(semi.1 < explicit.1);
}
