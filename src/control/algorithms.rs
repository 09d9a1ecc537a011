//! The registry of position-control algorithms: one row per algorithm generates the
//! `algorithm` enumeration (Rust enum and FMU enumeration items), [`AlgorithmParams`] (every
//! algorithm's parameter block, whose fields are the FMU's gain variables) and the law builder.
//!
//! **Adding an algorithm** is one new file and two lines: write `src/control/NAME.rs` with a
//! parameter block (`fmi2::block!`, value references not used by any other variable — the
//! committed `modelDescription/QuadrotorController.vrs` lists the taken ones) and a law
//! implementing [`AxisLaw`] with the constructor `new(&Params, &AxisContext) -> Result<Self,
//! String>`; add `pub mod NAME;` to `control/mod.rs` and one row below. Then
//! `cargo run -p fmutool -- xml` regenerates the model description (and appends the new
//! variables to the `.vrs` list); the gains declared with a tuning box (`.tune_log(low, high)`)
//! are what `scripts/fly tune NAME` searches; the conformance suite (`control/conformance.rs`)
//! runs the new law through every test, and the Python tools find it in the model description.

use super::controller::{axis_contexts, ControllerParams};
use super::law::{AxisContext, AxisLaw};
use super::time_scale::{scaled_context, TimeScaled};
use super::{adfoc, eso_rbf, ladrc, mftsmc, smc};

/// Generates the enumeration, the parameter blocks and the builder from the rows.
macro_rules! algorithms {
    ($(
        $idx:literal $variant:ident $name:literal $family:literal, $field:ident: $params:ty => $new:path, $desc:literal;
    )+) => {
        fmi2::enumeration! {
            /// The `algorithm` enumeration: the position-control law (1-based, as the FMU
            /// exposes it).
            Algorithm, "algorithm", "Algorithm", "The position-control law." {
                $( $variant = $idx, $name, $desc; )+
            }
        }

        /// Each algorithm's family, `(name, family)`: `paper` (the paper's method), `baseline`
        /// (the paper's comparison laws and the classic PID) or `state_of_the_art` (what
        /// quadrotor practitioners fly today). The model description carries it on the
        /// `algorithm` variable; the comparison's verdicts group the rivals by it.
        pub const FAMILIES: &[(&str, &str)] = &[$( ($name, $family), )+];

        /// The controller's model description text, its list of laws from the rows below.
        pub const MODEL_DESCRIPTION: &str = concat!(
            "Quadrotor position controller of 'ESO based adaptive neural network control for a quadrotor against wind and payload disturbances' (ESO + adaptive RBF network, eqs. 4-22) and comparison controllers, the position law chosen by algorithm: ",
            $( $name, ", ", )+
            "each a law of its own; the paper's feedback-linearising attitude loop or a cascaded angle -> rate loop with a prioritised rotor mixer (inner_loop); the paper's reference trajectories or an external reference."
        );

        fmi2::block! {
            /// Every algorithm's gains; only the selected algorithm's are used (and validated).
            #[derive(Copy)]
            pub struct AlgorithmParams {}
            nested {
                $( pub $field: $params, )+
            }
        }

        /// `vars` with every algorithm's tuning boxes ([`fmi2::Variable::tune_log`], declared
        /// with the gains in the law's file) in the group of that algorithm's name: the gains
        /// `scripts/fly tune NAME` searches, read from the model description.
        pub fn name_tuning_groups(vars: &mut [fmi2::Variable]) {
            $(
                let own = <$params as fmi2::Block>::variables();
                for v in vars.iter_mut().filter(|v| own.iter().any(|o| o.name == v.name)) {
                    *v = v.tuning_group($name);
                }
            )+
        }

        /// The three axis laws of `algorithm`, built for the controller's sample period and
        /// nominal model, and flown at the position time scale in use
        /// ([`super::time_scale`]; unwrapped at 1). Fails with the law's own message for an
        /// invalid gain.
        pub fn build_laws(
            algorithm: Algorithm,
            p: &AlgorithmParams,
            controller: &ControllerParams,
        ) -> Result<[Box<dyn AxisLaw>; 3], String> {
            let scale = controller.position_time_scale_in_use();
            let ctx = axis_contexts(controller).map(|c| if scale == 1.0 { c } else { scaled_context(&c, scale) });
            let laws = match algorithm {
                $( Algorithm::$variant => per_axis(&p.$field, &ctx, $new), )+
            }?;
            Ok(if scale == 1.0 {
                laws
            } else {
                laws.map(|law| Box::new(TimeScaled::new(law, scale)) as Box<dyn AxisLaw>)
            })
        }
    };
}

algorithms! {
    1 EsoRbf "eso_rbf" "paper", eso_rbf: eso_rbf::EsoRbfParams => eso_rbf::EsoRbf::new, "The paper's ESO + adaptive RBF-network controller, eqs. (4)-(22).";
    2 Ladrc "ladrc" "baseline", ladrc: ladrc::LadrcParams => ladrc::Ladrc::new, "Linear ADRC, Gao's bandwidth form: the same ESO with a fixed input gain.";
    3 Smc "smc" "baseline", smc: smc::SmcParams => smc::Smc::new, "Classical sliding mode with a boundary layer, no disturbance estimate.";
    4 Mftsmc "mftsmc" "baseline", mftsmc: mftsmc::MftsmcParams => mftsmc::Mftsmc::new, "Model-free nonsingular terminal sliding mode with a time-delay estimate.";
    5 Adfoc "adfoc" "baseline", adfoc: adfoc::AdfocParams => adfoc::Adfoc::new, "Adaptive fractional-order sliding mode with backstepping (Gruenwald-Letnikov).";
    6 Pid "pid" "baseline", pid: super::pid::PidParams => super::pid::Pid::new, "PID with derivative on the measurement and back-calculation anti-windup (Astrom & Hagglund).";
    7 Geometric "geometric" "state_of_the_art", geometric: super::geometric::GeometricParams => super::geometric::Geometric::new, "Geometric tracking control on SE(3), position part (Lee, Leok & McClamroch 2010).";
    8 L1 "l1" "state_of_the_art", l1: super::l1::L1Params => super::l1::L1::new, "L1 adaptive augmentation of the geometric controller: state predictor, piecewise-constant adaptation, low-pass filter (Wu et al., L1Quad, 2023).";
    9 Indi "indi" "state_of_the_art", indi: super::indi::IndiParams => super::indi::Indi::new, "Incremental nonlinear dynamic inversion of the translational dynamics from the measured acceleration and thrust (Smeur et al. 2018, Tal & Karaman 2021).";
}

/// One law per axis, each built by the law's constructor.
fn per_axis<P, L: AxisLaw + 'static>(
    p: &P,
    ctx: &[AxisContext; 3],
    new: fn(&P, &AxisContext) -> Result<L, String>,
) -> Result<[Box<dyn AxisLaw>; 3], String> {
    let [x, y, z] = ctx;
    Ok([
        Box::new(new(p, x)?),
        Box::new(new(p, y)?),
        Box::new(new(p, z)?),
    ])
}
