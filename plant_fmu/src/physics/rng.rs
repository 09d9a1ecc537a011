//! Counter-based random numbers: a value is a pure function of (seed, stream, index).
//!
//! Every random process of the plant (white-noise wind, Dryden innovations, measurement
//! noise, push times and directions) draws its samples by *index on an absolute time grid*,
//! never from a sequential generator. That is what makes the plant's trajectory independent
//! of how the importer splits time into communication steps, and what lets a restored
//! FMU state continue bit for bit without saving generator state.
//!
//! The generator is SplitMix64 (Steele, Lea & Flood 2014) used as a hash: a stream's base
//! is derived from (seed, stream id) by two rounds of the SplitMix64 finaliser, and sample
//! `i` is `mix64(base + i·γ)` with γ the golden-ratio increment, i.e. exactly the `i`-th
//! output of a SplitMix64 generator started at `base`. SplitMix64 passes BigCrush; the
//! streams of different (seed, id) pairs start at unrelated 64-bit offsets, so overlaps within
//! any feasible simulation length are negligible (2⁻⁶⁴ per sample pair).

/// The SplitMix64 increment (2⁶⁴/φ, odd).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 output finaliser (a bijection on u64 with full avalanche).
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Stream identifiers: one per random process and axis, so no two processes ever share
/// samples even with the same seed.
pub mod streams {
    /// Paper white-noise wind, axis 0..3 added.
    pub const WHITE_WIND: u64 = 0x0100;
    /// Dryden turbulence innovations, axis 0..3 added.
    pub const DRYDEN: u64 = 0x0200;
    /// Measurement noise, channel 0..9 added (x y z phi theta psi phi_dot theta_dot psi_dot).
    pub const SENSOR: u64 = 0x0300;
    /// Push start times.
    pub const PUSH_TIME: u64 = 0x0400;
    /// Push directions.
    pub const PUSH_DIRECTION: u64 = 0x0401;
    /// Accelerometer noise, body axis 0..3 added.
    pub const ACCELEROMETER: u64 = 0x0500;
}

/// One independent random stream, addressed by a 64-bit sample index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stream {
    base: u64,
}

impl Stream {
    /// The stream `id` of the generator seeded with `seed` (the FMU's Integer `seed`,
    /// sign-extended, so every i32 is a distinct seed).
    pub fn new(seed: i32, id: u64) -> Self {
        let s = mix64((seed as i64 as u64) ^ 0x6A09_E667_F3BC_C909);
        Self {
            base: mix64(s.wrapping_add(id.wrapping_mul(0xD1B5_4A32_D192_ED03))),
        }
    }

    /// The raw 64-bit sample `index` (negative grid indices wrap, which is harmless).
    #[inline]
    pub fn bits(&self, index: i64) -> u64 {
        mix64(self.base.wrapping_add((index as u64).wrapping_mul(GAMMA)))
    }

