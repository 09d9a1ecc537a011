//! The controller FMU through its C functions (typed by the FMI 2.0 headers): the shared
//! conformance suites for every algorithm, and behaviour specific to the controller.

#[macro_use]
#[path = "../fmi2/tests/harness/mod.rs"]
mod harness;

use harness::*;
use quadrotor_controller::control::algorithms::Algorithm;
use quadrotor_controller::fmu::{info, ControllerModel};
use std::cell::Cell;

/// The value reference of the controller's variable `name`.
fn vr(name: &str) -> u32 {
    info().vr(name)
}

fmi2::fmi2_export!(@module controller_fmi, ControllerModel, fmi_sys::fmi2, []);

fn api() -> Api {
    fmi2_api!(controller_fmi)
}

fn profile(configure: fn(&Fmu)) -> Profile {
    Profile {
        guid: fmi2::guid(info()),
        input: (vr("z"), 0.1),
        output: vr("u1"),
        fixed_parameter: (vr("kp"), 4.0),
        out_of_range: (vr("sample_period"), 2.0),
        outputs: vec![
            vr("u1"),
            vr("u2"),
            vr("u3"),
            vr("u4"),
            vr("d_hat_x"),
            vr("g_hat_z"),
            vr("weight_norm"),
            vr("switching_gain_norm"),
            vr("a_cmd_x"),
            vr("a_cmd_z"),
        ],
        configure,
        // A wobbling measured position, so every filter and the network are busy.
        drive: |f, k, t| {
            let vals = [
                0.3 * libm::sin(2.0 * t),
                -0.2 * t,
                0.5 * t + 0.01 * ((k % 5) as f64),
                0.01,
                -0.02,
            ];
            let vrs = [vr("x"), vr("y"), vr("z"), vr("phi"), vr("theta")];
            assert_eq!(f.set_reals(&vrs, &vals), OK);
        },
    }
}

fn algorithm(f: &Fmu, index: i32) {
    assert_eq!(f.set_integer(vr("algorithm"), index), OK);
}

thread_local! {
    /// The algorithm [`select_algorithm`] sets (a `Profile` takes a plain function; each test
    /// runs on its own thread).
    static ALGORITHM: Cell<i32> = const { Cell::new(1) };
}

fn select_algorithm(f: &Fmu) {
    algorithm(f, ALGORITHM.with(Cell::get));
}

/// Every algorithm of the registry (so a new one is tested without a line here), each with
/// the configure function that selects it; `ALGORITHM` is set as the iteration reaches it.
fn every_algorithm() -> impl Iterator<Item = (Algorithm, fn(&Fmu))> {
    Algorithm::ALL.into_iter().map(|a| {
        ALGORITHM.with(|c| c.set(a.index()));
        (a, select_algorithm as fn(&Fmu))
    })
}

/// The default algorithm (eso_rbf).
fn first_algorithm(f: &Fmu) {
    algorithm(f, 1);
}

#[test]
fn every_function_in_every_state() {
    assert_eq!(state_machine_matrix(&api(), &profile(first_algorithm)), 150);
}

#[test]
fn fmu_state_round_trips_for_every_algorithm() {
    for (_, configure) in every_algorithm() {
        state_round_trips(&api(), &profile(configure), 1e-3, 200, 200);
    }
}

#[test]
fn zero_error_at_hover_gives_hover_thrust_for_every_algorithm() {
    let a = api();
    for (alg, configure) in every_algorithm() {
        let p = profile(configure);
        let f = Fmu::new(&a, &p.guid);
        configure(&f);
        assert_eq!(f.set_integer(vr("trajectory"), 4), OK); // hover at [0, 0, 1]
        f.initialize();
        assert_eq!(f.set_real(vr("z"), 1.0), OK);
        let mut t = 0.0;
        for _ in 0..500 {
            assert_eq!(f.do_step(t, 1e-3), OK);
            t += 1e-3;
        }
        let u = f.get_reals(&[vr("u1"), vr("u2"), vr("u3"), vr("u4")]).1;
        assert!(
            (u[0] - 1.2 * 9.8).abs() < 1e-6,
            "algorithm {}: u1 = {}",
            alg.name(),
            u[0]
        );
        for v in &u[1..] {
            assert!(v.abs() < 1e-9, "algorithm {}: {u:?}", alg.name());
        }
    }
}

#[test]
fn outputs_stay_finite_and_within_limits_under_saturation() {
    let a = api();
    for (_, configure) in every_algorithm() {
        let p = profile(configure);
        let f = Fmu::new(&a, &p.guid);
        configure(&f);
        f.initialize();
        let mut t = 0.0;
        for k in 0..2000 {
            // The vehicle "measured" 50 m away and jumping: every limit is hit.
            let z = if k % 400 < 200 { -50.0 } else { 50.0 };
            assert_eq!(f.set_reals(&[vr("x"), vr("z")], &[z, z]), OK);
            assert_eq!(f.do_step(t, 1e-3), OK, "{}", f.last_message());
            t += 1e-3;
            let v = f.get_reals(&[vr("u1"), vr("phi_d"), vr("theta_d")]).1;
            assert!(v.iter().all(|x| x.is_finite()));
            // The derived limits of the default vehicle: u1_max = 4 x 8 N, max_tilt = pi/4.
            assert!((0.0..=32.0 + 1e-9).contains(&v[0]), "u1 = {}", v[0]);
            let tilt = libm::acos(libm::cos(v[1]) * libm::cos(v[2]));
            assert!(tilt <= std::f64::consts::FRAC_PI_4 + 1e-6, "tilt {tilt}");
        }
    }
}

