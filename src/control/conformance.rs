//! The conformance suite every position law passes: each test loops over [`Algorithm::ALL`] and
//! builds the laws through [`build_laws`], exactly as the controller does, so a new row in the
//! algorithm registry gets every test without a line here.
//!
//! Bounds are algorithm-independent: they were set from the values measured on every current
//! law (printed with `cargo test -p quadrotor_controller conformance -- --nocapture`) with a
//! margin, and the measured values are written next to each bound. Law-specific behaviour
//! (reaching-time bounds, limit cycles, adaptation, fractional memory) stays in the laws' files.

use super::algorithms::{build_laws, Algorithm, AlgorithmParams};
use super::controller::{axis_contexts, ControllerParams};
use super::differentiator::testkit::*;
use super::law::{Axis, AxisContext, AxisLaw, AxisReference};
use fmi2::block::Block;
use fmi2::variables::{Type, Values};

/// The three laws of `alg` with the default gains and the default nominal model.
fn laws(alg: Algorithm) -> [Box<dyn AxisLaw>; 3] {
    laws_with(alg, &AlgorithmParams::default())
}

fn laws_with(alg: Algorithm, p: &AlgorithmParams) -> [Box<dyn AxisLaw>; 3] {
    build_laws(alg, p, &ControllerParams::default())
        .unwrap_or_else(|e| panic!("{}: the default gains are refused: {e}", alg.name()))
}

/// The contexts the laws above are built with.
fn contexts() -> [AxisContext; 3] {
    axis_contexts(&ControllerParams::default())
}

/// The law of `alg` on `axis`, default gains.
fn law(alg: Algorithm, axis: Axis) -> Box<dyn AxisLaw> {
    let [x, y, z] = laws(alg);
    [x, y, z].into_iter().nth(axis.index()).unwrap()
}

fn is_finite(u: f64, law: &dyn AxisLaw) -> bool {
    let e = law.estimates();
    u.is_finite()
        && [
            e.pos,
            e.vel,
            e.disturbance,
            e.gain,
            e.weight_norm,
            e.switching_gain,
        ]
        .iter()
        .all(|v| v.is_finite())
}

/// Reset at rest on the reference, measurement on the reference: u is the weight on z and 0 on
/// x and y, sample after sample (the largest deviation measured is rounding, ≤ 2e-15 N).
#[test]
fn hover_after_reset_gives_the_weight_and_zero_on_x_y() {
    for alg in Algorithm::ALL {
        for (mut l, c) in laws(alg).into_iter().zip(contexts()) {
            let r = constant(2.0)(0.0);
            l.reset(2.0, &r);
            let expected = c.gravity / c.nominal_gain;
            let mut worst = 0.0_f64;
            for _ in 0..500 {
                let u = l.update(2.0, &r);
                l.applied(u);
                worst = worst.max((u - expected).abs());
            }
            assert!(
                worst < 1e-8,
                "{} {:?}: |u − {expected}| = {worst}",
                alg.name(),
                c.axis
            );
            if c.axis == Axis::Z {
                assert!((expected - 9.8 * 1.2).abs() < 1e-12);
            }
        }
    }
}

/// Sinusoid tracking on the toy double integrator (testkit::sine_tracking: 1 + 2 sin(0.5 t)
/// from (1 m, 1 m/s), 30 s, RMSE and max after 5 s), z and x, undisturbed and under the bounded
/// test disturbance (|d| ≤ 5.1 m/s²). Measured (z / x where they differ), m:
///
/// | law | clean RMSE | disturbed RMSE | disturbed max |
/// |---|---|---|---|
/// | eso_rbf | 1.3e-4 / 1.8e-4 | 0.0054 / 0.0106 | 0.0145 / 0.0345 |
/// | ladrc | 5.2e-4 | 0.0341 | 0.0732 |
/// | smc | 9.9e-5 | 0.1014 | 0.1997 |
/// | mftsmc | 4.1e-4 | 0.0206 | 0.0442 |
/// | adfoc | 1.4e-4 | 0.0753 | 0.1449 |
///
/// Bounds, the same for every law: clean RMSE 1e-3 m (≈ 2× the worst, ladrc). Under the
/// disturbance the laws differ by a factor of 20 and a bound must admit the weakest legitimate
/// one: a linear law of the paper's class (kp = 5) with no disturbance estimate and no
/// switching term is displaced by up to D/kp = 5.1/5 ≈ 1 m, the sinusoids alone by ≈ 0.3 m
/// RMS; so disturbed RMSE 0.5 m and max 1 m (the laws above meet it by 5× or more).
#[test]
fn tracks_a_sinusoid_with_bounded_error() {
    for alg in Algorithm::ALL {
        for axis in [Axis::Z, Axis::X] {
            let c = contexts()[axis.index()];
            let mut l = law(alg, axis);
            let (r0, dist) = sine_tracking(law(alg, axis).as_mut(), l.as_mut(), &c, |_, _| {});
            let (r1, m1) = (rmse(&dist, 5.0), max_abs_error(&dist, 5.0));
            eprintln!(
                "{:8} {axis:?}: RMSE after 5 s clean {r0:.2e} m, disturbed {r1:.4} m, max {m1:.4} m",
                alg.name()
            );
            assert!(r0 < 1e-3, "{} {axis:?}: clean RMSE {r0}", alg.name());
            assert!(
                r1 < 0.5 && m1 < 1.0,
                "{} {axis:?}: disturbed RMSE {r1}, max {m1}",
                alg.name()
            );
        }
    }
}

