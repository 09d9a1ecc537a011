//! Plant parameters, their defaults and their validation.
//!
//! The defaults are *exactly the paper's model*: eq. (1) with the Table 1 values, corrected by
//! errata 1 (gravity outside the 1/m), no disturbance, ideal actuators, perfect sensors.
//! Everything beyond the paper is switched on by an enumeration or Boolean parameter.
//!
//! Frames and units: world frame, z up, SI units throughout (m, s, kg, N, rad).

use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

fmi2::enumeration! {
    /// The payload disturbance `d_q` of eq. (1).
    PayloadModel, "payload_model", "PayloadModel", "The payload disturbance d_q of eq. (1)." {
        /// No payload: the paper's undisturbed model (default).
        None = 1, "none", "No payload disturbance";
        /// The paper's Case 1 signals (section "Numerical results"), from `disturbance_onset`.
        PaperCase1 = 2, "paper_case1", "Paper Case 1: d_q1 = -1.6 sin(0.1t) + 0.8 sin(0.44t), d_q2 = 1.5 sin(0.4t) + 1.5 cos(0.7t), d_q3 = cos(0.7t)";
        /// The paper's Case 2 signals, from `disturbance_onset`.
        PaperCase2 = 3, "paper_case2", "Paper Case 2: d_q1 = -1.5 sin(0.2t) + 0.7 cos(0.6t), d_q2 = 2 sin(t), d_q3 = 2 cos(0.3t)";
        /// A point mass on an elastic, tension-only cable (the experiment's 200 g bottle).
        Pendulum = 4, "pendulum", "Point-mass payload on a tension-only spring-damper cable";
    }
}

fmi2::enumeration! {
    /// The wind disturbance `d_w` of eq. (1).
    WindModel, "wind_model", "WindModel", "The wind disturbance d_w of eq. (1)." {
        /// No wind, no aerodynamic drag (default; the paper's model).
        None = 1, "none", "No wind";
        /// The paper's wind: per-axis uniform white noise of peak `wind_amplitude`, held over
        /// `wind_hold_period`, from `disturbance_onset`.
        PaperWhiteNoise = 2, "paper_white_noise", "Paper wind: uniform white noise with peak wind_amplitude, held over wind_hold_period";
        /// Mean wind plus MIL-F-8785C Dryden turbulence, acting through aerodynamic drag.
        Dryden = 3, "dryden", "Mean wind plus Dryden turbulence, acting through aerodynamic drag";
        /// Mean wind only, acting through aerodynamic drag.
        Constant = 4, "constant", "Constant mean wind, acting through aerodynamic drag";
    }
}

fmi2::enumeration! {
    /// The actuator model between requested and achieved u1..u4.
    RotorModel, "rotor_model", "RotorModel", "The actuator model between requested and achieved u1..u4." {
        /// Achieved = requested (default; the paper's model).
        Ideal = 1, "ideal", "Achieved thrusts equal the requested ones";
        /// Four rotors (plus configuration) with a first-order lag and thrust limits.
        FirstOrder = 2, "first_order", "Four rotors with first-order lag motor_time_constant and limits [rotor_thrust_min, rotor_thrust_max]";
    }
}

fmi2::enumeration! {
    /// Where the four rotors sit (body frame: x forward, y left, z up), which fixes the map
    /// between rotor thrusts and u1..u4 (`rotors.rs`). Both frames keep the spin pattern:
    /// rotors 1 and 3 give +z reaction torque, 2 and 4 −z.
    Frame, "frame", "Frame", "Rotor layout: which rotor thrusts make u2 (roll) and u3 (pitch)." {
        /// Rotor 1 on +x, 2 on −y, 3 on −x, 4 on +y, each at arm length l (default; the
        /// layout of eq. (1)'s l/Ix·u2 and l/Iy·u3).
        Plus = 1, "plus", "Plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y, at distance l";
        /// The plus layout turned by −45° about z: rotor 1 front-right (+x, −y), 2 rear-right
        /// (−x, −y), 3 rear-left (−x, +y), 4 front-left (+x, +y), each at l/√2 from both
        /// body axes.
        X = 2, "x", "X: rotor 1 front-right (+x,-y), 2 rear-right (-x,-y), 3 rear-left (-x,+y), 4 front-left (+x,+y), at l/sqrt(2) from both axes";
    }
}