    /// Uniform on [0, 1) with 53 random bits.
    #[inline]
    pub fn uniform(&self, index: i64) -> f64 {
        (self.bits(index) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform on [−1, 1).
    #[inline]
    pub fn symmetric(&self, index: i64) -> f64 {
        2.0 * self.uniform(index) - 1.0
    }

    /// Standard normal sample `index`: the normal quantile ([`normal_quantile`]) of the
    /// stream's sample `index` taken as a uniform on the open interval (0, 1), one uniform per
    /// Gaussian. Inversion instead of Box–Muller: 85 % of the samples cost a rational function
    /// and no logarithm or cosine, and each index still owns its own draw (|n| ≤ 8.3).
    #[inline]
    pub fn gaussian(&self, index: i64) -> f64 {
        // (k + ½)/2⁵³, k < 2⁵³: never 0 or 1, and symmetric about ½.
        let u = ((self.bits(index) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        normal_quantile(u)
    }
}

/// Φ⁻¹(p), the standard normal quantile for 0 < p < 1: Wichura's algorithm AS 241 (PPND16,
/// *Applied Statistics* 37(3), 1988, 477–484), relative error about 1e-16. Three rational
/// approximations: |p − ½| ≤ 0.425, then in `r = √(−ln min(p, 1 − p))` for r ≤ 5 and beyond.
// The coefficients as Wichura publishes them (20 digits), so they can be checked against the
// paper; the compiler rounds them to the nearest f64.
#[allow(clippy::excessive_precision)]
pub fn normal_quantile(p: f64) -> f64 {
    /// `c[0] + c[1] x + … + c[7] x⁷` (Horner).
    fn poly(c: &[f64; 8], x: f64) -> f64 {
        c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
    }
    const A: [f64; 8] = [
        3.387_132_872_796_366_608,
        133.141_667_891_784_377_45,
        1_971.590_950_306_551_442_7,
        13_731.693_765_509_461_125,
        45_921.953_931_549_871_457,
        67_265.770_927_008_700_853,
        33_430.575_583_588_128_105,
        2_509.080_928_730_122_672_7,
    ];
    const B: [f64; 8] = [
        1.0,
        42.313_330_701_600_911_252,
        687.187_007_492_057_908_3,
        5_394.196_021_424_751_107_7,
        21_213.794_301_586_595_867,
        39_307.895_800_092_710_61,
        28_729.085_735_721_942_674,
        5_226.495_278_852_854_561,
    ];
    const C: [f64; 8] = [
        1.423_437_110_749_683_577_34,
        4.630_337_846_156_545_295_9,
        5.769_497_221_460_691_405_5,
        3.647_848_324_763_204_605_04,
        1.270_458_252_452_368_382_58,
        0.241_780_725_177_450_611_77,
        0.022_723_844_989_269_184_583_3,
        7.745_450_142_783_414_076_4e-4,
    ];
    const D: [f64; 8] = [
        1.0,
        2.053_191_626_637_758_821_87,
        1.676_384_830_183_803_849_4,
        0.689_767_334_985_100_004_55,
        0.148_103_976_427_480_074_59,
        0.015_198_666_563_616_457_196_6,
        5.475_938_084_995_344_946e-4,
        1.050_750_071_644_416_843_24e-9,
    ];
    const E: [f64; 8] = [
        6.657_904_643_501_103_777_2,
        5.463_784_911_164_114_369_9,
        1.784_826_539_917_291_335_8,
        0.296_560_571_828_504_891_23,
        0.026_532_189_526_576_123_093,
        0.001_242_660_947_388_078_438_6,
        2.711_555_568_743_487_578_15e-5,
        2.010_334_399_292_288_132_65e-7,
    ];
    const F: [f64; 8] = [
        1.0,
        0.599_832_206_555_887_937_69,
        0.136_929_880_922_735_805_31,
        0.014_875_361_290_850_614_852_5,
        7.868_691_311_456_132_591e-4,
        1.846_318_317_510_054_681_8e-5,
        1.421_511_758_316_445_888_7e-7,
        2.044_263_103_389_939_785_64e-15,
    ];
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180_625 - q * q;
        return q * poly(&A, r) / poly(&B, r);
    }
    // The smaller tail; 1 − p is exact for p ≥ ½ (Sterbenz).
    let tail = if q < 0.0 { p } else { 1.0 - p };
    let r = (-libm::log(tail)).sqrt();
    let z = if r <= 5.0 {
        poly(&C, r - 1.6) / poly(&D, r - 1.6)
    } else {
        poly(&E, r - 5.0) / poly(&F, r - 5.0)
    };
    if q < 0.0 {
        -z
    } else {
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // First outputs of SplitMix64 seeded with 0 (state advanced before mixing), the
        // published reference sequence: proves `mix64` is the real finaliser.
        assert_eq!(mix64(GAMMA), 0xE220_A839_7B1D_CDAF);
        assert_eq!(mix64(GAMMA.wrapping_mul(2)), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn counter_based_and_reproducible() {
        let a = Stream::new(1, 7);
        let b = Stream::new(1, 7);
        for i in [-5i64, 0, 1, 1_000_000, i64::MAX] {
            assert_eq!(a.bits(i), b.bits(i));
            assert_eq!(a.gaussian(i).to_bits(), b.gaussian(i).to_bits());
        }
        // Order of evaluation does not matter: it is a function.
        let fwd: Vec<u64> = (0..100).map(|i| a.bits(i)).collect();
        let bwd: Vec<u64> = (0..100).rev().map(|i| a.bits(i)).collect();
        assert!(fwd.iter().eq(bwd.iter().rev()));
    }

    #[test]
    fn seeds_and_streams_differ() {
        let base = Stream::new(1, streams::DRYDEN);
        let other_seed = Stream::new(2, streams::DRYDEN);
        let other_stream = Stream::new(1, streams::DRYDEN + 1);
        let neg_seed = Stream::new(-1, streams::DRYDEN);
        let same = |s: &Stream| (0..1000).filter(|&i| s.bits(i) == base.bits(i)).count();
        assert_eq!(same(&other_seed), 0);
        assert_eq!(same(&other_stream), 0);
        assert_eq!(same(&neg_seed), 0);
        // Cross-correlation of two streams is ~ 0.
        let n = 100_000;
        let c: f64 = (0..n)
            .map(|i| base.gaussian(i) * other_stream.gaussian(i))
            .sum::<f64>()
            / n as f64;
        assert!(c.abs() < 0.015, "cross-correlation {c}");
    }

    #[test]
    fn uniform_and_gaussian_moments() {
        let s = Stream::new(42, 3);
        let n = 200_000;
        let (mut su, mut suu) = (0.0, 0.0);
        let (mut sg, mut sgg, mut sg4) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let u = s.uniform(i);
            assert!((0.0..1.0).contains(&u));
            let w = s.symmetric(i);
            assert!((-1.0..1.0).contains(&w));
            su += u;
            suu += u * u;
            let g = s.gaussian(i);
            assert!(g.is_finite());
            sg += g;
            sgg += g * g;
            sg4 += g * g * g * g;
        }
        let nf = n as f64;
        let mean_u = su / nf;
        let var_u = suu / nf - mean_u * mean_u;
        assert!((mean_u - 0.5).abs() < 0.003, "uniform mean {mean_u}");
        assert!(
            (var_u - 1.0 / 12.0).abs() < 0.001,
            "uniform variance {var_u}"
        );
        let mean_g = sg / nf;
        let var_g = sgg / nf - mean_g * mean_g;
        assert!(mean_g.abs() < 0.01, "gaussian mean {mean_g}");
        assert!((var_g - 1.0).abs() < 0.015, "gaussian variance {var_g}");
        let kurt = sg4 / nf / (var_g * var_g);
        assert!((kurt - 3.0).abs() < 0.1, "gaussian kurtosis {kurt}");
    }

    /// Φ⁻¹ against an independent implementation (SciPy's `scipy.special.ndtri`, Cephes), in all
    /// three regions, and its symmetry.
    #[test]
    fn normal_quantile_reference_values() {
        for (p, z) in [
            (0.5, 0.0),
            (0.975, 1.959_963_984_540_054),
            (0.8413447460685429, 1.0),
            (0.05, -1.644_853_626_951_472_7),
            (1e-10, -6.361_340_902_404_056),
            (1e-15, -7.941_345_326_170_998),
            (1.0 / (1u64 << 54) as f64, -8.292_361_075_813_597),
        ] {
            let got = normal_quantile(p);
            assert!(
                (got - z).abs() <= 4e-15 * z.abs().max(1.0),
                "p = {p:e}: {got} against {z}"
            );
        }
        // Exactly symmetric where 1 − p is exact (dyadic p, as every sample of `gaussian`).
        for k in 1..1024 {
            let p = k as f64 / 1024.0;
            assert_eq!(normal_quantile(p), -normal_quantile(1.0 - p), "{p}");
        }
        // Monotone across the region boundaries.
        for edge in [0.075, 0.925, libm::exp(-25.0)] {
            let below = normal_quantile(edge * (1.0 - 1e-12));
            let above = normal_quantile(edge * (1.0 + 1e-12));
            assert!(below < above, "{edge}: {below} {above}");
        }
    }

    #[test]
    fn neighbouring_samples_are_uncorrelated() {
        let s = Stream::new(9, 1);
        let n = 100_000;
        let c: f64 = (0..n)
            .map(|i| s.gaussian(i) * s.gaussian(i + 1))
            .sum::<f64>()
            / n as f64;
        assert!(c.abs() < 0.015, "lag-1 autocorrelation {c}");
    }
}
