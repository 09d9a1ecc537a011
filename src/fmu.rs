//! The controller as an FMI 2.0 co-simulation model: its variable table and the glue between
//! the layer's values and [`Controller`]. No control law here.
//!
//! Timing: the controller samples on its own grid t_k = start + k·sample_period. An
//! `fmi2DoStep` from t to t + h runs every sample with t ≤ t_k < t + h, each on the inputs held
//! during the step (the values set before the call), and leaves the outputs of the last sample
//! (zero-order hold). With h = sample_period each step runs exactly the sample at its start t,
//! so a master that sets y(t), steps the controller and passes u on to the plant closes the loop
//! with the delay of a sampled controller and no more. Before the first sample the outputs are
//! the hover trim (u1 = m·g).

use crate::control::algorithms::{build_laws, Algorithm, AlgorithmParams};
use crate::control::allocation::AllocationParams;
use crate::control::attitude::AttitudeParams;
use crate::control::controller::{
    Controller, ControllerOutput, ControllerParams, ExternalReference, Measurement,
};
use crate::control::eso_rbf::{Adaptation, EsoRbfParams};
use crate::control::ladrc::LadrcParams;
use crate::control::trajectory::Trajectory;
use crate::control::{adfoc::AdfocParams, mftsmc::MftsmcParams, smc::SmcParams};
use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{EnumType, Kind, Values, Variable};
use fmi2::{Context, DefaultExperiment, Model, ModelInfo};

const P: Kind = Kind::FixedParameter;
const IN: Kind = Kind::Input;
const OUT: Kind = Kind::DiscreteOutput;

pub static ALGORITHM: EnumType = EnumType {
    name: "Algorithm",
    description: "The position-control law.",
    items: &[
        (
            "eso_rbf",
            1,
            "The paper's ESO + adaptive RBF-network controller, eqs. (4)-(22).",
        ),
        (
            "ladrc",
            2,
            "Linear ADRC, Gao's bandwidth form: the same ESO with a fixed input gain.",
        ),
        (
            "smc",
            3,
            "Classical sliding mode with a boundary layer, no disturbance estimate.",
        ),
        (
            "mftsmc",
            4,
            "Model-free nonsingular terminal sliding mode with a time-delay estimate.",
        ),
        (
            "adfoc",
            5,
            "Adaptive fractional-order sliding mode with backstepping (Gruenwald-Letnikov).",
        ),
    ],
};
pub static TRAJECTORY: EnumType = EnumType {
    name: "Trajectory",
    description: "The reference the controller follows.",
    items: &[
        ("external", 1, "The reference inputs x_ref ... psi_ref."),
        (
            "case1",
            2,
            "Paper Case 1, eq. (35): x = 5 sin(t/3), y = -5 sin(t/3) cos(t/3), z = 0.7 t.",
        ),
        (
            "case2",
            3,
            "Paper Case 2 helix: x = 5 sin(t/3), y = 5 cos(t/3), z = 0.8 t.",
        ),
        ("hover", 4, "The flight experiment: hover at [0, 0, 1] m."),
    ],
};
pub static ADAPTATION: EnumType = EnumType {
    name: "Adaptation",
    description: "Discretisation of the weight update (22).",
    items: &[
        ("explicit", 1, "The paper's: control with the current weights, then a forward-Euler update (a ~30 Hz limit cycle in z at gamma = 1000)."),
        ("semi_implicit", 2, "Update the weights first, then control with the new weights."),
    ],
};