fmi2::block! {
/// Every parameter of the plant. `Default` is the paper's undisturbed model.
///
/// Field names are the FMU's parameter names; each field is declared once, with its FMU
/// variable (value reference, start value = the default, unit, range, description).
#[allow(non_snake_case)] // Ix, Iy, Iz are the paper's (Table 1) and the FMU's names.
pub struct PlantParams {
    // ---- Table 1 -------------------------------------------------------------------------
    /// Quadrotor mass m, kg (Table 1: 1.2).
    pub m: f64 = 0 => Variable::real(P, 1.2, "kg", "Quadrotor mass (Table 1).").min(1e-6),
    /// Gravitational acceleration g, m/s², acting along −z (Table 1: 9.8).
    pub g: f64 = 1 => Variable::real(P, 9.8, "m/s2", "Gravitational acceleration, along -z (Table 1).").min(0.0),
    /// Arm length l, m: centre of mass to rotor axis (Table 1: 0.16).
    pub l: f64 = 2 => Variable::real(P, 0.16, "m", "Arm length: centre of mass to rotor axis (Table 1).").min(1e-6),
    /// Roll moment of inertia Ix, kg·m² (Table 1: 1.7e-2).
    pub Ix: f64 = 3 => Variable::real(P, 1.7e-2, "kg.m2", "Roll moment of inertia (Table 1).").min(1e-9),
    /// Pitch moment of inertia Iy, kg·m² (Table 1: 1.7e-2).
    pub Iy: f64 = 4 => Variable::real(P, 1.7e-2, "kg.m2", "Pitch moment of inertia (Table 1).").min(1e-9),
    /// Yaw moment of inertia Iz, kg·m² (Table 1: 2.8e-2).
    pub Iz: f64 = 5 => Variable::real(P, 2.8e-2, "kg.m2", "Yaw moment of inertia (Table 1).").min(1e-9),

    // ---- Initial state (world frame, z up) -------------------------------------------------
    /// Initial position x, m (0: the paper's "initial states [0, 0, 0]").
    pub x0: f64 = 6 => Variable::real(P, 0.0, "m", "Initial position x, world frame (z up)."),
    /// Initial position y, m (0).
    pub y0: f64 = 7 => Variable::real(P, 0.0, "m", "Initial position y."),
    /// Initial position z, m (0).
    pub z0: f64 = 8 => Variable::real(P, 0.0, "m", "Initial position z."),
    /// Initial velocity ẋ, m/s (0).
    pub vx0: f64 = 9 => Variable::real(P, 0.0, "m/s", "Initial velocity x."),
    /// Initial velocity ẏ, m/s (0).
    pub vy0: f64 = 10 => Variable::real(P, 0.0, "m/s", "Initial velocity y."),
    /// Initial velocity ż, m/s (0).
    pub vz0: f64 = 11 => Variable::real(P, 0.0, "m/s", "Initial velocity z."),
    /// Initial roll angle φ, rad (0); |φ0| < π/2.
    pub phi0: f64 = 12 => Variable::real(P, 0.0, "rad", "Initial roll angle, |phi0| < pi/2."),
    /// Initial pitch angle θ, rad (0); |θ0| < π/2.
    pub theta0: f64 = 13 => Variable::real(P, 0.0, "rad", "Initial pitch angle, |theta0| < pi/2."),
    /// Initial yaw angle ψ, rad (0).
    pub psi0: f64 = 14 => Variable::real(P, 0.0, "rad", "Initial yaw angle."),
    /// Initial roll-angle rate φ̇, rad/s (0). Eq. (1) integrates Euler-angle rates directly.
    pub phi_dot0: f64 = 15 => Variable::real(P, 0.0, "rad/s", "Initial roll-angle rate (eq. 1 integrates Euler-angle rates)."),
    /// Initial pitch-angle rate θ̇, rad/s (0).
    pub theta_dot0: f64 = 16 => Variable::real(P, 0.0, "rad/s", "Initial pitch-angle rate."),
    /// Initial yaw-angle rate ψ̇, rad/s (0).
    pub psi_dot0: f64 = 17 => Variable::real(P, 0.0, "rad/s", "Initial yaw-angle rate."),

    // ---- Integrator ----------------------------------------------------------------------
    /// Internal fixed RK4 step, s (default 1e-4).
    ///
    /// Why 1e-4 s: the fastest dynamics are the closed-loop attitude motion (bandwidth
    /// ~20 rad/s) and, with the pendulum on, the axial cable spring (~150 rad/s at the default
    /// stiffness). ωh ≤ 0.015 keeps RK4's local error ((ωh)⁵/120 ≈ 6e-12 per step, ~1e-10
    /// globally) far below anything a controller can see, and a 1 ms communication step is
    /// exactly 10 substeps. Substeps sit on the absolute grid `start_time + k·solver_step`.
    /// At least 1e-6 s: a step costs one RK4 substep per solver_step, and below 1e-6 s the
    /// rounding of t + h dominates RK4's error anyway (the fuzzer found 1.1e-7 s
    /// making a 0.5 ms step 4500 substeps).
    pub solver_step: f64 = 18 => Variable::real(P, 1e-4, "s", "Internal fixed RK4 step on the absolute grid start + k*solver_step (1e-4 s: omega*h <= 0.015 for the attitude loop and the cable mode; a 1 ms step is 10 substeps; at least 1e-6 s).").min(1e-6).max(0.1),

    // ---- Disturbances: common ------------------------------------------------------------------
    /// Erratum 2: `false` (default) treats the paper's built-in disturbance signals
    /// (paper_case1/2 payload, paper_white_noise wind) as accelerations in m/s², added to
    /// ẍ, ÿ, z̈ as the paper's text states their unit. `true` reads them as forces in N
    /// divided by m, as eq. (1) writes. The `d_ext` inputs are always accelerations.
    pub disturbance_as_force: bool = 0 => Variable::boolean(P, false, "Erratum 2: false (default) reads the paper's disturbance signals as accelerations (m/s2, the unit the paper gives); true reads them as forces divided by m, as eq. 1 writes."),
    /// Start time of the paper's disturbances (paper wind, paper payload) and of the payload
    /// pushes, s (default 0; the paper uses 20 s in Case 1 and 25 s in Case 2). The physical
    /// models (pendulum, dryden, constant) act from the start: the bottle hangs and the fans
    /// blow before take-off in the paper's experiment.
    pub disturbance_onset: f64 = 19 => Variable::real(P, 0.0, "s", "Start of the paper's disturbance signals and of the payload pushes (paper: 20 s in Case 1, 25 s in Case 2)."),
    /// Seed of every random process (default 1). Each process and axis uses its own stream.
    pub seed: i32 = 0 => Variable::integer(P, 1, "Seed of every random process (each process and axis has its own stream)."),

    // ---- Payload ------------------------------------------------------------------------------
    /// Payload disturbance model (default none).
    pub payload_model: PayloadModel = 2 => Variable::enumeration_of::<PayloadModel>(P, 1, "Payload disturbance model."),
    /// Pendulum payload mass m_p, kg (default 0.2: the experiment's 200 g water bottle).
    pub payload_mass: f64 = 20 => Variable::real(P, 0.2, "kg", "Pendulum payload mass (the experiment's 200 g bottle).").min(1e-6),
    /// Unstretched cable length L, m (default 0.5), from the quadrotor's centre of mass.
    pub cable_length: f64 = 21 => Variable::real(P, 0.5, "m", "Unstretched cable length from the quadrotor's centre of mass.").min(1e-3),
    /// Axial cable stiffness k, N/m (default 4000).
    ///
    /// Stiff enough that the static stretch m_p·g/k = 0.49 mm is negligible next to L, soft
    /// enough that the axial mode ω = √(k(1/m_p + 1/m)) = 153 rad/s keeps ω·solver_step =
    /// 0.015 at the default step.
    pub cable_stiffness: f64 = 22 => Variable::real(P, 4000.0, "N/m", "Axial cable stiffness (tension only).").min(1e-3),
    /// Axial cable damping c, N·s/m (default 1.0: damping ratio ≈ 2 % of the axial mode,
    /// a lightly damped string; it does not damp the swing).
    pub cable_damping: f64 = 23 => Variable::real(P, 1.0, "N.s/m", "Axial cable damping (about 2 % of the axial mode).").min(0.0),
    /// Quadratic drag coefficient of the payload ½ρC_dA, N·s²/m² (default 0.008: a bottle
    /// of ≈0.014 m² frontal area, C_d ≈ 1). Acts only with the dryden and constant winds.
    pub payload_drag_coefficient: f64 = 24 => Variable::real(P, 0.008, "N.s2/m2", "Quadratic drag coefficient of the payload, with the dryden and constant winds.").min(0.0),
    /// Number of random horizontal pushes (default 0), the experiment's "manually adjusts the
    /// payload": applied to the payload with the pendulum, else to the quadrotor body.
    pub push_count: i32 = 1 => Variable::integer(P, 0, "Number of random pushes on the payload (the experiment's manual adjustments).").min(0.0).max(10000.0),
    /// Force of each push, N (default 1.0).
    pub push_force: f64 = 25 => Variable::real(P, 1.0, "N", "Force of each random horizontal push.").min(0.0),
    /// Duration of each push, s (default 0.2).
    pub push_duration: f64 = 26 => Variable::real(P, 0.2, "s", "Duration of each push.").min(0.0),
    /// Push start times are uniform in [disturbance_onset, disturbance_onset + push_window], s
    /// (default 30).
    pub push_window: f64 = 27 => Variable::real(P, 30.0, "s", "Pushes start uniformly in [disturbance_onset, disturbance_onset + push_window].").min(0.0),

    // ---- Wind -----------------------------------------------------------------------------------
    /// Wind disturbance model (default none).
    pub wind_model: WindModel = 3 => Variable::enumeration_of::<WindModel>(P, 1, "Wind disturbance model."),
    /// Peak value of the paper's white-noise wind, m/s² (default 5: "white noise with a peak
    /// value of 5").
    pub wind_amplitude: f64 = 28 => Variable::real(P, 5.0, "m/s2", "Peak of the paper's white-noise wind (uniform in +-amplitude), an acceleration; with disturbance_as_force = true the paper's signals are read as forces, and this is then a force in N divided by m. The applied wind is the output wind_acc_x/y/z (m/s2).").min(0.0),
    /// Sample-and-hold period of the paper's white-noise wind, s (default 0.1: the default
    /// sample time of Simulink's Band-Limited White Noise block, which the paper's
    /// MATLAB/Simulink study most likely used; the paper does not state it, erratum 11).
    pub wind_hold_period: f64 = 29 => Variable::real(P, 0.1, "s", "Hold period of the paper's white-noise wind (0.1 s: Simulink's Band-Limited White Noise default sample time; the paper does not say).").min(1e-6),
    /// Mean wind velocity, world x, m/s (default 4: the experiment's anemometer reading; the
    /// direction is arbitrary). Used by the dryden and constant models.
    pub wind_mean_x: f64 = 30 => Variable::real(P, 4.0, "m/s", "Mean wind velocity x (the experiment's 4 m/s fan), for dryden and constant."),
    /// Mean wind velocity, world y, m/s (default 0).
    pub wind_mean_y: f64 = 31 => Variable::real(P, 0.0, "m/s", "Mean wind velocity y."),
    /// Mean wind velocity, world z, m/s (default 0).
    pub wind_mean_z: f64 = 32 => Variable::real(P, 0.0, "m/s", "Mean wind velocity z."),
    /// Dryden turbulence intensity σ, m/s, per axis (default 0.4 ≈ 10 % of a 4 m/s fan).
    pub turbulence_sigma: f64 = 33 => Variable::real(P, 0.4, "m/s", "Dryden turbulence intensity per axis.").min(0.0),
    /// Dryden turbulence scale length L, m (default 1.0: MIL-F-8785C's vertical scale L_w = h
    /// at the experiment's 1 m altitude, and the order of an industrial fan's diameter;
    /// correlation time L/V = 0.25 s at 4 m/s).
    pub turbulence_length: f64 = 34 => Variable::real(P, 1.0, "m", "Dryden scale length (correlation time L/V).").min(1e-6),
    /// Sample period of the Dryden process, s (default 1e-3), on the absolute grid from
    /// start_time; the sample is held between grid points.
    pub turbulence_period: f64 = 35 => Variable::real(P, 1e-3, "s", "Sample period of the Dryden process on the absolute grid.").min(1e-7),
    /// Linear aerodynamic drag coefficient k_lin, N·s/m (default 0.25: rotor blade-flapping
    /// and induced drag, proportional to airspeed; identified values for 1–1.5 kg quadrotors
    /// are 0.2–0.4 N·s/m). Acts with the dryden and constant winds.
    pub drag_linear: f64 = 36 => Variable::real(P, 0.25, "N.s/m", "Linear aerodynamic drag coefficient.").min(0.0),
    /// Quadratic aerodynamic drag coefficient c_q = ½ρC_dA, N·s²/m² (default 0.03: ρ = 1.2
    /// kg/m³, C_d ≈ 1, frame area A ≈ 0.05 m²). At 4 m/s the total drag is 1.5 N = 1.2 m/s².
    pub drag_quadratic: f64 = 37 => Variable::real(P, 0.03, "N.s2/m2", "Quadratic aerodynamic drag coefficient 0.5*rho*Cd*A.").min(0.0),

    // ---- Rotors -----------------------------------------------------------------------------------
    /// Actuator model (default ideal).
    pub rotor_model: RotorModel = 4 => Variable::enumeration_of::<RotorModel>(P, 1, "Actuator model."),
    /// Rotor layout (default plus): the map between the rotor thrusts f1..f4 and u1..u4 of
    /// the first-order rotors, and the rotors of the outputs rotor_thrust_1..4 and
    /// rotors_at_limit with either rotor model (`rotors.rs`, docs/plant.md "Frames").
    pub frame: Frame = 6 => Variable::enumeration_of::<Frame>(P, 1, "Rotor layout (plus: rotor 1 on +x, 2 on -y, 3 on -x, 4 on +y; x: the plus layout turned by -45 deg about z, rotor 1 front-right, 2 rear-right, 3 rear-left, 4 front-left). Maps rotor thrusts to u1..u4 for first_order rotors, and names the rotors of rotor_thrust_1..4 and rotors_at_limit."),
    /// Yaw reaction-torque coefficient k_yaw, m: u4 = k_yaw(f1 − f2 + f3 − f4) (default 0.016,
    /// a typical drag-to-thrust ratio of a 10" propeller).
    pub rotor_yaw_coefficient: f64 = 38 => Variable::real(P, 0.016, "m", "Yaw reaction-torque coefficient: u4 = k(f1 - f2 + f3 - f4).").min(0.0),
    /// Motor/rotor first-order time constant τ, s (default 0.02), while the rotor's thrust
    /// rises (f_cmd ≥ f), and also while it falls when `motor_time_constant_down` is 0.
    pub motor_time_constant: f64 = 39 => Variable::real(P, 0.02, "s", "First-order rotor time constant while the thrust rises (f_cmd >= f); also while it falls when motor_time_constant_down is 0.").min(1e-6),
    /// First-order time constant τ_down while the rotor's thrust falls (f_cmd < f), s
    /// (default 0: the same as `motor_time_constant`). A propeller spins up under motor torque
    /// but slows down only by its aerodynamic drag (without active braking), so τ_down > τ_up
    /// on most vehicles (the Gazebo/RotorS rotor model: 0.0125 s up, 0.025 s down).
    pub motor_time_constant_down: f64 = 103 => Variable::real(P, 0.0, "s", "First-order rotor time constant while the thrust falls (f_cmd < f); 0 (default): the same as motor_time_constant.").min(0.0),
    /// Minimum thrust of one rotor, N (default 0: rotors do not reverse).
    pub rotor_thrust_min: f64 = 40 => Variable::real(P, 0.0, "N", "Minimum thrust of one rotor."),
    /// Maximum thrust of one rotor, N (default 8: 4 × 8 N = 2.7 × the hover thrust of 11.76 N).
    pub rotor_thrust_max: f64 = 41 => Variable::real(P, 8.0, "N", "Maximum thrust of one rotor."),

    // ---- Sensors ------------------------------------------------------------------------------------
    /// Adds Gaussian noise to the measured position, attitude and rate outputs (default false).
    pub measurement_noise: bool = 1 => Variable::boolean(P, false, "Adds seeded Gaussian noise to the measured position, attitude and rate outputs."),
    /// Position noise standard deviation, m (default 0.002: motion capture).
    pub position_noise_std: f64 = 42 => Variable::real(P, 0.002, "m", "Position measurement noise standard deviation.").min(0.0),
    /// Attitude noise standard deviation, rad (default 0.002).
    pub attitude_noise_std: f64 = 43 => Variable::real(P, 0.002, "rad", "Attitude measurement noise standard deviation.").min(0.0),
    /// Rate noise standard deviation, rad/s (default 0.01: a MEMS gyro at 1 kHz).
    pub rate_noise_std: f64 = 44 => Variable::real(P, 0.01, "rad/s", "Rate measurement noise standard deviation.").min(0.0),
    /// Noise sample period, s (default 1e-3), on the absolute grid from start_time.
    pub noise_period: f64 = 45 => Variable::real(P, 1e-3, "s", "Measurement noise sample period on the absolute grid.").min(1e-7),
    /// Accelerometer noise standard deviation per body axis, m/s² (default 0.03: a MEMS
    /// accelerometer's 150 µg/√Hz over a 500 Hz bandwidth); acts with `measurement_noise`.
    pub accel_noise_std: f64 = 107 => Variable::real(P, 0.03, "m/s2", "Accelerometer noise standard deviation per body axis (with measurement_noise; sampled every noise_period).").min(0.0),
    /// Accelerometer bias, body x, m/s² (default 0); always added.
    pub accel_bias_x: f64 = 108 => Variable::real(P, 0.0, "m/s2", "Accelerometer bias along body x, added to acc_x (with or without measurement_noise)."),
    /// Accelerometer bias, body y, m/s².
    pub accel_bias_y: f64 = 109 => Variable::real(P, 0.0, "m/s2", "Accelerometer bias along body y (as accel_bias_x)."),
    /// Accelerometer bias, body z, m/s².
    pub accel_bias_z: f64 = 110 => Variable::real(P, 0.0, "m/s2", "Accelerometer bias along body z (as accel_bias_x)."),

    // ---- Rotor efficiency and fault (first-order rotors only) ------------------------------------
    /// Thrust efficiency η1 of rotor 1 (plus frame: on +x; x frame: front-right),
    /// dimensionless (default 1). The thrust rotor 1
    /// produces is η1 times its motor's lagged thrust: a worn or chipped propeller, a weak
    /// motor or ESC. The limits [rotor_thrust_min, rotor_thrust_max] bound the motor's
    /// command, so at η1 = 0.7 rotor 1 gives at most 0.7 rotor_thrust_max. Acts only with
    /// rotor_model = first_order: ideal rotors achieve the request exactly, whatever η says.
    /// At exactly 1 the multiplication is exact, so the default changes no bit.
    pub rotor_efficiency_1: f64 = 82 => Variable::real(P, 1.0, DIMENSIONLESS, "Thrust efficiency of rotor 1 (plus: +x; x: front-right): its thrust is this times its motor's lagged thrust (limits bound the motor command). first_order rotors only; ignored by ideal rotors.").min(0.0).max(MAX_ROTOR_EFFICIENCY),
    /// Thrust efficiency η2 of rotor 2 (plus: on −y; x: rear-right), as rotor_efficiency_1.
    pub rotor_efficiency_2: f64 = 83 => Variable::real(P, 1.0, DIMENSIONLESS, "Thrust efficiency of rotor 2 (plus: -y; x: rear-right), as rotor_efficiency_1.").min(0.0).max(MAX_ROTOR_EFFICIENCY),
    /// Thrust efficiency η3 of rotor 3 (plus: on −x; x: rear-left), as rotor_efficiency_1.
    pub rotor_efficiency_3: f64 = 84 => Variable::real(P, 1.0, DIMENSIONLESS, "Thrust efficiency of rotor 3 (plus: -x; x: rear-left), as rotor_efficiency_1.").min(0.0).max(MAX_ROTOR_EFFICIENCY),
    /// Thrust efficiency η4 of rotor 4 (plus: on +y; x: front-left), as rotor_efficiency_1.
    pub rotor_efficiency_4: f64 = 85 => Variable::real(P, 1.0, DIMENSIONLESS, "Thrust efficiency of rotor 4 (plus: +y; x: front-left), as rotor_efficiency_1.").min(0.0).max(MAX_ROTOR_EFFICIENCY),
    /// The rotor that fails (0 = none, default; 1..4). From `fault_onset` on, its efficiency
    /// is multiplied by `fault_efficiency`. first_order rotors only.
    pub fault_rotor: i32 = 5 => Variable::integer(P, 0, "Rotor that fails: 0 = none (default), 1..4. From fault_onset on its efficiency is multiplied by fault_efficiency. first_order rotors only.").min(0.0).max(4.0),
    /// Factor on the failing rotor's efficiency after the onset, dimensionless (default 0.7:
    /// a rotor that loses 30 % of its thrust, e.g. a damaged propeller).
    pub fault_efficiency: f64 = 86 => Variable::real(P, 0.7, DIMENSIONLESS, "Factor on the failing rotor's efficiency from fault_onset on (0.7: 30 % thrust loss).").min(0.0).max(1.0),
    /// Time of the rotor fault, s (default 0). The fault switches at the first solver grid
    /// point start_time + k·solver_step at or after it (within the grid tolerance), so it
    /// does not depend on how the importer splits time; it acts from there to the end.
    pub fault_onset: f64 = 87 => Variable::real(P, 0.0, "s", "Time of the rotor fault: it switches at the first solver grid point at or after this time."),
}
}

