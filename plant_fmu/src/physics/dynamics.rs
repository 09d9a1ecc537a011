//! The right-hand side of the plant ODE (eq. (1) plus payload, drag and rotor states) and
//! the RK4 substep.
//!
//! State vector (world frame, z up, SI units):
//!
//! | index | quantity                                   | unit  |
//! |-------|--------------------------------------------|-------|
//! | 0..3  | quadrotor position x, y, z                 | m     |
//! | 3..6  | quadrotor velocity ẋ, ẏ, ż                 | m/s   |
//! | 6..9  | Euler angles φ, θ, ψ (Z-Y-X)               | rad   |
//! | 9..12 | Euler-angle rates φ̇, θ̇, ψ̇                  | rad/s |
//! | 12..15| payload position (pendulum)                | m     |
//! | 15..18| payload velocity (pendulum)                | m/s   |
//! | 18..22| rotor thrusts f1..f4 (first-order rotors)  | N     |
//!
//! The quadrotor part is integrated exactly as eq. (1) writes it: the Euler angles by their
//! second derivatives (not body rates), the translational accelerations with eq. (1)'s thrust
//! direction (the third column of R = Rz(ψ)Ry(θ)Rx(φ)), and — erratum 1 — gravity outside
//! the 1/m: z̈ = cosθ cosφ·u1/m − g + d3. States of switched-off models have zero
//! derivative and keep their initial values: RK4 integrates only the switched-on blocks.

use super::grid;
use super::params::{Frame, PayloadModel, PlantParams, RotorModel, WindModel};
use super::payload::{self, Pushes};
use super::rotors;
use super::sensors::{Accelerometer, SensorNoise};
use super::wind::{self, Dryden, WhiteNoise};
use std::cell::{Cell, RefCell};

/// Number of integrated states.
pub const NX: usize = 22;
/// The integrated state vector.
pub type State = [f64; NX];

pub const X: usize = 0;
pub const VX: usize = 3;
pub const PHI: usize = 6;
pub const THETA: usize = 7;
pub const PSI: usize = 8;
pub const PHI_DOT: usize = 9;
pub const THETA_DOT: usize = 10;
pub const PSI_DOT: usize = 11;
pub const PX: usize = 12;
pub const PVX: usize = 15;
pub const F1: usize = 18;

/// State names for error messages.
pub const STATE_NAMES: [&str; NX] = [
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "phi",
    "theta",
    "psi",
    "phi_dot",
    "theta_dot",
    "psi_dot",
    "payload_x",
    "payload_y",
    "payload_z",
    "payload_vx",
    "payload_vy",
    "payload_vz",
    "f1",
    "f2",
    "f3",
    "f4",
];

/// Everything constant during a substep that is not a state: the held inputs and the
/// piecewise-constant disturbances (white noise, Dryden sample, pushes), evaluated once per
/// substep at its midpoint so that RK4 never samples both sides of a switching instant.
///
/// Built in two parts: [`Model::held_context`] once per communication step (what depends on
/// the zero-order-held inputs only) and [`Model::update_context`] per substep (what depends on
/// its time).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ctx {
    /// Requested u1 N, u2 N, u3 N, u4 N·m (used as achieved with ideal rotors).
    pub u_req: [f64; 4],
    /// Eq. (1)'s input terms of the requested u: l/Ix·u2, l/Iy·u3, u4/Iz and u1/m (the
    /// products [`Model::derivative`] forms with ideal rotors, formed once).
    pub u_terms: [f64; 4],
    /// The held external disturbance acceleration d_ext, m/s².
    pub d_ext: [f64; 3],
    /// Clamped per-rotor commands, N (first-order rotors).
    pub f_cmd: [f64; 4],
    /// Per-rotor thrust efficiencies over the substep, the fault included (first-order
    /// rotors; unused, and zero, with ideal rotors).
    pub eta: [f64; 4],
    /// Acceleration on the quadrotor that is constant over the substep, m/s²: d_ext, paper
    /// white-noise wind, pushes on the body / m.
    pub a_body: [f64; 3],
    /// Push force on the payload, N (pendulum).
    pub f_payload: [f64; 3],
    /// Wind velocity, m/s (dryden/constant; zero otherwise).
    pub wind: [f64; 3],
    /// Whether the paper payload signal is on (after the onset).
    pub paper_on: bool,
}

impl Ctx {
    /// The disturbance acceleration constant over a stage whose time-dependent part is
    /// `timed` ([`Model::timed`] at the stage time), m/s²: a_body + timed.
    #[inline(always)]
    pub fn base(&self, timed: &[f64; 3]) -> [f64; 3] {
        [
            self.a_body[0] + timed[0],
            self.a_body[1] + timed[1],
            self.a_body[2] + timed[2],
        ]
    }
}

/// By-products of a derivative evaluation that the outputs need.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Aux {
    /// Total disturbance acceleration on the quadrotor beyond eq. (1)'s thrust and gravity
    /// terms, world frame, m/s².
    pub d: [f64; 3],
    /// Cable tension, N.
    pub tension: f64,
    /// Achieved u1 N, u2 N, u3 N, u4 N·m.
    pub u: [f64; 4],
    /// Achieved rotor thrusts f1..f4, N: efficiency times the lagged motor thrust
    /// (first-order rotors; zero with ideal rotors).
    pub f: [f64; 4],
}

