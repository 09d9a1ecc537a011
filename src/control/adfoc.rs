//! Adaptive fractional-order sliding-mode backstepping control (the paper's "ADFOC" baseline,
//! Case 3, ref. 40).
//!
//! # Published form
//!
//! Structure after Mofid & Mobayen, "Robust fractional-order sliding mode tracker for quad-rotor
//! UAVs: event-triggered adaptive backstepping approach under disturbance and uncertainty",
//! Aerosp. Sci. Technol. 146, 108916 (2024) (ref. 40): backstepping errors, a fractional-order
//! sliding surface on the second error, an adaptive switching gain with σ-modification
//! (Ioannou & Sun, *Robust Adaptive Control*, 1996, §8.4.1) and a smooth switching function.
//! The event trigger of ref. 40 is not part of the paper's comparison and is not implemented
//! (the law runs every sample). The fractional operators are Grünwald–Letnikov with a finite
//! memory ([`fractional`](super::fractional); Podlubny 1999). For the axis model
//! `ẍ = b0·u − g + d`:
//!
//! ```text
//!   e1 = x − x_d,   α1 = ẋ_d − c1 e1,   e2 = v̂ − α1,   α̇1 = ẍ_d − c1 (v̂ − ẋ_d)
//!   s  = e2 + λ D^{a−1} e2                       (a ∈ (0, 1): D^{a−1} an order-(1−a) integral)
//!   u  = (α̇1 − e1 − c2 e2 − λ D^a e2 − ρ̂ tanh(s/ε) + g) / b0
//!   dρ̂/dt = γ (|s| − σ ρ̂)
//! ```
//!
//! x is the measured position, v̂ the velocity of the shared state observer
//! ([`Differentiator`], no disturbance state); gravity is compensated explicitly; there is no
//! disturbance estimate (ρ̂ is a robust gain, not an estimate of d).
//!
//! # Lyapunov derivation (brief)
//!
//! ė1 = e2 − c1 e1. Since d/dt D^{a−1} = D^a, ṡ = ė2 + λ D^a e2 = b0 u − g + d − α̇1 + λ D^a e2,
//! and with the law above `ṡ = −e1 − c2 e2 − ρ̂ tanh(s/ε) + d`. Take
//! `V = ½e1² + ½s² + (1/2γ) ρ̃²`, ρ̃ = ρ̂ − ρ*, ρ* ≥ sup|d|, and write ζ = D^{a−1} e2, s = e2 + λζ:
//!
//! ```text
//!   V̇ = −c1 e1² + e1 e2 + s(−e1 − c2 e2 + d − ρ̂ tanh(s/ε)) + ρ̃ (|s| − σ ρ̂)
//!     = −c1 e1² − c2 e2² − λζ (e1 + c2 e2) + s d − ρ̂ s tanh(s/ε) + (ρ̂ − ρ*)|s| − σ ρ̃ ρ̂
//!     ≤ −c1 e1² − c2 e2² − (σ/2) ρ̃² − (ρ* − |d|)|s| + 0.2785 ε ρ̂ + (σ/2) ρ*² − λζ (e1 + c2 e2)
//! ```
//!
//! using |s| − s tanh(s/ε) ≤ 0.2785 ε (Polycarpou & Ioannou 1996) and −σρ̃ρ̂ ≤ −(σ/2)ρ̃² +
//! (σ/2)ρ*². The −e1 term cancels the backstepping coupling exactly for e2; the fractional part
//! of s leaves the cross term λζ(e1 + c2 e2), bounded because the finite memory bounds ζ
//! (|ζ| ≤ L^{1−a}/Γ(2−a) · sup|e2| over the window L) — by Young's inequality it is absorbed up
//! to a constant. So V̇ ≤ −κ V + δ: **uniform ultimate boundedness**, not asymptotic stability
//! (as for the paper's own Theorem 2, errata 9), and ρ̂ stays bounded with
//! `0 ≤ ρ̂ ≤ max(ρ̂(0), sup|s|/σ)`. (The derivation takes v̂ = v; the observer's velocity
//! error, bounded by 2 sup|d|/ω, enters as one more bounded perturbation.)
//!
//! # Discretisation
//!
//! D^{a−1} e2 and D^a e2 are GL sums over one shared ring buffer of e2 (one pass computes both;
//! by default in their sum-of-exponentials form, which shares its modes between the two).
//! ρ̂ is integrated exactly over each sample with |s| held (ZOH):
//! `ρ̂_k = e^{−γσh} ρ̂_{k−1} + (1 − e^{−γσh}) |s_{k−1}|/σ`, then u_k uses ρ̂_k. The sampled law
//! has an implicit loop through λ D^a e2 (its newest weight is h^{−a}): e2 then obeys
//! roughly `e2_{k+1} = (1 − c)e2_k + 0.8c e2_{k−1} + …` with `c = λ h^{1−a}`, which leaves the
//! unit circle at c ≈ 1.1; `new` refuses `λ h^{1−a} > 0.5` (λ > 2 at 1 kHz, a = 0.8).
//!
//! **Start of the memory.** By default reset clears the memory: the GL lower terminal is the
//! reset instant (the textbook operator). An initial error then makes e2 jump from "0 before"
//! to e2(0) = c1 e1(0), and D^a of that step is `h^{−a} e2(0)` at the first sample, decaying
//! like k^{−a}: a 1 m error kicks u by λ h^{−a} e2(0)/b0 ≈ 600 N for a few samples (measured
//! 611 N in `steady_history_avoids_the_initial_kick`; Case 3's 4 m start in y asks for
//! ≈ 2400 N). The vehicle's thrust/tilt limits clip it and [`AxisLaw::applied`] tells the
//! observer; on the toy with |u| clipped at 12 N the 1 m step then settles (2 %) in 1.9 s
//! with 0.4 % overshoot. The alternative `adfoc_steady_history = true` fills the memory with
//! e2(0), as if the error had been steady for the memory length: no kick (max |u| 8.5 N),
//! but the fictitious history inflates the fractional integral in s for ≈ L, giving 11 %
//! overshoot, 4.4 s settling and a 3× larger ρ̂ peak on the same step. With zero initial
//! error both are identical.
//!
//! # Parameters ([`AdfocParams`])
//!
//! **Defaults.** The FMU's start values of this law's gains are the committed tuning on real
//! rotors (`scripts/quadsim/tuned/adfoc.json`: `scripts/fly tune all --params realistic`); the
//! values in this table are the published ones, each parameter's preset (the parameter set
//! `paper`).
//!
//! | name | unit | published | meaning |
//! |---|---|---|---|
//! | `adfoc_c1` | 1/s | 2 | backstepping gain on e1 |
//! | `adfoc_c2` | 1/s | 3 | backstepping gain on e2 |
//! | `adfoc_lambda` | s^{a−1} | 1 | weight λ of the fractional integral in s |
//! | `adfoc_order` | – | 0.8 | fractional order a ∈ (0, 1) |
//! | `adfoc_gamma` | 1/s² | 5 | adaptation rate γ of ρ̂ |
//! | `adfoc_sigma` | s | 0.05 | σ-modification (leakage) |
//! | `adfoc_epsilon` | m/s | 0.2 | width ε of tanh(s/ε) |
//! | `adfoc_rho0` | m/s² | 0 | initial switching gain ρ̂(0) |
//! | `adfoc_memory_length` | samples | 5000 | GL memory (5 s at 1 kHz) |
//! | `adfoc_steady_history` | – | false | true: reset fills the memory with the initial e2 instead of clearing it (see above) |
//! | `adfoc_observer_omega` | rad/s | 40 | bandwidth of the velocity observer |
//! | `adfoc_fractional_method` | – | sum_of_exponentials | how the two GL sums are evaluated: `sum_of_exponentials` ([`SoeBasis`], ~40 modes, cost logarithmic in the memory; weights within 5e−8, Case 1/2/3 RMSE within 4.6e−10 relative of `exact`) or `exact` (the sums over the whole memory, linear in it) |
//!
//! # Tuning procedure (how the published values were chosen)
//!
//! 1. c1, c2 from the linear backstepping part: the errors obey
//!    [ė1; ė2] = [[−c1, 1], [−1, −c2]] [e1; e2], characteristic s² + (c1 + c2)s + c1c2 + 1.
//!    c1 = 2, c2 = 3 give s² + 5s + 7 (ωn = 2.6 rad/s, ζ = 0.94), the size of the paper's
//!    PD law s² + 8s + 5.
//! 2. a = 0.8: D^{a−1} is an order-0.2 integral — a mild integral action on e2 inside s;
//!    λ = 1 weights it so that a constant e2 adds 1.5 e2 to s after 5 s (the memory), and keeps
//!    λh^{1−a} = 0.25, well inside the discrete limit.
//! 3. γ, σ: at equilibrium ρ̂ = |s|/σ; σ = 0.05 s lets a residual |s| = 0.2 m/s sustain
//!    ρ̂ = 4 m/s² (the payload-size disturbance), and γσ = 0.25 1/s forgets a transient's gain in
//!    ≈ 4 s. γ = 5 makes ρ̂ grow by ≈ 5 m/s² per (m/s·s) of |s|.
//! 4. ε = 0.2 m/s: with ρ̂ ≈ 4 the in-layer gain ρ̂/ε ≈ 20 1/s on s stays ≈ 1/2 of the observer
//!    bandwidth, so no chattering.
//! 5. ρ̂(0) = 0: the switching gain is earned by the adaptation (no prior bound on d is assumed).
//!
//! The lead's closed-loop grid search refines c1, c2, γ, σ, ε around these values.