/// Largest accepted `push_count`: the push table is built once at construction.
pub const MAX_PUSH_COUNT: i32 = 100_000;

/// Largest accepted rotor efficiency (a propeller 50 % better than nominal).
pub const MAX_ROTOR_EFFICIENCY: f64 = 1.5;

/// Largest accepted `solver_step`, s.
pub const MAX_SOLVER_STEP: f64 = 0.1;

fn check(ok: bool, name: &str, value: f64, why: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("Parameter {name} = {value} is invalid: {why}."))
    }
}

fn positive(name: &str, v: f64, what: &str) -> Result<(), String> {
    check(
        v.is_finite() && v > 0.0,
        name,
        v,
        &format!("{what} must be positive and finite"),
    )
}

fn non_negative(name: &str, v: f64, what: &str) -> Result<(), String> {
    check(
        v.is_finite() && v >= 0.0,
        name,
        v,
        &format!("{what} must be zero or positive and finite"),
    )
}

fn finite(name: &str, v: f64, what: &str) -> Result<(), String> {
    check(v.is_finite(), name, v, &format!("{what} must be finite"))
}

impl PlantParams {
    /// The four rotor efficiencies η1..η4 (before any fault).
    pub fn rotor_efficiencies(&self) -> [f64; 4] {
        [
            self.rotor_efficiency_1,
            self.rotor_efficiency_2,
            self.rotor_efficiency_3,
            self.rotor_efficiency_4,
        ]
    }

