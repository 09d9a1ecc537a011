//! The actuator models through the plant: ideal rotors, and first-order rotors with lag and
//! thrust limits.

mod common;

use common::{hover, out_bits, plant};
use quadrotor_plant::physics::dynamics::F1;
use quadrotor_plant::physics::rotors::unmix;
use quadrotor_plant::physics::{Frame, PlantInputs, PlantParams, RotorModel};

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
        let e = 1.0 - libm::exp(-t / tau);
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

/// First-order rotors with the efficiencies `eta` and, optionally, a fault.
fn first_order(eta: [f64; 4], fault: Option<(i32, f64, f64)>) -> PlantParams {
    let (fault_rotor, fault_efficiency, fault_onset) = fault.unwrap_or((0, 0.7, 0.0));
    PlantParams {
        rotor_model: RotorModel::FirstOrder,
        rotor_efficiency_1: eta[0],
        rotor_efficiency_2: eta[1],
        rotor_efficiency_3: eta[2],
        rotor_efficiency_4: eta[3],
        fault_rotor,
        fault_efficiency,
        fault_onset,
        ..PlantParams::default()
    }
}

fn rotor_thrusts(o: &quadrotor_plant::physics::PlantOutputs) -> [f64; 4] {
    [
        o.rotor_thrust_1,
        o.rotor_thrust_2,
        o.rotor_thrust_3,
        o.rotor_thrust_4,
    ]
}