use super::differentiator::{check_omega, Differentiator};
use super::fractional::{check_config, GlMemory, GlWeights, SoeBasis, SoeState, SoeWeights};
use super::law::{require, require_positive, AxisContext, AxisEstimates, AxisLaw, AxisReference};
use super::smc::check_context;
use fmi2::variables::{Kind, Variable, DIMENSIONLESS};

const P: Kind = Kind::FixedParameter;

/// Largest accepted `λ h^{1−a}` (the sampled law's implicit loop gain through λ D^a e2).
pub const MAX_FRACTIONAL_LOOP_GAIN: f64 = 0.5;

/// Largest accepted `adfoc_memory_length` × samples per millisecond: the Grünwald–Letnikov sums
/// cost `adfoc_memory_length` terms per sample and axis, so this bounds the work of a 1 ms
/// `fmi2DoStep` (about 10 ms at the bound). At 1 kHz every memory up to
/// [`MAX_MEMORY_LENGTH`](super::fractional::MAX_MEMORY_LENGTH) is accepted; at the shortest
/// sample period (1 µs) up to 1000 samples.
pub const MAX_MEMORY_TERMS_PER_MS: f64 = 1e6;
fmi2::enumeration! {
    /// How the two Grünwald–Letnikov sums are evaluated (an FMI enumeration, 1-based).
    #[derive(Default)]
    FractionalMethod, "fractional_method", "FractionalMethod", "Evaluation of the Gruenwald-Letnikov sums." {
        /// The exact sums over the whole memory: `adfoc_memory_length` multiply-adds per sample.
        Exact = 1, "exact", "The exact GL sums over the whole memory (cost linear in adfoc_memory_length).";
        /// Sum-of-exponentials compression of the weights ([`SoeBasis`]): cost logarithmic in the
        /// memory. The default: Case 1/2/3 RMSE within 4.6e−10 (relative) of the exact sums.
        #[default]
        SumOfExponentials = 2, "sum_of_exponentials", "Sum-of-exponentials compression of the GL weights (cost logarithmic in adfoc_memory_length; relative weight error below 1e-4).";
    }
}