/// The plant's constants and disturbance generators, derived once from the parameters.
#[derive(Clone, Debug)]
pub struct Model {
    /// Absolute grid of the solver: `origin + k·step`, s.
    pub origin: f64,
    pub step: f64,

    // eq. (1)
    pub m: f64,
    pub inv_m: f64,
    pub g: f64,
    /// l/Ix, l/Iy, 1/Iz (1/kg·m, 1/kg·m²).
    pub l_ix: f64,
    pub l_iy: f64,
    pub inv_iz: f64,
    /// Gyroscopic coefficients (Iy − Iz)/Ix, (Iz − Ix)/Iy, (Ix − Iy)/Iz.
    pub k_phi: f64,
    pub k_theta: f64,
    pub k_psi: f64,

    // disturbances
    pub payload_model: PayloadModel,
    /// 1 (accelerations) or 1/m (forces), erratum 2.
    pub paper_scale: f64,
    pub onset: f64,
    pub white: Option<WhiteNoise>,
    pub dryden: Option<Dryden>,
    pub turbulence_period: f64,
    pub drag: bool,
    pub wind_mean: [f64; 3],
    pub k_lin: f64,
    pub c_q: f64,
    pub pendulum: bool,
    pub m_p: f64,
    pub inv_mp: f64,
    pub cable_length: f64,
    pub cable_stiffness: f64,
    pub cable_damping: f64,
    pub payload_cq: f64,
    pub pushes: Pushes,

    // actuators and sensors
    pub first_order: bool,
    /// 1/τ of a rotor whose thrust rises, and of one whose thrust falls, 1/s.
    pub inv_tau: f64,
    pub inv_tau_down: f64,
    pub frame: Frame,
    pub k_yaw: f64,
    pub f_min: f64,
    pub f_max: f64,
    /// Rotor efficiencies η1..η4 before the fault.
    pub eta: [f64; 4],
    /// The failing rotor's index 0..3, if any.
    pub fault_rotor: Option<usize>,
    /// Factor on its efficiency from `fault_time` on.
    pub fault_factor: f64,
    /// The solver grid point at which the fault switches, s: the first at or after
    /// `fault_onset` (outputs at this time and substeps after it see the fault).
    pub fault_time: f64,
    pub noise: Option<SensorNoise>,
    /// The accelerometer (its noise only with measurement noise).
    pub accelerometer: Accelerometer,
    /// The paper signal's anchored evaluation ([`payload::PaperSignal`]: one sin/cos pair per
    /// frequency per 1 ms instead of 150 trig calls; equal to the formulas to 1.3e−14 m/s²) and the
    /// last value, keyed by the bits of its time: a substep's end time is the next substep's
    /// start time (the same grid value), so each stage time is evaluated once.
    paper: RefCell<Option<payload::PaperSignal>>,
    paper_cache: Cell<(u64, [f64; 3])>,
}

/// The first solver grid point `origin + k·step` at or after `onset` (a time within the grid
/// tolerance of a grid point is that point), s.
pub fn fault_grid_time(onset: f64, origin: f64, step: f64) -> f64 {
    let k = match grid::snap(onset, origin, step) {
        Some(k) => k,
        None => libm::ceil((onset - origin) / step) as i64,
    };
    grid::time_of(origin, step, k)
}

impl Model {
    /// Builds the model; `p` must be valid.
    pub fn new(p: &PlantParams, start_time: f64) -> Self {
        let wind_mean = [p.wind_mean_x, p.wind_mean_y, p.wind_mean_z];
        let mean_speed = wind_mean.iter().map(|w| w * w).sum::<f64>().sqrt();
        Self {
            origin: start_time,
            step: p.solver_step,
            m: p.m,
            inv_m: 1.0 / p.m,
            g: p.g,
            l_ix: p.l / p.Ix,
            l_iy: p.l / p.Iy,
            inv_iz: 1.0 / p.Iz,
            k_phi: (p.Iy - p.Iz) / p.Ix,
            k_theta: (p.Iz - p.Ix) / p.Iy,
            k_psi: (p.Ix - p.Iy) / p.Iz,
            payload_model: p.payload_model,
            paper_scale: if p.disturbance_as_force {
                1.0 / p.m
            } else {
                1.0
            },
            onset: p.disturbance_onset,
            white: (p.wind_model == WindModel::PaperWhiteNoise).then(|| {
                WhiteNoise::new(
                    p.seed,
                    p.wind_amplitude,
                    p.disturbance_onset,
                    p.wind_hold_period,
                )
            }),
            dryden: (p.wind_model == WindModel::Dryden).then(|| {
                Dryden::new(
                    p.seed,
                    p.turbulence_sigma,
                    p.turbulence_length,
                    p.turbulence_period,
                    mean_speed,
                )
            }),
            turbulence_period: p.turbulence_period,
            drag: matches!(p.wind_model, WindModel::Dryden | WindModel::Constant),
            wind_mean,
            k_lin: p.drag_linear,
            c_q: p.drag_quadratic,
            pendulum: p.payload_model == PayloadModel::Pendulum,
            m_p: p.payload_mass,
            inv_mp: 1.0 / p.payload_mass,
            cable_length: p.cable_length,
            cable_stiffness: p.cable_stiffness,
            cable_damping: p.cable_damping,
            payload_cq: p.payload_drag_coefficient,
            pushes: Pushes::new(
                p.seed,
                p.push_count,
                p.push_force,
                p.push_duration,
                p.disturbance_onset,
                p.push_window,
                start_time,
                p.solver_step,
            ),
            first_order: p.rotor_model == RotorModel::FirstOrder,
            inv_tau: 1.0 / p.motor_time_constant,
            inv_tau_down: 1.0 / p.motor_time_constant_falling(),
            frame: p.frame,
            k_yaw: p.rotor_yaw_coefficient,
            f_min: p.rotor_thrust_min,
            f_max: p.rotor_thrust_max,
            eta: p.rotor_efficiencies(),
            fault_rotor: (p.fault_rotor > 0).then(|| (p.fault_rotor - 1) as usize),
            fault_factor: p.fault_efficiency,
            fault_time: fault_grid_time(p.fault_onset, start_time, p.solver_step),
            accelerometer: Accelerometer::new(
                p.seed,
                if p.measurement_noise {
                    p.accel_noise_std
                } else {
                    0.0
                },
                [p.accel_bias_x, p.accel_bias_y, p.accel_bias_z],
                start_time,
                p.noise_period,
            ),
            noise: p.measurement_noise.then(|| {
                SensorNoise::new(
                    p.seed,
                    p.position_noise_std,
                    p.attitude_noise_std,
                    p.rate_noise_std,
                    start_time,
                    p.noise_period,
                )
            }),
            paper: RefCell::new(match p.payload_model {
                PayloadModel::PaperCase1 => Some(payload::PaperSignal::case1()),
                PayloadModel::PaperCase2 => Some(payload::PaperSignal::case2()),
                _ => None,
            }),
            // A NaN's bits: no time matches.
            paper_cache: Cell::new((u64::MAX, [0.0; 3])),
        }
    }

