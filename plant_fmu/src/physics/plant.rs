//! The quadrotor plant: state, fixed-step RK4 on an absolute grid, outputs, persistence.

use fmi2::persist::{Persist, StateError, StateReader, StateWriter};

use super::dynamics::{Ctx, Model, State, F1, NX, PHI, PSI, PX, STATE_NAMES, THETA, VX, X};
use super::grid;
use super::params::PlantParams;
use super::wind::DrydenState;
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const OUT: Kind = Kind::Output;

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

/// Generates [`PlantOutputs`] as a block of FMU output variables, with its name table, so the
/// field list, the declarations, the names and the value order cannot drift apart.
macro_rules! outputs_struct {
    ($( $(#[$doc:meta])* $name:ident = $vr:literal => $decl:expr ),+ $(,)?) => {
        fmi2::block! {
            /// The plant's outputs at the current time. Field names are the FMU's variable names.
            ///
            /// World frame, z up, SI units.
            #[derive(Copy)]
            pub struct PlantOutputs {
                $( $(#[$doc])* pub $name: f64 = $vr => $decl, )+
            }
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
    x = 53 => Variable::real(OUT, 0.0, "m", "Measured position x (with measurement noise when on)."),
    /// Measured position y, m.
    y = 54 => Variable::real(OUT, 0.0, "m", "Measured position y."),
    /// Measured position z, m.
    z = 55 => Variable::real(OUT, 0.0, "m", "Measured position z."),
    /// True velocity ẋ, m/s (never noisy).
    vx = 56 => Variable::real(OUT, 0.0, "m/s", "Velocity x (true)."),
    /// True velocity ẏ, m/s.
    vy = 57 => Variable::real(OUT, 0.0, "m/s", "Velocity y (true)."),
    /// True velocity ż, m/s.
    vz = 58 => Variable::real(OUT, 0.0, "m/s", "Velocity z (true)."),
    /// Measured roll angle φ, rad.
    phi = 59 => Variable::real(OUT, 0.0, "rad", "Measured roll angle."),
    /// Measured pitch angle θ, rad.
    theta = 60 => Variable::real(OUT, 0.0, "rad", "Measured pitch angle."),
    /// Measured yaw angle ψ, rad.
    psi = 61 => Variable::real(OUT, 0.0, "rad", "Measured yaw angle."),
    /// Measured roll-angle rate φ̇, rad/s.
    phi_dot = 62 => Variable::real(OUT, 0.0, "rad/s", "Measured roll-angle rate."),
    /// Measured pitch-angle rate θ̇, rad/s.
    theta_dot = 63 => Variable::real(OUT, 0.0, "rad/s", "Measured pitch-angle rate."),
    /// Measured yaw-angle rate ψ̇, rad/s.
    psi_dot = 64 => Variable::real(OUT, 0.0, "rad/s", "Measured yaw-angle rate."),
    /// Noise-free position x, m.
    x_true = 65 => Variable::real(OUT, 0.0, "m", "True position x (no noise)."),
    /// Noise-free position y, m.
    y_true = 66 => Variable::real(OUT, 0.0, "m", "True position y."),
    /// Noise-free position z, m.
    z_true = 67 => Variable::real(OUT, 0.0, "m", "True position z."),
    /// True total disturbance acceleration on ẍ, m/s²: everything beyond eq. (1)'s thrust
    /// and gravity terms (paper signals as applied, d_ext, drag/m, cable force/m, pushes/m) —
    /// what an observer should estimate.
    d_x = 68 => Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration x: everything beyond eq. 1's thrust and gravity (what an observer should estimate)."),
    /// True total disturbance acceleration on ÿ, m/s².
    d_y = 69 => Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration y."),
    /// True total disturbance acceleration on z̈, m/s².
    d_z = 70 => Variable::real(OUT, 0.0, "m/s2", "True total disturbance acceleration z."),
    /// Payload position x, m (the quadrotor's position when there is no pendulum).
    payload_x = 71 => Variable::real(OUT, 0.0, "m", "Payload position x (the quadrotor's position without a pendulum)."),
    /// Payload position y, m.
    payload_y = 72 => Variable::real(OUT, 0.0, "m", "Payload position y."),
    /// Payload position z, m.
    payload_z = 73 => Variable::real(OUT, 0.0, "m", "Payload position z."),
    /// Cable tension, N (0 when slack or without pendulum).
    cable_tension = 74 => Variable::real(OUT, 0.0, "N", "Cable tension (0 when slack or without a pendulum)."),
    /// Achieved total thrust u1, N.
    u1_actual = 75 => Variable::real(OUT, 0.0, "N", "Achieved total thrust (after rotor lag and limits)."),
    /// Achieved roll force u2, N.
    u2_actual = 76 => Variable::real(OUT, 0.0, "N", "Achieved roll input."),
    /// Achieved pitch force u3, N.
    u3_actual = 77 => Variable::real(OUT, 0.0, "N", "Achieved pitch input."),
    /// Achieved yaw torque u4, N·m.
    u4_actual = 78 => Variable::real(OUT, 0.0, "N.m", "Achieved yaw torque."),
    /// Wind velocity x, m/s, world frame: mean plus Dryden turbulence (wind_model = dryden,
    /// constant), acting through the drag model; 0 for the other wind models (the paper's wind
    /// is an acceleration: [`PlantOutputs::wind_acc_x`]).
    wind_x = 79 => Variable::real(OUT, 0.0, "m/s", "Wind velocity x, world frame (wind_model = dryden, constant; it acts through drag); 0 for none and paper_white_noise (whose wind is the acceleration wind_acc_x)."),
    /// Wind velocity y, m/s (as wind_x).
    wind_y = 80 => Variable::real(OUT, 0.0, "m/s", "Wind velocity y (as wind_x)."),
    /// Wind velocity z, m/s (as wind_x).
    wind_z = 81 => Variable::real(OUT, 0.0, "m/s", "Wind velocity z, up (as wind_x)."),
    /// The paper's white-noise wind as applied to ẍ, m/s², world frame (wind_model =
    /// paper_white_noise; divided by m with disturbance_as_force); 0 for the other wind models.
    /// Part of d_x.
    wind_acc_x = 100 => Variable::real(OUT, 0.0, "m/s2", "White-noise wind acceleration x as applied (wind_model = paper_white_noise: uniform in +-wind_amplitude, held wind_hold_period, divided by m with disturbance_as_force); 0 for the other wind models. Part of d_x."),
    /// White-noise wind acceleration on ÿ, m/s² (as wind_acc_x).
    wind_acc_y = 101 => Variable::real(OUT, 0.0, "m/s2", "White-noise wind acceleration y (as wind_acc_x)."),
    /// White-noise wind acceleration on z̈, m/s² (as wind_acc_x).
    wind_acc_z = 102 => Variable::real(OUT, 0.0, "m/s2", "White-noise wind acceleration z (as wind_acc_x)."),
    /// Thrust of rotor 1 (plus frame: on +x; x frame: front-right), N: with first-order rotors the achieved one (efficiency ×
    /// the lagged motor thrust); with ideal rotors the request unmixed onto the four rotors
    /// (no limits: it may be negative).
    rotor_thrust_1 = 88 => Variable::real(OUT, 0.0, "N", "Thrust of rotor 1 (plus: +x; x: front-right): achieved (efficiency times lagged motor thrust) with first_order rotors; the unmixed request (no limits) with ideal rotors."),
    /// Thrust of rotor 2 (plus: on −y; x: rear-right), N (as rotor_thrust_1).
    rotor_thrust_2 = 89 => Variable::real(OUT, 0.0, "N", "Thrust of rotor 2 (plus: -y; x: rear-right), as rotor_thrust_1."),
    /// Thrust of rotor 3 (plus: on −x; x: rear-left), N (as rotor_thrust_1).
    rotor_thrust_3 = 90 => Variable::real(OUT, 0.0, "N", "Thrust of rotor 3 (plus: -x; x: rear-left), as rotor_thrust_1."),
    /// Thrust of rotor 4 (plus: on +y; x: front-left), N (as rotor_thrust_1).
    rotor_thrust_4 = 91 => Variable::real(OUT, 0.0, "N", "Thrust of rotor 4 (plus: +y; x: front-left), as rotor_thrust_1."),
    /// Number of rotors (0..4) whose thrust request (u1..u4 held over the step just taken,
    /// unmixed for the vehicle's `frame`) is at or beyond [rotor_thrust_min, rotor_thrust_max]: first-order rotors clamp
    /// it there; ideal rotors do not, and this counts the rotors a real vehicle would clip.
    rotors_at_limit = 92 => Variable::real(OUT, 0.0, DIMENSIONLESS, "Number of rotors (0-4) whose unmixed thrust request (the held u1..u4) is at or beyond [rotor_thrust_min, rotor_thrust_max]: clamped there by first_order rotors; with ideal rotors the rotors real limits would clip."),
    /// Accelerometer, body x, m/s²: the specific force `Rᵀ(a + g e_z)` on body x with the
    /// accelerometer's bias and noise ([`Accelerometer`](super::sensors::Accelerometer)).
    acc_x = 104 => Variable::real(OUT, 0.0, "m/s2", "Accelerometer: specific force along body x, R^T (a + g e_z) with the true attitude, plus accel_bias_x and (with measurement_noise) noise of accel_noise_std; reads (0, 0, g) at rest."),
    /// Accelerometer, body y, m/s².
    acc_y = 105 => Variable::real(OUT, 0.0, "m/s2", "Accelerometer: specific force along body y (as acc_x)."),
    /// Accelerometer, body z, m/s² (+g at rest).
    acc_z = 106 => Variable::real(OUT, 0.0, "m/s2", "Accelerometer: specific force along body z (as acc_x; +g at rest and level)."),
}

// Plant::check sums the state's blocks in pairs.
const _: () = assert!(PX % 2 == 0 && (F1 - PX) % 2 == 0 && (NX - F1) % 2 == 0);

/// Tag and version of the serialized plant state.
const STATE_TAG: u32 = u32::from_le_bytes(*b"QPLT");
const STATE_VERSION: u32 = 3;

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

    /// The integrated state vector at [`Plant::time`]: world frame, z up, SI units, laid out
    /// as in the index table of [`dynamics`](super::dynamics) (quadrotor, payload, rotor
    /// thrusts). The measured outputs are [`Plant::outputs`]; this is the true state.
    pub fn state(&self) -> &State {
        &self.y
    }

    /// The index `k` of the last solver grid point `start_time + k·solver_step` at or before
    /// [`Plant::time`]; `time()` is that grid point's time when the plant is on the grid.
    pub fn grid_index(&self) -> i64 {
        self.k
    }

    /// The Dryden filter's state: sample index on the turbulence grid and turbulence
    /// velocity, world frame, m/s (all zero when the Dryden model is off).
    pub fn dryden_state(&self) -> &DrydenState {
        &self.dryden
    }

    /// The model derived from the parameters: eq. (1)'s constants and the disturbance
    /// generators (e.g. the push schedule).
    pub fn model(&self) -> &Model {
        &self.model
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
            None => grid::floor((target - origin) / hs) as i64,
        };
        // What depends on the held inputs only, once for the whole step.
        let mut c = self.model.held_context(&self.u, &self.d_ext);
        // Whether the state's blocks that RK4 does not integrate are finite: they cannot
        // change during the step, so the per-substep check covers the integrated ones only.
        let others_finite = self.model.idle_states_finite(&self.y);
        // Up to the next grid point (a partial catch-up substep if we are off the grid),
        // then whole substeps. A substep from grid point k to k + 1 has its midpoint in grid
        // interval k.
        let mut whole = self.t == grid::time_of(origin, hs, self.k);
        while self.k < k_last {
            let tb = grid::time_of(origin, hs, self.k + 1);
            let k = whole.then_some(self.k);
            self.substep(&mut c, self.t, tb, k, others_finite)?;
            self.k += 1;
            self.t = tb;
            whole = true;
        }
        // One partial substep if the end is off the grid.
        if snapped.is_none() && target > self.t {
            self.substep(&mut c, self.t, target, None, others_finite)?;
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
    /// at the substep's midpoint. `c` holds the step's [`Model::held_context`]; `k` is the
    /// substep's grid index when it is a whole substep (from grid point k to k + 1);
    /// `others_finite` says whether the states RK4 does not integrate are finite.
    #[inline]
    fn substep(
        &mut self,
        c: &mut Ctx,
        ta: f64,
        tb: f64,
        k: Option<i64>,
        others_finite: bool,
    ) -> Result<(), String> {
        let tm = ta + 0.5 * (tb - ta);
        let turbulence = match &self.model.dryden {
            Some(d) => {
                let kd = grid::floor_index(tm, self.model.origin, self.model.turbulence_period);
                d.advance_to(&mut self.dryden, kd);
                self.dryden.value
            }
            None => [0.0; 3],
        };
        self.model.update_context(c, tm, k, &turbulence);
        self.model.rk4(c, ta, tb, &mut self.y);
        self.check(tb, others_finite)
    }

    /// The validity checks of eq. (1)'s state after a substep ending at `t` (s), the
    /// integrated blocks' states checked here and the others by `others_finite`.
    #[inline]
    fn check(&self, t: f64, others_finite: bool) -> Result<(), String> {
        // Fast path, branch-free over the states: 0·v is ±0 for a finite v and NaN for an
        // infinite or NaN one, so the sums are ±0 exactly when every state is finite.
        let mut z = [0.0f64; 2];
        let mut sum = |states: &[f64]| {
            for v in states.chunks_exact(2) {
                z[0] += 0.0 * v[0];
                z[1] += 0.0 * v[1];
            }
        };
        sum(&self.y[..PX]);
        if self.model.pendulum {
            sum(&self.y[PX..F1]);
        }
        if self.model.first_order {
            sum(&self.y[F1..]);
        }
        let limit = std::f64::consts::FRAC_PI_2;
        if others_finite
            && z[0] + z[1] == 0.0
            && self.y[PHI].abs() < limit
            && self.y[THETA].abs() < limit
        {
            return Ok(());
        }
        self.check_failed(t)
    }

    /// The error of a state that fails [`Plant::check`], with the states and angles that fail.
    #[cold]
    fn check_failed(&self, t: f64) -> Result<(), String> {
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
        let wind = if m.drag { c.wind } else { [0.0; 3] };
        let wind_acc = match &m.white {
            Some(w) => w.at(t).map(|v| v * m.paper_scale),
            None => [0.0; 3],
        };
        let request = super::rotors::unmix(&self.u, m.frame, m.k_yaw);
        let rotor = if m.first_order { aux.f } else { request };
        let at_limit = request
            .iter()
            .filter(|&&f| f <= m.f_min || f >= m.f_max)
            .count() as f64;
        let y = &self.y;
        let acc = m.accelerometer.read(
            t,
            [dy[VX], dy[VX + 1], dy[VX + 2]],
            [y[PHI], y[THETA], y[PSI]],
            m.g,
        );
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
            wind_acc_x: wind_acc[0],
            wind_acc_y: wind_acc[1],
            wind_acc_z: wind_acc[2],
            rotor_thrust_1: rotor[0],
            rotor_thrust_2: rotor[1],
            rotor_thrust_3: rotor[2],
            rotor_thrust_4: rotor[3],
            rotors_at_limit: at_limit,
            acc_x: acc[0],
            acc_y: acc[1],
            acc_z: acc[2],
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
        // The grid indices must be those of t: a step integrates from k and advances the
        // Dryden filter from its index, so an index far behind t would make one step run every
        // substep or turbulence sample in between.
        let model = Model::new(&params, start_time);
        let kt = grid::floor_index(t, model.origin, model.step);
        if k.abs_diff(kt) > 1 {
            return Err(StateError(format!(
                "The serialized plant state is at t = {t} s but on solver grid point {k} (t is in interval {kt} of solver_step = {} s): the state is inconsistent.",
                model.step
            )));
        }
        if model.dryden.is_some() {
            let kd = grid::floor_index(t, model.origin, model.turbulence_period);
            if index.abs_diff(kd) > 1 {
                return Err(StateError(format!(
                    "The serialized plant state is at t = {t} s but its Dryden turbulence is at sample {index} (t is in sample {kd}): the state is inconsistent."
                )));
            }
        }
        *self = Plant {
            model,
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
