//! The controller's closed-loop tests (moved from `src/control/controller.rs`, where they flew a
//! minimal copy of eq. (1)): the whole controller flying the real plant in-process (no FMI),
//! whose default is exactly eq. (1) with Table 1's values. Persistence mid-flight, the external
//! reference, the paper's Case 1 and Case 2 with its payload signals and wind, the two
//! discretisations of the weight update (errata item 10), LADRC on Case 1, and the cost of one
//! sample. Figures are printed (`cargo test -p closed_loop --test controller -- --nocapture`).

use fmi2::persist::{Persist, StateReader, StateWriter};
use quadrotor_controller::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use quadrotor_controller::control::controller::{
    Controller, ControllerOutput, ControllerParams, ExternalReference, Measurement,
};
use quadrotor_controller::control::eso_rbf::{Adaptation, EsoRbfParams};
use quadrotor_controller::control::ladrc::LadrcParams;
use quadrotor_controller::control::trajectory::Trajectory;
use quadrotor_plant::physics::grid;
use quadrotor_plant::physics::{PayloadModel, Plant, PlantInputs, PlantParams, WindModel};

/// Peak of the paper's white-noise wind ("white noise with a peak value of 5"), read as a force
/// in N and divided by m, as these tests have always applied it (the plant's own default reads
/// it as 5 m/s², erratum 2).
const WIND_PEAK_FORCE: f64 = 5.0;

/// A disturbance scenario of the plant: its built-in paper payload signals (accelerations,
/// erratum 2's default reading) and, optionally, the paper's white-noise wind (peak
/// [`WIND_PEAK_FORCE`]/m, held 0.1 s), both from `onset`; plus a constant acceleration
/// `offset` (m/s², through the `d_ext` inputs) from `onset` too.
#[derive(Clone, Copy, Debug)]
struct Disturbance {
    payload: PayloadModel,
    wind: bool,
    onset: f64,
    offset: [f64; 3],
}

/// The plant's default: eq. (1) undisturbed.
const UNDISTURBED: Disturbance = Disturbance {
    payload: PayloadModel::None,
    wind: false,
    onset: 0.0,
    offset: [0.0; 3],
};

impl Disturbance {
    /// The paper's Case 1 or Case 2 payload signals from `onset` (s).
    fn payload(payload: PayloadModel, onset: f64) -> Self {
        Disturbance {
            payload,
            onset,
            ..UNDISTURBED
        }
    }

    /// Plus a constant offset (m/s²) from the onset.
    fn offset(self, offset: [f64; 3]) -> Self {
        Disturbance { offset, ..self }
    }

    /// Plus the paper's white-noise wind (the plant's `paper_white_noise`, peak
    /// [`WIND_PEAK_FORCE`]/m) from the onset.
    fn wind(self) -> Self {
        Disturbance { wind: true, ..self }
    }

    /// The `d_ext` input at time `t` (s).
    fn d_ext(&self, t: f64) -> [f64; 3] {
        if grid::reached(t, self.onset) {
            self.offset
        } else {
            [0.0; 3]
        }
    }
}

/// The real plant with a disturbance scenario, flown by the controller one sample at a time.
#[derive(Clone)]
struct Vehicle {
    plant: Plant,
    dist: Disturbance,
}

impl Vehicle {
    /// At rest at `start` (m) at t = 0.
    fn new(dist: Disturbance, start: [f64; 3]) -> Self {
        let defaults = PlantParams::default();
        let params = PlantParams {
            x0: start[0],
            y0: start[1],
            z0: start[2],
            payload_model: dist.payload,
            wind_model: if dist.wind {
                WindModel::PaperWhiteNoise
            } else {
                WindModel::None
            },
            wind_amplitude: WIND_PEAK_FORCE / defaults.m,
            disturbance_onset: dist.onset,
            ..defaults
        };
        Vehicle {
            plant: Plant::new(params, 0.0).unwrap(),
            dist,
        }
    }

    /// What the controller measures now.
    fn measure(&self) -> Measurement {
        let y = self.plant.outputs();
        closed_loop::measurement(&y)
    }

    /// The true position now, m.
    fn position(&self) -> [f64; 3] {
        let y = self.plant.outputs();
        [y.x_true, y.y_true, y.z_true]
    }

    fn inputs(&self, o: &ControllerOutput, t: f64) -> PlantInputs {
        closed_loop::plant_inputs(o, self.dist.d_ext(t))
    }

