//! The controller's signals: its inputs ([`Measurement`], [`ExternalReference`]) and its
//! outputs ([`ControllerOutput`], with the [`hover_trim`](ControllerOutput::hover_trim) it
//! starts from).

use super::law::AxisReference;
use super::params::ControllerParams;
use super::trajectory::ReferencePoint;
use fmi2::variables::{Kind, Variable};

const OUT: Kind = Kind::DiscreteOutput;

fmi2::enumeration! {
    /// Where the actuator state the acceleration-increment laws (indi) need comes from.
    #[derive(Default)]
    ActuatorFeedback, "actuator_feedback", "ActuatorFeedback", "Where the rotors' present thrust comes from, for the laws that use the actuator state (indi)." {
        /// The controller's own first-order model of its commanded rotors (time constant
        /// `motor_time_constant`; INDI's standard actuator model): needs no input.
        #[default]
        Model = 1, "model", "The controller's first-order model of the rotors it commanded (time constant motor_time_constant): needs no input.";
        /// The sum of the rotor-thrust inputs `rotor_thrust_1..4` (ESC telemetry).
        Telemetry = 2, "telemetry", "The sum of the inputs rotor_thrust_1..4 (ESC telemetry, N).";
    }
}

const IN: Kind = Kind::Input;

fmi2::block! {
    /// Measured state (from the plant's sensors), world frame, z up.
    #[derive(Copy)]
    pub struct Measurement {
        /// Position, m.
        pub x: f64 = 53 => Variable::real(IN, 0.0, "m", "Measured position x, world frame (z up)."),
        pub y: f64 = 54 => Variable::real(IN, 0.0, "m", "Measured position y."),
        pub z: f64 = 55 => Variable::real(IN, 0.0, "m", "Measured position z."),
        /// Euler angles of eq. (1), rad.
        pub phi: f64 = 56 => Variable::real(IN, 0.0, "rad", "Measured roll angle."),
        pub theta: f64 = 57 => Variable::real(IN, 0.0, "rad", "Measured pitch angle."),
        pub psi: f64 = 58 => Variable::real(IN, 0.0, "rad", "Measured yaw angle."),
        /// Their time derivatives, rad/s.
        pub phi_dot: f64 = 59 => Variable::real(IN, 0.0, "rad/s", "Measured roll-angle rate."),
        pub theta_dot: f64 = 60 => Variable::real(IN, 0.0, "rad/s", "Measured pitch-angle rate."),
        pub psi_dot: f64 = 61 => Variable::real(IN, 0.0, "rad/s", "Measured yaw-angle rate."),
        /// Accelerometer: specific force in the body frame, m/s² (+g on body z at rest). Read
        /// only by the laws that use measured acceleration (indi); the plant's outputs of the
        /// same names.
        pub acc_x: f64 = 197 => Variable::real(IN, 0.0, "m/s2", "Accelerometer: specific force along body x (read by algorithm = indi only; the others ignore it)."),
        pub acc_y: f64 = 198 => Variable::real(IN, 0.0, "m/s2", "Accelerometer: specific force along body y (as acc_x)."),
        pub acc_z: f64 = 199 => Variable::real(IN, 0.0, "m/s2", "Accelerometer: specific force along body z, +g at rest and level (as acc_x)."),
        /// Rotor thrusts as the ESCs report them, N (rotor numbering of `frame`). Read only with
        /// `actuator_feedback = telemetry`.
        pub rotor_thrust_1: f64 = 200 => Variable::real(IN, 0.0, "N", "Thrust of rotor 1 as ESC telemetry reports it (read only with actuator_feedback = telemetry, by the laws that use the actuator state: indi)."),
        pub rotor_thrust_2: f64 = 201 => Variable::real(IN, 0.0, "N", "Thrust of rotor 2 (as rotor_thrust_1)."),
        pub rotor_thrust_3: f64 = 202 => Variable::real(IN, 0.0, "N", "Thrust of rotor 3 (as rotor_thrust_1)."),
        pub rotor_thrust_4: f64 = 203 => Variable::real(IN, 0.0, "N", "Thrust of rotor 4 (as rotor_thrust_1)."),
    }
}