    /// The initial state. The payload hangs at rest relative to the quadrotor, straight below
    /// it at L + m_p·g/k (the static stretch), so the cable starts in equilibrium; the rotors
    /// start at the thrust that holds the vehicle (and payload) in hover (each motor at
    /// hover/4 divided by its rotor's efficiency at the start, within the limits), so the
    /// default all-zero initial state is an equilibrium with every model.
    pub fn initial_state(&self, p: &PlantParams) -> State {
        let mut y = [0.0; NX];
        y[..12].copy_from_slice(&[
            p.x0,
            p.y0,
            p.z0,
            p.vx0,
            p.vy0,
            p.vz0,
            p.phi0,
            p.theta0,
            p.psi0,
            p.phi_dot0,
            p.theta_dot0,
            p.psi_dot0,
        ]);
        if self.pendulum {
            let drop = self.cable_length + self.m_p * self.g / self.cable_stiffness;
            y[PX..PX + 6].copy_from_slice(&[p.x0, p.y0, p.z0 - drop, p.vx0, p.vy0, p.vz0]);
        } else {
            y[PX..PX + 6].copy_from_slice(&[p.x0, p.y0, p.z0, p.vx0, p.vy0, p.vz0]);
        }
        let carried = if self.pendulum {
            self.m + self.m_p
        } else {
            self.m
        };
        // Each motor at the thrust that makes its rotor give a quarter of the hover thrust at
        // its efficiency at the start (hover / 1 = hover exactly for the default).
        let hover = carried * self.g / 4.0;
        let eta = if self.first_order {
            self.efficiencies(self.origin)
        } else {
            [1.0; 4]
        };
        for i in 0..4 {
            let f = if eta[i] > 0.0 { hover / eta[i] } else { hover };
            y[F1 + i] = f.clamp(self.f_min, self.f_max);
        }
        y
    }

    /// The substep context at time `t` (s; the substep midpoint, or the output time):
    /// held inputs `u` and `d_ext`, and the current Dryden sample `turbulence` (m/s).
    pub fn context(&self, t: f64, u: &[f64; 4], d_ext: &[f64; 3], turbulence: &[f64; 3]) -> Ctx {
        let mut c = self.held_context(u, d_ext);
        self.update_context(&mut c, t, None, turbulence);
        c
    }

    /// The part of the context that depends on the held inputs `u` and `d_ext` only:
    /// computed once per communication step, completed per substep by
    /// [`Model::update_context`].
    #[inline]
    pub fn held_context(&self, u: &[f64; 4], d_ext: &[f64; 3]) -> Ctx {
        let mut c = Ctx {
            u_req: *u,
            u_terms: [
                self.l_ix * u[1],
                self.l_iy * u[2],
                self.inv_iz * u[3],
                u[0] * self.inv_m,
            ],
            d_ext: *d_ext,
            ..Ctx::default()
        };
        if self.first_order {
            c.f_cmd = rotors::commands(u, self.frame, self.k_yaw, self.f_min, self.f_max);
        }
        c
    }