#[test]
fn an_efficiency_scales_the_achieved_thrust() {
    let eta = [0.8, 1.0, 1.2, 0.5];
    // A heavy frame, so that the open-loop moment of unequal rotors does not roll it over
    // while the motors settle.
    let p = PlantParams {
        Ix: 1e3,
        Iy: 1e3,
        Iz: 1e3,
        ..first_order(eta, None)
    };
    let mut pl = plant(p.clone());
    // At the start every rotor gives a quarter of the hover thrust (the motors start at
    // hover/4/eta), so the vehicle starts in equilibrium.
    let hover = p.m * p.g;
    let o = pl.outputs();
    for (i, f) in rotor_thrusts(&o).iter().enumerate() {
        assert!((f - hover / 4.0).abs() < 1e-12, "rotor {}: {f}", i + 1);
    }
    assert!((o.u1_actual - hover).abs() < 1e-12);
    // A held request: each rotor's motor settles at its command, the rotor gives eta times it.
    let inp = PlantInputs {
        u: [12.0, 0.4, -0.3, 0.0],
        d_ext: [0.0; 3],
    };
    let cmd = unmix(&inp.u, p.frame, p.rotor_yaw_coefficient);
    for _ in 0..400 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let o = pl.outputs();
    let got = rotor_thrusts(&o);
    for i in 0..4 {
        // 0.4 s = 20 time constants: the lag has settled to ~2e-9 of the initial offset.
        assert!(
            (got[i] - eta[i] * cmd[i]).abs() < 1e-7,
            "rotor {}: {} vs {}",
            i + 1,
            got[i],
            eta[i] * cmd[i]
        );
        // Exactly eta times the motor state.
        assert_eq!(got[i], eta[i] * pl.state()[F1 + i]);
    }
    let want = quadrotor_plant::physics::rotors::mix(&got, p.frame, p.rotor_yaw_coefficient);
    assert_eq!([o.u1_actual, o.u2_actual, o.u3_actual, o.u4_actual], want);
    // The limits bound the motor command: at eta = 0.5 rotor 4 gives at most 4 N.
    let mut pl = plant(p);
    let full = PlantInputs {
        u: [100.0, 0.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    for _ in 0..500 {
        pl.step(&full, 1e-3).unwrap();
    }
    let o = pl.outputs();
    assert!((o.rotor_thrust_4 - 4.0).abs() < 1e-6, "{o:?}");
    assert!((o.rotor_thrust_3 - 9.6).abs() < 1e-6, "{o:?}");
    assert_eq!(o.rotors_at_limit, 4.0);
}

#[test]
fn the_fault_switches_at_its_onset_on_the_absolute_grid() {
    // Onset 0.01234 s is off the 1e-4 s solver grid: the fault switches at 0.0124 s, the
    // first grid point after it, whatever the communication steps are.
    let p = first_order([1.0; 4], Some((2, 0.6, 0.01234)));
    let h = PlantInputs {
        u: [p.m * p.g, 0.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    let mut pl = plant(p.clone());
    let mut t_switch = None;
    for _ in 0..300 {
        pl.step(&h, 1e-4).unwrap();
        let o = pl.outputs();
        let f2 = pl.state()[F1 + 1];
        if o.rotor_thrust_2 != f2 {
            assert_eq!(o.rotor_thrust_2, 0.6 * f2);
            t_switch.get_or_insert(pl.time());
        } else {
            assert!(
                t_switch.is_none(),
                "the fault switched back at {}",
                pl.time()
            );
        }
    }
    let ts = t_switch.expect("the fault never switched");
    assert_eq!(ts, 124.0 * 1e-4, "switched at {ts}");
    // Splitting time differently (odd communication steps, one of them ending between the
    // onset and its grid point) gives the same trajectory, bit for bit, at common times.
    let mut a = plant(p.clone());
    let mut b = plant(p.clone());
    for _ in 0..20 {
        a.step(&h, 1e-3).unwrap();
    }
    for s in [0.0123, 0.0077] {
        b.step(&h, s).unwrap();
    }
    assert_eq!(a.time(), b.time());
    assert_eq!(out_bits(&a.outputs()), out_bits(&b.outputs()));
    assert_eq!(a.state(), b.state());
    // After the fault the rotor's thrust decays to 0.6 of its motor's: the vehicle loses
    // rotor 2's share (u2 = f4 - f2 becomes positive).
    for _ in 0..100 {
        a.step(&h, 1e-3).unwrap();
    }
    let o = a.outputs();
    assert!(
        (o.rotor_thrust_2 - 0.6 * p.m * p.g / 4.0).abs() < 1e-6,
        "{o:?}"
    );
    assert!(o.u2_actual > 0.0);
    // A fault at t = 0 acts from the start: the motors start so that rotor 2 still gives
    // its hover share.
    let p0 = first_order([1.0; 4], Some((2, 0.6, 0.0)));
    let pl0 = plant(p0.clone());
    let o = pl0.outputs();
    assert!(
        (o.rotor_thrust_2 - p0.m * p0.g / 4.0).abs() < 1e-12,
        "{o:?}"
    );
    assert!((pl0.state()[F1 + 1] - p0.m * p0.g / 4.0 / 0.6).abs() < 1e-12);
}

#[test]
fn default_efficiencies_change_no_bit() {
    // Efficiency 1 (default) and a "fault" that multiplies by 1 against the same flight: the
    // multiplication by exactly 1.0 is exact, so every output and state is bit-identical.
    let base = first_order([1.0; 4], None);
    assert_eq!(
        base,
        PlantParams {
            rotor_model: RotorModel::FirstOrder,
            ..PlantParams::default()
        }
    );
    let unity_fault = first_order([1.0; 4], Some((3, 1.0, 0.02)));
    // Ideal rotors ignore the efficiencies and the fault.
    let ideal = PlantParams::default();
    let ideal_eta = PlantParams {
        rotor_efficiency_1: 0.5,
        rotor_efficiency_3: 1.3,
        fault_rotor: 4,
        fault_efficiency: 0.1,
        ..PlantParams::default()
    };
    for (a, b) in [(base, unity_fault), (ideal, ideal_eta)] {
        let mut pa = plant(a.clone());
        let mut pb = plant(b);
        assert_eq!(out_bits(&pa.outputs()), out_bits(&pb.outputs()));
        for n in 0..80 {
            let inp = common::block_inputs(&a, n);
            pa.step(&inp, 1e-3).unwrap();
            pb.step(&inp, 1e-3).unwrap();
            assert_eq!(out_bits(&pa.outputs()), out_bits(&pb.outputs()), "step {n}");
            assert_eq!(
                pa.state().map(f64::to_bits),
                pb.state().map(f64::to_bits),
                "step {n}"
            );
        }
    }
    // IEEE: 1.0 * x == x bit for bit, for every class of x.
    for x in [
        0.0,
        -0.0,
        f64::MIN_POSITIVE / 3.0,
        1e-300,
        2.94,
        7.999_999_999_999_999,
        -1.5,
        f64::MAX,
    ] {
        assert_eq!((1.0 * x).to_bits(), f64::to_bits(x));
    }
}

#[test]
fn rotor_outputs_with_ideal_rotors_are_the_unmixed_request() {
    let p = PlantParams::default();
    let mut pl = plant(p.clone());
    // u2 = 7 N at u1 = 11 N needs f2 = (5.5 - 7)/2 < 0: beyond the 0-8 N limits.
    let inp = PlantInputs {
        u: [11.0, 7.0, 0.2, 0.0],
        d_ext: [0.0; 3],
    };
    pl.step(&inp, 1e-3).unwrap();
    let o = pl.outputs();
    let f = unmix(&inp.u, p.frame, p.rotor_yaw_coefficient);
    assert_eq!(rotor_thrusts(&o), f);
    assert!(f[1] < 0.0);
    assert_eq!(o.rotors_at_limit, 1.0);
    pl.step(&hover(&p), 1e-3).unwrap();
    assert_eq!(pl.outputs().rotors_at_limit, 0.0);
}

#[test]
fn x_frame_rotors_achieve_the_request_and_clip_per_rotor() {
    let p = PlantParams {
        rotor_model: RotorModel::FirstOrder,
        frame: Frame::X,
        motor_time_constant: 0.005,
        ..PlantParams::default()
    };
    // Inside the envelope the achieved u settles on the request, and each rotor on the X
    // frame's unmix of it: a positive roll force raises the left rotors (3, 4), a positive
    // pitch force the rear ones (2, 3).
    let req = [12.0, 0.4, 0.2, 0.01];
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: req,
        d_ext: [0.0; 3],
    };
    for _ in 0..100 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let o = pl.outputs();
    let got = [o.u1_actual, o.u2_actual, o.u3_actual, o.u4_actual];
    for i in 0..4 {
        assert!((got[i] - req[i]).abs() < 1e-6, "{got:?}");
    }
    let f = unmix(&req, Frame::X, p.rotor_yaw_coefficient);
    for (got, want) in rotor_thrusts(&o).iter().zip(f) {
        assert!((got - want).abs() < 1e-6, "{o:?}");
    }
    let f = unmix(&[12.0, 0.4, 0.2, 0.0], Frame::X, p.rotor_yaw_coefficient);
    assert!(
        f[2] > f[1] && f[3] > f[0] && f[2] > f[3] && f[1] > f[0],
        "{f:?}"
    );
    assert_eq!(o.rotors_at_limit, 0.0);
    // A pitch force beyond the envelope at low thrust: u1 = 4 N, u3 = 8/√2 N asks for the
    // front rotors 1, 4 at −1 N and the rear rotors 2, 3 at 3 N. Rotors 1 and 4 clip at 0 N, so
    // the plant achieves u1 = 6 N and u3 = 6/√2 N, and counts two rotors at their limit.
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [4.0, 0.0, 8.0 * c, 0.0],
        d_ext: [0.0; 3],
    };
    for _ in 0..100 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let o = pl.outputs();
    assert_eq!(o.rotors_at_limit, 2.0, "{o:?}");
    assert!((o.u1_actual - 6.0).abs() < 1e-6, "{o:?}");
    assert!((o.u3_actual - 6.0 * c).abs() < 1e-6, "{o:?}");
    assert!(
        o.u2_actual.abs() < 1e-6 && o.u4_actual.abs() < 1e-6,
        "{o:?}"
    );
    // A weak front-right rotor (1) in the X frame: less thrust there rolls +φ and pitches +θ
    // equally, u2 = u3 = c (h − f1) with the other three rotors at h = m g/4.
    let mut pl = plant(PlantParams {
        rotor_efficiency_1: 0.5,
        ..p.clone()
    });
    let inp = hover(&p);
    for _ in 0..50 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let o = pl.outputs();
    let (f1, h) = (o.rotor_thrust_1, p.m * p.g / 4.0);
    assert!(f1 < h, "{o:?}");
    for u in [o.u2_actual, o.u3_actual] {
        assert!((u - c * (h - f1)).abs() < 1e-9, "{o:?}");
    }
}

#[test]
fn falling_thrust_lags_with_the_down_constant() {
    let (up, down) = (0.0125, 0.025);
    let p = PlantParams {
        rotor_model: RotorModel::FirstOrder,
        motor_time_constant: up,
        motor_time_constant_down: down,
        ..PlantParams::default()
    };
    let hover_u1 = p.m * p.g;
    // A 4 N step up rises with τ_up, a 4 N step down falls with τ_down: exact first-order
    // responses (RK4's error is far below 1e-9 at ωh = 0.008).
    for (du, tau) in [(4.0, up), (-4.0, down)] {
        let mut pl = plant(p.clone());
        let inp = PlantInputs {
            u: [hover_u1 + du, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        for _ in 0..60 {
            pl.step(&inp, 1e-3).unwrap();
            let t = pl.time();
            let want = hover_u1 + du * (1.0 - libm::exp(-t / tau));
            let got = pl.outputs().u1_actual;
            assert!(
                (got - want).abs() < 1e-9,
                "du = {du}, t = {t}: {got} vs {want}"
            );
        }
    }
    // A roll request raises rotor 4 with τ_up and lowers rotor 2 with τ_down at once.
    let mut pl = plant(p.clone());
    let inp = PlantInputs {
        u: [hover_u1, 1.0, 0.0, 0.0],
        d_ext: [0.0; 3],
    };
    for _ in 0..20 {
        pl.step(&inp, 1e-3).unwrap();
    }
    let (t, h) = (pl.time(), hover_u1 / 4.0);
    let o = pl.outputs();
    assert!((o.rotor_thrust_4 - (h + 0.5 * (1.0 - libm::exp(-t / up)))).abs() < 1e-9);
    assert!((o.rotor_thrust_2 - (h - 0.5 * (1.0 - libm::exp(-t / down)))).abs() < 1e-9);
}

#[test]
fn the_default_down_constant_is_the_symmetric_lag_bit_for_bit() {
    // motor_time_constant_down = 0 (default) and = motor_time_constant: the same flight.
    let a = PlantParams {
        rotor_model: RotorModel::FirstOrder,
        ..PlantParams::default()
    };
    assert_eq!(a.motor_time_constant_down, 0.0);
    assert_eq!(a.motor_time_constant_falling(), a.motor_time_constant);
    let b = PlantParams {
        motor_time_constant_down: a.motor_time_constant,
        ..a.clone()
    };
    let (mut pa, mut pb) = (plant(a.clone()), plant(b));
    for n in 0..80 {
        let inp = common::block_inputs(&a, n);
        pa.step(&inp, 1e-3).unwrap();
        pb.step(&inp, 1e-3).unwrap();
        assert_eq!(out_bits(&pa.outputs()), out_bits(&pb.outputs()), "step {n}");
    }
}