fmi2::fmi2_variables! {
    reals {
        sample_period: Variable::real(P, 1e-3, "s", "Controller sample period.").min(1e-6).max(1.0),
        m: Variable::real(P, 1.2, "kg", "Nominal mass (Table 1): the nominal gain 1/m of every law and the hover trim.").min(1e-06),
        g: Variable::real(P, 9.8, "m/s2", "Nominal gravitational acceleration (Table 1).").min(0.0),
        l: Variable::real(P, 0.16, "m", "Nominal arm length (Table 1), for the attitude loop.").min(1e-09),
        Ix: Variable::real(P, 1.7e-2, "kg.m2", "Nominal roll inertia (Table 1).").min(1e-09),
        Iy: Variable::real(P, 1.7e-2, "kg.m2", "Nominal pitch inertia (Table 1).").min(1e-09),
        Iz: Variable::real(P, 2.8e-2, "kg.m2", "Nominal yaw inertia (Table 1).").min(1e-09),
        max_tilt: Variable::real(P, 0.61, "rad", "Tilt limit of the commanded thrust vector (35 degrees).").min(0.0).max(1.5),
        u1_min: Variable::real(P, 0.0, "N", "Minimum total thrust.").min(0.0),
        u1_max: Variable::real(P, 30.0, "N", "Maximum total thrust (about 2.5 m g).").min(0.0),
        fz_min: Variable::real(P, 1.0, "N", "Minimum vertical thrust component kept by the tilt limit.").min(0.0),
        att_omega: Variable::real(P, 20.0, "rad/s", "Attitude-loop bandwidth: kp = omega^2, kd = 2 zeta omega.").min(0.0).max(10000.0),
        att_zeta: Variable::real(P, 1.0, "", "Attitude-loop damping ratio (1: critical).").min(0.0).max(10.0),
        u2_max: Variable::real(P, 1e3, "N", "Limit on |u2| (1000 N: effectively none).").min(0.0),
        u3_max: Variable::real(P, 1e3, "N", "Limit on |u3| (1000 N: effectively none).").min(0.0),
        u4_max: Variable::real(P, 1e3, "N.m", "Limit on |u4| (1000 N m: effectively none).").min(0.0),
        cmd_filter_omega: Variable::real(P, 40.0, "rad/s", "Natural frequency of the attitude command filters (desired rates come from them).").min(0.0).max(10000.0),
        cmd_filter_zeta: Variable::real(P, 1.0, "", "Damping ratio of the attitude command filters.").min(0.0).max(10.0),
        omega_o: Variable::real(P, 20.0, "rad/s", "eso_rbf: ESO bandwidth; beta = 3w, 3w^2, w^3 (20: the paper's 60, 1200, 8000).").min(0.0).max(10000.0),
        kp: Variable::real(P, 5.0, "1/s2", "eso_rbf: position gain kp of eq. (21).").min(0.0).max(10000.0),
        kd: Variable::real(P, 8.0, "1/s", "eso_rbf: velocity gain kd of eq. (21).").min(0.0).max(10000.0),
        gamma: Variable::real(P, 1000.0, "", "eso_rbf: adaptation gain of eq. (22) (0 freezes the weights).").min(0.0).max(1000000000.0),
        rbf_center_span: Variable::real(P, 1.0, "", "eso_rbf: RBF centres evenly on [-span, span], the same on both inputs (1: the paper's c = -1, -0.5, 0, 0.5, 1).").min(0.0).max(1000.0),
        rbf_width: Variable::real(P, 3.0, "", "eso_rbf: Gaussian width b of eq. (20).").min(0.0).max(1000.0),
        g_hat_min: Variable::real(P, 0.5 / 1.2, "1/kg", "eso_rbf: lower bound of the projection of G-hat (0.5/m).").min(0.0),
        g_hat_max: Variable::real(P, 2.0 / 1.2, "1/kg", "eso_rbf: upper bound of the projection of G-hat (2/m).").min(0.0),
        weight_norm_max: Variable::real(P, 100.0, "1/kg", "eso_rbf: cap on the norm of the network weights.").min(0.0),
        ladrc_omega_o: Variable::real(P, 20.0, "rad/s", "ladrc: ESO bandwidth.").min(0.0).max(10000.0),
        ladrc_omega_c: Variable::real(P, 2.236_067_977_499_79, "rad/s", "ladrc: controller bandwidth (sqrt(5): the same kp = 5 as the paper's law).").min(0.0).max(10000.0),
        ladrc_kp: Variable::real(P, 5.0, "1/s2", "ladrc: position gain with ladrc_use_paper_gains.").min(0.0).max(10000.0),
        ladrc_kd: Variable::real(P, 8.0, "1/s", "ladrc: velocity gain with ladrc_use_paper_gains.").min(0.0).max(10000.0),
        smc_lambda: Variable::real(P, 2.5, "1/s", "smc: sliding-surface slope.").min(0.0).max(10000.0),
        smc_k: Variable::real(P, 3.0, "1/s", "smc: linear reaching gain.").min(0.0).max(10000.0),
        smc_eta: Variable::real(P, 8.0, "m/s2", "smc: switching gain (above the largest expected disturbance).").min(0.0).max(10000.0),
        smc_phi: Variable::real(P, 1.0, "m/s", "smc: boundary-layer thickness.").min(0.0).max(10000.0),
        smc_observer_omega: Variable::real(P, 40.0, "rad/s", "smc: bandwidth of the velocity observer.").min(0.0).max(10000.0),
        mftsmc_alpha_ratio: Variable::real(P, 1.0, "", "mftsmc: alpha of the ultra-local model as a multiple of 1/m.").min(0.0).max(1000.0),
        mftsmc_filter_omega: Variable::real(P, 30.0, "rad/s", "mftsmc: low-pass cut-off of the time-delay estimate of F.").min(0.0).max(10000.0),
        mftsmc_beta: Variable::real(P, 1.5, "", "mftsmc: terminal-surface gain beta.").min(0.0).max(10000.0),
        mftsmc_p: Variable::real(P, 5.0, "", "mftsmc: exponent numerator p (1 < p/q < 2).").min(0.0).max(1000.0),
        mftsmc_q: Variable::real(P, 3.0, "", "mftsmc: exponent denominator q.").min(0.0).max(1000.0),
        mftsmc_k: Variable::real(P, 5.0, "m/s2", "mftsmc: reaching gain.").min(0.0).max(10000.0),
        mftsmc_phi: Variable::real(P, 0.1, "m", "mftsmc: boundary layer on s.").min(0.0).max(10000.0),
        mftsmc_observer_omega: Variable::real(P, 40.0, "rad/s", "mftsmc: bandwidth of the velocity observer.").min(0.0).max(10000.0),
        adfoc_c1: Variable::real(P, 2.0, "1/s", "adfoc: backstepping gain on e1.").min(0.0).max(10000.0),
        adfoc_c2: Variable::real(P, 3.0, "1/s", "adfoc: backstepping gain on e2.").min(0.0).max(10000.0),
        adfoc_lambda: Variable::real(P, 1.0, "", "adfoc: weight of the fractional integral in the surface.").min(0.0).max(1000.0),
        adfoc_order: Variable::real(P, 0.8, "", "adfoc: fractional order a in (0, 1); the surface uses D^(a-1).").min(0.0).max(1.0),
        adfoc_gamma: Variable::real(P, 5.0, "", "adfoc: adaptation rate of the switching gain.").min(0.0).max(1000000.0),
        adfoc_sigma: Variable::real(P, 0.05, "s", "adfoc: sigma-modification of the adaptive gain.").min(0.0).max(1000.0),
        adfoc_epsilon: Variable::real(P, 0.2, "m/s", "adfoc: width of the smooth switching function tanh(s/epsilon).").min(0.0).max(1000.0),
        adfoc_rho0: Variable::real(P, 0.0, "m/s2", "adfoc: initial switching gain.").min(0.0).max(10000.0),
        adfoc_observer_omega: Variable::real(P, 40.0, "rad/s", "adfoc: bandwidth of the velocity observer.").min(0.0).max(10000.0),
        x: Variable::real(IN, 0.0, "m", "Measured position x, world frame (z up)."),
        y: Variable::real(IN, 0.0, "m", "Measured position y."),
        z: Variable::real(IN, 0.0, "m", "Measured position z."),
        phi: Variable::real(IN, 0.0, "rad", "Measured roll angle."),
        theta: Variable::real(IN, 0.0, "rad", "Measured pitch angle."),
        psi: Variable::real(IN, 0.0, "rad", "Measured yaw angle."),
        phi_dot: Variable::real(IN, 0.0, "rad/s", "Measured roll-angle rate."),
        theta_dot: Variable::real(IN, 0.0, "rad/s", "Measured pitch-angle rate."),
        psi_dot: Variable::real(IN, 0.0, "rad/s", "Measured yaw-angle rate."),
        x_ref: Variable::real(IN, 0.0, "m", "Reference position x (trajectory = external)."),
        y_ref: Variable::real(IN, 0.0, "m", "Reference position y."),
        z_ref: Variable::real(IN, 0.0, "m", "Reference position z."),
        vx_ref: Variable::real(IN, 0.0, "m/s", "Reference velocity x."),
        vy_ref: Variable::real(IN, 0.0, "m/s", "Reference velocity y."),
        vz_ref: Variable::real(IN, 0.0, "m/s", "Reference velocity z."),
        ax_ref: Variable::real(IN, 0.0, "m/s2", "Reference acceleration x (feed-forward)."),
        ay_ref: Variable::real(IN, 0.0, "m/s2", "Reference acceleration y."),
        az_ref: Variable::real(IN, 0.0, "m/s2", "Reference acceleration z."),
        psi_ref: Variable::real(IN, 0.0, "rad", "Reference yaw angle."),
        u1: Variable::real(OUT, 0.0, "N", "Total thrust."),
        u2: Variable::real(OUT, 0.0, "N", "Roll input (a force entering as l/Ix u2, erratum 12)."),
        u3: Variable::real(OUT, 0.0, "N", "Pitch input (a force entering as l/Iy u3)."),
        u4: Variable::real(OUT, 0.0, "N.m", "Yaw torque."),
        phi_d: Variable::real(OUT, 0.0, "rad", "Desired roll angle (command-filtered)."),
        theta_d: Variable::real(OUT, 0.0, "rad", "Desired pitch angle (command-filtered)."),
        psi_d: Variable::real(OUT, 0.0, "rad", "Desired yaw angle (command-filtered)."),
        x_hat: Variable::real(OUT, 0.0, "m", "Estimated position x (ESO Z1, or the law's observer)."),
        y_hat: Variable::real(OUT, 0.0, "m", "Estimated position y."),
        z_hat: Variable::real(OUT, 0.0, "m", "Estimated position z."),
        vx_hat: Variable::real(OUT, 0.0, "m/s", "Estimated velocity x (ESO Z2)."),
        vy_hat: Variable::real(OUT, 0.0, "m/s", "Estimated velocity y."),
        vz_hat: Variable::real(OUT, 0.0, "m/s", "Estimated velocity z."),
        d_hat_x: Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance x (ESO Z3), comparable with the plant's d_x."),
        d_hat_y: Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance y."),
        d_hat_z: Variable::real(OUT, 0.0, "m/s2", "Estimated lumped disturbance z, gravity excluded (Z3 + g)."),
        g_hat_x: Variable::real(OUT, 0.0, "1/kg", "Network estimate G-hat of the input gain, x (eq. 19)."),
        g_hat_y: Variable::real(OUT, 0.0, "1/kg", "G-hat, y."),
        g_hat_z: Variable::real(OUT, 0.0, "1/kg", "G-hat, z."),
        weight_norm: Variable::real(OUT, 0.0, "1/kg", "Norm of all adaptive weights (network weights; adfoc: switching gains)."),
        e_x: Variable::real(OUT, 0.0, "m", "Tracking error x_d - x."),
        e_y: Variable::real(OUT, 0.0, "m", "Tracking error y_d - y."),
        e_z: Variable::real(OUT, 0.0, "m", "Tracking error z_d - z."),
        x_d: Variable::real(OUT, 0.0, "m", "Reference position x in use."),
        y_d: Variable::real(OUT, 0.0, "m", "Reference position y in use."),
        z_d: Variable::real(OUT, 0.0, "m", "Reference position z in use."),
    }
    integers {
        algorithm: Variable::enumeration(P, &ALGORITHM, 1, "The position-control law."),
        trajectory: Variable::enumeration(P, &TRAJECTORY, 2, "The reference."),
        adaptation: Variable::enumeration(P, &ADAPTATION, 2, "eso_rbf: discretisation of the weight update (22); semi_implicit by default (see the documentation for the measured figures)."),
        rbf_nodes: Variable::integer(P, 5, "eso_rbf: number of Gaussian nodes (eq. 20).").min(1.0).max(64.0),
        mftsmc_filter_order: Variable::integer(P, 1, "mftsmc: order of the low-pass filter on the estimate of F (1 or 2).").min(1.0).max(2.0),
        adfoc_memory_length: Variable::integer(P, 5000, "adfoc: Gruenwald-Letnikov memory in samples (5000 = 5 s at 1 kHz).").min(1.0).max(1000000.0),
    }
    booleans {
        start_at_reference_velocity: Variable::boolean(P, false, "eso_rbf: start the ESO velocity at the reference velocity (false: from rest, as the paper)."),
        ladrc_use_paper_gains: Variable::boolean(P, false, "ladrc: use ladrc_kp, ladrc_kd instead of omega_c^2, 2 omega_c."),
        ladrc_start_at_reference_velocity: Variable::boolean(P, false, "ladrc: start the ESO velocity at the reference velocity."),
        adfoc_steady_history: Variable::boolean(P, false, "adfoc: fill the fractional memory with the initial error at reset."),
    }
}