/// Saturation: while tracking the sine, the actuator is clipped to hover ± 0.3 N for 5 s (the
/// reference needs up to 1.2 N: the error grows); the clipped force is what the toy receives
/// and what `applied` reports. The law stays finite and, once released, tracks again.
/// Measured: error at the release 0.50 m for every law; max |e| over 30–40 s (20 s after the
/// release) 1.4e-4 (smc) to 7.3e-4 m (ladrc). Bounds: the clip must leave > 0.1 m of
/// error (it really saturates), recovery to < 5e-3 m — a law with an integral root as slow as
/// 0.25 rad/s (the slowest of the class) decays by e^{−5} in those 20 s.
#[test]
fn recovers_after_saturation() {
    let reference = sine(2.0, 0.5, 1.0);
    for alg in Algorithm::ALL {
        for axis in [Axis::Z, Axis::X] {
            let c = contexts()[axis.index()];
            let hover = c.gravity / c.nominal_gain;
            let mut l = law(alg, axis);
            let mut toy = Toy::new(&c, 1.0, 1.0);
            l.reset(1.0, &reference(0.0));
            let (mut at_release, mut late) = (0.0_f64, 0.0_f64);
            let mut held = hover;
            for k in 0..40_000 {
                let t = k as f64 * c.dt;
                let r = reference(t);
                l.sense(&toy.sensing(held, 0.0));
                let u = l.update(toy.pos, &r);
                assert!(
                    is_finite(u, l.as_ref()),
                    "{} {axis:?}: not finite at {t}",
                    alg.name()
                );
                let applied = if (5.0..10.0).contains(&t) {
                    u.clamp(hover - 0.3, hover + 0.3)
                } else {
                    u
                };
                l.applied(applied);
                held = applied;
                if (t - 10.0).abs() < 0.5 * c.dt {
                    at_release = (toy.pos - r.pos).abs();
                }
                if t >= 30.0 {
                    late = late.max((toy.pos - r.pos).abs());
                }
                toy.step(applied, t, c.dt, &no_disturbance);
            }
            eprintln!(
                "{:8} {axis:?}: |e| at the release {at_release:.3} m, max |e| over 30-40 s {late:.2e} m",
                alg.name()
            );
            assert!(
                at_release > 0.1,
                "{} {axis:?}: the clip did not bite ({at_release})",
                alg.name()
            );
            assert!(late < 5e-3, "{} {axis:?}: no recovery ({late})", alg.name());
        }
    }
}

/// Save after 1.5 s, continue, load into a freshly built law, continue: bit-identical outputs
/// and estimates; truncated states are refused (testkit::persist_round_trip), on every axis.
#[test]
fn persist_round_trip_is_bit_exact() {
    for alg in Algorithm::ALL {
        for ((mut a, mut fresh), c) in laws(alg).into_iter().zip(laws(alg)).zip(contexts()) {
            persist_round_trip(a.as_mut(), fresh.as_mut(), &c);
        }
    }
}

