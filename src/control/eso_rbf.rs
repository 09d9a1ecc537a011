//! The paper's position law: ESO-based adaptive RBF-network control, eqs. (4), (17)–(22), one
//! translational axis.
//!
//! # Per sample (axis x as in the paper; y and z are identical)
//!
//! With the measured position `X1` (m), the reference `x_d, ẋ_d, ẍ_d` (m, m/s, m/s²) and the
//! ESO estimates `Z1, Z2, Z3` ([`super::eso`], m, m/s, m/s²):
//!
//! ```text
//! q  = x_d − X1            (m)      eq. (17): the *measured* position
//! q̇  = ẋ_d − Z2            (m/s)    eq. (17) with the ESO's velocity: the law uses only output
//!                                   information (the paper's remark after eq. 21)
//! h  = h([q, q̇])                    eq. (20), rbf.rs
//! Ĝ  = clamp(Ŵᵀh, Ĝ_min, Ĝ_max)  (1/kg)  eq. (19) with the projection below
//! v  = −Z3 + ẍ_d + kp q + kd q̇  (m/s²)
//! u  = v / Ĝ              (N)      eq. (21)
//! Ŵ' = −γ (QᵀΞΘ) h u        (1/(kg·s))  eq. (22)
//! ```
//!
//! **Eq. (22) per axis (errata item 8).** The printed law mixes per-axis and three-axis
//! quantities. Per axis `Q = [q, q̇]ᵀ`, `Θ = [0, 1]ᵀ` and `Ξ` solves eq. (29) with `ϑ = I`
//! ([`super::lyapunov`]), so `QᵀΞΘ = q·Ξ12 + q̇·Ξ22` is a scalar (0.1 q + 0.075 q̇ for the
//! paper's gains) and `(1/Ĝ)(−Z3 + ẍ_d + KᵀQ)` is this axis's `u`. The sign follows from the
//! proof: `V̇4 = (1/γ)W̃ᵀŴ'` must cancel `QᵀΞΘ W̃ᵀh u` in (31), with `u` (not `u*`) in (23)
//! (errata item 7).
//!
//! **Gravity (errata item 3).** Gravity is part of the lumped disturbance: on z, `Z3 ≈ −g + d`
//! and `u_z` includes the weight support. [`AxisEstimates::disturbance`] reports `Z3 + g`.
//!
//! **ESO input gain (errata item 4).** The ESO integrates `b0·u_applied` with the nominal gain
//! `b0 = G_nom` of the axis context, not `Ĝ`; `Ĝ` only appears in eq. (21).
//!
//! # Projection of Ĝ (errata item 9)
//!
//! The law divides by `Ĝ`, and nothing in the paper keeps `Ĝ` away from zero; without a
//! projection `Ĝ` crosses zero within seconds. After every weight update, if `Ŵᵀh` (with this
//! sample's `h`) leaves `[g_hat_min, g_hat_max]`, the weights are corrected minimally (least
//! norm) along `h`: `Ŵ += (Ĝ_clamped − Ŵᵀh)·h/‖h‖²`, which puts `Ŵᵀh` exactly on the bound. The
//! control always uses the clamped value (when `h` changes between samples `Ŵᵀh` can be
//! slightly outside again). Defaults `[0.5, 2]·(1/1.2 kg) = [0.4167, 1.667]` 1/kg: the true gain
//! `1/m` is covered from half to twice the nominal mass. The first activation is reported once
//! through [`AxisLaw::take_notice`]. In addition, `‖Ŵ‖` is capped at `weight_norm_max` (default
//! 100 1/kg, ~250× the initial norm; never active in ordinary flight) so the weight components
//! orthogonal to `h`, which the projection does not touch, cannot drift without bound under
//! absurd inputs.
//!
//! # Initial weights (errata item 11)
//!
//! Not given in the paper. We start with the least-norm weights that make `Ĝ = G_nom` at zero
//! error: `Ŵ0 = G_nom·h(0)/‖h(0)‖²`, so the law starts as the nominal ESO-feedback law (21)
//! with the true nominal gain, and adapts from there.
//!
//! # Explicit or semi-implicit weight update (errata item 10)
//!
//! * [`Adaptation::Explicit`] — the paper's reading: compute `u` with the current `Ŵ`, then
//!   `Ŵ ← Ŵ + dt·Ŵ'` (forward Euler).
//! * [`Adaptation::SemiImplicit`] (default) — first `Ŵ ← Ŵ + dt·Ŵ'` with this sample's errors
//!   (and the `u` of the current `Ŵ`), project, then compute `u` with the new `Ŵ`.
//!
//! Why it matters: linearised about hover on z, the weight loop adds a term `δu̇ ≈ γ‖h‖²u²/Ĝ ·
//! (Ξ12 q + Ξ22 q̇)` — with `γ = 1000`, `u ≈ mg` that is a ~35 Hz, almost undamped (ζ ≈ 0.02)
//! oscillatory mode. Forward Euler puts an extra sample of delay into that loop and pushes the
//! mode unstable (the ~30 Hz limit cycle of errata item 10, bounded only by the projection);
//! updating the weights before they are used removes the delay. The closed-loop figures of
//! `closed_loop/tests/controller.rs` (printed with `--nocapture`) are the measurement behind the default:
//! at undisturbed hover the explicit update swings `u1` with a std of 5.8 N at ~32 Hz, the
//! semi-implicit one holds `u1 = mg` to 1e-9 N.
//!
//! # What the adaptation can and cannot do here (a measured caveat)
//!
//! Because the ESO integrates `b0·u` with the nominal gain, any gain mismatch is already in
//! `Z3`, and the closed loop sees `ẍ ≈ D(1 − b0/Ĝ) + (b0/Ĝ)(ẍ_d + KᵀQ)` with `D` the lumped
//! disturbance (gravity included on z). The gain that makes eq. (21) cancel `D` exactly is
//! therefore `b0` itself; whenever `Ĝ` drifts away from `b0`, a fraction `1 − b0/Ĝ` of the
//! disturbance is left to the PD. Eq. (22) has no leakage, so with persistent disturbances `Ĝ`
//! wanders (on x and y it spends 30–50 % of the time on a bound with γ = 1000, ~5 % with
//! γ = 100) and on z its small oscillations about `b0` modulate `u1`. The figures are printed by
//! `closed_loop/tests/controller.rs`'s `explicit_vs_semi_implicit_u1_std_and_time_on_bounds` test.
//!
//! # Robust weight updates
//!
//! `adaptive_law` selects eq. (22) (`paper`, the default) or a robust version, `e_modification`
//! or `normalized`; `weight_projection` adds a projection of the weights onto the ball
//! `‖Ŵ − Ŵ0‖ ≤ weight_projection_radius`, combinable with each. The equations as implemented,
//! their sources, the parameters and the measurements behind the defaults are in
//! [`super::adaptive_law`]. With `adaptive_law = paper` and `weight_projection = false` the law
//! is eq. (22) with the clamp of Ĝ alone (recorded trajectories in `adaptive_law.rs`'s tests
//! check it bit for bit).
//!
//! # The literal paper configuration
//!
//! The paper's law as printed is `adaptive_law = paper`, `adaptation = explicit` (forward Euler),
//! `gamma = 1000`, with the other defaults (ω_o 20, kp 5, kd 8, 5 nodes on the diagonal, span 1,
//! width 3); the only additions are the clamp of `Ĝ` (errata item 9, without which `Ĝ` crosses
//! zero) and the weight-norm cap (never active in flight):
//!
//! ```text
//! scripts/fly run experiment --algorithms eso_rbf --set controller.adaptive_law=paper \
//!     --set controller.adaptation=explicit --set controller.gamma=1000
//! ```
//!
//! Measured (seed 1): experiment mean |e| 0.244 / 0.033 / 0.014 m, `Ĝ` on a bound 40 / 33 / 6 %
//! of the samples after the onset, std of the per-sample u1 difference 9.95 N; Case 1 RMSE
//! 0.0734 / 0.0909 / 0.0109 m. The project's default differs only by `adaptation =
//! semi_implicit` (errata item 10), and the FMU's defaults are the committed tuning (`--params paper`
//! flies the paper's gains).