fn enum_param<T>(v: &Values, vr: I, name: &str, from: fn(i32) -> Option<T>) -> Result<T, String> {
    let i = v.integer[vr as usize];
    from(i).ok_or_else(|| format!("Parameter {name} = {i} is not one of its enumeration items."))
}

/// Everything the controller is built from, as the importer set it.
pub fn params_from(v: &Values) -> Result<(Algorithm, ControllerParams, AlgorithmParams), String> {
    let r = |vr: R| v.real[vr as usize];
    let i = |vr: I| v.integer[vr as usize];
    let b = |vr: B| v.boolean[vr as usize];
    let algorithm = enum_param(v, I::algorithm, "algorithm", Algorithm::from_index)?;
    let controller = ControllerParams {
        dt: r(R::sample_period),
        mass: r(R::m),
        gravity: r(R::g),
        allocation: AllocationParams {
            max_tilt: r(R::max_tilt),
            u1_min: r(R::u1_min),
            u1_max: r(R::u1_max),
            fz_min: r(R::fz_min),
        },
        attitude: AttitudeParams {
            ix: r(R::Ix),
            iy: r(R::Iy),
            iz: r(R::Iz),
            arm_length: r(R::l),
            att_omega: r(R::att_omega),
            att_zeta: r(R::att_zeta),
            u2_max: r(R::u2_max),
            u3_max: r(R::u3_max),
            u4_max: r(R::u4_max),
        },
        cmd_filter_omega: r(R::cmd_filter_omega),
        cmd_filter_zeta: r(R::cmd_filter_zeta),
        trajectory: enum_param(v, I::trajectory, "trajectory", Trajectory::from_index)?,
    };
    let laws = AlgorithmParams {
        eso_rbf: EsoRbfParams {
            omega_o: r(R::omega_o),
            kp: r(R::kp),
            kd: r(R::kd),
            gamma: r(R::gamma),
            rbf_nodes: usize::try_from(i(I::rbf_nodes)).unwrap_or(0),
            rbf_centre_span: r(R::rbf_center_span),
            rbf_width: r(R::rbf_width),
            g_hat_min: r(R::g_hat_min),
            g_hat_max: r(R::g_hat_max),
            weight_norm_max: r(R::weight_norm_max),
            adaptation: enum_param(v, I::adaptation, "adaptation", Adaptation::from_index)?,
            start_at_reference_velocity: b(B::start_at_reference_velocity),
        },
        ladrc: LadrcParams {
            omega_o: r(R::ladrc_omega_o),
            omega_c: r(R::ladrc_omega_c),
            use_paper_gains: b(B::ladrc_use_paper_gains),
            kp: r(R::ladrc_kp),
            kd: r(R::ladrc_kd),
            start_at_reference_velocity: b(B::ladrc_start_at_reference_velocity),
        },
        smc: SmcParams {
            smc_lambda: r(R::smc_lambda),
            smc_k: r(R::smc_k),
            smc_eta: r(R::smc_eta),
            smc_phi: r(R::smc_phi),
            smc_observer_omega: r(R::smc_observer_omega),
        },
        mftsmc: MftsmcParams {
            mftsmc_alpha_ratio: r(R::mftsmc_alpha_ratio),
            mftsmc_filter_omega: r(R::mftsmc_filter_omega),
            mftsmc_filter_order: u32::try_from(i(I::mftsmc_filter_order)).unwrap_or(0),
            mftsmc_beta: r(R::mftsmc_beta),
            mftsmc_p: r(R::mftsmc_p),
            mftsmc_q: r(R::mftsmc_q),
            mftsmc_k: r(R::mftsmc_k),
            mftsmc_phi: r(R::mftsmc_phi),
            mftsmc_observer_omega: r(R::mftsmc_observer_omega),
        },
        adfoc: AdfocParams {
            adfoc_c1: r(R::adfoc_c1),
            adfoc_c2: r(R::adfoc_c2),
            adfoc_lambda: r(R::adfoc_lambda),
            adfoc_order: r(R::adfoc_order),
            adfoc_gamma: r(R::adfoc_gamma),
            adfoc_sigma: r(R::adfoc_sigma),
            adfoc_epsilon: r(R::adfoc_epsilon),
            adfoc_rho0: r(R::adfoc_rho0),
            adfoc_memory_length: usize::try_from(i(I::adfoc_memory_length)).unwrap_or(0),
            adfoc_steady_history: b(B::adfoc_steady_history),
            adfoc_observer_omega: r(R::adfoc_observer_omega),
        },
    };
    Ok((algorithm, controller, laws))
}