fmi2::block! {
    /// Parameters of the ADFOC (see the module docs for units and the tuning procedure).
    #[derive(Copy)]
    pub struct AdfocParams {
        /// Backstepping gain on e1, 1/s.
        pub adfoc_c1: f64 = 44 => Variable::real(P, 1.7980295193440974, "1/s", "adfoc: backstepping gain on e1.").min(0.0).max(10000.0).preset(2.0).tune_log(0.3, 10.0),
        /// Backstepping gain on e2, 1/s.
        pub adfoc_c2: f64 = 45 => Variable::real(P, 7.596044367266323, "1/s", "adfoc: backstepping gain on e2.").min(0.0).max(10000.0).preset(3.0).tune_log(0.3, 20.0),
        /// Weight of the fractional integral in s, s^{a−1}.
        pub adfoc_lambda: f64 = 46 => Variable::real(P, 0.10089635260642703, DIMENSIONLESS, "adfoc: weight of the fractional integral in the surface s = e2 + lambda D^(a-1) e2. Its SI unit, s^(a-1) with a = adfoc_order, depends on that parameter and has no fixed FMI unit: declared dimensionless, applied to SI values.").min(0.0).max(1000.0).preset(1.0).tune_log(0.1, 10.0),
        /// Fractional order a ∈ (0, 1).
        pub adfoc_order: f64 = 47 => Variable::real(P, 0.8, DIMENSIONLESS, "adfoc: fractional order a in (0, 1); the surface uses D^(a-1).").min(0.0).max(1.0),
        /// Adaptation rate γ, 1/s².
        pub adfoc_gamma: f64 = 48 => Variable::real(P, 0.7542260203614817, "1/s2", "adfoc: adaptation rate gamma of the switching gain, d(rho)/dt = gamma (|s| - sigma rho).").min(0.0).max(1000000.0).preset(5.0).tune_log(0.1, 100.0),
        /// σ-modification, s.
        pub adfoc_sigma: f64 = 49 => Variable::real(P, 0.07914579460108966, "s", "adfoc: sigma-modification of the adaptive gain.").min(0.0).max(1000.0).preset(0.05).tune_log(0.01, 10.0),
        /// Width of tanh(s/ε), m/s.
        pub adfoc_epsilon: f64 = 50 => Variable::real(P, 0.14259031028791058, "m/s", "adfoc: width of the smooth switching function tanh(s/epsilon).").min(0.0).max(1000.0).preset(0.2).tune_log(0.01, 2.0),
        /// Initial switching gain ρ̂(0), m/s².
        pub adfoc_rho0: f64 = 51 => Variable::real(P, 0.0, "m/s2", "adfoc: initial switching gain.").min(0.0).max(10000.0),
        /// GL memory in samples.
        pub adfoc_memory_length: usize = 5 => Variable::integer(P, 5000, "adfoc: Gruenwald-Letnikov memory in samples (5000 = 5 s at 1 kHz).").min(1.0).max(600000.0),
        /// Reset fills the GL memory with the initial e2 (a steady history) instead of leaving it
        /// empty (lower terminal at the reset).
        pub adfoc_steady_history: bool = 3 => Variable::boolean(P, false, "adfoc: fill the fractional memory with the initial error at reset."),
        /// Velocity-observer bandwidth, rad/s.
        pub adfoc_observer_omega: f64 = 52 => Variable::real(P, 36.209486944215556, "rad/s", "adfoc: bandwidth of the velocity observer.").min(0.0).max(10000.0).preset(40.0).tune_log(5.0, 100.0),
        /// How the GL sums are evaluated.
        pub adfoc_fractional_method: FractionalMethod = 30 => Variable::enumeration_of::<FractionalMethod>(P, 2, "adfoc: evaluation of the Gruenwald-Letnikov sums: sum_of_exponentials (default; cost logarithmic in the memory, RMSE within 1e-9 of exact) or exact (linear in the memory)."),
    }
}
impl AdfocParams {
    /// Checks every parameter; the message names the first bad one and its value.
    pub fn validate(&self) -> Result<(), String> {
        require_positive(
            "adfoc_c1",
            self.adfoc_c1,
            "the backstepping gain on the position error must be positive.",
        )?;
        require_positive(
            "adfoc_c2",
            self.adfoc_c2,
            "the backstepping gain on the velocity error must be positive.",
        )?;
        require(
            self.adfoc_lambda.is_finite() && self.adfoc_lambda >= 0.0,
            "adfoc_lambda",
            self.adfoc_lambda,
            "the weight of the fractional term must be zero or positive.",
        )?;
        require(
            self.adfoc_order > 0.0 && self.adfoc_order < 1.0,
            "adfoc_order",
            self.adfoc_order,
            "the fractional order must lie strictly between 0 and 1.",
        )?;
        require(
            self.adfoc_gamma.is_finite() && self.adfoc_gamma >= 0.0,
            "adfoc_gamma",
            self.adfoc_gamma,
            "the adaptation rate must be zero or positive.",
        )?;
        require_positive(
            "adfoc_sigma",
            self.adfoc_sigma,
            "the sigma-modification must be positive to keep the adaptive gain bounded.",
        )?;
        require_positive(
            "adfoc_epsilon",
            self.adfoc_epsilon,
            "the width of the smooth switching function must be positive.",
        )?;
        require(
            self.adfoc_rho0.is_finite() && self.adfoc_rho0 >= 0.0,
            "adfoc_rho0",
            self.adfoc_rho0,
            "the initial switching gain must be zero or positive.",
        )?;
        check_config(
            "adfoc_order",
            self.adfoc_order,
            1.0,
            "adfoc_memory_length",
            self.adfoc_memory_length,
        )?;
        check_omega("adfoc_observer_omega", self.adfoc_observer_omega, 1.0)
    }
}

