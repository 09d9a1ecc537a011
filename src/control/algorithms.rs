//! The position-control algorithms the controller offers, and where each one's laws come from.
//! A new algorithm is a file with its law and one arm here; nothing else changes.

use super::adfoc::{Adfoc, AdfocParams};
use super::controller::{axis_contexts, eso_rbf_laws, ladrc_laws, ControllerParams};
use super::eso_rbf::EsoRbfParams;
use super::ladrc::LadrcParams;
use super::law::{AxisContext, AxisLaw};
use super::mftsmc::{Mftsmc, MftsmcParams};
use super::smc::{Smc, SmcParams};

/// The `algorithm` enumeration (1-based, as the FMU exposes it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// The paper's ESO + adaptive RBF-network law, eqs. (4)-(22).
    #[default]
    EsoRbf = 1,
    /// Linear ADRC (Gao's bandwidth parameterisation).
    Ladrc = 2,
    /// Classical sliding mode with a boundary layer.
    Smc = 3,
    /// Model-free terminal sliding mode.
    Mftsmc = 4,
    /// Adaptive fractional-order sliding mode with backstepping.
    Adfoc = 5,
}

impl Algorithm {
    pub const ALL: [Algorithm; 5] = [
        Algorithm::EsoRbf,
        Algorithm::Ladrc,
        Algorithm::Smc,
        Algorithm::Mftsmc,
        Algorithm::Adfoc,
    ];
    pub fn index(self) -> i32 {
        self as i32
    }
    pub fn from_index(i: i32) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.index() == i)
    }
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::EsoRbf => "eso_rbf",
            Algorithm::Ladrc => "ladrc",
            Algorithm::Smc => "smc",
            Algorithm::Mftsmc => "mftsmc",
            Algorithm::Adfoc => "adfoc",
        }
    }
    pub fn from_name(s: &str) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// Every algorithm's gains; only the selected algorithm's are used (and validated).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AlgorithmParams {
    pub eso_rbf: EsoRbfParams,
    pub ladrc: LadrcParams,
    pub smc: SmcParams,
    pub mftsmc: MftsmcParams,
    pub adfoc: AdfocParams,
}

fn per_axis<P: Copy, L: AxisLaw + 'static>(
    p: P,
    ctx: &[AxisContext; 3],
    new: impl Fn(P, AxisContext) -> Result<L, String>,
) -> Result<[Box<dyn AxisLaw>; 3], String> {
    let [x, y, z] = *ctx;
    Ok([
        Box::new(new(p, x)?),
        Box::new(new(p, y)?),
        Box::new(new(p, z)?),
    ])
}

/// The three axis laws of `algorithm`, built for the controller's sample period and nominal
/// model. Fails with the law's own message for an invalid gain.
pub fn build_laws(
    algorithm: Algorithm,
    p: &AlgorithmParams,
    controller: &ControllerParams,
) -> Result<[Box<dyn AxisLaw>; 3], String> {
    let ctx = axis_contexts(controller);
    match algorithm {
        Algorithm::EsoRbf => eso_rbf_laws(&p.eso_rbf, &ctx),
        Algorithm::Ladrc => ladrc_laws(&p.ladrc, &ctx),
        Algorithm::Smc => per_axis(p.smc, &ctx, Smc::new),
        Algorithm::Mftsmc => per_axis(p.mftsmc, &ctx, Mftsmc::new),
        Algorithm::Adfoc => per_axis(p.adfoc, &ctx, Adfoc::new),
    }
}