fn measurement(v: &Values) -> Measurement {
    let r = |vr: R| v.real[vr as usize];
    Measurement {
        x: r(R::x),
        y: r(R::y),
        z: r(R::z),
        phi: r(R::phi),
        theta: r(R::theta),
        psi: r(R::psi),
        phi_dot: r(R::phi_dot),
        theta_dot: r(R::theta_dot),
        psi_dot: r(R::psi_dot),
    }
}

fn external_reference(v: &Values) -> ExternalReference {
    let r = |vr: R| v.real[vr as usize];
    ExternalReference {
        x_ref: r(R::x_ref),
        y_ref: r(R::y_ref),
        z_ref: r(R::z_ref),
        vx_ref: r(R::vx_ref),
        vy_ref: r(R::vy_ref),
        vz_ref: r(R::vz_ref),
        ax_ref: r(R::ax_ref),
        ay_ref: r(R::ay_ref),
        az_ref: r(R::az_ref),
        psi_ref: r(R::psi_ref),
    }
}

/// The outputs before the first sample: the hover trim, with the reference at the start time.
fn initial_outputs(p: &ControllerParams, start_time: f64, v: &mut Values) {
    let mut o = ControllerOutput::hover_trim(p);
    let point = p
        .trajectory
        .evaluate(start_time)
        .unwrap_or_else(|| external_reference(v).point());
    o.x_ref_used = point.axes[0].pos;
    o.y_ref_used = point.axes[1].pos;
    o.z_ref_used = point.axes[2].pos;
    write_outputs(&o, v);
}