    /// The true disturbance acceleration (gravity excluded, m/s²) the plant applies at `t` (s)
    /// with the controller output `o` held: what `d̂` should estimate.
    fn disturbance(&mut self, o: &ControllerOutput, t: f64) -> [f64; 3] {
        self.plant.set_inputs(&self.inputs(o, t)).unwrap();
        let y = self.plant.outputs();
        [y.d_x, y.d_y, y.d_z]
    }

    /// Advances the plant over one controller sample `[t, t + dt)` with `o` held.
    fn step(&mut self, o: &ControllerOutput, t: f64, dt: f64) {
        let u = self.inputs(o, t);
        self.plant
            .step(&u, dt)
            .unwrap_or_else(|e| panic!("{:?}: {e}", self.dist));
    }
}

fn eso_rbf_controller(traj: Trajectory, adaptation: Adaptation) -> Controller {
    eso_rbf_controller_with(
        traj,
        &EsoRbfParams {
            adaptation,
            ..EsoRbfParams::preset()
        },
    )
}

fn eso_rbf_controller_with(traj: Trajectory, lp: &EsoRbfParams) -> Controller {
    let p = ControllerParams {
        trajectory: traj,
        ..ControllerParams::preset()
    };
    let laws = AlgorithmParams {
        eso_rbf: *lp,
        ..AlgorithmParams::preset()
    };
    Controller::new(p, build_laws(Algorithm::EsoRbf, &laws, &p).unwrap()).unwrap()
}

#[derive(Debug, Default)]
struct Run {
    rmse_all: [f64; 3],
    rmse_window: [f64; 3],
    max_err_window: [f64; 3],
    u1_std_window: f64,
    u1_mean_window: f64,
    /// rms of the sample-to-sample change of u1 over the window, N (chatter).
    u1_delta_rms_window: f64,
    /// Dominant frequency of u1 over the window from the crossings of its mean, Hz.
    u1_crossing_hz: f64,
    /// rms over the window of u1 minus the thrust an ideal controller needs,
    /// `m‖(ẍ_d − d_x, ÿ_d − d_y, z̈_d + g − d_z)‖`, N: the part of u1's variation that is not
    /// disturbance rejection.
    u1_excess_rms_window: f64,
    on_bound_fraction: [f64; 3],
    d_hat_err_rms_window: [f64; 3],
    tilt_fraction: f64,
}