/// Adaptive fractional-order sliding-mode backstepping law on one axis.
#[derive(Debug, Clone)]
pub struct Adfoc {
    params: AdfocParams,
    ctx: AxisContext,
    /// Weights of D^{a−1} and D^a.
    w_int: GlWeights,
    w_der: GlWeights,
    /// The sum-of-exponentials form of both (`adfoc_fractional_method = sum_of_exponentials`).
    soe: Option<Soe>,
    /// Exact ZOH factor e^{−γσh} of the ρ̂ update.
    rho_decay: f64,
    observer: Differentiator,
    memory: GlMemory,
    rho_hat: f64,
    s: f64,
    u: f64,
}

/// The SOE evaluation of D^{a−1} and D^a: shared modes, two coefficient sets, one state.
#[derive(Debug, Clone)]
struct Soe {
    basis: SoeBasis,
    int: SoeWeights,
    der: SoeWeights,
    state: SoeState,
}

/// The exact method saves what it always saved; the SOE method adds its mode sums after the
/// memory.
impl fmi2::persist::Persist for Adfoc {
    fn save(&self, w: &mut fmi2::persist::StateWriter) {
        self.observer.save(w);
        self.memory.save(w);
        if let Some(soe) = &self.soe {
            soe.state.save(w);
        }
        self.rho_hat.save(w);
        self.s.save(w);
        self.u.save(w);
    }

