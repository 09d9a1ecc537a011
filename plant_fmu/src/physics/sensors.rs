//! Measurement noise on the position, attitude and rate outputs.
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
}