fn write_outputs(o: &ControllerOutput, v: &mut Values) {
    let pairs = [
        (R::u1, o.u1),
        (R::u2, o.u2),
        (R::u3, o.u3),
        (R::u4, o.u4),
        (R::phi_d, o.phi_d),
        (R::theta_d, o.theta_d),
        (R::psi_d, o.psi_d),
        (R::x_hat, o.x_hat),
        (R::y_hat, o.y_hat),
        (R::z_hat, o.z_hat),
        (R::vx_hat, o.vx_hat),
        (R::vy_hat, o.vy_hat),
        (R::vz_hat, o.vz_hat),
        (R::d_hat_x, o.d_hat_x),
        (R::d_hat_y, o.d_hat_y),
        (R::d_hat_z, o.d_hat_z),
        (R::g_hat_x, o.g_hat_x),
        (R::g_hat_y, o.g_hat_y),
        (R::g_hat_z, o.g_hat_z),
        (R::weight_norm, o.weight_norm),
        (R::e_x, o.e_x),
        (R::e_y, o.e_y),
        (R::e_z, o.e_z),
        (R::x_d, o.x_ref_used),
        (R::y_d, o.y_ref_used),
        (R::z_d, o.z_ref_used),
    ];
    for (vr, value) in pairs {
        v.real[vr as usize] = value;
    }
}