fmi2::block! {
    /// The reference inputs, world frame (z up), used only with
    /// [`Trajectory::External`](super::trajectory::Trajectory::External). With
    /// `reference_filter = third_order` (the default) only the positions and the yaw are read:
    /// velocity and acceleration come from the [tracking loop](super::reference_filter); with
    /// `reference_filter = none` every input is used as given (an unconnected one is 0).
    #[derive(Copy)]
    pub struct ExternalReference {
        /// Desired position, m.
        pub x_ref: f64 = 62 => Variable::real(IN, 0.0, "m", "Reference position x, world frame (z up); used with trajectory = external (ignored, and logged once, otherwise)."),
        pub y_ref: f64 = 63 => Variable::real(IN, 0.0, "m", "Reference position y (as x_ref)."),
        pub z_ref: f64 = 64 => Variable::real(IN, 0.0, "m", "Reference position z, up (as x_ref)."),
        /// Desired velocity, m/s.
        pub vx_ref: f64 = 65 => Variable::real(IN, 0.0, "m/s", "Reference velocity x: used with trajectory = external and reference_filter = none; ignored (and logged once) with third_order, which derives it from x_ref."),
        pub vy_ref: f64 = 66 => Variable::real(IN, 0.0, "m/s", "Reference velocity y (as vx_ref)."),
        pub vz_ref: f64 = 67 => Variable::real(IN, 0.0, "m/s", "Reference velocity z (as vx_ref)."),
        /// Desired acceleration (feed-forward), m/s².
        pub ax_ref: f64 = 68 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration x (feed-forward): used with trajectory = external and reference_filter = none; ignored (and logged once) with third_order, which derives it from x_ref."),
        pub ay_ref: f64 = 69 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration y (as ax_ref)."),
        pub az_ref: f64 = 70 => Variable::real(IN, 0.0, "m/s2", "Reference acceleration z (as ax_ref)."),
        /// Desired yaw, rad.
        pub psi_ref: f64 = 71 => Variable::real(IN, 0.0, "rad", "Reference yaw angle; used with trajectory = external (never filtered: the attitude command filter smooths it)."),
    }
}

impl ExternalReference {
    /// The names of the inputs, in [`ExternalReference::values`] order.
    pub const NAMES: [&'static str; 10] = [
        "x_ref", "y_ref", "z_ref", "vx_ref", "vy_ref", "vz_ref", "ax_ref", "ay_ref", "az_ref",
        "psi_ref",
    ];

    /// Every input, in [`ExternalReference::NAMES`] order.
    pub fn values(&self) -> [f64; 10] {
        [
            self.x_ref,
            self.y_ref,
            self.z_ref,
            self.vx_ref,
            self.vy_ref,
            self.vz_ref,
            self.ax_ref,
            self.ay_ref,
            self.az_ref,
            self.psi_ref,
        ]
    }

    /// The inputs as given, as a reference point.
    pub fn point(&self) -> ReferencePoint {
        let ax = |pos, vel, acc| AxisReference { pos, vel, acc };
        ReferencePoint {
            axes: [
                ax(self.x_ref, self.vx_ref, self.ax_ref),
                ax(self.y_ref, self.vy_ref, self.ay_ref),
                ax(self.z_ref, self.vz_ref, self.az_ref),
            ],
            psi: self.psi_ref,
        }
    }
}