    /// Sets the time-dependent part of `c` (from [`Model::held_context`]) for the substep
    /// whose midpoint is `t` (s), with the current Dryden sample `turbulence` (m/s).
    /// `k`, when given, is the substep's grid index, i.e. [`grid::floor_index`] of `t` (a
    /// whole substep's midpoint), so the push lookup needs no grid arithmetic.
    #[inline]
    pub fn update_context(&self, c: &mut Ctx, t: f64, k: Option<i64>, turbulence: &[f64; 3]) {
        c.paper_on = matches!(
            self.payload_model,
            PayloadModel::PaperCase1 | PayloadModel::PaperCase2
        ) && grid::reached(t, self.onset);
        c.a_body = c.d_ext;
        if let Some(w) = &self.white {
            let s = w.at(t);
            for (a, s) in c.a_body.iter_mut().zip(s) {
                *a += self.paper_scale * s;
            }
        }
        let push = match k {
            Some(k) => self.pushes.force(k),
            None => self.pushes.force_at(t, self.origin, self.step),
        };
        if self.pendulum {
            c.f_payload = push;
        } else {
            for (a, f) in c.a_body.iter_mut().zip(push) {
                *a += f * self.inv_m;
            }
        }
        if self.drag {
            c.wind = std::array::from_fn(|a| self.wind_mean[a] + turbulence[a]);
        }
        if self.first_order {
            c.eta = self.efficiencies(t);
        }
    }

    /// Whether the states of the blocks that [`Model::rk4`] does not integrate (the payload's
    /// without the pendulum, the rotors' with ideal rotors) are finite in `y`.
    #[inline]
    pub fn idle_states_finite(&self, y: &State) -> bool {
        (self.pendulum || y[PX..F1].iter().all(|v| v.is_finite()))
            && (self.first_order || y[F1..].iter().all(|v| v.is_finite()))
    }

    /// The rotor efficiencies at time `t` (s; a substep midpoint or an output time): η1..η4,
    /// with the failing rotor's multiplied by the fault factor from the fault's grid time on.
    /// Midpoints never fall on the grid, so a substep is either wholly before or wholly after
    /// the switch.
    #[inline]
    pub fn efficiencies(&self, t: f64) -> [f64; 4] {
        let mut eta = self.eta;
        if let Some(i) = self.fault_rotor {
            if t >= self.fault_time {
                eta[i] *= self.fault_factor;
            }
        }
        eta
    }

    /// The paper payload signal as applied at absolute time `t`, m/s² (before the gate).
    #[inline]
    pub fn paper_signal(&self, t: f64) -> [f64; 3] {
        let (key, cached) = self.paper_cache.get();
        if key == t.to_bits() {
            return cached;
        }
        let s = match self.paper.borrow_mut().as_mut() {
            Some(sig) => sig.at(t),
            None => return [0.0; 3],
        };
        let s = s.map(|v| v * self.paper_scale);
        self.paper_cache.set((t.to_bits(), s));
        s
    }

    /// [`Model::paper_signal`] at two times (a stage's midpoint and end), together.
    #[inline]
    pub fn paper_signal2(&self, t1: f64, t2: f64) -> ([f64; 3], [f64; 3]) {
        let (s1, s2) = match self.paper.borrow_mut().as_mut() {
            Some(sig) => sig.at2(t1, t2),
            None => return ([0.0; 3], [0.0; 3]),
        };
        let (s1, s2) = (
            s1.map(|v| v * self.paper_scale),
            s2.map(|v| v * self.paper_scale),
        );
        self.paper_cache.set((t2.to_bits(), s2));
        (s1, s2)
    }

    /// The explicitly time-dependent disturbance acceleration at time `t` (s), m/s²: the
    /// paper payload signal when it is on. Separate from [`Model::derivative`] because RK4's
    /// two midpoint stages share their time, so it is evaluated three times per substep,
    /// not four.
    #[inline]
    pub fn timed(&self, c: &Ctx, t: f64) -> [f64; 3] {
        if c.paper_on {
            self.paper_signal(t)
        } else {
            [0.0; 3]
        }
    }

    /// dy/dt for state `y`, with the substep context `c` and the time-dependent disturbance
    /// `timed` = [`Model::timed`] at the stage time. The derivatives of the switched-off
    /// models' states are zero.
    #[inline]
    pub fn derivative(&self, c: &Ctx, timed: &[f64; 3], y: &State, dy: &mut State) -> Aux {
        self.derivative_with(c, timed, &Trig::of(y), y, dy)
    }

    /// [`Model::derivative`] with the sines and cosines of `y`'s angles given.
    fn derivative_with(
        &self,
        c: &Ctx,
        timed: &[f64; 3],
        trig: &Trig,
        y: &State,
        dy: &mut State,
    ) -> Aux {
        let on = Blocks {
            pendulum: self.pendulum,
            first_order: self.first_order,
            drag: self.drag,
        };
        self.eval(on, true, c, &c.base(timed), trig, y, dy)
    }