pub static INFO: ModelInfo = ModelInfo {
    model_name: "QuadrotorController",
    model_identifier: "QuadrotorController",
    description: "Quadrotor position controller of 'ESO based adaptive neural network control for a quadrotor against wind and payload disturbances' (ESO + adaptive RBF network, eqs. 4-22), with the comparison controllers LADRC, SMC, MFTSMC and ADFOC, a feedback-linearising attitude loop and the paper's reference trajectories.",
    version: env!("CARGO_PKG_VERSION"),
    variables: VARIABLES,
    enum_types: &[&ALGORITHM, &TRAJECTORY, &ADAPTATION],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 10.0,
        step_size: 1e-3,
    },
    documentation: "<p>A sampled controller. It samples on its own grid t_k = start + k*sample_period. An fmi2DoStep from t to t + h runs every sample with t &lt;= t_k &lt; t + h, each on the inputs set before the call, and holds the outputs of the last sample (zero-order hold). With h = sample_period every step runs the sample at its start, so a master that sets the plant's outputs at t, steps the controller and passes u1..u4 to the plant closes the loop with the delay of a sampled controller and no more. Before the first sample the outputs are the hover trim u1 = m g.</p><p>Connect the plant's outputs x, y, z, phi, theta, psi, phi_dot, theta_dot, psi_dot to the inputs of the same names and u1..u4 to the plant. With trajectory = external the reference inputs are used; otherwise the built-in trajectories of the paper.</p>",
};