/// Runs a closed loop for `t_end` s from rest at `start`; statistics "window" are over
/// `t ≥ t_win`.
fn simulate(
    ctl: &mut Controller,
    start: [f64; 3],
    t_end: f64,
    t_win: f64,
    dist: Disturbance,
) -> Run {
    let dt = ctl.params().dt;
    let p = EsoRbfParams::preset();
    let mut v = Vehicle::new(dist, start);
    let (m, g) = (v.plant.params().m, v.plant.params().g);
    ctl.reset(&v.measure(), 0.0);
    let n = libm::round(t_end / dt) as usize;
    let (mut se_all, mut se_win, mut max_win) = ([0.0; 3], [0.0; 3], [0.0f64; 3]);
    let (mut u_sum, mut u_sq, mut n_win) = (0.0, 0.0, 0usize);
    let (mut du_sq, mut u_prev) = (0.0, f64::NAN);
    let mut u_hist = Vec::with_capacity(n);
    let mut excess_sq = 0.0;
    let mut on_bound = [0usize; 3];
    let mut d_err = [0.0; 3];
    let ext = ExternalReference::default();
    for k in 0..n {
        let t = k as f64 * dt;
        let o = *ctl.sample(t, &v.measure(), &ext);
        let vals = [
            o.u1,
            o.u2,
            o.u3,
            o.u4,
            o.phi_d,
            o.theta_d,
            o.psi_d,
            o.x_hat,
            o.d_hat_z,
            o.g_hat_z,
            o.weight_norm,
        ];
        assert!(
            vals.iter().all(|v| v.is_finite()),
            "non-finite output at t = {t}: {o:?}"
        );
        let e = [o.e_x, o.e_y, o.e_z];
        let gh = [o.g_hat_x, o.g_hat_y, o.g_hat_z];
        let dh = [o.d_hat_x, o.d_hat_y, o.d_hat_z];
        let dtrue = v.disturbance(&o, t);
        for i in 0..3 {
            se_all[i] += e[i] * e[i];
            if t >= t_win {
                se_win[i] += e[i] * e[i];
                max_win[i] = max_win[i].max(e[i].abs());
                let tol = 1e-9;
                if (gh[i] - p.g_hat_min).abs() < tol || (gh[i] - p.g_hat_max).abs() < tol {
                    on_bound[i] += 1;
                }
                d_err[i] += (dh[i] - dtrue[i]).powi(2);
            }
        }
        if t >= t_win {
            n_win += 1;
            u_sum += o.u1;
            u_sq += o.u1 * o.u1;
            if u_prev.is_finite() {
                du_sq += (o.u1 - u_prev).powi(2);
            }
            u_prev = o.u1;
            u_hist.push(o.u1);
            let params = ctl.params();
            let acc = params
                .trajectory
                .evaluate_at_speed(t, params.trajectory_speed)
                .map_or([0.0; 3], |r| r.axes.map(|a| a.acc));
            let need = [acc[0] - dtrue[0], acc[1] - dtrue[1], acc[2] + g - dtrue[2]];
            let ideal = m * (need[0] * need[0] + need[1] * need[1] + need[2] * need[2]).sqrt();
            excess_sq += (o.u1 - ideal).powi(2);
        }
        v.step(&o, t, dt);
    }
    let mean = u_sum / n_win as f64;
    let crossings = u_hist
        .windows(2)
        .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
        .count();
    let (samples, tilt, _) = ctl.sample_counts();
    Run {
        rmse_all: se_all.map(|v| (v / n as f64).sqrt()),
        rmse_window: se_win.map(|v| (v / n_win as f64).sqrt()),
        max_err_window: max_win,
        u1_std_window: (u_sq / n_win as f64 - mean * mean).max(0.0).sqrt(),
        u1_mean_window: mean,
        u1_delta_rms_window: (du_sq / (n_win - 1) as f64).sqrt(),
        u1_crossing_hz: crossings as f64 / 2.0 / (n_win as f64 * dt),
        u1_excess_rms_window: (excess_sq / n_win as f64).sqrt(),
        on_bound_fraction: on_bound.map(|c| c as f64 / n_win as f64),
        d_hat_err_rms_window: d_err.map(|v| (v / n_win as f64).sqrt()),
        tilt_fraction: tilt as f64 / samples as f64,
    }
}

fn fmt3(v: [f64; 3]) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v[0], v[1], v[2])
}

#[test]
fn persist_round_trip_is_bit_identical() {
    let dist = Disturbance::payload(PayloadModel::PaperCase1, 0.2).offset([0.3, -0.2, 0.5]);
    let mut a = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
    let mut s = Vehicle::new(dist, [0.0; 3]);
    a.reset(&s.measure(), 0.0);
    let ext = ExternalReference::default();
    let dt = 1e-3;
    let mut k = 0usize;
    let run =
        |c: &mut Controller, s: &mut Vehicle, k: &mut usize, n: usize| -> Vec<ControllerOutput> {
            let mut outs = Vec::new();
            for _ in 0..n {
                let t = *k as f64 * dt;
                let o = *c.sample(t, &s.measure(), &ext);
                outs.push(o);
                s.step(&o, t, dt);
                *k += 1;
            }
            outs
        };
    run(&mut a, &mut s, &mut k, 500);
    let o500 = *a.output();
    let mut w = StateWriter::new();
    a.save(&mut w);
    let bytes = w.into_bytes();
    let (s_saved, k_saved) = (s.clone(), k);
    let oa = run(&mut a, &mut s, &mut k, 500);
    // A controller built from scratch, restored from the bytes saved after sample 500,
    // replays samples 500..1000 with the plant state of that moment.
    let mut b = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
    let mut r = StateReader::new(&bytes);
    b.load(&mut r).unwrap();
    r.finish().unwrap();
    let bits = |o: &ControllerOutput| {
        let mut w = StateWriter::new();
        o.save(&mut w);
        w.into_bytes()
    };
    assert_eq!(bits(b.output()), bits(&o500));
    let (mut s2, mut k2) = (s_saved, k_saved);
    let ob = run(&mut b, &mut s2, &mut k2, 500);
    assert_eq!(oa.len(), 500);
    for (i, (x, y)) in oa.iter().zip(&ob).enumerate() {
        assert_eq!(bits(x), bits(y), "sample {} differs after restore", 500 + i);
    }
    assert_eq!(
        s.plant.state(),
        s2.plant.state(),
        "plant trajectories diverged"
    );
    // The restored controller's state equals the original's at the same sample.
    let mut wa = StateWriter::new();
    a.save(&mut wa);
    let mut wb = StateWriter::new();
    b.save(&mut wb);
    assert_eq!(wa.into_bytes(), wb.into_bytes());
    // A clone continues identically as well.
    let mut c = a.clone();
    let (mut s3, mut k3) = (s.clone(), k);
    let oa = run(&mut a, &mut s, &mut k, 500);
    let oc = run(&mut c, &mut s3, &mut k3, 500);
    assert!(oa.iter().zip(&oc).all(|(x, y)| bits(x) == bits(y)));
    // Every truncation is refused.
    for cut in [0, 1, bytes.len() / 2, bytes.len() - 1] {
        let mut d = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
        assert!(d.load(&mut StateReader::new(&bytes[..cut])).is_err());
    }
}