#[test]
fn nan_inputs_are_rejected_without_changing_the_state() {
    let a = api();
    let p = profile(first_algorithm);
    let f = Fmu::new(&a, &p.guid);
    f.initialize();
    assert_eq!(f.do_step(0.0, 1e-3), OK);
    let before = f.get_reals(&p.outputs).1;
    let (_, good) = f.get_state();
    assert_eq!(f.set_reals(&[vr("x"), vr("y")], &[1.0, f64::NAN]), ERROR);
    assert!(f.last_message().contains("y = NaN"), "{}", f.last_message());
    assert_eq!(bits(&[f.get_reals(&p.outputs).1]), bits(&[before]));
    // x was not set either: restoring the state, x is still 0.
    assert_eq!(f.set_state(good), OK);
    assert_eq!(f.get_real(vr("x")), 0.0);
    f.free_state(good);
}

#[test]
fn impossible_settings_fail_initialization_naming_the_parameter() {
    let a = api();
    let p = profile(first_algorithm);
    // Inside the declared ranges (so fmi2SetReal accepts them) but impossible together.
    for (vr, value, needle) in [
        (vr("omega_o"), 0.0, "omega_o = 0"),
        (vr("kp"), 0.0, "kp = 0"),
        (vr("rbf_width"), 0.0, "width"),
        (vr("u1_max"), 5.0, "u1_m"),
    ] {
        let f = Fmu::new(&a, &p.guid);
        assert_eq!(f.set_real(vr, value), OK);
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.exit_init(), ERROR);
        assert!(
            f.last_message().contains(needle),
            "{needle}: {}",
            f.last_message()
        );
    }
}

#[test]
fn a_long_step_runs_every_sample_and_equals_short_steps() {
    let a = api();
    let p = profile(first_algorithm);
    let run_with = |h: f64, n: usize| {
        let f = Fmu::new(&a, &p.guid);
        f.initialize();
        assert_eq!(f.set_real(vr("z"), 0.2), OK);
        let mut t = 0.0;
        for _ in 0..n {
            assert_eq!(f.do_step(t, h), OK);
            t += h;
        }
        f.get_reals(&p.outputs).1
    };
    // With held inputs, 10 steps of 10 ms run the same 100 samples as 100 steps of 1 ms.
    assert_eq!(bits(&[run_with(1e-3, 100)]), bits(&[run_with(1e-2, 10)]));
}

#[test]
fn reset_restores_the_start_state_for_every_algorithm() {
    let a = api();
    for (_, configure) in every_algorithm() {
        let p = profile(configure);
        let f = Fmu::new(&a, &p.guid);
        let fly = |f: &Fmu| {
            configure(f);
            f.initialize();
            bits(&run(f, &p, 0.0, 1e-3, 300))
        };
        let first = fly(&f);
        assert_eq!(f.reset(), OK);
        // After fmi2Reset every variable has its start value again (the algorithm too)...
        assert_eq!(f.setup(0.0, None), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.get_integer(vr("algorithm")), (OK, 1));
        assert_eq!(f.get_real(vr("u1")), 1.2 * 9.8);
        // ...and the same configuration flies bit for bit the same again.
        assert_eq!(f.reset(), OK);
        assert_eq!(fly(&f), first);
    }
}

/// With a built-in trajectory (the default case1) a reference input set to a non-zero value is
/// ignored, and the importer is told so once, in the category logEvents.
#[test]
fn an_ignored_reference_input_is_logged_once_as_an_event() {
    let a = api();
    let p = profile(first_algorithm);
    let fly = |events: bool| {
        let f = Fmu::new(&a, &p.guid);
        if !events {
            assert_eq!(f.set_debug_logging(false, &["logEvents"]), OK);
        }
        f.initialize();
        assert_eq!(f.set_real(vr("x_ref"), 1.5), OK);
        let mut t = 0.0;
        for _ in 0..50 {
            assert_eq!(f.do_step(t, 1e-3), OK);
            t += 1e-3;
        }
        let said: Vec<String> = f
            .messages()
            .into_iter()
            .filter(|m| m.contains("reference input"))
            .collect();
        said
    };
    let said = fly(true);
    assert_eq!(said.len(), 1, "{said:?}");
    assert!(
        said[0].contains("x_ref = 1.5 is ignored: trajectory = case1"),
        "{}",
        said[0]
    );
    assert!(fly(false).is_empty(), "logEvents off: nothing said");
}