/// Hostile but finite inputs — huge, tiny, alternating measurements and references, jumps,
/// the applied force clipped to the thrust range — give finite controls and estimates, and a
/// reset afterwards gives hover again.
#[test]
fn finite_outputs_under_hostile_inputs() {
    for alg in Algorithm::ALL {
        for (mut l, c) in laws(alg).into_iter().zip(contexts()) {
            let name = alg.name();
            l.reset(0.0, &AxisReference::default());
            // Extremes, each held for a few samples.
            for &y in &[
                1e300,
                -1e300,
                0.0,
                1e-300,
                -1e-300,
                5.0,
                5.0,
                5.0,
                f64::MIN_POSITIVE,
            ] {
                for &rp in &[-1e300, 1e300, 0.0] {
                    let r = AxisReference {
                        pos: rp,
                        vel: -rp,
                        acc: rp,
                    };
                    let u = l.update(y, &r);
                    assert!(
                        is_finite(u, l.as_ref()),
                        "{name} {:?}: y = {y}, r = {rp}: u = {u}",
                        c.axis
                    );
                    l.applied(u);
                }
            }
            // Alternating magnitudes and jumps, the applied force limited as the allocation would.
            for k in 0..20_000u64 {
                let mag = [1e-3, 0.3, 3.0, 50.0, 1e4, 1e7][(k % 6) as usize];
                let sign = if (k / 7) % 2 == 0 { 1.0 } else { -1.0 };
                let r = AxisReference {
                    pos: sign * mag,
                    vel: -sign * mag * 0.5,
                    acc: sign * 10.0,
                };
                let y = -sign * ((k % 13) as f64) * if k % 1000 < 3 { 1e6 } else { 1.0 };
                let u = l.update(y, &r);
                assert!(
                    is_finite(u, l.as_ref()),
                    "{name} {:?}: sample {k}: u = {u}",
                    c.axis
                );
                l.applied(u.clamp(-30.0, 30.0));
            }
            let r = constant(1.0)(0.0);
            l.reset(1.0, &r);
            let u = l.update(1.0, &r);
            let expected = c.gravity / c.nominal_gain;
            assert!(
                (u - expected).abs() < 1e-8,
                "{name} {:?}: after the hostile run and a reset u = {u}, not {expected}",
                c.axis
            );
        }
    }
}

/// For every Real and Integer gain of every parameter block (`AlgorithmParams::variables()`,
/// the declarations themselves), set 0, −1 where the declared range allows it, and NaN (Real;
/// an in-process caller is not stopped by the FMU's range check): when building the selected
/// algorithm's laws refuses it, the message is "Parameter NAME = VALUE is invalid: …". Every
/// algorithm refuses at least one such value; a variable is refused by one algorithm only (only
/// the selected algorithm's gains are validated); every Real gain refuses NaN (so each is
/// checked by its own algorithm). An invalid context (sample period 0) is refused by every law.
#[test]
fn validation_messages_name_the_fmu_parameter_and_value() {
    let vars = AlgorithmParams::variables();
    // (variable, algorithm, value) of every refusal.
    let mut refusals: Vec<(&str, Algorithm, f64)> = Vec::new();
    for alg in Algorithm::ALL {
        for var in &vars {
            let values: Vec<f64> = match var.ty {
                Type::Real { min, .. } => [0.0, -1.0]
                    .into_iter()
                    .filter(|&x| min.is_none_or(|lo| x >= lo))
                    .chain([f64::NAN])
                    .collect(),
                Type::Integer { min, .. } => [0, -1]
                    .into_iter()
                    .filter(|&x| min.is_none_or(|lo| x >= lo))
                    .map(f64::from)
                    .collect(),
                _ => continue,
            };
            for x in values {
                let mut v = Values::from_start(&vars);
                match var.ty {
                    Type::Real { .. } => v.real[var.vr as usize] = x,
                    _ => v.integer[var.vr as usize] = x as i32,
                }
                let msg = match AlgorithmParams::read(&v) {
                    // A value the block itself cannot hold (a negative count).
                    Err(msg) => msg,
                    Ok(p) => match build_laws(alg, &p, &ControllerParams::default()) {
                        Ok(_) => continue,
                        Err(msg) => msg,
                    },
                };
                let needle = format!("Parameter {} = {x} is invalid", var.name);
                assert!(
                    msg.contains(&needle),
                    "{}: the message does not name {} = {x}: {msg}",
                    alg.name(),
                    var.name
                );
                refusals.push((var.name, alg, x));
            }
        }
        let n = refusals.iter().filter(|r| r.1 == alg).count();
        eprintln!("{:8}: {n} refused values", alg.name());
        assert!(n > 0, "{}: no gain is validated", alg.name());
        let bad_context = ControllerParams {
            dt: 0.0,
            ..Default::default()
        };
        assert!(
            build_laws(alg, &AlgorithmParams::default(), &bad_context).is_err(),
            "{}: a zero sample period is accepted",
            alg.name()
        );
    }
    for var in &vars {
        let mut algs: Vec<_> = refusals
            .iter()
            .filter(|r| r.0 == var.name)
            .map(|r| r.1.name())
            .collect();
        algs.dedup();
        // A negative count is refused when the block is read, whatever the algorithm.
        let by_read = matches!(var.ty, Type::Integer { .. }) && algs.len() == Algorithm::ALL.len();
        assert!(
            algs.len() <= 1 || by_read,
            "{} is validated by several algorithms: {algs:?}",
            var.name
        );
        if matches!(var.ty, Type::Real { .. }) {
            assert!(
                refusals.iter().any(|r| r.0 == var.name && r.2.is_nan()),
                "{} = NaN is accepted by every algorithm",
                var.name
            );
        }
    }
}