#[test]
fn external_reference_is_followed() {
    let p = ControllerParams {
        trajectory: Trajectory::External,
        ..ControllerParams::preset()
    };
    let mut c = Controller::new(
        p,
        build_laws(Algorithm::EsoRbf, &AlgorithmParams::preset(), &p).unwrap(),
    )
    .unwrap();
    let mut s = Vehicle::new(UNDISTURBED, [0.0; 3]);
    let ext = ExternalReference {
        x_ref: 1.0,
        y_ref: -0.5,
        z_ref: 2.0,
        psi_ref: 0.3,
        ..Default::default()
    };
    c.reset_with_reference(&s.measure(), 0.0, &ext);
    for k in 0..15_000 {
        let t = k as f64 * 1e-3;
        let o = *c.sample(t, &s.measure(), &ext);
        assert_eq!((o.x_ref_used, o.y_ref_used, o.z_ref_used), (1.0, -0.5, 2.0));
        s.step(&o, t, 1e-3);
    }
    let pos = s.position();
    assert!(
        (pos[0] - 1.0).abs() < 0.02 && (pos[1] + 0.5).abs() < 0.02 && (pos[2] - 2.0).abs() < 0.02,
        "{pos:?}"
    );
    let psi = s.plant.outputs().psi;
    assert!((psi - 0.3).abs() < 1e-3, "yaw {psi}");
}

/// The closed loops of the paper's Case 1 and Case 2 on the plant: undisturbed and with the
/// paper's payload signals (plus a constant offset in Case 1), and with its wind as well.
///
/// The wind bound, 0.4 m, is measured on the plant's wind sequence (seed 1): max |e| 0.23 m
/// (Case 1, y) and 0.30 m (Case 2, y); the peak error depends on the sequence (other seeds of
/// the plant reach 0.66 m in Case 1).
#[test]
fn closed_loop_case1_case2_tracks_with_bounded_error() {
    let t_end = 60.0;
    let case1 = Disturbance::payload(PayloadModel::PaperCase1, 20.0);
    let case2 = Disturbance::payload(PayloadModel::PaperCase2, 25.0);
    let scenarios: Vec<(&str, Trajectory, Disturbance, f64, f64)> = vec![
        (
            "case1 undisturbed",
            Trajectory::Case1,
            UNDISTURBED,
            10.0,
            0.05,
        ),
        (
            "case1 payload(t≥20 s)+const",
            Trajectory::Case1,
            case1.offset([0.5, -0.5, -1.0]),
            20.0,
            0.08,
        ),
        (
            "case2 undisturbed",
            Trajectory::Case2,
            UNDISTURBED,
            10.0,
            0.05,
        ),
        (
            "case2 payload(t≥25 s)",
            Trajectory::Case2,
            case2,
            25.0,
            0.08,
        ),
        (
            "case1 payload+wind(t≥20 s)",
            Trajectory::Case1,
            case1.wind(),
            20.0,
            0.4,
        ),
        (
            "case2 payload+wind(t≥25 s)",
            Trajectory::Case2,
            case2.wind(),
            25.0,
            0.4,
        ),
    ];
    for (name, traj, dist, t_win, bound) in scenarios {
        let mut c = eso_rbf_controller(traj, Adaptation::SemiImplicit);
        let r = simulate(&mut c, [0.0; 3], t_end, t_win, dist);
        println!(
            "eso_rbf {name:30}: RMSE whole 60 s {} m, RMSE t≥{t_win} s {} m, max|e| t≥{t_win} s {} m, \
             d̂ error rms {} m/s², Ĝ on bound {}, tilt-limited {:.3}",
            fmt3(r.rmse_all),
            fmt3(r.rmse_window),
            fmt3(r.max_err_window),
            fmt3(r.d_hat_err_rms_window),
            fmt3(r.on_bound_fraction),
            r.tilt_fraction
        );
        for i in 0..3 {
            assert!(
                r.max_err_window[i] < bound,
                "{name}: axis {i} max error {} ≥ {bound}",
                r.max_err_window[i]
            );
        }
        assert!(r.rmse_all.iter().all(|v| v.is_finite() && *v < 5.0));
    }
}