    fn load(
        &mut self,
        r: &mut fmi2::persist::StateReader<'_>,
    ) -> Result<(), fmi2::persist::StateError> {
        self.observer.load(r)?;
        self.memory.load(r)?;
        if let Some(soe) = &mut self.soe {
            soe.state.load(r)?;
        }
        self.rho_hat.load(r)?;
        self.s.load(r)?;
        self.u.load(r)
    }
}

impl Adfoc {
    pub fn new(params: &AdfocParams, ctx: &AxisContext) -> Result<Self, String> {
        let (params, ctx) = (*params, *ctx);
        params.validate()?;
        check_context(&ctx)?;
        let a = params.adfoc_order;
        let loop_gain = params.adfoc_lambda * libm::pow(ctx.dt, 1.0 - a);
        if loop_gain > MAX_FRACTIONAL_LOOP_GAIN {
            return Err(format!(
                "Parameter adfoc_lambda = {} is invalid at the sample period {} s: λ·dt^(1−a) = {loop_gain} exceeds {MAX_FRACTIONAL_LOOP_GAIN}: the sampled fractional-derivative term loses its stability margin (it diverges beyond about 1.1).",
                params.adfoc_lambda, ctx.dt
            ));
        }
        let n = params.adfoc_memory_length;
        let per_ms = n as f64 * (1e-3 / ctx.dt);
        if per_ms > MAX_MEMORY_TERMS_PER_MS * (1.0 + 1e-9) {
            return Err(format!(
                "Parameter adfoc_memory_length = {n} is invalid at the sample period {} s: the fractional sums would add {per_ms:.3e} terms per millisecond of simulated time on each axis (more than {MAX_MEMORY_TERMS_PER_MS:e}), so one 1 ms step could take seconds; shorten the memory or lengthen sample_period.",
                ctx.dt
            ));
        }
        let soe = match params.adfoc_fractional_method {
            FractionalMethod::Exact => None,
            FractionalMethod::SumOfExponentials => {
                let basis = SoeBasis::new(n, &[a - 1.0, a]);
                let int = SoeWeights::new(a - 1.0, ctx.dt, &basis).map_err(|e| {
                    format!("Parameter adfoc_fractional_method = sum_of_exponentials: {e}")
                })?;
                let der = SoeWeights::new(a, ctx.dt, &basis).map_err(|e| {
                    format!("Parameter adfoc_fractional_method = sum_of_exponentials: {e}")
                })?;
                Some(Soe {
                    state: SoeState::new(&basis),
                    basis,
                    int,
                    der,
                })
            }
        };
        let mut law = Self {
            soe,
            params,
            ctx,
            w_int: GlWeights::new(a - 1.0, ctx.dt, n),
            w_der: GlWeights::new(a, ctx.dt, n),
            rho_decay: libm::exp(-params.adfoc_gamma * params.adfoc_sigma * ctx.dt),
            observer: Differentiator::new(
                params.adfoc_observer_omega,
                ctx.nominal_gain,
                ctx.gravity,
                ctx.dt,
            ),
            memory: GlMemory::new(n),
            rho_hat: params.adfoc_rho0,
            s: 0.0,
            u: 0.0,
        };
        law.reset(0.0, &AxisReference::default());
        Ok(law)
    }