/// The accessor `fmutool` uses.
pub fn info() -> &'static ModelInfo {
    &INFO
}

/// The controller FMU's model: the controller once initialized, and its sample grid.
#[derive(Clone, Debug, Default)]
pub struct ControllerModel {
    controller: Option<Controller>,
    /// Start of the sample grid, s.
    start_time: f64,
    /// Sample period, s.
    dt: f64,
    /// Index of the next sample on the grid start_time + k·dt.
    next_sample: u64,
}

/// Builds the controller from the parameter values (validating every parameter).
fn build(values: &Values) -> Result<Controller, String> {
    let (algorithm, controller, laws) = params_from(values)?;
    controller.validate()?;
    let laws = build_laws(algorithm, &laws, &controller)?;
    Controller::new(controller, laws)
}

impl Persist for ControllerModel {
    fn save(&self, w: &mut StateWriter) {
        w.bool(self.controller.is_some());
        w.f64(self.start_time);
        w.f64(self.dt);
        w.u64(self.next_sample);
        if let Some(c) = &self.controller {
            c.save(w);
        }
    }
    /// Loads into a model of the same structure (same parameters); see [`Model::restore`].
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let has = r.bool()?;
        if has != self.controller.is_some() {
            return Err(StateError(
                "The serialized controller state does not match this instance's initialization."
                    .into(),
            ));
        }
        self.start_time = r.f64()?;
        self.dt = r.f64()?;
        self.next_sample = r.u64()?;
        if let Some(c) = self.controller.as_mut() {
            c.load(r)?;
        }
        Ok(())
    }
}