    /// [`Model::derivative`] with the model switches `on` passed in, so that RK4 calls it
    /// with constants ([`Model::rk4`]) and the switched-off models' code, branches and states
    /// vanish from the compiled substep. `on` must be the model's own switches. With
    /// `zero_off = false` the entries of `dy` of switched-off models' states are left as they
    /// are (RK4's stage arrays start at zero and it integrates only the switched-on blocks).
    /// `trig` holds the sines and cosines of `y`'s Euler angles; `base` is the disturbance
    /// acceleration constant over the stage, [`Ctx::base`] of the stage time's
    /// [`Model::timed`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn eval(
        &self,
        on: Blocks,
        zero_off: bool,
        c: &Ctx,
        base: &[f64; 3],
        trig: &Trig,
        y: &State,
        dy: &mut State,
    ) -> Aux {
        let [(sphi, cphi), (sth, cth), (spsi, cpsi)] = trig.0;

        // Efficiency 1 is exact in IEEE arithmetic (1·x = x), so the default changes no bit.
        let f = if on.first_order {
            [
                c.eta[0] * y[F1],
                c.eta[1] * y[F1 + 1],
                c.eta[2] * y[F1 + 2],
                c.eta[3] * y[F1 + 3],
            ]
        } else {
            [0.0; 4]
        };
        let (u, ut) = if on.first_order {
            let u = rotors::mix(&f, self.frame, self.k_yaw);
            let ut = [
                self.l_ix * u[1],
                self.l_iy * u[2],
                self.inv_iz * u[3],
                u[0] * self.inv_m,
            ];
            (u, ut)
        } else {
            (c.u_req, c.u_terms)
        };

        // Eq. (1), rotational part.
        let (p, q, r) = (y[PHI_DOT], y[THETA_DOT], y[PSI_DOT]);
        dy[PHI] = p;
        dy[THETA] = q;
        dy[PSI] = r;
        dy[PHI_DOT] = q * r * self.k_phi + ut[0];
        dy[THETA_DOT] = p * r * self.k_theta + ut[1];
        dy[PSI_DOT] = p * q * self.k_psi + ut[2];

        // Disturbance acceleration d (everything beyond thrust and gravity).
        let v = [y[VX], y[VX + 1], y[VX + 2]];
        let mut d = *base;
        if on.drag {
            let f = wind::drag(&v, &c.wind, self.k_lin, self.c_q);
            for i in 0..3 {
                d[i] += f[i] * self.inv_m;
            }
        }
        let mut tension = 0.0;
        if on.pendulum {
            let qp = [y[X], y[X + 1], y[X + 2]];
            let pp = [y[PX], y[PX + 1], y[PX + 2]];
            let pv = [y[PVX], y[PVX + 1], y[PVX + 2]];
            let (t_c, f_q) = payload::cable(
                &qp,
                &v,
                &pp,
                &pv,
                self.cable_length,
                self.cable_stiffness,
                self.cable_damping,
            );
            tension = t_c;
            let mut f_p = [
                c.f_payload[0] - f_q[0],
                c.f_payload[1] - f_q[1],
                c.f_payload[2] - f_q[2],
            ];
            if on.drag {
                let fd = wind::drag(&pv, &c.wind, 0.0, self.payload_cq);
                for i in 0..3 {
                    f_p[i] += fd[i];
                }
            }
            for i in 0..3 {
                d[i] += f_q[i] * self.inv_m;
                dy[PX + i] = pv[i];
                dy[PVX + i] = f_p[i] * self.inv_mp;
            }
            dy[PVX + 2] -= self.g;
        } else if zero_off {
            dy[PX..PX + 6].fill(0.0);
        }

        // Eq. (1), translational part (erratum 1: −g outside the 1/m).
        let tm = ut[3];
        dy[X] = v[0];
        dy[X + 1] = v[1];
        dy[X + 2] = v[2];
        dy[VX] = (cphi * cpsi * sth + sphi * spsi) * tm + d[0];
        dy[VX + 1] = (cphi * sth * spsi - cpsi * sphi) * tm + d[1];
        dy[VX + 2] = cth * cphi * tm - self.g + d[2];

        if on.first_order {
            for i in 0..4 {
                dy[F1 + i] =
                    rotors::lag_rate(c.f_cmd[i], y[F1 + i], self.inv_tau, self.inv_tau_down);
            }
        } else if zero_off {
            dy[F1..F1 + 4].fill(0.0);
        }
        Aux { d, tension, u, f }
    }

    /// One classical RK4 substep of `y` from `ta` to `tb` (s) with context `c`.
    ///
    /// Compiled once per combination of the switches that change the state derivative's
    /// structure (pendulum, first-order rotors, drag), so each substep runs straight-line code
    /// for its own models. Only the switched-on blocks are integrated (the quadrotor's 12
    /// states always, the payload's 6 with the pendulum, the rotors' 4 with first-order
    /// rotors): the others have zero derivative, and RK4 would add exactly 0 to them.
    #[inline]
    pub fn rk4(&self, c: &Ctx, ta: f64, tb: f64, y: &mut State) {
        match (self.pendulum, self.first_order, self.drag) {
            (false, false, false) => self.rk4_for::<false, false, false>(c, ta, tb, y),
            (false, false, true) => self.rk4_for::<false, false, true>(c, ta, tb, y),
            (false, true, false) => self.rk4_for::<false, true, false>(c, ta, tb, y),
            (false, true, true) => self.rk4_for::<false, true, true>(c, ta, tb, y),
            (true, false, false) => self.rk4_for::<true, false, false>(c, ta, tb, y),
            (true, false, true) => self.rk4_for::<true, false, true>(c, ta, tb, y),
            (true, true, false) => self.rk4_for::<true, true, false>(c, ta, tb, y),
            (true, true, true) => self.rk4_for::<true, true, true>(c, ta, tb, y),
        }
    }

    /// [`Model::rk4`] for the switches `PENDULUM`, `FIRST_ORDER`, `DRAG` (the model's own).
    #[inline(always)]
    fn rk4_for<const PENDULUM: bool, const FIRST_ORDER: bool, const DRAG: bool>(
        &self,
        c: &Ctx,
        ta: f64,
        tb: f64,
        y: &mut State,
    ) {
        let on = Blocks {
            pendulum: PENDULUM,
            first_order: FIRST_ORDER,
            drag: DRAG,
        };
        let h = tb - ta;
        let hh = 0.5 * h;
        let tm = ta + hh;
        let mut k1 = [0.0; NX];
        let mut k2 = [0.0; NX];
        let mut k3 = [0.0; NX];
        let mut k4 = [0.0; NX];
        let mut yt = [0.0; NX];
        // The disturbance acceleration constant over each stage, once per stage time (the
        // two midpoint stages share theirs); the paper signal is the only time-dependent part.
        let (sa, sm, sb) = if c.paper_on {
            let sa = self.paper_signal(ta);
            let (sm, sb) = self.paper_signal2(tm, tb);
            (c.base(&sa), c.base(&sm), c.base(&sb))
        } else {
            let s = c.base(&[0.0; 3]);
            (s, s, s)
        };
        // The angles' sines and cosines once per substep from libm; the three later stages
        // turn them by their small increments (Trig::turned), so no stage waits on a libm
        // call for the one before it.
        let trig = Trig::of(y);
        self.eval(on, false, c, &sa, &trig, y, &mut k1);
        stage::<PENDULUM, FIRST_ORDER>(&mut yt, y, hh, &k1);
        self.eval(on, false, c, &sm, &trig.turned(&yt, hh, &k1), &yt, &mut k2);
        stage::<PENDULUM, FIRST_ORDER>(&mut yt, y, hh, &k2);
        self.eval(on, false, c, &sm, &trig.turned(&yt, hh, &k2), &yt, &mut k3);
        stage::<PENDULUM, FIRST_ORDER>(&mut yt, y, h, &k3);
        self.eval(on, false, c, &sb, &trig.turned(&yt, h, &k3), &yt, &mut k4);
        let h6 = h / 6.0;
        let mut update = |i: usize| y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        (0..PX).for_each(&mut update);
        if PENDULUM {
            (PX..F1).for_each(&mut update);
        }
        if FIRST_ORDER {
            (F1..NX).for_each(&mut update);
        }
    }
}