    pub fn params(&self) -> &AdfocParams {
        &self.params
    }

    /// The fractional sliding variable s of the last sample, m/s.
    pub fn sliding_variable(&self) -> f64 {
        self.s
    }

    /// The adaptive switching gain ρ̂, m/s².
    pub fn rho_hat(&self) -> f64 {
        self.rho_hat
    }
}

impl AxisLaw for Adfoc {
    fn reset(&mut self, pos: f64, reference: &AxisReference) {
        let vel = if reference.vel.is_finite() {
            reference.vel
        } else {
            0.0
        };
        self.observer.reset(pos, vel);
        // v̂ starts at the reference velocity, so e2(0) = c1 e1(0).
        let e2_0 = self.params.adfoc_c1 * (pos - reference.pos);
        if self.params.adfoc_steady_history && e2_0.is_finite() {
            self.memory.fill(e2_0);
            if let Some(soe) = &mut self.soe {
                soe.state.fill(&soe.basis, e2_0);
            }
        } else {
            self.memory.reset();
            if let Some(soe) = &mut self.soe {
                soe.state.reset();
            }
        }
        self.rho_hat = self.params.adfoc_rho0;
        self.s = 0.0;
        self.u = self.ctx.gravity / self.ctx.nominal_gain;
        self.observer.applied(self.u);
    }

    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64 {
        let p = &self.params;
        // ρ̂ over the last sample with |s_{k−1}| held (exact).
        let rho =
            self.rho_decay * self.rho_hat + (1.0 - self.rho_decay) * self.s.abs() / p.adfoc_sigma;
        if rho.is_finite() {
            self.rho_hat = rho;
        }
        self.observer.update(pos);
        let v = self.observer.vel();
        let e1 = pos - reference.pos;
        let alpha1 = reference.vel - p.adfoc_c1 * e1;
        let e2 = v - alpha1;
        let alpha1_dot = reference.acc - p.adfoc_c1 * (v - reference.vel);
        let e2 = if e2.is_finite() { e2 } else { 0.0 };
        let (frac_int, frac_der) = match &mut self.soe {
            None => {
                self.memory.push(e2);
                self.w_int.apply_pair(&self.w_der, &self.memory)
            }
            Some(soe) => {
                // f_{k−N}, the sample this push drops (0 while the memory is not full).
                let leaving = self.memory.get(self.memory.len() - 1).unwrap_or(0.0);
                self.memory.push(e2);
                soe.state.advance(&soe.basis, &self.memory, leaving);
                soe.state.apply_pair(&soe.int, &soe.der, &self.memory)
            }
        };
        let s = e2 + p.adfoc_lambda * frac_int;
        let switching = self.rho_hat * libm::tanh(s / p.adfoc_epsilon);
        let a_cmd = alpha1_dot - e1 - p.adfoc_c2 * e2 - p.adfoc_lambda * frac_der - switching
            + self.ctx.gravity;
        let u = a_cmd / self.ctx.nominal_gain;
        if s.is_finite() {
            self.s = s;
        }
        if u.is_finite() {
            self.u = u;
        }
        // Held by the observer unless `applied` reports something else.
        self.observer.applied(self.u);
        self.u
    }

    fn applied(&mut self, u_applied: f64) {
        if u_applied.is_finite() {
            self.observer.applied(u_applied);
        }
    }

    fn estimates(&self) -> AxisEstimates {
        AxisEstimates {
            pos: self.observer.pos(),
            vel: self.observer.vel(),
            disturbance: 0.0,
            gain: self.ctx.nominal_gain,
            weight_norm: 0.0,
            switching_gain: self.rho_hat,
        }
    }