/// The figures of errata item 10: std of u1 at undisturbed hover and under the Case 1
/// payload signals (from t = 0 at hover; from t = 20 s on the Case 1 trajectory), explicit
/// vs semi-implicit weight update, for the paper's γ = 1000 and for γ = 100; and the time Ĝ
/// spends on its bounds.
#[test]
fn explicit_vs_semi_implicit_u1_std_and_time_on_bounds() {
    let mut figures = Vec::new();
    for gamma in [1000.0, 100.0] {
        for adaptation in Adaptation::ALL {
            let scenarios: [(&str, Trajectory, Disturbance, f64, f64); 3] = [
                (
                    "hover undisturbed",
                    Trajectory::Hover,
                    UNDISTURBED,
                    40.0,
                    10.0,
                ),
                (
                    "hover case1 payload",
                    Trajectory::Hover,
                    Disturbance::payload(PayloadModel::PaperCase1, 0.0),
                    40.0,
                    10.0,
                ),
                (
                    "case1 payload t≥20",
                    Trajectory::Case1,
                    Disturbance::payload(PayloadModel::PaperCase1, 20.0),
                    60.0,
                    20.0,
                ),
            ];
            for (name, traj, dist, t_end, t_win) in scenarios {
                let lp = EsoRbfParams {
                    adaptation,
                    gamma,
                    ..EsoRbfParams::preset()
                };
                let mut c = eso_rbf_controller_with(traj, &lp);
                let r = simulate(&mut c, [0.0; 3], t_end, t_win, dist);
                println!(
                    "γ={gamma:<5} {:13} {name:20} (t ≥ {t_win} s): u1 mean {:.3} N, std {:.3e} N, u1 − ideal rms {:.3e} N, \
                     rms Δu1/sample {:.3e} N, mean crossings {:5.1} Hz, RMSE {} m, Ĝ on bound {}",
                    adaptation.name(),
                    r.u1_mean_window,
                    r.u1_std_window,
                    r.u1_excess_rms_window,
                    r.u1_delta_rms_window,
                    r.u1_crossing_hz,
                    fmt3(r.rmse_window),
                    fmt3(r.on_bound_fraction)
                );
                figures.push((gamma, adaptation, name, r));
            }
        }
    }
    let get = |g: f64, a: Adaptation, n: &str| {
        &figures
            .iter()
            .find(|f| f.0 == g && f.1 == a && f.2 == n)
            .unwrap()
            .3
    };
    // Semi-implicit: a quiet hover; explicit: the ~30 Hz limit cycle of errata item 10.
    let semi = get(1000.0, Adaptation::SemiImplicit, "hover undisturbed");
    let expl = get(1000.0, Adaptation::Explicit, "hover undisturbed");
    assert!(semi.u1_std_window < 0.01, "{semi:?}");
    assert!(expl.u1_std_window > 1.0, "{expl:?}");
    assert!((20.0..45.0).contains(&expl.u1_crossing_hz), "{expl:?}");
    // Under disturbance the semi-implicit update has far less excess thrust than explicit.
    for n in ["hover case1 payload", "case1 payload t≥20"] {
        let (s, e) = (
            get(1000.0, Adaptation::SemiImplicit, n),
            get(1000.0, Adaptation::Explicit, n),
        );
        assert!(
            s.u1_excess_rms_window < 0.5 * e.u1_excess_rms_window,
            "{n}: {s:?} vs {e:?}"
        );
    }
}

#[test]
fn ladrc_controller_flies_case1() {
    let p = ControllerParams::preset();
    let laws = AlgorithmParams {
        ladrc: LadrcParams::preset(),
        ..AlgorithmParams::preset()
    };
    let mut c = Controller::new(p, build_laws(Algorithm::Ladrc, &laws, &p).unwrap()).unwrap();
    let r = simulate(
        &mut c,
        [0.0; 3],
        40.0,
        20.0,
        Disturbance::payload(PayloadModel::PaperCase1, 20.0),
    );
    println!(
        "ladrc case1 payload(t≥20 s): RMSE whole {} m, t≥20 s {} m",
        fmt3(r.rmse_all),
        fmt3(r.rmse_window)
    );
    assert!(r.max_err_window.iter().all(|e| *e < 0.5));
}

