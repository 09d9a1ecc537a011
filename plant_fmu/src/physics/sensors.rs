//! Measurement noise on the position, attitude and rate outputs, and the accelerometer.
//!
//! White Gaussian noise, one independent stream per channel, sampled on the absolute grid
//! `start_time + k·noise_period` and held in between. A sample is a pure function of
//! (seed, channel, k), so what a controller sees at a communication point does not depend
//! on how the importer reached it, and a restored state needs no generator state. Velocities
//! are not measured by the paper's setup (motion capture gives position; the ESO
//! reconstructs velocity), so they stay true.

use super::grid;
use super::rng::{streams, Stream};

/// Channels, in output order.
pub const CHANNELS: [&str; 9] = [
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "phi_dot",
    "theta_dot",
    "psi_dot",
];

/// The noise generator of the nine measured channels.
#[derive(Clone, Debug)]
pub struct SensorNoise {
    streams: [Stream; 9],
    /// Standard deviation per channel: m (position), rad (attitude), rad/s (rates).
    std: [f64; 9],
    origin: f64,
    period: f64,
}

impl SensorNoise {
    pub fn new(
        seed: i32,
        position_std: f64,
        attitude_std: f64,
        rate_std: f64,
        origin: f64,
        period: f64,
    ) -> Self {
        let std = std::array::from_fn(|c| match c / 3 {
            0 => position_std,
            1 => attitude_std,
            _ => rate_std,
        });
        Self {
            streams: std::array::from_fn(|c| Stream::new(seed, streams::SENSOR + c as u64)),
            std,
            origin,
            period,
        }
    }

    /// The noise of every channel at time `t` (s): m, rad, rad/s as the channel.
    pub fn at(&self, t: f64) -> [f64; 9] {
        let k = grid::floor_index(t, self.origin, self.period);
        std::array::from_fn(|c| self.std[c] * self.streams[c].gaussian(k))
    }
}

/// The accelerometer: the specific force in the body frame, as a strapdown MEMS accelerometer
/// at the centre of mass measures it,
///
/// ```text
///   f_meas = Rᵀ (a + g e_z) + b + n,     R = Rz(ψ) Ry(θ) Rx(φ)
/// ```
///
/// with `a` the vehicle's true acceleration (world frame, z up, m/s²: thrust, gravity and every
/// disturbance — wind, drag, cable, pushes — as the dynamics give it), `g e_z` the gravity it
/// does not feel, `b` a constant bias per body axis (`accel_bias_x/y/z`, m/s²) and `n` white
/// Gaussian noise of standard deviation `accel_noise_std` (m/s²) per axis, sampled on the
/// measurement-noise grid and held in between (only with `measurement_noise`). At rest and
/// level it reads `(0, 0, g)`. Its streams are its own, so switching it on changes no other
/// channel's noise. The true attitude rotates it (a real accelerometer is fixed to the body);
/// the attitude outputs' noise does not enter.
#[derive(Clone, Debug)]
pub struct Accelerometer {
    streams: [Stream; 3],
    /// Noise standard deviation, m/s² (0 without measurement noise).
    std: f64,
    /// Bias per body axis, m/s².
    bias: [f64; 3],
    origin: f64,
    period: f64,
}

impl Accelerometer {
    pub fn new(seed: i32, std: f64, bias: [f64; 3], origin: f64, period: f64) -> Self {
        Self {
            streams: std::array::from_fn(|c| Stream::new(seed, streams::ACCELEROMETER + c as u64)),
            std,
            bias,
            origin,
            period,
        }
    }

