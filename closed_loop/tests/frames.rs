//! The rotor layouts in closed loop (no FMI): the plant's `frame` with first-order rotors, flown
//! by the cascaded inner loop whose mixer allocates into the controller's `frame`. Figures are
//! printed (`cargo test --test frames -- --nocapture`).
//!
//! The interface between the two is u1..u4 (total thrust, roll/pitch forces, yaw torque), not
//! rotor thrusts, so inside the rotor envelope a frame mismatch changes nothing: the plant
//! unmixes the same u for its own layout. It matters at the envelope's edge: the controller's
//! mixer keeps its commands inside *its* layout's envelope, and the other layout's envelope is
//! the same one turned by 45°, so the plant then clips rotors the mixer thought it had kept
//! inside (and the clipped rotors produce roll, pitch and yaw nobody asked for).

use quadrotor_controller::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use quadrotor_controller::control::cascade::InnerLoop;
use quadrotor_controller::control::controller::{Controller, ControllerParams, ExternalReference};
use quadrotor_controller::control::mixer::{self, Frame as ControllerFrame, RotorParams};
use quadrotor_controller::control::trajectory::Trajectory;
use quadrotor_plant::physics::rng::Stream;
use quadrotor_plant::physics::{rotors, Frame, PayloadModel, Plant, PlantParams, RotorModel};

const DT: f64 = 1e-3;

#[derive(Debug)]
struct Flight {
    /// RMSE of the tracking error from `from` seconds on, [x, y, z], m.
    rmse: [f64; 3],
    /// Largest |error| of any axis from `from` seconds on, m.
    max_error: f64,
    /// Samples at which the plant clamps at least one rotor request (the command unmixed for
    /// the plant's layout beyond [rotor_thrust_min, rotor_thrust_max] by more than 1 µN; a
    /// request exactly at a limit, where the mixer puts saturated rotors, is not clipped).
    clipped: usize,
    /// Largest |φ|, |θ| of the flight, rad.
    max_tilt: f64,
}

fn controller_frame(f: Frame) -> ControllerFrame {
    match f {
        Frame::Plus => ControllerFrame::Plus,
        Frame::X => ControllerFrame::X,
    }
}

/// eso_rbf with the cascaded inner loop in the controller's layout `cf` on the first-order
/// plant in the layout `pf`, from the plant's `start` position (m), for `seconds`.
fn fly(
    cf: Frame,
    pf: Frame,
    trajectory: Trajectory,
    plant: PlantParams,
    seconds: f64,
    from: f64,
) -> Flight {
    let mut cp = ControllerParams {
        trajectory,
        inner_loop: InnerLoop::Cascaded,
        ..ControllerParams::preset()
    };
    cp.rotor.frame = controller_frame(cf);
    let laws = build_laws(Algorithm::EsoRbf, &AlgorithmParams::preset(), &cp).unwrap();
    let mut c = Controller::new(cp, laws).unwrap();
    let mut p = Plant::new(
        PlantParams {
            rotor_model: RotorModel::FirstOrder,
            frame: pf,
            ..plant
        },
        0.0,
    )
    .unwrap();
    let n = libm::round(seconds / DT) as usize;
    let k0 = libm::round(from / DT) as usize;
    let (mut sq, mut max_error, mut clipped, mut max_tilt) = ([0.0; 3], 0.0f64, 0, 0.0f64);
    for k in 0..n {
        let t = k as f64 * DT;
        let y = p.outputs();
        let o = *c.sample(
            t,
            &closed_loop::measurement(&y),
            &ExternalReference::default(),
        );
        let e = [
            o.x_ref_used - y.x_true,
            o.y_ref_used - y.y_true,
            o.z_ref_used - y.z_true,
        ];
        if k >= k0 {
            for i in 0..3 {
                sq[i] += e[i] * e[i];
                max_error = max_error.max(e[i].abs());
            }
        }
        max_tilt = max_tilt.max(y.phi.abs()).max(y.theta.abs());
        let u = closed_loop::plant_inputs(&o, [0.0; 3]);
        let pp = p.params();
        let r = rotors::unmix(&u.u, pf, pp.rotor_yaw_coefficient);
        let (lo, hi) = (pp.rotor_thrust_min - 1e-6, pp.rotor_thrust_max + 1e-6);
        clipped += usize::from(r.iter().any(|&f| f < lo || f > hi));
        p.step(&u, DT)
            .unwrap_or_else(|e| panic!("controller {cf:?}, plant {pf:?}: {e}"));
    }
    let m = (n - k0) as f64;
    Flight {
        rmse: sq.map(|s| (s / m).sqrt()),
        max_error,
        clipped,
        max_tilt,
    }
}