fmi2::block! {
    /// Everything the controller outputs after a sample.
    #[derive(Copy)]
    pub struct ControllerOutput {
        /// Total thrust, N.
        pub u1: f64 = 72 => Variable::real(OUT, 0.0, "N", "Total thrust."),
        /// Roll input of eq. (1), N (a force, errata item 12).
        pub u2: f64 = 73 => Variable::real(OUT, 0.0, "N", "Roll input (a force entering as l/Ix u2, erratum 12)."),
        /// Pitch input of eq. (1), N.
        pub u3: f64 = 74 => Variable::real(OUT, 0.0, "N", "Pitch input (a force entering as l/Iy u3)."),
        /// Yaw torque of eq. (1), N·m.
        pub u4: f64 = 75 => Variable::real(OUT, 0.0, "N.m", "Yaw torque."),
        /// Desired roll, pitch, yaw as tracked by the attitude loop (command-filter outputs), rad.
        pub phi_d: f64 = 76 => Variable::real(OUT, 0.0, "rad", "Desired roll angle (command-filtered)."),
        pub theta_d: f64 = 77 => Variable::real(OUT, 0.0, "rad", "Desired pitch angle (command-filtered)."),
        pub psi_d: f64 = 78 => Variable::real(OUT, 0.0, "rad", "Desired yaw angle (command-filtered)."),
        /// Estimated position (the laws' observers at this sample), m.
        pub x_hat: f64 = 79 => Variable::real(OUT, 0.0, "m", "Estimated position x (ESO Z1, or the law's observer)."),
        pub y_hat: f64 = 80 => Variable::real(OUT, 0.0, "m", "Estimated position y."),
        pub z_hat: f64 = 81 => Variable::real(OUT, 0.0, "m", "Estimated position z."),
        /// Estimated velocity, m/s.
        pub vx_hat: f64 = 82 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity x (ESO Z2)."),
        pub vy_hat: f64 = 83 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity y."),
        pub vz_hat: f64 = 84 => Variable::real(OUT, 0.0, "m/s", "Estimated velocity z."),
        /// Estimated lumped disturbance acceleration, gravity excluded, m/s².
        pub d_hat_x: f64 = 85 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance x (ESO Z3), comparable with the plant's d_x."),
        pub d_hat_y: f64 = 86 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance y."),
        pub d_hat_z: f64 = 87 => Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance z, gravity excluded (Z3 + g)."),
        /// Input-gain estimates Ĝ, 1/kg.
        pub g_hat_x: f64 = 88 => Variable::real(OUT, 0.0, "1/kg", "Network estimate G-hat of the input gain, x (eq. 19)."),
        pub g_hat_y: f64 = 89 => Variable::real(OUT, 0.0, "1/kg", "G-hat, y."),
        pub g_hat_z: f64 = 90 => Variable::real(OUT, 0.0, "1/kg", "G-hat, z."),
        /// Norm of the adaptive network weights Ŵ of the three axes together, 1/kg (eso_rbf;
        /// 0 for the other laws).
        pub weight_norm: f64 = 91 => Variable::real(OUT, 0.0, "1/kg", "Norm of the RBF network weights of the three axes together (eso_rbf; 0 for the other laws)."),
        /// Tracking error reference − measured, m.
        pub e_x: f64 = 92 => Variable::real(OUT, 0.0, "m", "Tracking error x_d - x."),
        pub e_y: f64 = 93 => Variable::real(OUT, 0.0, "m", "Tracking error y_d - y."),
        pub e_z: f64 = 94 => Variable::real(OUT, 0.0, "m", "Tracking error z_d - z."),
        /// The reference position used in this sample, m.
        pub x_ref_used: f64 = 95 as "x_d" => Variable::real(OUT, 0.0, "m", "Reference position x in use."),
        pub y_ref_used: f64 = 96 as "y_d" => Variable::real(OUT, 0.0, "m", "Reference position y in use."),
        pub z_ref_used: f64 = 97 as "z_d" => Variable::real(OUT, 0.0, "m", "Reference position z in use."),
        /// Norm of the adaptive switching gains ρ̂ of the three axes together, m/s² (adfoc; 0
        /// for the other laws).
        pub switching_gain_norm: f64 = 184 => Variable::real(OUT, 0.0, "m/s2", "Norm of the adaptive switching gains rho-hat of the three axes together (adfoc; 0 for the other laws)."),
        /// The commanded acceleration of the position law, m/s², world frame (z up), gravity
        /// excluded: `u1·b3(φ_d, θ_d, ψ_d)/m − g·e_z` with the allocation's thrust and
        /// unfiltered desired angles, i.e. after the tilt and thrust limits (0 at hover). A
        /// point-mass plant `ẍ = a_cmd (+ its disturbances)` flies it.
        pub a_cmd_x: f64 = 181 => Variable::real(OUT, 0.0, "m/s2", "Commanded acceleration x of the position law, world frame: u1*b3(phi_d, theta_d, psi_d)/m - g*e_z with the allocation's thrust and unfiltered desired angles (after the tilt and thrust limits), gravity excluded (0 at hover); drives a point-mass plant x'' = a_cmd."),
        pub a_cmd_y: f64 = 182 => Variable::real(OUT, 0.0, "m/s2", "Commanded acceleration y (as a_cmd_x)."),
        pub a_cmd_z: f64 = 183 => Variable::real(OUT, 0.0, "m/s2", "Commanded acceleration z, up, gravity excluded (as a_cmd_x: 0 at hover)."),
    }
}

impl ControllerOutput {
    /// The hover trim: `u1 = m·g`, everything else 0, the gains at `1/m`.
    pub fn hover_trim(p: &ControllerParams) -> ControllerOutput {
        let g = 1.0 / p.mass;
        ControllerOutput {
            u1: p.mass * p.gravity,
            g_hat_x: g,
            g_hat_y: g,
            g_hat_z: g,
            ..Default::default()
        }
    }
}