    fn clone_box(&self) -> Box<dyn AxisLaw> {
        Box::new(self.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::differentiator::testkit::*;
    use crate::control::law::Axis;

    fn law(axis: Axis) -> Adfoc {
        Adfoc::new(&AdfocParams::preset(), &ctx(axis)).unwrap()
    }

    /// ρ̂ grows while |s| is large (a 3 m initial error), never exceeds the σ-modification
    /// bound max(ρ̂0, sup|s|/σ), and over a long run with a persistent disturbance settles at
    /// the σ-equilibrium mean ρ̂ ≈ mean|s|/σ instead of drifting.
    #[test]
    fn adaptive_gain_grows_then_stays_bounded() {
        let c = ctx(Axis::Z);
        let p = AdfocParams::preset();
        let mut l = law(Axis::Z);
        let reference = sine(1.0, 0.3, 0.0);
        let persistent = |t: f64| 3.0 + disturbance(t);
        let mut toy = Toy::new(&c, 3.0, 0.0);
        l.reset(3.0, &reference(0.0));
        let (mut rho_early, mut s_sup, mut rho_sup) = (0.0_f64, 0.0_f64, 0.0_f64);
        let (mut max_mid, mut max_late) = (0.0_f64, 0.0_f64);
        let (mut rho_sum, mut s_sum, mut n_late) = (0.0, 0.0, 0.0);
        let t_end = 100.0;
        for k in 0..(t_end / c.dt) as usize {
            let t = k as f64 * c.dt;
            let u = l.update(toy.pos, &reference(t));
            l.applied(u);
            let rho = l.estimates().switching_gain;
            let s = l.sliding_variable().abs();
            s_sup = s_sup.max(s);
            rho_sup = rho_sup.max(rho);
            if t <= 1.0 {
                rho_early = rho_early.max(rho);
            }
            if (30.0..60.0).contains(&t) {
                max_mid = max_mid.max(rho);
            }
            if t >= 60.0 {
                max_late = max_late.max(rho);
                rho_sum += rho;
                s_sum += s;
                n_late += 1.0;
            }
            toy.step(u, t, c.dt, &persistent);
        }
        let bound = p.adfoc_rho0.max(s_sup / p.adfoc_sigma);
        let (rho_mean, eq) = (rho_sum / n_late, s_sum / n_late / p.adfoc_sigma);
        eprintln!(
            "ADFOC ρ̂: max in the first 1 s {rho_early:.3}, overall {rho_sup:.3} (σ-bound sup|s|/σ = {bound:.1}); max over 30–60 s {max_mid:.3}, over 60–100 s {max_late:.3}; mean over 60–100 s {rho_mean:.3} vs mean|s|/σ {eq:.3}"
        );
        assert!(rho_early > 4.0, "ρ̂ did not grow: {rho_early}");
        assert!(rho_sup <= bound, "ρ̂ = {rho_sup} above the σ-bound {bound}");
        assert!(
            max_late <= 1.2 * max_mid,
            "ρ̂ drifts: {max_mid} then {max_late}"
        );
        assert!(
            (rho_mean / eq - 1.0).abs() < 0.1,
            "not at the σ-equilibrium: {rho_mean} vs {eq}"
        );
    }

    /// The sampled implicit loop through λ D^a e2: stable up to λ h^{1−a} ≈ 1.1 as derived in
    /// the module docs (λ = 4.4 bounded, λ = 4.8 diverges); `new` allows up to 0.5.
    #[test]
    fn discrete_limit_of_the_fractional_derivative_term() {
        let c = ctx(Axis::X);
        let run = |lam: f64| {
            let mut l = law(Axis::X);
            l.params.adfoc_lambda = lam;
            let reference = constant(1.0);
            let mut toy = Toy::new(&c, 0.0, 0.0);
            l.reset(0.0, &reference(0.0));
            let mut late = 0.0_f64;
            for k in 0..4000 {
                let t = k as f64 * c.dt;
                let u = l.update(toy.pos, &reference(t));
                l.applied(u);
                if k > 3000 {
                    late = late.max(u.abs());
                }
                toy.step(u, t, c.dt, &no_disturbance);
            }
            late
        };
        let (stable, unstable) = (run(4.4), run(4.8));
        eprintln!("ADFOC late |u|: λ = 4.4 → {stable:.3e} N, λ = 4.8 → {unstable:.3e} N");
        assert!(stable < 1.0 && unstable > 1e6);
    }

    /// A 1 m initial error: with an empty memory (default) the GL derivative of the e2 step
    /// kicks u by λ h^{−a} e2(0)/b0 at the first sample; the steady history avoids it.
    #[test]
    fn steady_history_avoids_the_initial_kick() {
        let c = ctx(Axis::X);
        let mut kicks = Vec::new();
        for steady in [true, false] {
            let p = AdfocParams {
                adfoc_steady_history: steady,
                ..AdfocParams::preset()
            };
            let mut l = Adfoc::new(&p, &c).unwrap();
            let out = simulate(
                &mut l,
                &c,
                0.0,
                0.0,
                &constant(1.0),
                &no_disturbance,
                5.0,
                |_, _| {},
            );
            kicks.push(out.iter().map(|s| s.u.abs()).fold(0.0, f64::max));
            assert!(out.last().unwrap().error().abs() < 0.05);
        }
        let expected = 1.0 * libm::pow(c.dt, -0.8) * 2.0 / c.nominal_gain;
        eprintln!(
            "ADFOC 1 m step, max |u|: steady history {:.2} N, empty memory {:.1} N (λh^(-a)e2(0)/b0 = {expected:.1})",
            kicks[0], kicks[1]
        );
        assert!(kicks[0] < 20.0);
        assert!(kicks[1] > 0.9 * expected);
    }

    /// The SOE method against the exact one on the toy (sine reference, disturbance, 3 m
    /// start, 20 s): the same control to a small fraction; the exact method is the default.
    #[test]
    fn sum_of_exponentials_follows_the_exact_sums() {
        assert_eq!(
            AdfocParams::preset().adfoc_fractional_method,
            FractionalMethod::SumOfExponentials
        );
        let c = ctx(Axis::Z);
        let reference = sine(1.0, 0.3, 0.0);
        let mut runs = Vec::new();
        for method in [FractionalMethod::Exact, FractionalMethod::SumOfExponentials] {
            for steady in [false, true] {
                let p = AdfocParams {
                    adfoc_fractional_method: method,
                    adfoc_steady_history: steady,
                    ..AdfocParams::preset()
                };
                let mut l = Adfoc::new(&p, &c).unwrap();
                let out = simulate(
                    &mut l,
                    &c,
                    3.0,
                    0.0,
                    &reference,
                    &disturbance,
                    20.0,
                    |_, _| {},
                );
                runs.push(out);
            }
        }
        for steady in 0..2 {
            let (e, f) = (&runs[steady], &runs[2 + steady]);
            let du = e
                .iter()
                .zip(f)
                .map(|(a, b)| (a.u - b.u).abs())
                .fold(0.0, f64::max);
            let umax = e.iter().map(|a| a.u.abs()).fold(0.0, f64::max);
            let de = e
                .iter()
                .zip(f)
                .map(|(a, b)| (a.error() - b.error()).abs())
                .fold(0.0, f64::max);
            eprintln!("ADFOC SOE vs exact (steady history {steady}): max |Δu| {du:.2e} N of {umax:.1}, max |Δe| {de:.2e} m");
            assert!(du <= 1e-5 * umax && de < 1e-7);
        }
    }

    /// The law-specific checks (the conformance suite covers 0, negative and NaN gains): the
    /// fractional order lies in (0, 1), and `new` refuses a λ beyond the sampled loop's limit
    /// that `validate` alone accepts.
    #[test]
    fn validate_checks_the_order_and_the_discrete_lambda_limit() {
        for (order, needle) in [(1.0, "adfoc_order = 1"), (1.5, "adfoc_order = 1.5")] {
            let p = AdfocParams {
                adfoc_order: order,
                ..AdfocParams::preset()
            };
            let e = p.validate().unwrap_err();
            assert!(e.contains(needle), "{e}");
            assert!(Adfoc::new(&p, &ctx(Axis::X)).is_err());
        }
        let p = AdfocParams {
            adfoc_rho0: 0.0,
            adfoc_lambda: 5.0,
            ..AdfocParams::preset()
        };
        assert!(p.validate().is_ok());
        let e = Adfoc::new(&p, &ctx(Axis::X)).unwrap_err();
        assert!(e.contains("adfoc_lambda = 5"), "{e}");
    }

    /// The parameter fuzz target's step-cost bound: the longest memory at the
    /// shortest sample period made one 1 ms step sum 6·10^8 terms per axis (seconds per step).
    #[test]
    fn memory_times_sample_rate_is_bounded() {
        let fast = AxisContext {
            dt: 1e-6,
            ..ctx(Axis::X)
        };
        let p = |n| AdfocParams {
            adfoc_memory_length: n,
            ..AdfocParams::preset()
        };
        if let Err(e) = Adfoc::new(&p(1000), &fast) {
            panic!("{e}");
        }
        let e = Adfoc::new(&p(1001), &fast).unwrap_err();
        assert!(
            e.contains("adfoc_memory_length = 1001") && e.contains("sample period 0.000001 s"),
            "{e}"
        );
        assert!(Adfoc::new(&p(600_000), &ctx(Axis::X)).is_ok());
    }
}