use super::adaptive_law::{self, AdaptiveLaw};
use super::eso::Eso;
use super::law::{AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::lyapunov::xi_for_gains;
use super::rbf::{RbfNetwork, H_NORM2_MIN};
use fmi2::persist_fields;
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

fmi2::enumeration! {
    /// How the weight update (22) is discretised (an FMI enumeration, 1-based).
    #[derive(Default)]
    Adaptation, "adaptation", "Adaptation", "Discretisation of the weight update (22)." {
        /// Control with the current weights, then forward-Euler weight update (the paper's).
        Explicit = 1, "explicit", "The paper's: control with the current weights, then a forward-Euler update (a ~30 Hz limit cycle in z at gamma = 1000).";
        /// Weight update first, then control with the new weights.
        #[default]
        SemiImplicit = 2, "semi_implicit", "Update the weights first, then control with the new weights.";
    }
}

fmi2::block! {
    /// Parameters of the ESO-RBF law (the same on all three axes). `Default` = the committed
    /// tuning; `preset()` = the paper's values. Tuned (the boxes of `scripts/fly tune`): the ESO
    /// bandwidth, kp, kd, the adaptation gain and the adaptive law; gamma down to 0.1 lets the
    /// search switch adaptation off in effect, so the box contains LADRC-like laws with any kp, kd.
    #[derive(Copy)]
    pub struct EsoRbfParams {
        /// Observer bandwidth ω_o, rad/s (β = 3ω, 3ω², ω³). Default: the committed tuning (the paper's 20:
        /// β = 60, 1200, 8000).
        pub omega_o: f64 = 18 => Variable::real(P, 17.117559511383437, "rad/s", "eso_rbf: ESO bandwidth; beta = 3w, 3w^2, w^3 (the paper's 20: 60, 1200, 8000).").min(0.0).max(10000.0).preset(20.0).tune_log(5.0, 80.0),
        /// Position gain kp, 1/s². Default: the committed tuning (the paper's 5).
        pub kp: f64 = 19 => Variable::real(P, 5.727610440470225, "1/s2", "eso_rbf: position gain kp of eq. (21).").min(0.0).max(10000.0).preset(5.0).tune_log(0.5, 40.0),
        /// Velocity gain kd, 1/s. Default: the committed tuning (the paper's 8).
        pub kd: f64 = 20 => Variable::real(P, 6.011848644094179, "1/s", "eso_rbf: velocity gain kd of eq. (21).").min(0.0).max(10000.0).preset(8.0).tune_log(1.0, 20.0),
        /// Adaptation gain γ of eq. (22) (≥ 0; 0 freezes the weights). Default: the committed tuning
        /// (`scripts/quadsim/tuned/eso_rbf.json`; the paper's 1000 with `adaptive_law = paper`).
        pub gamma: f64 = 21 => Variable::real(P, 0.156923686305338, DIMENSIONLESS, "eso_rbf: adaptation gain of eq. (22) (0 freezes the weights). Declared dimensionless: eq. (22) is not dimensionally homogeneous (its Xi solves eq. 29 with the identity, mixing m and m/s), so gamma is the paper's number applied to SI values.").min(0.0).max(1000000000.0).preset(1000.0).tune_log(0.1, 10000.0),
        /// Number of Gaussian nodes (1 … 64). Default 5.
        pub rbf_nodes: usize = 3 => Variable::integer(P, 5, "eso_rbf: number of Gaussian nodes (eq. 20).").min(1.0).max(64.0),
        /// Centres evenly on `[−span, span]` (same value on both inputs). Default 1 (the paper's
        /// `c = [−1, −0.5, 0, 0.5, 1]`).
        pub rbf_centre_span: f64 = 22 as "rbf_center_span" => Variable::real(P, 1.0, DIMENSIONLESS, "eso_rbf: RBF centres evenly on [-span, span], the same on both inputs (1: the paper's c = -1, -0.5, 0, 0.5, 1). Declared dimensionless: it applies to q in m and to q-dot in m/s alike, as in the paper.").min(0.0).max(1000.0),
        /// Gaussian width b (> 0). Default 3.
        pub rbf_width: f64 = 23 => Variable::real(P, 3.0, DIMENSIONLESS, "eso_rbf: Gaussian width b of eq. (20). Declared dimensionless: it applies to q in m and to q-dot in m/s alike, as in the paper.").min(0.0).max(1000.0),
        /// Lower bound of Ĝ, 1/kg. Default 0: derived, 0.5/m (0.41667 for 1.2 kg).
        pub g_hat_min: f64 = 24 => Variable::real(P, 0.0, "1/kg", "eso_rbf: lower bound of the projection of G-hat. 0 (default): derived, 0.5/m.").min(0.0),
        /// Upper bound of Ĝ, 1/kg. Default 0: derived, 2/m (1.66667 for 1.2 kg).
        pub g_hat_max: f64 = 25 => Variable::real(P, 0.0, "1/kg", "eso_rbf: upper bound of the projection of G-hat. 0 (default): derived, 2/m.").min(0.0),
        /// Cap on ‖Ŵ‖, 1/kg. Default 100.
        pub weight_norm_max: f64 = 26 => Variable::real(P, 100.0, "1/kg", "eso_rbf: cap on the norm of the network weights.").min(0.0),
        /// Discretisation of the weight update. Default semi-implicit.
        pub adaptation: Adaptation = 2 => Variable::enumeration_of::<Adaptation>(P, 2, "eso_rbf: discretisation of the weight update (22); semi_implicit by default; erratum 10 gives the reason and the measured figures."),
        /// The weight update: eq. (22) or a robust version ([`super::adaptive_law`]). Default
        /// `normalized` (the committed tuning; the paper's is `paper`).
        pub adaptive_law: AdaptiveLaw = 20 => Variable::enumeration_of::<AdaptiveLaw>(P, 3, "eso_rbf: weight update: paper (eq. 22), e_modification (Narendra & Annaswamy 1987) or normalized (Ioannou & Sun 1996, ch. 8).").preset(1.0).tune_items(),
        /// e-modification leakage weight ν (unit N·kg; used with `adaptive_law =
        /// e_modification`). Default 100.
        pub e_modification_nu: f64 = 160 => Variable::real(P, 100.0, "N.kg", "eso_rbf: e-modification leakage weight nu: W' = -gamma*(s*u*h + nu*|s|*(W - W0)) (adaptive_law = e_modification).").min(0.0).max(1000000000.0),
        /// Reference force ū of the normalisation `m² = 1 + ‖h‖²u²/ū²`, N (used with
        /// `adaptive_law = normalized`). Default 1.
        pub normalization_force: f64 = 161 => Variable::real(P, 1.0, "N", "eso_rbf: reference force u_ref of the normalised gradient, m^2 = 1 + |h|^2 u^2/u_ref^2 (adaptive_law = normalized).").min(0.0).max(1000000.0),
        /// Project the weights onto the ball `‖Ŵ − Ŵ0‖ ≤ weight_projection_radius` after every
        /// update (Ioannou & Sun 1996, parameter projection; any `adaptive_law`). Default false.
        pub weight_projection: bool = 20 => Variable::boolean(P, false, "eso_rbf: project the weights onto the ball |W - W0| <= weight_projection_radius after every update (Ioannou & Sun 1996), with any adaptive_law."),
        /// Radius M of the weight ball, 1/kg (`weight_projection = true`). Default 0.25 (chosen
        /// by the rule of [`super::adaptive_law`]: the largest experiment gain among the radii
        /// that keep Case 1 within 10 % of the paper's law).
        pub weight_projection_radius: f64 = 162 => Variable::real(P, 0.25, "1/kg", "eso_rbf: radius M of the ball |W - W0| <= M of the weight projection (weight_projection = true); |G-hat - W0'h| <= M |h|.").min(0.0).max(1000.0),
        /// Start the ESO's velocity at the reference velocity (true) or at zero (false, default:
        /// the paper's simulations and its flight start from rest).
        pub start_at_reference_velocity: bool = 0 => Variable::boolean(P, false, "eso_rbf: start the ESO velocity at the reference velocity (false: from rest, as the paper)."),
    }
}
/// Maximum number of RBF nodes accepted.
pub const MAX_RBF_NODES: usize = 64;

/// The derived projection bounds of Ĝ as multiples of the nominal gain `1/m`: `[0.5/m, 2/m]`
/// (errata item 9), so the bounds follow the declared mass.
pub const G_HAT_BOUNDS_PER_NOMINAL: [f64; 2] = [0.5, 2.0];

impl EsoRbfParams {
    /// The parameters with a 0 (derived) `g_hat_min`, `g_hat_max` set to `0.5/m`, `2/m` for the
    /// nominal gain `b0 = 1/m` (1/kg).
    pub fn for_nominal_gain(&self, b0: f64) -> EsoRbfParams {
        let mut p = *self;
        if p.g_hat_min == 0.0 {
            p.g_hat_min = G_HAT_BOUNDS_PER_NOMINAL[0] * b0;
        }
        if p.g_hat_max == 0.0 {
            p.g_hat_max = G_HAT_BOUNDS_PER_NOMINAL[1] * b0;
        }
        p
    }

    /// Checks every parameter; the message names the parameter and its value.
    pub fn validate(&self) -> Result<(), String> {
        let reals = [
            ("omega_o", self.omega_o),
            ("kp", self.kp),
            ("kd", self.kd),
            ("gamma", self.gamma),
            ("rbf_center_span", self.rbf_centre_span),
            ("rbf_width", self.rbf_width),
            ("g_hat_min", self.g_hat_min),
            ("g_hat_max", self.g_hat_max),
            ("weight_norm_max", self.weight_norm_max),
            ("e_modification_nu", self.e_modification_nu),
            ("normalization_force", self.normalization_force),
            ("weight_projection_radius", self.weight_projection_radius),
        ];
        for (n, v) in reals {
            if !v.is_finite() {
                return Err(format!(
                    "Parameter {n} = {v} is invalid: it must be a finite number."
                ));
            }
        }
        let bad =
            |n: &str, v: f64, why: &str| Err(format!("Parameter {n} = {v} is invalid: {why}."));
        if self.omega_o <= 0.0 {
            return bad(
                "omega_o",
                self.omega_o,
                "the observer bandwidth must be positive",
            );
        }
        if self.kp <= 0.0 {
            return bad(
                "kp",
                self.kp,
                "the position gain must be positive (s² + kd s + kp must be Hurwitz)",
            );
        }
        if self.kd <= 0.0 {
            return bad(
                "kd",
                self.kd,
                "the velocity gain must be positive (s² + kd s + kp must be Hurwitz)",
            );
        }
        if self.gamma < 0.0 {
            return bad(
                "gamma",
                self.gamma,
                "the adaptation gain must not be negative",
            );
        }
        if self.rbf_nodes == 0 || self.rbf_nodes > MAX_RBF_NODES {
            return Err(format!(
                "Parameter rbf_nodes = {} is invalid: the network needs between 1 and {MAX_RBF_NODES} nodes.",
                self.rbf_nodes
            ));
        }
        if self.rbf_centre_span < 0.0 {
            return bad(
                "rbf_center_span",
                self.rbf_centre_span,
                "the centre span must not be negative",
            );
        }
        if self.rbf_width <= 0.0 {
            return bad(
                "rbf_width",
                self.rbf_width,
                "the Gaussian width must be positive",
            );
        }
        if self.g_hat_min < 0.0 {
            return bad(
                "g_hat_min",
                self.g_hat_min,
                "the lower bound of the gain estimate must be positive (the law divides by it), or 0 to derive it as 0.5/m",
            );
        }
        if self.g_hat_max < 0.0 {
            return bad(
                "g_hat_max",
                self.g_hat_max,
                "the upper bound of the gain estimate must be positive, or 0 to derive it as 2/m",
            );
        }
        if self.g_hat_min > 0.0 && self.g_hat_max > 0.0 && self.g_hat_min >= self.g_hat_max {
            return Err(format!(
                "Parameter g_hat_max = {} is invalid: it must exceed g_hat_min = {}.",
                self.g_hat_max, self.g_hat_min
            ));
        }
        if self.weight_norm_max <= 0.0 {
            return bad(
                "weight_norm_max",
                self.weight_norm_max,
                "the weight-norm cap must be positive",
            );
        }
        if self.e_modification_nu < 0.0 {
            return bad(
                "e_modification_nu",
                self.e_modification_nu,
                "the leakage weight must not be negative",
            );
        }
        if self.normalization_force <= 0.0 {
            return bad(
                "normalization_force",
                self.normalization_force,
                "the reference force of the normalisation must be positive",
            );
        }
        if self.weight_projection_radius <= 0.0 {
            return bad(
                "weight_projection_radius",
                self.weight_projection_radius,
                "the radius of the weight ball must be positive",
            );
        }
        Ok(())
    }
}

/// Checks the axis context every law is built with.
pub(crate) fn validate_context(ctx: &AxisContext) -> Result<(), String> {
    if !(ctx.dt.is_finite() && ctx.dt > 0.0) {
        return Err(format!(
            "The sample period dt = {} s must be finite and positive.",
            ctx.dt
        ));
    }
    if !(ctx.nominal_gain.is_finite() && ctx.nominal_gain > 0.0) {
        return Err(format!(
            "The nominal input gain {} 1/kg of axis {} must be finite and positive (check the nominal mass).",
            ctx.nominal_gain,
            ctx.axis.name()
        ));
    }
    if !ctx.gravity.is_finite() {
        return Err(format!(
            "The gravity {} m/s² of axis {} must be finite.",
            ctx.gravity,
            ctx.axis.name()
        ));
    }
    Ok(())
}

const NOTICE_NONE: u32 = 0;
const NOTICE_PENDING: u32 = 1;
const NOTICE_TAKEN: u32 = 2;

/// The ESO-RBF law on one axis.
#[derive(Debug, Clone)]
pub struct EsoRbf {
    p: EsoRbfParams,
    ctx: AxisContext,
    /// `Ξ12`, `Ξ22` of eq. (29).
    xi12: f64,
    xi22: f64,
    eso: Eso,
    rbf: RbfNetwork,
    /// The initial weights Ŵ0 (derived from the parameters, not state): the centre of the
    /// e-modification's leakage and of the weight projection.
    w0: Vec<f64>,
    /// Measurement of the current sample, m (fed to the ESO in `applied`).
    last_y: f64,
    /// Last commanded virtual control, N.
    u_cmd: f64,
    /// Ĝ used by the last control, 1/kg.
    g_hat: f64,
    /// ESO state used by the last control (the estimates at that sample time).
    z_used: [f64; 3],
    /// An `update` whose `applied` has not come yet.
    pending: bool,
    /// Samples since reset.
    sample: u64,
    /// Samples on which the control used a clamped Ĝ.
    samples_on_bound: u64,
    notice_state: u32,
    first_proj_sample: u64,
    first_proj_value: f64,
    first_proj_bound: f64,
}

persist_fields!(EsoRbf {
    eso,
    rbf,
    last_y,
    u_cmd,
    g_hat,
    z_used,
    pending,
    sample,
    samples_on_bound,
    notice_state,
    first_proj_sample,
    first_proj_value,
    first_proj_bound,
});

impl EsoRbf {
    /// Builds the law for one axis; fails with a message on invalid parameters or a nominal gain
    /// outside `[g_hat_min, g_hat_max]`.
    pub fn new(params: &EsoRbfParams, ctx: &AxisContext) -> Result<EsoRbf, String> {
        params.validate()?;
        validate_context(ctx)?;
        let params = &params.for_nominal_gain(ctx.nominal_gain);
        if params.g_hat_min >= params.g_hat_max {
            return Err(format!(
                "Parameter g_hat_max = {} is invalid: it must exceed g_hat_min = {} (0 derives them as 2/m and 0.5/m).",
                params.g_hat_max, params.g_hat_min
            ));
        }
        if ctx.nominal_gain < params.g_hat_min || ctx.nominal_gain > params.g_hat_max {
            return Err(format!(
                "The nominal input gain {} 1/kg of axis {} lies outside [g_hat_min, g_hat_max] = [{}, {}] 1/kg; widen the bounds or check the nominal mass.",
                ctx.nominal_gain,
                ctx.axis.name(),
                params.g_hat_min,
                params.g_hat_max
            ));
        }
        let xi = xi_for_gains(params.kp, params.kd)?;
        let mut rbf = RbfNetwork::new(params.rbf_nodes, params.rbf_centre_span, params.rbf_width);
        rbf.init_to([0.0, 0.0], ctx.nominal_gain);
        if rbf.weight_norm() > params.weight_norm_max {
            return Err(format!(
                "Parameter weight_norm_max = {} is invalid: the initial weights already have norm {} 1/kg.",
                params.weight_norm_max,
                rbf.weight_norm()
            ));
        }
        let w0 = rbf.weights().to_vec();
        let mut law = EsoRbf {
            p: *params,
            ctx: *ctx,
            xi12: xi[(0, 1)],
            xi22: xi[(1, 1)],
            eso: Eso::new(params.omega_o, ctx.nominal_gain, ctx.dt),
            rbf,
            w0,
            last_y: 0.0,
            u_cmd: 0.0,
            g_hat: ctx.nominal_gain,
            z_used: [0.0; 3],
            pending: false,
            sample: 0,
            samples_on_bound: 0,
            notice_state: NOTICE_NONE,
            first_proj_sample: 0,
            first_proj_value: 0.0,
            first_proj_bound: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &EsoRbfParams {
        &self.p
    }

    /// `(Ξ12, Ξ22)` of eq. (29).
    pub fn xi(&self) -> (f64, f64) {
        (self.xi12, self.xi22)
    }

    /// The network weights Ŵ, 1/kg.
    pub fn weights(&self) -> &[f64] {
        self.rbf.weights()
    }

    /// Samples since reset on which the control used a clamped Ĝ.
    pub fn samples_on_bound(&self) -> u64 {
        self.samples_on_bound
    }

    /// Samples since reset.
    pub fn samples(&self) -> u64 {
        self.sample
    }

    #[inline]
    fn clamp_gain(&self, g: f64) -> f64 {
        if g.is_nan() {
            self.p.g_hat_min
        } else {
            g.clamp(self.p.g_hat_min, self.p.g_hat_max)
        }
    }

    fn note_projection(&mut self, value: f64, bound: f64) {
        if self.notice_state == NOTICE_NONE {
            self.notice_state = NOTICE_PENDING;
            self.first_proj_sample = self.sample;
            self.first_proj_value = value;
            self.first_proj_bound = bound;
        }
    }

    /// One weight update of eq. (22) with the stored `h` (`n2 = ‖h‖²`, `g_raw = Ŵᵀh` before the
    /// update) and the projection; returns the new `Ŵᵀh`.
    #[inline]
    fn adapt(&mut self, s: f64, u: f64, g_raw: f64, n2: f64) -> f64 {
        let mut g = g_raw;
        match self.p.adaptive_law {
            AdaptiveLaw::Paper => {
                // Eq. (22) as the paper prints it.
                let scale = -self.ctx.dt * self.p.gamma * s * u;
                if scale != 0.0 && scale.is_finite() {
                    self.rbf.add_along_h(scale);
                    g = self.rbf.output();
                }
            }
            law => {
                if adaptive_law::step(
                    law,
                    &mut self.rbf,
                    &self.w0,
                    self.ctx.dt * self.p.gamma,
                    s,
                    u,
                    n2,
                    self.p.e_modification_nu,
                    self.p.normalization_force,
                ) {
                    g = self.rbf.output();
                }
            }
        }
        if self.rbf.limit_norm(self.p.weight_norm_max) {
            g = self.rbf.output();
        }
        if n2 >= H_NORM2_MIN {
            let gc = self.clamp_gain(g);
            if gc != g {
                self.note_projection(g, gc);
                self.rbf.add_along_h((gc - g) / n2);
                g = self.rbf.output();
            }
        }
        if self.p.weight_projection
            && self
                .rbf
                .project_to_ball(&self.w0, self.p.weight_projection_radius)
        {
            g = self.rbf.output();
        }
        g
    }

    /// The initial weights Ŵ0, 1/kg.
    pub fn initial_weights(&self) -> &[f64] {
        &self.w0
    }
}

impl AxisLaw for EsoRbf {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let v0 = if self.p.start_at_reference_velocity {
            reference.vel
        } else {
            0.0
        };
        self.eso.reset([pos, v0, -self.ctx.gravity]);
        self.rbf.init_to([0.0, 0.0], self.ctx.nominal_gain);
        self.last_y = pos;
        self.u_cmd = self.ctx.gravity / self.ctx.nominal_gain;
        self.g_hat = self.ctx.nominal_gain;
        self.z_used = self.eso.z();
        self.pending = false;
        self.sample = 0;
        self.samples_on_bound = 0;
        self.notice_state = NOTICE_NONE;
        self.first_proj_sample = 0;
        self.first_proj_value = 0.0;
        self.first_proj_bound = 0.0;
    }

    fn update(&mut self, pos: f64, r: &AxisReference) -> f64 {
        if self.pending {
            // `applied` was skipped: advance the observer with the commanded control.
            self.eso.update(self.last_y, self.u_cmd);
        }
        let z = self.eso.z();
        let q = r.pos - pos;
        let qd = r.vel - z[1];
        let (g_raw, n2) = self.rbf.eval([q, qd]);
        let v = -z[2] + r.acc + self.p.kp * q + self.p.kd * qd;
        let s = q * self.xi12 + qd * self.xi22;
        let g_now = self.clamp_gain(g_raw);
        let g = match self.p.adaptation {
            Adaptation::Explicit => {
                if g_now != g_raw {
                    self.note_projection(g_raw, g_now);
                }
                self.adapt(s, v / g_now, g_raw, n2);
                g_now
            }
            Adaptation::SemiImplicit => {
                let g_new = self.adapt(s, v / g_now, g_raw, n2);
                self.clamp_gain(g_new)
            }
        };
        let u = v / g;
        let tol = 1e-12 * self.p.g_hat_max;
        if (g - self.p.g_hat_min).abs() <= tol || (g - self.p.g_hat_max).abs() <= tol {
            self.samples_on_bound += 1;
        }
        self.g_hat = g;
        self.z_used = z;
        self.last_y = pos;
        self.u_cmd = u;
        self.pending = true;
        self.sample += 1;
        u
    }

    fn applied(&mut self, u_applied: f64) {
        self.eso.update(self.last_y, u_applied);
        self.pending = false;
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.z_used[0],
            vel: self.z_used[1],
            disturbance: self.z_used[2] + self.ctx.gravity,
            gain: self.g_hat,
            weight_norm: self.rbf.weight_norm(),
            switching_gain: 0.0,
        }
    }

    fn clone_box(&self) -> Box<dyn AxisLaw> {
        Box::new(self.clone())
    }

    fn take_notice(&mut self) -> Option<String> {
        if self.notice_state != NOTICE_PENDING {
            return None;
        }
        self.notice_state = NOTICE_TAKEN;
        let which = if self.first_proj_bound <= self.p.g_hat_min {
            "lower bound g_hat_min"
        } else {
            "upper bound g_hat_max"
        };
        Some(format!(
            "The projection of the gain estimate on axis {} activated for the first time at sample {} after reset (t - t0 = {:.3} s): the network output {:.6} 1/kg was clamped to the {which} = {:.6} 1/kg.",
            self.ctx.axis.name(),
            self.first_proj_sample,
            self.first_proj_sample as f64 * self.ctx.dt,
            self.first_proj_value,
            self.first_proj_bound
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::law::Axis;

    use crate::control::differentiator::testkit::ctx;

    #[test]
    fn zero_error_at_hover_gives_exactly_the_weight() {
        for adaptation in Adaptation::ALL {
            let p = EsoRbfParams {
                adaptation,
                ..EsoRbfParams::preset()
            };
            for axis in Axis::ALL {
                let mut law = EsoRbf::new(&p, &ctx(axis)).unwrap();
                let r = AxisReference {
                    pos: 1.0,
                    vel: 0.0,
                    acc: 0.0,
                };
                law.reset(1.0, &r);
                let want = if axis == Axis::Z { 1.2 * 9.8 } else { 0.0 };
                let u = law.update(1.0, &r);
                assert!((u - want).abs() < 1e-12, "{axis:?} {adaptation:?}: u = {u}");
                let e = law.estimates();
                assert!((e.gain - 1.0 / 1.2).abs() < 1e-15);
                assert!(e.disturbance.abs() < 1e-12 && (e.pos - 1.0).abs() < 1e-12 && e.vel == 0.0);
                assert!(law.take_notice().is_none());
            }
        }
    }

    /// Hover on an exact double integrator with the nominal mass, no disturbance, starting at
    /// zero error: the semi-implicit update keeps `u_z = mg` to rounding for 20 s; the explicit
    /// (forward-Euler) update of eq. (22) with γ = 1000 is unstable at this equilibrium — the
    /// rounding residue grows into the limit cycle of errata item 10, bounded only by the
    /// projection of Ĝ.
    #[test]
    fn hover_equilibrium_is_stable_only_with_the_semi_implicit_update() {
        let mut dev = [0.0f64; 2];
        for (i, adaptation) in Adaptation::ALL.into_iter().enumerate() {
            let p = EsoRbfParams {
                adaptation,
                ..EsoRbfParams::preset()
            };
            let mut law = EsoRbf::new(&p, &ctx(Axis::Z)).unwrap();
            let r = AxisReference {
                pos: 1.0,
                vel: 0.0,
                acc: 0.0,
            };
            law.reset(1.0, &r);
            let (mut x, mut v, dt) = (1.0f64, 0.0f64, 1e-3);
            for _ in 0..20_000 {
                let u = law.update(x, &r);
                dev[i] = dev[i].max((u - 11.76).abs());
                law.applied(u);
                let a = u / 1.2 - 9.8;
                x += v * dt + 0.5 * a * dt * dt;
                v += a * dt;
            }
        }
        println!(
            "eso_rbf hover from zero error, 20 s: max |u_z − mg| explicit = {:.3e} N, semi-implicit = {:.3e} N",
            dev[0], dev[1]
        );
        assert!(dev[1] < 1e-9, "semi-implicit drifted by {}", dev[1]);
        assert!(
            dev[0] > 1.0,
            "explicit update unexpectedly stable ({})",
            dev[0]
        );
    }

    fn drive(law: &mut EsoRbf, n: usize) -> Vec<f64> {
        let mut out = Vec::new();
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let r = AxisReference {
                pos: 0.5 * libm::sin(2.0 * t),
                vel: libm::cos(2.0 * t),
                acc: -2.0 * libm::sin(2.0 * t),
            };
            let u = law.update(0.05 * t, &r);
            law.applied(u.clamp(-30.0, 30.0));
            out.push(u);
        }
        out
    }

    #[test]
    fn explicit_and_semi_implicit_differ_but_agree_without_adaptation() {
        let c = ctx(Axis::Z);
        let mk = |adaptation, gamma| {
            let mut l = EsoRbf::new(
                &EsoRbfParams {
                    adaptation,
                    gamma,
                    ..EsoRbfParams::preset()
                },
                &c,
            )
            .unwrap();
            l.reset(0.0, &AxisReference::default());
            l
        };
        let a = drive(&mut mk(Adaptation::Explicit, 1000.0), 300);
        let b = drive(&mut mk(Adaptation::SemiImplicit, 1000.0), 300);
        let diff = a
            .iter()
            .zip(&b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            diff > 1e-3,
            "explicit and semi-implicit gave the same controls (max diff {diff})"
        );
        // With γ = 0 the weights never move and the two orders are the same law.
        let a = drive(&mut mk(Adaptation::Explicit, 0.0), 300);
        let b = drive(&mut mk(Adaptation::SemiImplicit, 0.0), 300);
        assert_eq!(a, b);
    }

    #[test]
    fn gain_stays_in_bounds_under_hostile_inputs() {
        for adaptation in Adaptation::ALL {
            let p = EsoRbfParams {
                adaptation,
                ..EsoRbfParams::preset()
            };
            let mut law = EsoRbf::new(&p, &ctx(Axis::Z)).unwrap();
            law.reset(0.0, &AxisReference::default());
            let mut seen_min = false;
            let mut seen_max = false;
            for k in 0..20_000u64 {
                // Huge alternating errors, jumps of the reference, small errors in between.
                let mag = [1e-3, 0.3, 3.0, 50.0, 1e4, 1e7][(k % 6) as usize];
                let sign = if (k / 7) % 2 == 0 { 1.0 } else { -1.0 };
                let r = AxisReference {
                    pos: sign * mag,
                    vel: -sign * mag * 0.5,
                    acc: sign * 10.0,
                };
                let y = -sign * ((k % 13) as f64);
                let u = law.update(y, &r);
                assert!(u.is_finite(), "sample {k}: u = {u}");
                let e = law.estimates();
                assert!(
                    e.gain >= p.for_nominal_gain(1.0 / 1.2).g_hat_min
                        && e.gain <= p.for_nominal_gain(1.0 / 1.2).g_hat_max,
                    "sample {k}: Ĝ = {}",
                    e.gain
                );
                // Cap, then at most one correction along h of norm ≤ cap + Ĝ_max/‖h‖.
                let bound = 2.0 * p.weight_norm_max
                    + p.for_nominal_gain(1.0 / 1.2).g_hat_max / H_NORM2_MIN.sqrt();
                assert!(
                    e.weight_norm.is_finite() && e.weight_norm <= bound,
                    "{}",
                    e.weight_norm
                );
                assert!(law.weights().iter().all(|w| w.is_finite()));
                seen_min |= e.gain == p.for_nominal_gain(1.0 / 1.2).g_hat_min;
                seen_max |= e.gain == p.for_nominal_gain(1.0 / 1.2).g_hat_max;
                // The applied force is limited, as the allocation would.
                law.applied(u.clamp(0.0, 30.0));
                assert!(law.eso.z().iter().all(|z| z.is_finite()));
            }
            assert!(
                seen_min && seen_max,
                "{adaptation:?}: the hostile sequence never reached both bounds"
            );
            assert!(law.samples_on_bound() > 0);
            let msg = law.take_notice().expect("projection notice");
            assert!(msg.contains("axis z") && msg.contains("sample"), "{msg}");
            assert!(law.take_notice().is_none(), "notice given twice");
        }
    }

    /// A 1-D double integrator with a 30 % heavier vehicle than nominal and a sinusoidal
    /// disturbance: the law tracks a sine with a small error.
    #[test]
    fn tracks_on_a_double_integrator_with_wrong_mass() {
        for adaptation in Adaptation::ALL {
            let p = EsoRbfParams {
                adaptation,
                ..EsoRbfParams::preset()
            };
            let mut law = EsoRbf::new(&p, &ctx(Axis::Z)).unwrap();
            let (mut x, mut v) = (0.0, 0.0);
            let m_true = 1.56;
            let dt = 1e-3;
            let reference = |t: f64| AxisReference {
                pos: 1.0 + libm::sin(0.5 * t),
                vel: 0.5 * libm::cos(0.5 * t),
                acc: -0.25 * libm::sin(0.5 * t),
            };
            law.reset(x, &reference(0.0));
            let mut max_late = 0.0f64;
            for k in 0..30_000 {
                let t = k as f64 * dt;
                let r = reference(t);
                let u = law.update(x, &r).clamp(0.0, 30.0);
                law.applied(u);
                let sub = 10;
                let h = dt / sub as f64;
                for j in 0..sub {
                    let tt = t + j as f64 * h;
                    let a = u / m_true - 9.8 + 1.0 * libm::cos(0.7 * tt) + 0.5;
                    x += v * h + 0.5 * a * h * h;
                    v += a * h;
                }
                if t > 10.0 {
                    max_late = max_late.max((r.pos - x).abs());
                }
            }
            println!("eso_rbf 1-D, m = 1.56 kg vs nominal 1.2 kg, {adaptation:?}: max |e| after 10 s = {max_late:.4} m");
            assert!(max_late < 0.02, "{adaptation:?}: {max_late}");
        }
    }

    /// The law-specific checks (the conformance suite covers 0, negative and NaN gains): the
    /// projection interval must be ordered and contain the nominal gain; the adaptation
    /// enumeration round-trips.
    #[test]
    fn validation_of_the_projection_interval() {
        let d = EsoRbfParams::preset();
        assert!(d.validate().is_ok());
        let e = EsoRbfParams {
            g_hat_min: 2.0,
            g_hat_max: 1.0,
            ..d
        }
        .validate()
        .unwrap_err();
        assert!(
            e.contains("g_hat_max = 1 is invalid: it must exceed g_hat_min = 2"),
            "{e}"
        );
        assert_eq!(
            EsoRbfParams { omega_o: -3.0, ..d }.validate().unwrap_err(),
            "Parameter omega_o = -3 is invalid: the observer bandwidth must be positive."
        );
        // Nominal gain outside the bounds.
        let e = EsoRbf::new(
            &EsoRbfParams {
                g_hat_min: 1.0,
                g_hat_max: 2.0,
                ..d
            },
            &ctx(Axis::X),
        )
        .unwrap_err();
        assert!(e.contains("outside"), "{e}");
        for a in Adaptation::ALL {
            assert_eq!(Adaptation::from_index(a.index()), Some(a));
            assert_eq!(Adaptation::from_name(a.name()), Some(a));
        }
        assert_eq!(Adaptation::from_index(3), None);
    }

    #[test]
    fn xi_is_the_lyapunov_solution() {
        let law = EsoRbf::new(&EsoRbfParams::preset(), &ctx(Axis::X)).unwrap();
        let (a, b) = law.xi();
        assert!((a - 0.1).abs() < 1e-14 && (b - 0.075).abs() < 1e-14);
    }
}