/// Below this |x| (2⁻²⁷), sin x rounds to x and cos x to 1: x³/6 is under a quarter of an ulp
/// of x and x²/2 under a quarter of an ulp of 1.
const TINY_ANGLE: f64 = 7.450_580_596_923_828e-9;

/// `x.sin_cos()`, with the tiny angles' correctly rounded (x, 1) taken without the libm call
/// (glibc's sincos returns exactly that below 2⁻²⁷ too, so the bits are the same; test). The
/// paper's scenarios never yaw: ψ stays exactly 0 there, and a third of the calls go.
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() < TINY_ANGLE {
        (x, 1.0)
    } else {
        libm::sincos(x)
    }
}

/// The sine and cosine of each Euler angle of a state: [(sin φ, cos φ), (sin θ, cos θ),
/// (sin ψ, cos ψ)].
#[derive(Clone, Copy)]
struct Trig([(f64, f64); 3]);

/// Above this |δ| (rad) [`Trig::turned`] calls libm instead of its series (2⁻⁵: the series'
/// first omitted terms, δ⁹/9! and δ¹⁰/10!, are below 10⁻¹⁹). An RK4 stage's increment is
/// h·ω: with the default 0.1 ms substep the series holds up to ω = 312 rad/s.
const SERIES_ANGLE: f64 = 0.031_25;

impl Trig {
    /// From libm, for the state `y`'s angles.
    #[inline(always)]
    fn of(y: &State) -> Trig {
        // ψ through the tiny-angle shortcut: the paper's scenarios never yaw (only ψ: the test
        // on φ and θ as well costs more in tilted flight than it saves).
        Trig([
            libm::sincos(y[PHI]),
            libm::sincos(y[THETA]),
            sin_cos(y[PSI]),
        ])
    }

    /// The sines and cosines of the stage state `yt` = y + a·k, whose angles are this state's
    /// turned by δ = a·k: sin(x + δ) = sin x + (sin x·(cos δ − 1) + cos x·sin δ) and
    /// cos(x + δ) = cos x + (cos x·(cos δ − 1) − sin x·sin δ), with sin δ and cos δ − 1 from
    /// their Taylor series (exact to below 10⁻¹⁹ relative for |δ| ≤ 2⁻⁵). They differ from
    /// libm's sin and cos of the rounded stage angle by a few units in the last place. An
    /// increment too large for the series takes libm's values of `yt`'s angle.
    #[inline(always)]
    fn turned(&self, yt: &State, a: f64, k: &State) -> Trig {
        let mut out = self.0;
        for (i, sc) in out.iter_mut().enumerate() {
            let d = a * k[PHI + i];
            let (s, c) = *sc;
            if d.abs() <= SERIES_ANGLE {
                let d2 = d * d;
                // sin δ = δ − δ³/3! + δ⁵/5! − δ⁷/7!, cos δ − 1 = −δ²/2! + δ⁴/4! − δ⁶/6! + δ⁸/8!
                // (Horner in δ², reciprocal coefficients: no division on the stage's path).
                let sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0))));
                let cd1 =
                    -d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0 - d2 * (1.0 / 40320.0))));
                *sc = (s + (s * cd1 + c * sd), c + (c * cd1 - s * sd));
            } else {
                *sc = libm::sincos(yt[PHI + i]);
            }
        }
        Trig(out)
    }
}