/// Cost of one whole controller sample (three ESO-RBF axes + allocation + filters +
/// attitude), replaying the measurements of a recorded Case 1 closed loop so the inputs are
/// realistic. Run with
/// `cargo test --release -p closed_loop --test controller -- --ignored --nocapture timing`.
#[test]
#[ignore]
fn timing_per_sample() {
    let mut c = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
    let mut s = Vehicle::new(
        Disturbance::payload(PayloadModel::PaperCase1, 5.0),
        [0.0; 3],
    );
    c.reset(&s.measure(), 0.0);
    let ext = ExternalReference::default();
    let n = 20_000;
    let mut meas = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 * 1e-3;
        meas.push(s.measure());
        let o = *c.sample(t, &s.measure(), &ext);
        s.step(&o, t, 1e-3);
    }
    let reps = 50;
    let mut ctls: Vec<Controller> = (0..reps)
        .map(|_| {
            let mut c = eso_rbf_controller(Trajectory::Case1, Adaptation::SemiImplicit);
            c.reset(&meas[0], 0.0);
            c
        })
        .collect();
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for c in &mut ctls {
        for (k, m) in meas.iter().enumerate() {
            acc += c.sample(k as f64 * 1e-3, m, &ext).u1;
        }
    }
    let ns = start.elapsed().as_nanos() as f64 / (n * reps) as f64;
    println!("controller sample: {ns:.1} ns (checksum {acc:.3})");
    if !cfg!(debug_assertions) {
        assert!(ns < 1000.0, "{ns} ns per sample");
    }
}

/// `inner_loop = cascaded` behind three laws on Case 1 with the paper's payload signals: every
/// commanded u1..u4 unmixes (the plant's own map) into rotor thrusts inside 0–8 N, and the
/// tracking stays bounded (0.5 m; 1 m, half the lost threshold, for pid).
#[test]
fn cascaded_inner_loop_keeps_every_rotor_in_the_envelope() {
    use quadrotor_controller::control::cascade::InnerLoop;
    use quadrotor_plant::physics::{rotors::unmix, Frame};
    for alg in [Algorithm::EsoRbf, Algorithm::Ladrc, Algorithm::Pid] {
        let p = ControllerParams {
            inner_loop: InnerLoop::Cascaded,
            ..ControllerParams::preset()
        };
        let laws = build_laws(alg, &AlgorithmParams::preset(), &p).unwrap();
        let mut c = Controller::new(p, laws).unwrap();
        let mut v = Vehicle::new(
            Disturbance::payload(PayloadModel::PaperCase1, 10.0),
            [0.0; 3],
        );
        c.reset(&v.measure(), 0.0);
        let ext = ExternalReference::default();
        let (dt, mut max_e, mut at_limit) = (p.dt, 0.0f64, 0usize);
        let n = 30_000;
        for k in 0..n {
            let t = k as f64 * dt;
            let o = *c.sample(t, &v.measure(), &ext);
            let f = unmix(
                &[o.u1, o.u2, o.u3, o.u4],
                Frame::Plus,
                p.rotor.rotor_yaw_coefficient,
            );
            assert!(
                f.iter().all(|f| (-1e-9..=8.0 + 1e-9).contains(f)),
                "{alg:?} t = {t}: rotor thrusts {f:?}"
            );
            at_limit += usize::from(f.iter().any(|f| *f < 1e-9 || *f > 8.0 - 1e-9));
            if t >= 10.0 {
                max_e = max_e.max(o.e_x.abs()).max(o.e_y.abs()).max(o.e_z.abs());
            }
            v.step(&o, t, dt);
        }
        println!(
            "{alg:?} cascaded, case1 payload from 10 s: max |e| after 10 s {max_e:.4} m, a rotor at a limit in {:.2} % of the samples, mixer cut {} samples",
            100.0 * at_limit as f64 / n as f64,
            c.mixer_limited_samples()
        );
        // pid has no disturbance estimate (0.6 m with either inner loop on this run).
        let bound = if alg == Algorithm::Pid { 1.0 } else { 0.5 };
        assert!(max_e < bound, "{alg:?}: {max_e}");
    }
}