#[test]
fn an_x_frame_plant_flown_by_an_x_frame_controller_hovers_and_tracks() {
    // Hover: the climb to [0, 0, 1] m and 10 s there, level, as in the plus frame.
    let hover = |f: Frame| fly(f, f, Trajectory::Hover, PlantParams::default(), 15.0, 5.0);
    let (x, plus) = (hover(Frame::X), hover(Frame::Plus));
    println!("x on x, hover: {x:?}\nplus on plus, hover: {plus:?}");
    assert!(x.max_error < 0.02 && x.max_tilt < 1e-9, "{x:?}");
    assert!(
        x.max_error < 1.1 * plus.max_error,
        "x {x:?} vs plus {plus:?}"
    );
    // Case 1's trajectory with its payload signals from 10 s, against the same in the plus
    // frame: both track, within 25 % of each other (the u1..u4 interface is the same).
    let case1 = |f: Frame| {
        fly(
            f,
            f,
            Trajectory::Case1,
            PlantParams {
                payload_model: PayloadModel::PaperCase1,
                disturbance_onset: 10.0,
                ..PlantParams::default()
            },
            30.0,
            5.0,
        )
    };
    let (x, plus) = (case1(Frame::X), case1(Frame::Plus));
    println!("x on x, case1: {x:?}\nplus on plus, case1: {plus:?}");
    assert!(x.max_error < 0.5, "{x:?}");
    for i in 0..3 {
        assert!(
            x.rmse[i] < 1.25 * plus.rmse[i] + 1e-3,
            "axis {i}: x {x:?} vs plus {plus:?}"
        );
    }
}

#[test]
fn a_frame_mismatch_clips_rotors_the_matched_mixer_keeps_inside() {
    // An aggressive start: 2 m beside the hover point, so the position loop asks for the
    // largest tilt and the rate loop for large roll and pitch together (near the diagonal).
    let start = PlantParams {
        x0: 2.0,
        y0: -2.0,
        ..PlantParams::default()
    };
    for pf in [Frame::Plus, Frame::X] {
        let matched = fly(pf, pf, Trajectory::Hover, start.clone(), 10.0, 6.0);
        let other = match pf {
            Frame::Plus => Frame::X,
            Frame::X => Frame::Plus,
        };
        let mismatched = fly(other, pf, Trajectory::Hover, start.clone(), 10.0, 6.0);
        println!("plant {pf:?}: matched {matched:?}\n  controller {other:?}: {mismatched:?}");
        // The matched mixer never commands beyond the plant's envelope.
        assert_eq!(matched.clipped, 0, "{matched:?}");
        assert!(matched.max_error < 0.05, "{matched:?}");
        // The mismatched one does (and the flight still recovers here: the clipping is short).
        assert!(mismatched.clipped > 0, "{mismatched:?}");
    }
}

/// The two crates' rotor geometry is one: the plant's unmix recovers the mixer's rotor thrusts
/// from the u1..u4 it commands (random demands from far inside to a million times beyond each
/// envelope), and the controller's mix inverts the plant's unmix, in both layouts.
#[test]
fn the_plants_unmix_inverts_the_controllers_mixer() {
    let rng = Stream::new(7, 0x6d69_7865);
    let mut draw = 0i64;
    let mut next = |lo: f64, hi: f64| {
        draw += 1;
        lo + (hi - lo) * rng.uniform(draw)
    };
    for frame in [Frame::Plus, Frame::X] {
        let cf = controller_frame(frame);
        // (min, max, yaw coefficient, airmode): the default envelope with and without airmode,
        // a narrow one and a strong yaw.
        for (lo, hi, k, airmode) in [
            (0.0, 8.0, 0.016, false),
            (0.5, 4.0, 0.05, true),
            (0.0, 8.0, 0.016, true),
            (1.0, 1.5, 0.01, false),
        ] {
            let p = RotorParams {
                rotor_thrust_min: lo,
                rotor_thrust_max: hi,
                rotor_yaw_coefficient: k,
                airmode,
                frame: cf,
            };
            for n in 0..50_000 {
                let scale: f64 = [0.1, 1.0, 10.0, 100.0, 1e6][n % 5];
                let u = [
                    next(-0.2, 1.2) * 4.0 * hi * scale.min(10.0),
                    next(-1.0, 1.0) * scale,
                    next(-1.0, 1.0) * scale,
                    next(-1.0, 1.0) * scale * 0.05,
                ];
                let m = mixer::desaturate(u, &p);
                let back = rotors::unmix(&m.u, frame, k);
                for i in 0..4 {
                    assert!(
                        (back[i] - m.f[i]).abs() < 1e-9,
                        "{frame:?} {u:?}: {back:?} vs {:?}",
                        m.f
                    );
                }
            }
        }
        let k = 0.016;
        for u in [
            [11.76, 0.0, 0.0, 0.0],
            [10.0, 0.3, -0.2, 0.01],
            [0.0, -1.0, 2.0, -0.05],
            [5.0, 0.7, 0.7, 0.02],
        ] {
            let back = mixer::mix(&rotors::unmix(&u, frame, k), cf, k);
            for i in 0..4 {
                assert!(
                    (back[i] - u[i]).abs() < 1e-12,
                    "{frame:?}: {u:?} -> {back:?}"
                );
            }
        }
    }
}