    /// The reading at time `t` (s) for the true world-frame acceleration `a` (m/s², z up), the
    /// true Euler angles `angles` (rad) and gravity `g` (m/s²): body-frame specific force, m/s².
    pub fn read(&self, t: f64, a: [f64; 3], angles: [f64; 3], g: f64) -> [f64; 3] {
        let f = [a[0], a[1], a[2] + g];
        let [(sphi, cphi), (sth, cth), (spsi, cpsi)] = angles.map(libm::sincos);
        // The columns of R: body x, y, z axes in world coordinates; Rᵀ f is f on each.
        let b1 = [cpsi * cth, spsi * cth, -sth];
        let b2 = [
            cpsi * sth * sphi - spsi * cphi,
            spsi * sth * sphi + cpsi * cphi,
            cth * sphi,
        ];
        let b3 = [
            cpsi * sth * cphi + spsi * sphi,
            spsi * sth * cphi - cpsi * sphi,
            cth * cphi,
        ];
        let dot = |b: [f64; 3]| b[0] * f[0] + b[1] * f[1] + b[2] * f[2];
        let k = grid::floor_index(t, self.origin, self.period);
        let body = [dot(b1), dot(b2), dot(b3)];
        std::array::from_fn(|c| {
            let n = if self.std > 0.0 {
                self.std * self.streams[c].gaussian(k)
            } else {
                0.0
            };
            body[c] + self.bias[c] + n
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_hold_and_independence() {
        let s = SensorNoise::new(1, 0.002, 0.003, 0.01, 0.0, 1e-3);
        let n = 100_000;
        let mut sum2 = [0.0; 9];
        let mut cross = 0.0;
        for k in 0..n {
            let t = k as f64 * 1e-3;
            let v = s.at(t);
            // Held within the sample period.
            assert_eq!(s.at(t + 0.3e-3), v);
            assert_eq!(s.at(t + 0.999e-3), v);
            for c in 0..9 {
                sum2[c] += v[c] * v[c];
            }
            cross += v[0] * v[1] / (0.002 * 0.002);
        }
        for c in 0..9 {
            let std = (sum2[c] / n as f64).sqrt();
            assert!(
                (std / s.std[c] - 1.0).abs() < 0.02,
                "channel {}: std {std} vs {}",
                CHANNELS[c],
                s.std[c]
            );
        }
        assert!((cross / n as f64).abs() < 0.015);
        // Reproducible, seed-dependent.
        let same = SensorNoise::new(1, 0.002, 0.003, 0.01, 0.0, 1e-3);
        let other = SensorNoise::new(2, 0.002, 0.003, 0.01, 0.0, 1e-3);
        assert_eq!(s.at(1.2345), same.at(1.2345));
        assert_ne!(s.at(1.2345), other.at(1.2345));
    }

    /// Level at rest it reads +g on body z; the bias adds per axis; tilted by φ about x the
    /// gravity it does not feel appears on body y and z; its noise has the declared spread.
    #[test]
    fn the_accelerometer_reads_the_specific_force_in_the_body_frame() {
        let g = 9.8;
        let a = Accelerometer::new(1, 0.0, [0.0; 3], 0.0, 1e-3);
        assert_eq!(a.read(0.5, [0.0; 3], [0.0; 3], g), [0.0, 0.0, g]);
        let biased = Accelerometer::new(1, 0.0, [0.1, -0.2, 0.3], 0.0, 1e-3);
        assert_eq!(
            biased.read(0.5, [0.0; 3], [0.0; 3], g),
            [0.1, -0.2, g + 0.3]
        );
        // Hover at roll φ: thrust T along b3 with a = 0 needs T = m g / cos φ; at rest with a
        // roll φ the reading is Rᵀ(g e_z) = (0, g sin φ, g cos φ).
        let phi = 0.3_f64;
        let r = a.read(0.0, [0.0; 3], [phi, 0.0, 0.7], g);
        assert!(r[0].abs() < 1e-15, "{r:?}");
        assert!((r[1] - g * libm::sin(phi)).abs() < 1e-12, "{r:?}");
        assert!((r[2] - g * libm::cos(phi)).abs() < 1e-12, "{r:?}");
        // Free fall reads zero whatever the attitude.
        let r = a.read(0.0, [0.0, 0.0, -g], [0.2, -0.4, 1.0], g);
        assert!(r.iter().all(|v| v.abs() < 1e-12), "{r:?}");
        // A horizontal acceleration of the level vehicle shows on the body axes by the yaw.
        let r = a.read(
            0.0,
            [1.0, 0.0, 0.0],
            [0.0, 0.0, std::f64::consts::FRAC_PI_2],
            g,
        );
        assert!(r[0].abs() < 1e-12 && (r[1] + 1.0).abs() < 1e-12, "{r:?}");
        let noisy = Accelerometer::new(3, 0.05, [0.0; 3], 0.0, 1e-3);
        let n = 50_000;
        let mut sum2 = [0.0; 3];
        for k in 0..n {
            let r = noisy.read(k as f64 * 1e-3, [0.0; 3], [0.0; 3], g);
            for c in 0..3 {
                let e = r[c] - if c == 2 { g } else { 0.0 };
                sum2[c] += e * e;
            }
        }
        for s in sum2 {
            let std = (s / n as f64).sqrt();
            assert!((std / 0.05 - 1.0).abs() < 0.03, "{std}");
        }
    }
}