/// Which models with states or per-stage terms are on: the switches [`Model::rk4`]
/// compiles a substep for.
#[derive(Clone, Copy)]
struct Blocks {
    pendulum: bool,
    first_order: bool,
    drag: bool,
}

/// `out = y + a·k` on the switched-on blocks' states.
#[inline(always)]
fn stage<const PENDULUM: bool, const FIRST_ORDER: bool>(
    out: &mut State,
    y: &State,
    a: f64,
    k: &State,
) {
    for i in 0..PX {
        out[i] = y[i] + a * k[i];
    }
    if PENDULUM {
        for i in PX..F1 {
            out[i] = y[i] + a * k[i];
        }
    }
    if FIRST_ORDER {
        for i in F1..NX {
            out[i] = y[i] + a * k[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(p: &PlantParams) -> Model {
        p.validate().unwrap();
        Model::new(p, 0.0)
    }

    #[test]
    fn hover_is_an_equilibrium_of_eq_1() {
        let p = PlantParams::default();
        let m = model(&p);
        let y = m.initial_state(&p);
        let c = m.context(0.0, &[p.m * p.g, 0.0, 0.0, 0.0], &[0.0; 3], &[0.0; 3]);
        let mut dy = [1.0; NX];
        let aux = m.derivative(&c, &m.timed(&c, 0.0), &y, &mut dy);
        for (i, v) in dy.iter().enumerate() {
            assert!(v.abs() < 1e-14, "{} derivative {v}", STATE_NAMES[i]);
        }
        assert_eq!(aux.d, [0.0; 3]);
    }

    #[test]
    fn thrust_direction_and_gyroscopic_terms_are_eq_1() {
        let p = PlantParams::default();
        let m = model(&p);
        let mut y = [0.0; NX];
        let (phi, theta, psi) = (0.1, -0.2, 0.7);
        let (pd, qd, rd) = (0.3, -0.5, 1.1);
        y[PHI] = phi;
        y[THETA] = theta;
        y[PSI] = psi;
        y[PHI_DOT] = pd;
        y[THETA_DOT] = qd;
        y[PSI_DOT] = rd;
        let u = [10.0, 0.1, -0.2, 0.03];
        let c = m.context(0.0, &u, &[0.5, -0.25, 0.125], &[0.0; 3]);
        let mut dy = [0.0; NX];
        m.derivative(&c, &m.timed(&c, 0.0), &y, &mut dy);
        let (s, co) = (libm::sin, libm::cos);
        let ax = ((co(phi) * co(psi) * s(theta) + s(phi) * s(psi)) * u[0]) / p.m + 0.5;
        let ay = ((co(phi) * s(theta) * s(psi) - co(psi) * s(phi)) * u[0]) / p.m - 0.25;
        let az = (co(theta) * co(phi) * u[0]) / p.m - p.g + 0.125;
        let pdd = qd * rd * (p.Iy - p.Iz) / p.Ix + p.l / p.Ix * u[1];
        let qdd = pd * rd * (p.Iz - p.Ix) / p.Iy + p.l / p.Iy * u[2];
        let rdd = pd * qd * (p.Ix - p.Iy) / p.Iz + u[3] / p.Iz;
        let want = [ax, ay, az, pdd, qdd, rdd];
        let got = [
            dy[VX],
            dy[VX + 1],
            dy[VX + 2],
            dy[PHI_DOT],
            dy[THETA_DOT],
            dy[PSI_DOT],
        ];
        for i in 0..6 {
            assert!(
                (want[i] - got[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                want[i],
                got[i]
            );
        }
        assert_eq!([dy[PHI], dy[THETA], dy[PSI]], [pd, qd, rd]);
    }

    /// The classical RK4 substep over all 22 states with [`Model::derivative`]: what
    /// [`Model::rk4`]'s per-combination compiled substeps must reproduce bit for bit.
    fn reference_rk4(m: &Model, c: &Ctx, ta: f64, tb: f64, y: &mut State) {
        let h = tb - ta;
        let hh = 0.5 * h;
        let tm = ta + hh;
        let (mut k1, mut k2, mut k3, mut k4, mut yt) =
            ([0.0; NX], [0.0; NX], [0.0; NX], [0.0; NX], [0.0; NX]);
        let trig = Trig::of(y);
        m.derivative_with(c, &m.timed(c, ta), &trig, y, &mut k1);
        for i in 0..NX {
            yt[i] = y[i] + hh * k1[i];
        }
        m.derivative_with(c, &m.timed(c, tm), &trig.turned(&yt, hh, &k1), &yt, &mut k2);
        for i in 0..NX {
            yt[i] = y[i] + hh * k2[i];
        }
        m.derivative_with(c, &m.timed(c, tm), &trig.turned(&yt, hh, &k2), &yt, &mut k3);
        for i in 0..NX {
            yt[i] = y[i] + h * k3[i];
        }
        m.derivative_with(c, &m.timed(c, tb), &trig.turned(&yt, h, &k3), &yt, &mut k4);
        let h6 = h / 6.0;
        for i in 0..NX {
            y[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// Every combination of the switches the substep is compiled for (pendulum, first-order
    /// rotors, drag), with the paper signals and pushes too: 200 substeps of `Model::rk4` from
    /// a tilted, spinning, moving state equal the reference RK4 (the full derivative at every
    /// stage, with the same stage trigonometry) bit for bit.
    #[test]
    fn compiled_substeps_are_the_reference_rk4() {
        for combo in 0..8 {
            let p = PlantParams {
                payload_model: if combo & 1 != 0 {
                    PayloadModel::Pendulum
                } else {
                    PayloadModel::PaperCase2
                },
                rotor_model: if combo & 2 != 0 {
                    RotorModel::FirstOrder
                } else {
                    RotorModel::Ideal
                },
                wind_model: if combo & 4 != 0 {
                    WindModel::Constant
                } else {
                    WindModel::PaperWhiteNoise
                },
                push_count: 5,
                push_window: 0.01,
                phi0: 0.3,
                theta0: -0.2,
                psi0: 1.3,
                phi_dot0: 0.5,
                theta_dot0: -0.7,
                psi_dot0: 0.9,
                vx0: 0.4,
                vy0: -0.3,
                vz0: 0.2,
                ..PlantParams::default()
            };
            let m = model(&p);
            let mut y = m.initial_state(&p);
            // Slightly off the payload's and rotors' equilibria, so every block moves.
            y[PX] += 0.01;
            y[PVX + 1] -= 0.05;
            y[F1 + 2] += 0.3;
            let mut r = y;
            let u = [12.5, 0.05, -0.04, 0.01];
            for k in 0..200 {
                let (ta, tb) = (k as f64 * p.solver_step, (k + 1) as f64 * p.solver_step);
                let c = m.context(
                    ta + 0.5 * (tb - ta),
                    &u,
                    &[0.1, -0.2, 0.3],
                    &[0.5, 0.0, -0.1],
                );
                m.rk4(&c, ta, tb, &mut y);
                reference_rk4(&m, &c, ta, tb, &mut r);
                for i in 0..NX {
                    assert_eq!(
                        y[i].to_bits(),
                        r[i].to_bits(),
                        "combination {combo}, substep {k}: {} = {} vs {}",
                        STATE_NAMES[i],
                        y[i],
                        r[i]
                    );
                }
            }
        }
    }

    /// The stage sines and cosines turned by the series are libm's of the stage angle to a few
    /// units in the last place; beyond the series' range they are libm's own.
    #[test]
    fn turned_stage_trigonometry_is_libm_s() {
        let mut y = [0.0; NX];
        let mut k = [0.0; NX];
        let mut yt = [0.0; NX];
        let mut worst = 0.0f64;
        for i in 0..20_000u32 {
            let x = -7.0 + 14.0 * f64::from(i) / 20_000.0;
            let rate = [0.0, 1e-3, 3.7, -150.0, 312.0, -600.0, 2e4][i as usize % 7];
            for a in [0.5e-4, 1e-4, 1e-3] {
                y[PHI..PHI + 3].copy_from_slice(&[x, 0.5 * x, -x]);
                k[PHI..PHI + 3].copy_from_slice(&[rate, -rate, 0.5 * rate]);
                for j in PHI..PHI + 3 {
                    yt[j] = y[j] + a * k[j];
                }
                let got = Trig::of(&y).turned(&yt, a, &k);
                for j in 0..3 {
                    let want = libm::sincos(yt[PHI + j]);
                    if (a * k[PHI + j]).abs() > SERIES_ANGLE {
                        assert_eq!(got.0[j], want, "x {x} rate {rate} a {a}");
                    } else {
                        worst = worst.max((got.0[j].0 - want.0).abs());
                        worst = worst.max((got.0[j].1 - want.1).abs());
                    }
                }
            }
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst difference {worst:e}");
    }

    /// The tiny-angle shortcut gives libm's own bits: ±0, subnormals, and up to the threshold.
    #[test]
    fn tiny_angles_are_libm_s_sin_cos() {
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        let mut xs = vec![0.0, f64::MIN_POSITIVE, 5e-324, 1e-300, 1e-20, 1e-12, 1e-9];
        xs.push(f64::from_bits(TINY_ANGLE.to_bits() - 1));
        xs.push(TINY_ANGLE);
        for i in 0..10_000u64 {
            xs.push(TINY_ANGLE * (i as f64 / 10_000.0));
            xs.push(f64::from_bits(
                0x3e3f_ffff_ffff_ffff - i * 0x0000_0100_0000_0000,
            ));
        }
        for x in xs {
            for v in [x, -x] {
                assert_eq!(bits(sin_cos(v)), bits(libm::sincos(v)), "sin_cos({v:e})");
            }
        }
    }

    #[test]
    fn rk4_is_exact_for_a_cubic() {
        // With constant angular acceleration φ is quadratic in t: RK4 reproduces it to
        // rounding in a single (large) step.
        let p = PlantParams::default();
        let m = model(&p);
        let mut y = [0.0; NX];
        y[PHI_DOT] = 0.2;
        let c = m.context(0.0, &[0.0, 0.01, 0.0, 0.0], &[0.0; 3], &[0.0; 3]);
        m.rk4(&c, 0.0, 0.05, &mut y);
        let a = p.l / p.Ix * 0.01;
        let want = 0.2 * 0.05 + 0.5 * a * 0.05 * 0.05;
        assert!((y[PHI] - want).abs() < 1e-16, "{} vs {want}", y[PHI]);
    }
}
