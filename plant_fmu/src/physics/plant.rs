//! The quadrotor plant: state, fixed-step RK4 on an absolute grid, outputs, persistence.

use fmi2::persist::{Persist, StateError, StateReader, StateWriter};

use super::dynamics::{Model, State, NX, PHI, PSI, PX, STATE_NAMES, THETA, VX, X};
use super::grid;
use super::params::PlantParams;
use super::wind::DrydenState;

/// The plant's inputs, zero-order held over a communication step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantInputs {
    /// u1 total thrust (N), u2 roll force (N), u3 pitch force (N), u4 yaw torque (N·m), as in
    /// eq. (1) (u2, u3 enter as l/I·u: erratum 12). With `rotor_model = first_order` these are
    /// requests that the rotors may lag and saturate.
    pub u: [f64; 4],
    /// External disturbance acceleration added to ẍ, ÿ, z̈ (world frame, m/s²), always an
    /// acceleration whatever `disturbance_as_force` says.
    pub d_ext: [f64; 3],
}

/// Generates [`PlantOutputs`] with its name table, so the field list, the names and the
/// value order cannot drift apart.
macro_rules! outputs_struct {
    ($( $(#[$doc:meta])* $name:ident ),+ $(,)?) => {
        /// The plant's outputs at the current time. Field names are the FMU's variable names.
        ///
        /// World frame, z up, SI units.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct PlantOutputs {
            $( $(#[$doc])* pub $name: f64, )+
        }

        /// The number of outputs.
        pub const OUTPUT_COUNT: usize = [$( stringify!($name), )+].len();

        impl PlantOutputs {
            /// Output names in [`PlantOutputs::values`] order.
            pub const NAMES: [&'static str; OUTPUT_COUNT] = [$( stringify!($name), )+];

            /// Every output, in [`PlantOutputs::NAMES`] order.
            pub fn values(&self) -> [f64; OUTPUT_COUNT] {
                [$( self.$name, )+]
            }
        }
    };
}

outputs_struct! {
    /// Measured position x, m (with measurement noise when on).
    x,
    /// Measured position y, m.
    y,
    /// Measured position z, m.
    z,
    /// True velocity ẋ, m/s (never noisy).
    vx,
    /// True velocity ẏ, m/s.
    vy,
    /// True velocity ż, m/s.
    vz,
    /// Measured roll angle φ, rad.
    phi,
    /// Measured pitch angle θ, rad.
    theta,
    /// Measured yaw angle ψ, rad.
    psi,
    /// Measured roll-angle rate φ̇, rad/s.
    phi_dot,
    /// Measured pitch-angle rate θ̇, rad/s.
    theta_dot,
    /// Measured yaw-angle rate ψ̇, rad/s.
    psi_dot,
    /// Noise-free position x, m.
    x_true,
    /// Noise-free position y, m.
    y_true,
    /// Noise-free position z, m.
    z_true,
    /// True total disturbance acceleration on ẍ, m/s²: everything beyond eq. (1)'s thrust
    /// and gravity terms (paper signals as applied, d_ext, drag/m, cable force/m, pushes/m) —
    /// what an observer should estimate.
    d_x,
    /// True total disturbance acceleration on ÿ, m/s².
    d_y,
    /// True total disturbance acceleration on z̈, m/s².
    d_z,
    /// Payload position x, m (the quadrotor's position when there is no pendulum).
    payload_x,
    /// Payload position y, m.
    payload_y,
    /// Payload position z, m.
    payload_z,
    /// Cable tension, N (0 when slack or without pendulum).
    cable_tension,
    /// Achieved total thrust u1, N.
    u1_actual,
    /// Achieved roll force u2, N.
    u2_actual,
    /// Achieved pitch force u3, N.
    u3_actual,
    /// Achieved yaw torque u4, N·m.
    u4_actual,
    /// Wind velocity x, m/s (dryden, constant); for paper_white_noise the applied wind
    /// disturbance acceleration, m/s²; 0 without wind.
    wind_x,
    /// Wind y (as wind_x).
    wind_y,
    /// Wind z (as wind_x).
    wind_z,
}

/// Tag and version of the serialized plant state.
const STATE_TAG: u32 = u32::from_le_bytes(*b"QPLT");
const STATE_VERSION: u32 = 1;

/// The quadrotor plant of eq. (1) with its optional wind, payload, rotor and sensor models.
///
/// Time advances on the absolute grid `t_k = start_time + k·solver_step`: a communication
/// step integrates up to the next grid point, then whole substeps, then one partial substep
/// if its end is off the grid. Splitting time differently into grid-landing communication
/// steps therefore gives bit-identical trajectories.
#[derive(Clone, Debug)]
pub struct Plant {
    params: PlantParams,
    model: Model,
    start_time: f64,
    /// Current time, s.
    t: f64,
    /// Index of the last solver grid point at or before `t` (`t` equals its time when on
    /// the grid).
    k: i64,
    y: State,
    dryden: DrydenState,
    /// Held inputs (the last set or stepped).
    u: [f64; 4],
    d_ext: [f64; 3],
}

/// Formats a number with up to `decimals` decimals, trailing zeros removed.
fn fmt_num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

impl Plant {
    /// A plant at `start_time` (s) in the initial state of `params` (validated).
    pub fn new(params: PlantParams, start_time: f64) -> Result<Plant, String> {
        params.validate()?;
        if !start_time.is_finite() {
            return Err(format!(
                "The start time {start_time} s is invalid: it must be finite."
            ));
        }
        let model = Model::new(&params, start_time);
        let mut p = Plant {
            y: model.initial_state(&params),
            dryden: DrydenState::default(),
            params,
            model,
            start_time,
            t: start_time,
            k: 0,
            u: [0.0; 4],
            d_ext: [0.0; 3],
        };
        p.reset();
        Ok(p)
    }

    /// Back to the initial state at `start_time`, with zero held inputs.
    pub fn reset(&mut self) {
        self.t = self.start_time;
        self.k = 0;
        self.y = self.model.initial_state(&self.params);
        self.dryden = match &self.model.dryden {
            Some(d) => d.initial(),
            None => DrydenState::default(),
        };
        self.u = [0.0; 4];
        self.d_ext = [0.0; 3];
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The start time, s.
    pub fn start_time(&self) -> f64 {
        self.start_time
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Sets the held inputs without advancing time. `u*_actual` (ideal rotors) and `d_*`
    /// depend on the inputs directly, so an FMU that sets inputs at a communication point
    /// calls this before [`Plant::outputs`]; [`Plant::step`] sets them too.
    pub fn set_inputs(&mut self, inputs: &PlantInputs) -> Result<(), String> {
        const NAMES: [&str; 7] = ["u1", "u2", "u3", "u4", "d_ext_x", "d_ext_y", "d_ext_z"];
        for (name, v) in NAMES.iter().zip(inputs.u.iter().chain(inputs.d_ext.iter())) {
            if !v.is_finite() {
                return Err(format!(
                    "At t = {} s the input {name} = {v} is not finite.",
                    fmt_num(self.t, 6)
                ));
            }
        }
        self.u = inputs.u;
        self.d_ext = inputs.d_ext;
        Ok(())
    }

    /// Advances by `h` > 0 s with `inputs` held (zero-order hold). On `Err` the state is
    /// whatever the failing substep left (the FMU goes to its error state).
    ///
    /// When `time() + h` is within the grid tolerance ([`grid::REL_TOL`]) of a solver grid
    /// point, the plant lands exactly on that point and `time()` returns the grid time, which
    /// may differ from the importer's accumulated time by its rounding error; a step shorter
    /// than that tolerance is absorbed without moving time.
    pub fn step(&mut self, inputs: &PlantInputs, h: f64) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "At t = {} s the communication step size h = {h} s is invalid: it must be positive and finite.",
                fmt_num(self.t, 6)
            ));
        }
        self.set_inputs(inputs)?;
        let (origin, hs) = (self.model.origin, self.model.step);
        let target = self.t + h;
        let snapped = grid::snap(target, origin, hs);
        let k_last = match snapped {
            Some(k) => k,
            None => ((target - origin) / hs).floor() as i64,
        };
        // Up to the next grid point (a partial catch-up substep if we are off the grid),
        // then whole substeps.
        while self.k < k_last {
            let tb = grid::time_of(origin, hs, self.k + 1);
            self.substep(self.t, tb)?;
            self.k += 1;
            self.t = tb;
        }
        // One partial substep if the end is off the grid.
        if snapped.is_none() && target > self.t {
            self.substep(self.t, target)?;
            self.t = target;
        }
        // Outputs are right-continuous: bring the Dryden sample to the current time.
        if let Some(d) = &self.model.dryden {
            let kd = grid::floor_index(self.t, origin, self.model.turbulence_period);
            d.advance_to(&mut self.dryden, kd);
        }
        Ok(())
    }

    /// One RK4 substep from `ta` to `tb` (s); the piecewise-constant disturbances are taken
    /// at the substep's midpoint.
    #[inline]
    fn substep(&mut self, ta: f64, tb: f64) -> Result<(), String> {
        let tm = ta + 0.5 * (tb - ta);
        let turbulence = match &self.model.dryden {
            Some(d) => {
                let kd = grid::floor_index(tm, self.model.origin, self.model.turbulence_period);
                d.advance_to(&mut self.dryden, kd);
                self.dryden.value
            }
            None => [0.0; 3],
        };
        let c = self.model.context(tm, &self.u, &self.d_ext, &turbulence);
        self.model.rk4(&c, ta, tb, &mut self.y);
        self.check(tb)
    }

    /// The validity checks of eq. (1)'s state after a substep ending at `t` (s).
    fn check(&self, t: f64) -> Result<(), String> {
        if self.y.iter().any(|v| !v.is_finite()) {
            let bad: Vec<String> = self
                .y
                .iter()
                .zip(STATE_NAMES)
                .filter(|(v, _)| !v.is_finite())
                .map(|(v, n)| format!("{n} = {v}"))
                .collect();
            return Err(format!(
                "At t = {} s the plant state became non-finite ({}): the integration diverged.",
                fmt_num(t, 6),
                bad.join(", ")
            ));
        }
        let limit = std::f64::consts::FRAC_PI_2;
        for (i, what, sym) in [(PHI, "roll", "phi"), (THETA, "pitch", "theta")] {
            let a = self.y[i];
            if a.abs() >= limit {
                return Err(format!(
                    "At t = {} s the {what} angle {sym} = {} rad ({}°) left the model's validity range |{sym}| < 90°.",
                    fmt_num(t, 6),
                    fmt_num(a, 4),
                    fmt_num(a.to_degrees(), 1)
                ));
            }
        }
        Ok(())
    }

    /// The outputs at the current time (right-continuous: the piecewise-constant
    /// disturbances shown are those the next substep applies).
    pub fn outputs(&self) -> PlantOutputs {
        let t = self.t;
        let m = &self.model;
        let turbulence = match &m.dryden {
            Some(d) => {
                let mut st = self.dryden;
                d.advance_to(&mut st, grid::floor_index(t, m.origin, m.turbulence_period));
                st.value
            }
            None => [0.0; 3],
        };
        let c = m.context(t, &self.u, &self.d_ext, &turbulence);
        let mut dy = [0.0; NX];
        let aux = m.derivative(&c, &m.timed(&c, t), &self.y, &mut dy);
        let noise = m.noise.as_ref().map_or([0.0; 9], |n| n.at(t));
        let wind = if m.drag {
            c.wind
        } else if let Some(w) = &m.white {
            w.at(t).map(|v| v * m.paper_scale)
        } else {
            [0.0; 3]
        };
        let y = &self.y;
        let payload = if m.pendulum {
            [y[PX], y[PX + 1], y[PX + 2]]
        } else {
            [y[X], y[X + 1], y[X + 2]]
        };
        PlantOutputs {
            x: y[X] + noise[0],
            y: y[X + 1] + noise[1],
            z: y[X + 2] + noise[2],
            vx: y[VX],
            vy: y[VX + 1],
            vz: y[VX + 2],
            phi: y[PHI] + noise[3],
            theta: y[THETA] + noise[4],
            psi: y[PSI] + noise[5],
            phi_dot: y[PHI + 3] + noise[6],
            theta_dot: y[THETA + 3] + noise[7],
            psi_dot: y[PSI + 3] + noise[8],
            x_true: y[X],
            y_true: y[X + 1],
            z_true: y[X + 2],
            d_x: aux.d[0],
            d_y: aux.d[1],
            d_z: aux.d[2],
            payload_x: payload[0],
            payload_y: payload[1],
            payload_z: payload[2],
            cable_tension: aux.tension,
            u1_actual: aux.u[0],
            u2_actual: aux.u[1],
            u3_actual: aux.u[2],
            u4_actual: aux.u[3],
            wind_x: wind[0],
            wind_y: wind[1],
            wind_z: wind[2],
        }
    }
}

/// Everything: a tag and version, the parameters (the derived model is rebuilt from them),
/// the time and grid index, the integrated states (quadrotor, payload, rotors), the Dryden
/// filter state and the held inputs. Random processes are counter-based, so there is no
/// generator state to save.
impl Persist for Plant {
    fn save(&self, w: &mut StateWriter) {
        w.u32(STATE_TAG);
        w.u32(STATE_VERSION);
        self.params.save(w);
        w.f64(self.start_time);
        w.f64(self.t);
        w.u64(self.k as u64);
        self.y.save(w);
        w.u64(self.dryden.index as u64);
        self.dryden.value.save(w);
        self.u.save(w);
        self.d_ext.save(w);
    }

    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let tag = r.u32()?;
        if tag != STATE_TAG {
            return Err(StateError(format!(
                "The serialized state does not start with the plant's tag (found {tag:#010x}): it is not a QuadrotorPlant state."
            )));
        }
        let version = r.u32()?;
        if version != STATE_VERSION {
            return Err(StateError(format!(
                "The serialized plant state has format version {version}; this plant reads version {STATE_VERSION}."
            )));
        }
        let mut params = PlantParams::default();
        params.load(r)?;
        params.validate().map_err(|e| {
            StateError(format!(
                "The serialized plant state holds invalid parameters: {e}"
            ))
        })?;
        let start_time = r.f64()?;
        let t = r.f64()?;
        let k = r.u64()? as i64;
        let mut y = [0.0; NX];
        y.load(r)?;
        let index = r.u64()? as i64;
        let mut value = [0.0; 3];
        value.load(r)?;
        let mut u = [0.0; 4];
        u.load(r)?;
        let mut d_ext = [0.0; 3];
        d_ext.load(r)?;
        if !(start_time.is_finite() && t.is_finite() && t >= start_time) {
            return Err(StateError(format!(
                "The serialized plant state has an impossible time t = {t} s (start time {start_time} s)."
            )));
        }
        *self = Plant {
            model: Model::new(&params, start_time),
            params,
            start_time,
            t,
            k,
            y,
            dryden: DrydenState { index, value },
            u,
            d_ext,
        };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::dynamics::{F1, PHI_DOT, PVX, THETA_DOT, VX};
    use crate::physics::params::{PayloadModel, RotorModel, WindModel};
    use crate::physics::wind::Dryden;

    fn hover(p: &PlantParams) -> PlantInputs {
        PlantInputs {
            u: [p.m * p.g, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        }
    }

    /// Inputs held over 10-ms block `n` (a function of the block number, so any splitting of
    /// the block into communication steps sees the same held inputs).
    fn block_inputs(p: &PlantParams, n: usize) -> PlantInputs {
        let t = n as f64 * 0.01;
        PlantInputs {
            u: [
                p.m * p.g * (1.0 + 0.1 * (2.3 * t).sin()),
                0.02 * (3.1 * t).sin(),
                0.015 * (2.7 * t).cos(),
                0.003 * (1.9 * t).sin(),
            ],
            d_ext: [0.1 * (0.7 * t).sin(), -0.05, 0.02 * (1.1 * t).cos()],
        }
    }

    fn out_bits(o: &PlantOutputs) -> [u64; OUTPUT_COUNT] {
        o.values().map(f64::to_bits)
    }

    fn plant(p: PlantParams) -> Plant {
        Plant::new(p, 0.0).unwrap()
    }

    fn dist(o: &PlantOutputs) -> f64 {
        ((o.payload_x - o.x_true).powi(2)
            + (o.payload_y - o.y_true).powi(2)
            + (o.payload_z - o.z_true).powi(2))
        .sqrt()
    }

    // ---- the paper's model, analytic cases ---------------------------------------------

    #[test]
    fn hover_stays_at_rest() {
        let p = PlantParams::default();
        let mut pl = plant(p.clone());
        let inp = hover(&p);
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            pl.step(&inp, 1e-3).unwrap();
            for v in &pl.y[..12] {
                worst = worst.max(v.abs());
            }
        }
        assert!((pl.time() - 10.0).abs() < 1e-12);
        println!("hover: max |state| over 10 s = {worst:e}");
        assert!(worst < 1e-12, "hover drifts by {worst}");
    }

    #[test]
    fn free_fall_is_parabolic() {
        let p = PlantParams {
            z0: 3.0,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let inp = PlantInputs::default();
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            pl.step(&inp, 1e-3).unwrap();
            let t = pl.time();
            let want = 3.0 - 0.5 * p.g * t * t;
            let o = pl.outputs();
            worst = worst.max((o.z - want).abs() / want.abs().max(1.0));
            assert!((o.vz + p.g * t).abs() < 1e-9 * (p.g * t).max(1.0));
            assert_eq!((o.x, o.y, o.vx, o.vy), (0.0, 0.0, 0.0, 0.0));
        }
        println!("free fall: max relative z error over 10 s = {worst:e}");
        assert!(worst < 1e-9, "free fall error {worst}");
    }

    #[test]
    fn constant_roll_input_is_quadratic_in_time() {
        let p = PlantParams::default();
        let mut pl = plant(p.clone());
        let u2 = 0.01;
        let inp = PlantInputs {
            u: [p.m * p.g, u2, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        for _ in 0..1000 {
            pl.step(&inp, 1e-3).unwrap();
            let t = pl.time();
            let want = 0.5 * (p.l / p.Ix) * u2 * t * t;
            let o = pl.outputs();
            assert!(
                (o.phi - want).abs() <= 1e-12 * want.max(1e-3),
                "t={t}: {} vs {want}",
                o.phi
            );
            assert!((o.phi_dot - (p.l / p.Ix) * u2 * t).abs() < 1e-12);
            assert_eq!((o.theta, o.psi), (0.0, 0.0));
        }
    }

    // ---- RK4 order --------------------------------------------------------------------------

    /// Final state after `t_end` s with inputs varying per communication block of `dt` s.
    fn trajectory(p: &PlantParams, t_end: f64, dt: f64) -> State {
        let mut pl = Plant::new(p.clone(), 0.0).unwrap();
        let n = (t_end / dt).round() as usize;
        for i in 0..n {
            let t = i as f64 * dt;
            let inp = PlantInputs {
                u: [
                    p.m * p.g * (1.0 + 0.2 * (1.3 * t).sin()),
                    0.05 * (2.1 * t).sin(),
                    0.04 * (1.7 * t).cos(),
                    0.01 * (0.9 * t).sin(),
                ],
                d_ext: [0.0; 3],
            };
            pl.step(&inp, dt).unwrap();
        }
        pl.y
    }

    fn max_diff(a: &State, b: &State) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn rk4_converges_at_fourth_order() {
        let base = PlantParams {
            vx0: 1.0,
            phi_dot0: 0.8,
            theta_dot0: -0.5,
            psi_dot0: 1.5,
            ..PlantParams::default()
        };
        let at = |h: f64| {
            trajectory(
                &PlantParams {
                    solver_step: h,
                    ..base.clone()
                },
                2.0,
                0.02,
            )
        };
        let reference = at(1e-4);
        let e1 = max_diff(&at(0.02), &reference);
        let e2 = max_diff(&at(0.01), &reference);
        let e3 = max_diff(&at(0.005), &reference);
        let (r1, r2) = (e1 / e2, e2 / e3);
        println!("RK4 (eq. 1): errors {e1:.3e} {e2:.3e} {e3:.3e}, ratios {r1:.2} {r2:.2}");
        assert!((12.0..=20.0).contains(&r1), "ratio {r1}");
        assert!((12.0..=20.0).contains(&r2), "ratio {r2}");
    }

    #[test]
    fn rk4_converges_at_fourth_order_with_coupled_models() {
        // Pendulum (taut), first-order rotors and drag in a constant wind: every smooth
        // part of the state vector.
        let base = PlantParams {
            vx0: 1.0,
            phi_dot0: 0.8,
            theta_dot0: -0.5,
            psi_dot0: 1.5,
            payload_model: PayloadModel::Pendulum,
            rotor_model: RotorModel::FirstOrder,
            wind_model: WindModel::Constant,
            ..PlantParams::default()
        };
        let at = |h: f64| {
            trajectory(
                &PlantParams {
                    solver_step: h,
                    ..base.clone()
                },
                1.0,
                0.01,
            )
        };
        let reference = at(5e-5);
        let e1 = max_diff(&at(1e-3), &reference);
        let e2 = max_diff(&at(5e-4), &reference);
        let e3 = max_diff(&at(2.5e-4), &reference);
        let (r1, r2) = (e1 / e2, e2 / e3);
        println!("RK4 (coupled): errors {e1:.3e} {e2:.3e} {e3:.3e}, ratios {r1:.2} {r2:.2}");
        assert!((12.0..=20.0).contains(&r1), "ratio {r1}");
        assert!((12.0..=20.0).contains(&r2), "ratio {r2}");
    }

    // ---- the paper's disturbance signals -------------------------------------------------

    #[test]
    fn paper_payload_signals_match_formulas_after_onset() {
        type Sig = fn(f64) -> [f64; 3];
        // The printed formulas, written out independently of payload.rs, and their
        // antiderivatives.
        let case1: Sig = |t| {
            [
                -1.6 * (0.1 * t).sin() + 0.8 * (0.44 * t).sin(),
                1.5 * (0.4 * t).sin() + 1.5 * (0.7 * t).cos(),
                (0.7 * t).cos(),
            ]
        };
        let int1: Sig = |t| {
            [
                16.0 * (0.1 * t).cos() - 0.8 / 0.44 * (0.44 * t).cos(),
                -3.75 * (0.4 * t).cos() + 1.5 / 0.7 * (0.7 * t).sin(),
                (0.7 * t).sin() / 0.7,
            ]
        };
        let case2: Sig = |t| {
            [
                -1.5 * (0.2 * t).sin() + 0.7 * (0.6 * t).cos(),
                2.0 * t.sin(),
                2.0 * (0.3 * t).cos(),
            ]
        };
        let int2: Sig = |t| {
            [
                7.5 * (0.2 * t).cos() + 0.7 / 0.6 * (0.6 * t).sin(),
                -2.0 * t.cos(),
                2.0 / 0.3 * (0.3 * t).sin(),
            ]
        };
        let onset = 0.5;
        for (model, f, int) in [
            (PayloadModel::PaperCase1, case1, int1),
            (PayloadModel::PaperCase2, case2, int2),
        ] {
            for as_force in [false, true] {
                let p = PlantParams {
                    payload_model: model,
                    disturbance_onset: onset,
                    disturbance_as_force: as_force,
                    ..PlantParams::default()
                };
                let scale = if as_force { 1.0 / p.m } else { 1.0 };
                let mut pl = plant(p.clone());
                let inp = hover(&p);
                for _ in 0..3000 {
                    let t = pl.time();
                    let o = pl.outputs();
                    let want = if t < onset - 1e-12 {
                        [0.0; 3]
                    } else {
                        f(t).map(|v| v * scale)
                    };
                    for (got, want) in [o.d_x, o.d_y, o.d_z].iter().zip(want) {
                        assert!(
                            (got - want).abs() < 1e-14,
                            "{model:?} t={t}: {got} vs {want}"
                        );
                    }
                    pl.step(&inp, 1e-3).unwrap();
                }
                // The signal enters eq. (1) as an acceleration (scaled by 1/m as a force):
                // with the vehicle level the velocity is its exact integral.
                let t = pl.time();
                let (a, b) = (int(t), int(onset));
                let o = pl.outputs();
                for (i, v) in [o.vx, o.vy, o.vz].iter().enumerate() {
                    let want = scale * (a[i] - b[i]);
                    assert!((v - want).abs() < 1e-10, "{model:?} v[{i}] {v} vs {want}");
                }
            }
        }
    }

    fn white_noise_run(seed: i32, as_force: bool) -> Vec<(f64, PlantOutputs)> {
        let p = PlantParams {
            wind_model: WindModel::PaperWhiteNoise,
            disturbance_onset: 0.35,
            disturbance_as_force: as_force,
            seed,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let inp = hover(&p);
        let mut v = Vec::new();
        for _ in 0..3000 {
            v.push((pl.time(), pl.outputs()));
            pl.step(&inp, 1e-3).unwrap();
        }
        v.push((pl.time(), pl.outputs()));
        v
    }

    #[test]
    fn paper_white_noise_through_the_plant() {
        let (onset, hold, amp) = (0.35, 0.1, 5.0);
        let a = white_noise_run(1, false);
        let b = white_noise_run(1, false);
        let c = white_noise_run(2, false);
        let f = white_noise_run(1, true);
        let m = PlantParams::default().m;
        let mut groups: Vec<(i64, [f64; 3])> = Vec::new();
        let mut integral = [0.0; 3];
        for i in 0..a.len() {
            let (t, oa) = a[i];
            assert_eq!(
                out_bits(&oa),
                out_bits(&b[i].1),
                "not reproducible at t={t}"
            );
            let w = [oa.wind_x, oa.wind_y, oa.wind_z];
            assert_eq!(
                w,
                [oa.d_x, oa.d_y, oa.d_z],
                "the wind is the only disturbance"
            );
            let wf = [f[i].1.wind_x, f[i].1.wind_y, f[i].1.wind_z];
            for ax in 0..3 {
                assert!((wf[ax] - w[ax] / m).abs() <= 1e-15 * w[ax].abs());
            }
            if t < onset - 1e-9 {
                assert_eq!(w, [0.0; 3], "nonzero before the onset at t={t}");
                continue;
            }
            let oc = c[i].1;
            assert!(oc.wind_x != oa.wind_x && oc.wind_y != oa.wind_y && oc.wind_z != oa.wind_z);
            assert!(w.iter().all(|v| v.abs() <= amp));
            let k = ((t - onset) / hold + 1e-9).floor() as i64;
            match groups.last() {
                Some(&(kk, ww)) if kk == k => assert_eq!(ww, w, "not held at t={t}"),
                Some(&(_, ww)) => {
                    assert!(ww != w, "no new sample at t={t}");
                    groups.push((k, w));
                }
                None => groups.push((k, w)),
            }
            if i + 1 < a.len() {
                for ax in 0..3 {
                    integral[ax] += w[ax] * 1e-3;
                }
            }
        }
        assert_eq!(groups.len(), 27); // 0.35 .. 3.0 s in 0.1 s holds
                                      // The held acceleration is integrated exactly.
        let o = a.last().unwrap().1;
        for (ax, v) in [o.vx, o.vy, o.vz].iter().enumerate() {
            assert!((v - integral[ax]).abs() < 1e-10, "{v} vs {}", integral[ax]);
        }
    }

    // ---- Dryden ------------------------------------------------------------------------------

    #[test]
    fn dryden_wind_through_the_plant() {
        let p = PlantParams {
            wind_model: WindModel::Dryden,
            turbulence_period: 0.01,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let gen = Dryden::new(p.seed, p.turbulence_sigma, p.turbulence_length, 0.01, 4.0);
        let mut st = gen.initial();
        let inp = hover(&p);
        for i in 0..3000i64 {
            let o = pl.outputs();
            gen.advance_to(&mut st, i / 10);
            let w = [o.wind_x, o.wind_y, o.wind_z];
            assert_eq!(w, [4.0 + st.value[0], st.value[1], st.value[2]], "step {i}");
            let f = crate::physics::wind::drag(
                &[o.vx, o.vy, o.vz],
                &w,
                p.drag_linear,
                p.drag_quadratic,
            );
            for (d, f) in [o.d_x, o.d_y, o.d_z].iter().zip(f) {
                assert!((d - f / p.m).abs() < 1e-15, "drag/m");
            }
            pl.step(&inp, 1e-3).unwrap();
        }
        // Blown downwind: the drag accelerates the hovering vehicle along +x.
        assert!(pl.outputs().vx > 1.0);
    }

    #[test]
    fn dryden_statistics_through_the_plant() {
        // 400 s at a coarse solver step (no stiff part is on), sampled every 10 ms.
        let p = PlantParams {
            wind_model: WindModel::Dryden,
            solver_step: 1e-3,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let inp = hover(&p);
        let dt = 0.01;
        let n = 40_000;
        let mut w = Vec::with_capacity(n);
        for _ in 0..n {
            pl.step(&inp, dt).unwrap();
            w.push(pl.outputs().wind_x - p.wind_mean_x);
        }
        let mean = w.iter().sum::<f64>() / n as f64;
        let var = w.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let ratio = var.sqrt() / p.turbulence_sigma;
        let acf = |lag: usize| {
            (0..n - lag)
                .map(|i| (w[i] - mean) * (w[i + lag] - mean))
                .sum::<f64>()
                / (n - lag) as f64
                / var
        };
        let lag = (1..200).find(|&l| acf(l) <= (-1.0f64).exp()).unwrap();
        let tc = lag as f64 * dt;
        let want = p.turbulence_length / p.wind_mean_x;
        println!("Dryden (plant, 400 s): std/sigma = {ratio:.4}, correlation time {tc} s vs L/V = {want} s");
        assert!((ratio - 1.0).abs() < 0.05, "std/sigma = {ratio}");
        assert!((tc / want - 1.0).abs() < 0.2, "correlation time {tc}");
    }

    // ---- pendulum --------------------------------------------------------------------------

    /// A pendulum run with hover thrust (m + m_p)g and one small push on the payload at
    /// 0.2 s; returns (t, outputs) from 0.5 s (after the push) to `t_end`.
    fn swing(p: PlantParams, push: f64, t_end: f64) -> (Plant, Vec<(f64, PlantOutputs)>) {
        let p = PlantParams {
            payload_model: PayloadModel::Pendulum,
            cable_damping: 0.0,
            push_count: 1,
            push_force: push,
            push_duration: 0.2,
            disturbance_onset: 0.2,
            push_window: 0.0,
            ..p
        };
        let u1 = (p.m + p.payload_mass) * p.g;
        let mut pl = plant(p);
        let inp = PlantInputs {
            u: [u1, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        let mut rec = Vec::new();
        while pl.time() < t_end - 1e-9 {
            pl.step(&inp, 1e-3).unwrap();
            if pl.time() >= 0.5 {
                rec.push((pl.time(), pl.outputs()));
            }
        }
        (pl, rec)
    }

    /// Angular frequency of the horizontal payload-relative swing from its zero crossings.
    fn swing_omega(rec: &[(f64, PlantOutputs)]) -> f64 {
        let rx: Vec<f64> = rec.iter().map(|(_, o)| o.payload_x - o.x_true).collect();
        let ry: Vec<f64> = rec.iter().map(|(_, o)| o.payload_y - o.y_true).collect();
        let amp = |r: &[f64]| r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let r = if amp(&rx) >= amp(&ry) { rx } else { ry };
        let mut crossings = Vec::new();
        for i in 1..r.len() {
            if (r[i - 1] < 0.0) != (r[i] < 0.0) {
                let (t0, t1) = (rec[i - 1].0, rec[i].0);
                crossings.push(t0 + (t1 - t0) * r[i - 1] / (r[i - 1] - r[i]));
            }
        }
        assert!(
            crossings.len() >= 8,
            "only {} zero crossings",
            crossings.len()
        );
        let half = (crossings.last().unwrap() - crossings[0]) / (crossings.len() - 1) as f64;
        std::f64::consts::PI / half
    }

    #[test]
    fn pendulum_swing_frequency_free_quadrotor() {
        let p = PlantParams::default();
        let (_, rec) = swing(p.clone(), 0.1, 12.0);
        let omega = swing_omega(&rec);
        let want = (p.g * (p.m + p.payload_mass) / (p.m * p.cable_length)).sqrt();
        let err = omega / want - 1.0;
        println!(
            "pendulum, free quadrotor: omega = {omega:.5} rad/s vs {want:.5} ({:+.3} %)",
            100.0 * err
        );
        assert!(err.abs() < 0.02);
        // The attitude is untouched: the cable acts at the centre of mass.
        let o = rec.last().unwrap().1;
        assert_eq!((o.phi, o.theta, o.psi), (0.0, 0.0, 0.0));
    }

    #[test]
    fn pendulum_swing_frequency_held_quadrotor() {
        // A quadrotor a million times heavier than its payload is held in place by its
        // inertia (its displacement is m_p/m = 2e-7 of the payload's): the payload swings as a
        // simple pendulum.
        let p = PlantParams {
            m: 1.0e6,
            ..PlantParams::default()
        };
        let (_, rec) = swing(p.clone(), 0.1, 12.0);
        let omega = swing_omega(&rec);
        let want = (p.g / p.cable_length).sqrt();
        let err = omega / want - 1.0;
        println!(
            "pendulum, held quadrotor: omega = {omega:.5} rad/s vs {want:.5} ({:+.3} %)",
            100.0 * err
        );
        assert!(err.abs() < 0.02);
        let o = rec.last().unwrap().1;
        assert!(o.x_true.abs() < 1e-6 && o.y_true.abs() < 1e-6 && o.z_true.abs() < 1e-6);
    }

    /// Total mechanical energy of the free quadrotor + payload under constant vertical thrust
    /// u1 (level attitude): kinetic + gravity + cable spring − u1·z (the thrust's potential).
    fn energy(pl: &Plant, u1: f64) -> (f64, f64) {
        let (p, y) = (&pl.params, &pl.y);
        let sq = |a: &[f64]| a.iter().map(|v| v * v).sum::<f64>();
        let kinetic = 0.5 * p.m * sq(&y[VX..VX + 3]) + 0.5 * p.payload_mass * sq(&y[PVX..PVX + 3]);
        let r: Vec<f64> = (0..3).map(|i| y[PX + i] - y[X + i]).collect();
        let s = (sq(&r).sqrt() - p.cable_length).max(0.0);
        let potential = p.m * p.g * y[X + 2]
            + p.payload_mass * p.g * y[PX + 2]
            + 0.5 * p.cable_stiffness * s * s
            - u1 * y[X + 2];
        (kinetic + potential, kinetic)
    }

    #[test]
    fn pendulum_conserves_energy_without_damping() {
        // A 0.5 N push for 0.2 s: a ≈ 12° swing; then no external work but the constant
        // thrust, whose potential is included.
        let p = PlantParams {
            payload_model: PayloadModel::Pendulum,
            cable_damping: 0.0,
            push_count: 1,
            push_force: 0.5,
            push_duration: 0.2,
            disturbance_onset: 0.2,
            push_window: 0.0,
            ..PlantParams::default()
        };
        let u1 = (p.m + p.payload_mass) * p.g;
        let mut pl = plant(p);
        let inp = PlantInputs {
            u: [u1, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        for _ in 0..500 {
            pl.step(&inp, 1e-3).unwrap();
        }
        let (e0, _) = energy(&pl, u1);
        let (mut drift, mut kmin, mut kmax) = (0.0f64, f64::MAX, 0.0f64);
        for _ in 0..20_000 {
            pl.step(&inp, 1e-3).unwrap();
            let (e, k) = energy(&pl, u1);
            drift = drift.max((e - e0).abs());
            kmin = kmin.min(k);
            kmax = kmax.max(k);
        }
        println!("pendulum energy: max |E - E0| over 20 s = {drift:.3e} J (kinetic energy swings {kmin:.4}..{kmax:.4} J)");
        assert!(kmax - kmin > 5e-3, "the test does not swing");
        assert!(drift < 1e-10, "energy drift {drift} J");
    }

    #[test]
    fn slack_cable_never_pushes_and_stays_bounded() {
        // Jerk the quadrotor down at 30 m/s² for 0.1 s: the payload is left behind, "thrown
        // upward" relative to the vehicle; the cable goes slack, then snaps taut again.
        let p = PlantParams {
            payload_model: PayloadModel::Pendulum,
            ..PlantParams::default()
        };
        let u1 = (p.m + p.payload_mass) * p.g;
        let mut pl = plant(p.clone());
        let (mut min_dist, mut max_dist) = (f64::MAX, 0.0f64);
        let (mut slack_steps, mut retaut) = (0, false);
        for i in 0..5000 {
            let d_ext = if i < 100 { [0.0, 0.0, -30.0] } else { [0.0; 3] };
            pl.step(
                &PlantInputs {
                    u: [u1, 0.0, 0.0, 0.0],
                    d_ext,
                },
                1e-3,
            )
            .unwrap();
            let o = pl.outputs();
            assert!(o.values().iter().all(|v| v.is_finite()));
            let d = dist(&o);
            assert!(o.cable_tension >= 0.0);
            if d <= p.cable_length {
                assert_eq!(o.cable_tension, 0.0, "a slack cable pulls at step {i}");
                slack_steps += 1;
            } else if slack_steps > 0 && o.cable_tension > 0.0 {
                retaut = true;
            }
            min_dist = min_dist.min(d);
            max_dist = max_dist.max(d);
        }
        println!(
            "slack cable: distance {min_dist:.4}..{max_dist:.4} m, slack for {slack_steps} ms"
        );
        assert!(
            min_dist < p.cable_length - 0.1,
            "never really slack ({min_dist})"
        );
        assert!(retaut, "the cable never became taut again");
        assert!(
            max_dist < p.cable_length + 0.05,
            "runaway stretch {max_dist}"
        );
    }

    #[test]
    fn pendulum_starts_in_equilibrium() {
        let p = PlantParams {
            payload_model: PayloadModel::Pendulum,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let o = pl.outputs();
        assert!((o.cable_tension - p.payload_mass * p.g).abs() < 1e-12);
        assert!((o.d_z + p.payload_mass * p.g / p.m).abs() < 1e-12);
        let inp = PlantInputs {
            u: [(p.m + p.payload_mass) * p.g, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        for _ in 0..2000 {
            pl.step(&inp, 1e-3).unwrap();
        }
        let o = pl.outputs();
        assert!(
            o.z_true.abs() < 1e-12 && o.vz.abs() < 1e-12,
            "{} {}",
            o.z_true,
            o.vz
        );
        assert!(
            (o.payload_z + p.cable_length + p.payload_mass * p.g / p.cable_stiffness).abs() < 1e-12
        );
    }

    // ---- pushes on the body -----------------------------------------------------------------

    #[test]
    fn pushes_on_the_body_appear_in_the_disturbance() {
        let p = PlantParams {
            push_count: 3,
            push_force: 1.2,
            push_duration: 0.2,
            disturbance_onset: 0.5,
            push_window: 2.0,
            ..PlantParams::default()
        };
        let mut pl = plant(p.clone());
        let starts = pl.model.pushes.start_times(0.0, p.solver_step);
        let inp = hover(&p);
        let mut active_ms = 0;
        for _ in 0..3000 {
            let t = pl.time();
            let o = pl.outputs();
            let n_active = starts
                .iter()
                .filter(|&&s| s <= t + 1e-9 && t + 1e-9 < s + 0.2)
                .count();
            let mag = o.d_x.hypot(o.d_y);
            if n_active == 1 {
                assert!((mag - 1.0).abs() < 1e-12, "push/m at t={t}: {mag}");
                active_ms += 1;
            } else if n_active == 0 {
                assert_eq!(mag, 0.0, "t={t}");
            }
            assert_eq!(o.d_z, 0.0);
            pl.step(&inp, 1e-3).unwrap();
        }
        assert!(active_ms >= 200, "pushes seen for {active_ms} ms");
    }

    // ---- communication-step invariance -------------------------------------------------------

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
                assert_eq!(a.k, other.k);
                let (sa, so) = (a.y.map(f64::to_bits), other.y.map(f64::to_bits));
                assert_eq!(sa, so, "{label}/{what}: state differs at block {n}");
                assert_eq!(a.dryden, other.dryden, "{label}/{what}: Dryden state");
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

    fn all_models(onset: f64) -> PlantParams {
        PlantParams {
            payload_model: PayloadModel::Pendulum,
            push_count: 6,
            push_window: 2.0,
            disturbance_onset: onset + 0.3,
            wind_model: WindModel::Dryden,
            rotor_model: RotorModel::FirstOrder,
            measurement_noise: true,
            seed: 12345,
            ..PlantParams::default()
        }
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
            assert_eq!(a.k, b.k);
            for i in 0..NX {
                assert!(
                    (a.y[i] - b.y[i]).abs() <= 1e-10 * a.y[i].abs().max(1e-2),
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
        assert!((c.time() - t).abs() < 1e-12 && c.time() == 1.0 && c.k == 10_000);
    }

    // ---- persistence -------------------------------------------------------------------------

    fn persist_round_trip(p: PlantParams) {
        let mut a = plant(p.clone());
        for n in 0..120 {
            a.step(&block_inputs(&p, n), 1e-2).unwrap();
        }
        let mut w = StateWriter::new();
        a.save(&mut w);
        let bytes = w.into_bytes();
        let mut expected = Vec::new();
        for n in 120..220 {
            a.step(&block_inputs(&p, n), 1e-2).unwrap();
            expected.push(out_bits(&a.outputs()));
        }
        // A fresh plant with other parameters: loading replaces everything.
        let mut b = plant(PlantParams::default());
        let mut r = StateReader::new(&bytes);
        b.load(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(b.params, p);
        assert!((b.time() - 1.2).abs() < 1e-12);
        for (i, n) in (120..220).enumerate() {
            b.step(&block_inputs(&p, n), 1e-2).unwrap();
            assert_eq!(
                out_bits(&b.outputs()),
                expected[i],
                "diverged after restore, block {n}"
            );
        }
        // Every truncation is refused.
        for len in 0..bytes.len() {
            let mut c = plant(PlantParams::default());
            assert!(
                c.load(&mut StateReader::new(&bytes[..len])).is_err(),
                "truncated to {len} accepted"
            );
        }
    }

    #[test]
    fn persist_round_trip_with_every_model() {
        persist_round_trip(all_models(0.0));
        persist_round_trip(PlantParams {
            payload_model: PayloadModel::PaperCase2,
            wind_model: WindModel::PaperWhiteNoise,
            disturbance_as_force: true,
            push_count: 5,
            push_window: 2.0,
            measurement_noise: true,
            seed: -3,
            ..PlantParams::default()
        });
    }

    #[test]
    fn persist_rejects_foreign_and_invalid_states() {
        let pl = plant(PlantParams::default());
        let mut w = StateWriter::new();
        pl.save(&mut w);
        let good = w.into_bytes();
        let mut bad_tag = good.clone();
        bad_tag[0] ^= 0xFF;
        let mut c = pl.clone();
        let e = c.load(&mut StateReader::new(&bad_tag)).unwrap_err();
        assert!(e.0.contains("tag"), "{e}");
        let mut bad_version = good.clone();
        bad_version[4] = 99;
        let e = c.load(&mut StateReader::new(&bad_version)).unwrap_err();
        assert!(e.0.contains("version 99"), "{e}");
        // m is the first parameter (after tag and version): make it negative.
        let mut bad_param = good.clone();
        bad_param[8..16].copy_from_slice(&(-1.0f64).to_bits().to_le_bytes());
        let e = c.load(&mut StateReader::new(&bad_param)).unwrap_err();
        assert!(e.0.contains("Parameter m = -1"), "{e}");
        // A failed load leaves the plant untouched here (it loads into locals first).
        assert_eq!(c.params, PlantParams::default());
    }

    // ---- rotors ----------------------------------------------------------------------------------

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
            let e = 1.0 - (-t / tau).exp();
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
        assert!(pl.y[F1..F1 + 4].iter().all(|&f| (0.0..=8.0).contains(&f)));
    }

    // ---- sensors -----------------------------------------------------------------------------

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

    // ---- errors, reset -------------------------------------------------------------------------

    #[test]
    fn leaving_the_validity_range_is_an_error() {
        let p = PlantParams::default();
        let mut pl = plant(p.clone());
        let inp = PlantInputs {
            u: [p.m * p.g, 1.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        let err = (0..2000)
            .find_map(|_| pl.step(&inp, 1e-3).err())
            .expect("the roll angle never left the range");
        // φ = ½(l/Ix)u2 t² reaches π/2 at t = √(π Ix / (l u2)) = 0.5778 s.
        assert!(err.starts_with("At t = 0.577"), "{err}");
        assert!(err.contains("the roll angle phi = 1.57"), "{err}");
        assert!(
            err.ends_with("(90°) left the model's validity range |phi| < 90°."),
            "{err}"
        );

        let mut pl = plant(p.clone());
        let inp = PlantInputs {
            u: [p.m * p.g, 0.0, -1.0, 0.0],
            d_ext: [0.0; 3],
        };
        let err = (0..2000).find_map(|_| pl.step(&inp, 1e-3).err()).unwrap();
        assert!(
            err.contains("pitch angle theta = -1.57") && err.contains("|theta| < 90°"),
            "{err}"
        );

        // Overflow to a non-finite state names the states.
        let mut pl = plant(p.clone());
        let inp = PlantInputs {
            u: [1e308, 0.0, 0.0, 0.0],
            d_ext: [0.0; 3],
        };
        let err = pl.step(&inp, 1e-3).unwrap_err();
        assert!(
            err.starts_with("At t = 0.0001 s the plant state became non-finite (vz = inf"),
            "{err}"
        );

        // Bad step sizes and inputs.
        let mut pl = plant(p.clone());
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            let e = pl.step(&hover(&p), h).unwrap_err();
            assert!(e.contains("communication step size"), "{e}");
        }
        let e = pl
            .step(
                &PlantInputs {
                    u: [f64::NAN, 0.0, 0.0, 0.0],
                    d_ext: [0.0; 3],
                },
                1e-3,
            )
            .unwrap_err();
        assert_eq!(e, "At t = 0 s the input u1 = NaN is not finite.");
        let e = pl
            .step(
                &PlantInputs {
                    u: [0.0; 4],
                    d_ext: [0.0, f64::INFINITY, 0.0],
                },
                1e-3,
            )
            .unwrap_err();
        assert!(e.contains("d_ext_y = inf"), "{e}");
        assert_eq!(pl.time(), 0.0);
        // Invalid parameters and start times.
        assert!(Plant::new(
            PlantParams {
                m: -1.0,
                ..PlantParams::default()
            },
            0.0
        )
        .unwrap_err()
        .starts_with("Parameter m = -1 is invalid"));
        assert!(Plant::new(PlantParams::default(), f64::NAN).is_err());
    }

    #[test]
    fn reset_returns_to_the_initial_state() {
        let p = all_models(0.0);
        let fresh = plant(p.clone());
        let mut pl = fresh.clone();
        let mut first = Vec::new();
        for n in 0..50 {
            pl.step(&block_inputs(&p, n), 1e-2).unwrap();
            first.push(out_bits(&pl.outputs()));
        }
        pl.reset();
        assert_eq!(pl.time(), 0.0);
        assert_eq!(out_bits(&pl.outputs()), out_bits(&fresh.outputs()));
        for (n, want) in first.iter().enumerate() {
            pl.step(&block_inputs(&p, n), 1e-2).unwrap();
            assert_eq!(&out_bits(&pl.outputs()), want);
        }
    }

    #[test]
    fn output_names_are_the_fmu_names() {
        assert_eq!(OUTPUT_COUNT, 29);
        assert_eq!(PlantOutputs::NAMES[0], "x");
        assert_eq!(PlantOutputs::NAMES[15], "d_x");
        assert_eq!(PlantOutputs::NAMES[28], "wind_z");
        let o = PlantOutputs {
            cable_tension: 7.0,
            ..PlantOutputs::default()
        };
        let i = PlantOutputs::NAMES
            .iter()
            .position(|&n| n == "cable_tension")
            .unwrap();
        assert_eq!(o.values()[i], 7.0);
    }

    /// Timing (release): `cargo test --release -p quadrotor_plant -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn benchmark_step() {
        let case1 = PlantParams {
            payload_model: PayloadModel::PaperCase1,
            wind_model: WindModel::PaperWhiteNoise,
            ..PlantParams::default()
        };
        for (label, p) in [
            ("paper model", PlantParams::default()),
            ("paper Case 1 (payload + white noise)", case1),
            ("all models", all_models(0.0)),
        ] {
            let mut pl = plant(p.clone());
            let inp = hover(&p);
            let n = 200_000;
            let t0 = std::time::Instant::now();
            for _ in 0..n {
                pl.step(std::hint::black_box(&inp), 1e-3).unwrap();
            }
            let dt = t0.elapsed().as_secs_f64() / n as f64;
            println!(
                "{label}: {:.3} µs per 1 ms step (10 RK4 substeps)",
                dt * 1e6
            );
            std::hint::black_box(pl.outputs());
        }
    }

    #[test]
    fn state_indices_are_consistent() {
        assert_eq!(STATE_NAMES[PHI_DOT], "phi_dot");
        assert_eq!(STATE_NAMES[THETA_DOT], "theta_dot");
        assert_eq!(STATE_NAMES[PVX], "payload_vx");
        assert_eq!(STATE_NAMES[F1], "f1");
    }
}