    /// The time constant of a rotor whose thrust falls, s: `motor_time_constant_down`, or
    /// `motor_time_constant` when that is 0.
    pub fn motor_time_constant_falling(&self) -> f64 {
        if self.motor_time_constant_down > 0.0 {
            self.motor_time_constant_down
        } else {
            self.motor_time_constant
        }
    }

    /// Checks every parameter, including those of models that are switched off (a value is
    /// either meaningful or not, whatever the switches say), and the step-size limits that
    /// keep RK4 stable and accurate for the stiff parts that are switched on.
    pub fn validate(&self) -> Result<(), String> {
        positive("m", self.m, "the mass")?;
        non_negative("g", self.g, "the gravitational acceleration")?;
        positive("l", self.l, "the arm length")?;
        positive("Ix", self.Ix, "the roll moment of inertia")?;
        positive("Iy", self.Iy, "the pitch moment of inertia")?;
        positive("Iz", self.Iz, "the yaw moment of inertia")?;

        for (name, v) in [
            ("x0", self.x0),
            ("y0", self.y0),
            ("z0", self.z0),
            ("vx0", self.vx0),
            ("vy0", self.vy0),
            ("vz0", self.vz0),
            ("psi0", self.psi0),
            ("phi_dot0", self.phi_dot0),
            ("theta_dot0", self.theta_dot0),
            ("psi_dot0", self.psi_dot0),
        ] {
            finite(name, v, "an initial state")?;
        }
        let half_pi = std::f64::consts::FRAC_PI_2;
        check(
            self.phi0.is_finite() && self.phi0.abs() < half_pi,
            "phi0",
            self.phi0,
            "the initial roll angle must satisfy |phi0| < pi/2, the validity range of eq. (1)'s Euler angles",
        )?;
        check(
            self.theta0.is_finite() && self.theta0.abs() < half_pi,
            "theta0",
            self.theta0,
            "the initial pitch angle must satisfy |theta0| < pi/2, the validity range of eq. (1)'s Euler angles",
        )?;

        check(
            self.solver_step.is_finite()
                && self.solver_step > 0.0
                && self.solver_step <= MAX_SOLVER_STEP,
            "solver_step",
            self.solver_step,
            &format!("the integrator step must be positive and at most {MAX_SOLVER_STEP} s"),
        )?;

        finite(
            "disturbance_onset",
            self.disturbance_onset,
            "the disturbance onset time",
        )?;

        positive("payload_mass", self.payload_mass, "the payload mass")?;
        positive("cable_length", self.cable_length, "the cable length")?;
        positive(
            "cable_stiffness",
            self.cable_stiffness,
            "the cable stiffness",
        )?;
        non_negative("cable_damping", self.cable_damping, "the cable damping")?;
        non_negative(
            "payload_drag_coefficient",
            self.payload_drag_coefficient,
            "the payload drag coefficient",
        )?;
        check(
            (0..=MAX_PUSH_COUNT).contains(&self.push_count),
            "push_count",
            self.push_count as f64,
            &format!("the number of pushes must be between 0 and {MAX_PUSH_COUNT}"),
        )?;
        finite("push_force", self.push_force, "the push force")?;
        positive("push_duration", self.push_duration, "the push duration")?;
        non_negative("push_window", self.push_window, "the push window")?;

        non_negative(
            "wind_amplitude",
            self.wind_amplitude,
            "the white-noise peak value",
        )?;
        positive(
            "wind_hold_period",
            self.wind_hold_period,
            "the white-noise hold period",
        )?;
        finite("wind_mean_x", self.wind_mean_x, "the mean wind")?;
        finite("wind_mean_y", self.wind_mean_y, "the mean wind")?;
        finite("wind_mean_z", self.wind_mean_z, "the mean wind")?;
        non_negative(
            "turbulence_sigma",
            self.turbulence_sigma,
            "the turbulence intensity",
        )?;
        positive(
            "turbulence_length",
            self.turbulence_length,
            "the turbulence scale length",
        )?;
        positive(
            "turbulence_period",
            self.turbulence_period,
            "the turbulence sample period",
        )?;
        non_negative(
            "drag_linear",
            self.drag_linear,
            "the linear drag coefficient",
        )?;
        non_negative(
            "drag_quadratic",
            self.drag_quadratic,
            "the quadratic drag coefficient",
        )?;

        positive(
            "rotor_yaw_coefficient",
            self.rotor_yaw_coefficient,
            "the yaw reaction-torque coefficient",
        )?;
        positive(
            "motor_time_constant",
            self.motor_time_constant,
            "the motor time constant",
        )?;
        non_negative(
            "motor_time_constant_down",
            self.motor_time_constant_down,
            "the motor time constant for falling thrust (0: motor_time_constant)",
        )?;
        finite(
            "rotor_thrust_min",
            self.rotor_thrust_min,
            "the minimum rotor thrust",
        )?;
        finite(
            "rotor_thrust_max",
            self.rotor_thrust_max,
            "the maximum rotor thrust",
        )?;
        check(
            self.rotor_thrust_min <= self.rotor_thrust_max,
            "rotor_thrust_min",
            self.rotor_thrust_min,
            &format!(
                "the minimum rotor thrust must not exceed rotor_thrust_max = {}",
                self.rotor_thrust_max
            ),
        )?;

        non_negative(
            "position_noise_std",
            self.position_noise_std,
            "the position noise standard deviation",
        )?;
        non_negative(
            "attitude_noise_std",
            self.attitude_noise_std,
            "the attitude noise standard deviation",
        )?;
        non_negative(
            "rate_noise_std",
            self.rate_noise_std,
            "the rate noise standard deviation",
        )?;
        positive("noise_period", self.noise_period, "the noise sample period")?;
        non_negative(
            "accel_noise_std",
            self.accel_noise_std,
            "the accelerometer noise standard deviation",
        )?;
        for (name, v) in [
            ("accel_bias_x", self.accel_bias_x),
            ("accel_bias_y", self.accel_bias_y),
            ("accel_bias_z", self.accel_bias_z),
        ] {
            finite(name, v, "the accelerometer bias")?;
        }

        for (name, v) in [
            ("rotor_efficiency_1", self.rotor_efficiency_1),
            ("rotor_efficiency_2", self.rotor_efficiency_2),
            ("rotor_efficiency_3", self.rotor_efficiency_3),
            ("rotor_efficiency_4", self.rotor_efficiency_4),
        ] {
            check(
                (0.0..=MAX_ROTOR_EFFICIENCY).contains(&v),
                name,
                v,
                &format!("a rotor's thrust efficiency must lie in [0, {MAX_ROTOR_EFFICIENCY}]"),
            )?;
        }
        check(
            (0..=4).contains(&self.fault_rotor),
            "fault_rotor",
            self.fault_rotor as f64,
            "the failing rotor must be 0 (none) or 1 to 4",
        )?;
        check(
            (0.0..=1.0).contains(&self.fault_efficiency),
            "fault_efficiency",
            self.fault_efficiency,
            "the factor on the failing rotor's efficiency must lie in [0, 1]",
        )?;
        finite("fault_onset", self.fault_onset, "the rotor fault time")?;

        // Step-size limits of the stiff parts that are switched on (RK4 is stable up to
        // ωh ≈ 2.8; ωh ≤ 1 keeps it accurate).
        if self.payload_model == PayloadModel::Pendulum {
            let omega = self.cable_axial_frequency();
            check(
                omega * self.solver_step <= 1.0,
                "solver_step",
                self.solver_step,
                &format!(
                    "with the pendulum payload the cable's axial mode (cable_stiffness = {} N/m) oscillates at {:.1} rad/s, so solver_step must be at most 1/omega = {:.3e} s for a stable and accurate RK4 integration",
                    self.cable_stiffness,
                    omega,
                    1.0 / omega
                ),
            )?;
        }
        if self.rotor_model == RotorModel::FirstOrder {
            check(
                self.solver_step <= self.motor_time_constant,
                "solver_step",
                self.solver_step,
                &format!(
                    "with the first-order rotor model solver_step must not exceed motor_time_constant = {} s",
                    self.motor_time_constant
                ),
            )?;
            check(
                self.solver_step <= self.motor_time_constant_falling(),
                "solver_step",
                self.solver_step,
                &format!(
                    "with the first-order rotor model solver_step must not exceed motor_time_constant_down = {} s",
                    self.motor_time_constant_down
                ),
            )?;
        }
        Ok(())
    }

    /// The axial angular frequency of the cable spring between the free quadrotor and the
    /// payload, rad/s: √(k (1/m_p + 1/m)).
    pub fn cable_axial_frequency(&self) -> f64 {
        (self.cable_stiffness * (1.0 / self.payload_mass + 1.0 / self.m)).sqrt()
    }
}