impl Model for ControllerModel {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        ControllerModel::default()
    }

    fn init_outputs(&mut self, values: &mut Values, start_time: f64) {
        if let Ok((_, p, _)) = params_from(values) {
            initial_outputs(&p, start_time, values);
        }
    }

    fn initialize(
        &mut self,
        values: &mut Values,
        start_time: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let controller = build(values)?;
        let p = controller.params();
        ctx.notice(&format!(
            "QuadrotorController initialized at t = {start_time} s: algorithm = {}, trajectory = {}, sample period = {} s.",
            params_from(values)?.0.name(),
            p.trajectory.name(),
            p.dt
        ));
        self.dt = p.dt;
        initial_outputs(p, start_time, values);
        self.controller = Some(controller);
        self.start_time = start_time;
        self.next_sample = 0;
        Ok(())
    }

    fn do_step(
        &mut self,
        values: &mut Values,
        t: f64,
        h: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String> {
        let meas = measurement(values);
        let ext = external_reference(values);
        let c = self
            .controller
            .as_mut()
            .ok_or("the controller was not initialized (internal error).")?;
        let t_end = t + h;
        let tol = 1e-9 * t_end.abs().max(1.0);
        loop {
            let tk = self.start_time + self.next_sample as f64 * self.dt;
            if tk >= t_end - tol {
                break;
            }
            c.sample(tk, &meas, &ext);
            self.next_sample += 1;
        }
        while let Some(notice) = c.take_notice() {
            ctx.notice(&notice);
        }
        let out = c.output();
        if !out.u1.is_finite() {
            return Err(format!(
                "At t = {t} s the controller produced a non-finite thrust u1 = {}.",
                out.u1
            ));
        }
        write_outputs(out, values);
        Ok(())
    }

    fn restore(
        values: &Values,
        _start_time: f64,
        r: &mut StateReader<'_>,
    ) -> Result<Self, StateError> {
        // Peek the flag: an initialized snapshot needs the controller built from its parameters.
        let mut probe = r.clone();
        let mut m = ControllerModel::default();
        if probe.bool()? {
            m.controller = Some(build(values).map_err(StateError)?);
        }
        m.load(r)?;
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_values_are_the_control_defaults() {
        let v = Values::from_start(VARIABLES);
        let (alg, c, l) = params_from(&v).unwrap();
        assert_eq!(alg, Algorithm::EsoRbf);
        let mut want = ControllerParams::default();
        // The FMU caps u2..u4 at 1000 (a start value must be finite) where the Rust default is
        // unlimited; nothing in the paper's scenarios comes near either.
        want.attitude.u2_max = 1e3;
        want.attitude.u3_max = 1e3;
        want.attitude.u4_max = 1e3;
        assert_eq!(c, want);
        assert_eq!(l, AlgorithmParams::default());
    }

    /// Every rejection names the parameter by its FMU variable name: zero out each Real
    /// parameter (where its range allows) for each algorithm, and when initialization refuses
    /// it, the message must say "NAME = 0".
    #[test]
    fn validation_messages_use_the_fmu_names() {
        use fmi2::variables::Type;
        let mut refused = 0;
        for alg in Algorithm::ALL {
            for var in VARIABLES.iter().filter(|v| v.kind == Kind::FixedParameter) {
                let Type::Real { min, .. } = var.ty else {
                    continue;
                };
                if min.is_some_and(|lo| lo > 0.0) {
                    continue;
                }
                let mut v = Values::from_start(VARIABLES);
                v.integer[I::algorithm as usize] = alg.index();
                v.real[var.vr as usize] = 0.0;
                if let Err(msg) = build(&v) {
                    refused += 1;
                    assert!(
                        msg.contains(&format!("{} = 0", var.name)),
                        "{} = 0 with {}: the message does not name it: {msg}",
                        var.name,
                        alg.name()
                    );
                }
            }
        }
        assert!(refused > 30, "only {refused} refusals checked");
    }

    #[test]
    fn enumerations_match_the_rust_enums() {
        for (name, value, _) in ALGORITHM.items {
            assert_eq!(Algorithm::from_index(*value).unwrap().name(), *name);
        }
        for (name, value, _) in TRAJECTORY.items {
            assert_eq!(Trajectory::from_index(*value).unwrap().name(), *name);
        }
        for (name, value, _) in ADAPTATION.items {
            assert_eq!(Adaptation::from_index(*value).unwrap().name(), *name);
        }
    }
}
