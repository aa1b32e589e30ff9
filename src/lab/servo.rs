//! The lateral-strain servo of a compression rig (`platen_control = "lateral-strain"`).
//!
//! A brittle rock specimen under axial-displacement control snaps back past its peak: the
//! machine's stored energy drives the fracture faster than the platen. Rock labs follow the
//! post-peak branch by servo-controlling the platen on the specimen's circumferential strain,
//! which grows monotonically through the peak (the ISRM suggested method for the complete
//! stress–strain curve); the platen then slows and backs off as the specimen softens. This
//! servo does that: its platen speed is the feed-forward that gives the target lateral strain
//! rate on the elastic branch (the axial rate over ν) plus a proportional correction of the
//! lateral strain's lag behind its target, closed over [`TIME_CONSTANT_TRANSITS`].
//!
//! Its gauge is the mean radial strain of every skin sphere, not a chain at mid-height: a band
//! may form anywhere along the height (at 0.79 of it in the 8,000-sphere cement UCS), and a
//! mid-height chain would not see it open. The speed is set when the rig samples (the world
//! synchronised on every rank), and held between samples.

use crate::lab::platens::RadialGauge;
use crate::solver::World;

/// The time over which the servo closes the lateral strain's error, in elastic transits of the
/// height: slow against the gauge's delay (a wave's half transit from the platen to the
/// specimen's middle, plus a sample), fast against the test (about 25 transits to the peak).
pub const TIME_CONSTANT_TRANSITS: f64 = 3.0;

/// The servo's state: the target, the gains, and the speed it commanded last.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct LateralServo {
    /// Target lateral strain rate, extension positive [1/s].
    rate: f64,
    /// The platen speed that gives `rate` on the elastic branch, L·rate/ν [m/s].
    feed_forward: f64,
    /// Platen speed per unit of lateral strain behind the target, L/(ν·τ) [m/s].
    gain: f64,
    /// The speed limit either way, twice the feed-forward [m/s].
    limit: f64,
    /// Time over which the target rate is reached (the axial control's acceleration) [s].
    accel_time: f64,
    /// The approach speed commanded at the last sample [m/s].
    speed: f64,
    gauge: RadialGauge,
}

impl LateralServo {
    /// A servo at lateral strain rate `rate` on a specimen of height `length` and Poisson ratio
    /// `poisson`, whose elastic transit takes `transit` [s].
    pub fn new(rate: f64, poisson: f64, length: f64, transit: f64, accel_time: f64) -> Self {
        // ν → 0 would ask for an infinite speed; 0.05 bounds the feed-forward at 20 × the rate.
        let nu = poisson.max(0.05);
        let feed_forward = length * rate / nu;
        LateralServo {
            rate,
            feed_forward,
            gain: length / (nu * TIME_CONSTANT_TRANSITS * transit),
            limit: 2.0 * feed_forward,
            accel_time,
            speed: 0.0,
            gauge: RadialGauge::default(),
        }
    }

    /// Measure lateral strains from the spheres' positions now (the start of the stage).
    pub fn set_reference(&mut self, world: &World) {
        self.gauge = RadialGauge::over_skin(world);
        self.speed = 0.0;
    }

    /// The lateral strain the servo aims at `t` after the stage began: the rate's integral
    /// over a ramp from rest to `rate` in `accel_time`.
    pub fn target(&self, t: f64) -> f64 {
        let a = self.accel_time;
        if t < a {
            self.rate * t * t / (2.0 * a)
        } else {
            self.rate * (t - 0.5 * a)
        }
    }

    /// The approach speed for lateral strain `lateral` (extension positive) at `t`: the
    /// ramped feed-forward plus the gain times the lag behind the target, within the limit.
    pub fn command(&self, t: f64, lateral: f64) -> f64 {
        let ramp = if self.accel_time > 0.0 {
            (t / self.accel_time).min(1.0)
        } else {
            1.0
        };
        let error = self.target(t) - lateral;
        (ramp * self.feed_forward + self.gain * error).clamp(-self.limit, self.limit)
    }

    /// Read the gauge on `world` at stage time `t` and set the speed to hold until the next.
    pub fn update(&mut self, world: &World, t: f64) {
        let lateral = -self.gauge.strain(world);
        self.speed = self.command(t, lateral);
    }

    /// The approach speed to drive the platens at [m/s].
    pub fn speed(&self) -> f64 {
        self.speed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn servo() -> LateralServo {
        // 2/s on a 50 mm specimen, ν 0.2, a 34 µs transit, 170 µs of acceleration.
        LateralServo::new(2.0, 0.2, 0.05, 34e-6, 170e-6)
    }

    #[test]
    fn on_target_it_drives_the_feed_forward_and_it_backs_off_when_ahead() {
        let s = servo();
        let ff = 0.05 * 2.0 / 0.2;
        let t = 1e-3;
        assert!((s.command(t, s.target(t)) - ff).abs() < 1e-12);
        // Lagging: faster; ahead by the strain it would gain in one time constant: stopped;
        // far ahead (a specimen bulging past its peak): backing off at the limit.
        assert!(s.command(t, s.target(t) - 1e-5) > ff);
        let tau = TIME_CONSTANT_TRANSITS * 34e-6;
        let ahead = ff / s.gain;
        // That strain is the rate times the time constant.
        assert!((ahead - 2.0 * tau).abs() < 1e-15);
        assert!(s.command(t, s.target(t) + ahead).abs() < 1e-9);
        assert_eq!(s.command(t, s.target(t) + 1.0), -2.0 * ff);
    }

    #[test]
    fn the_target_follows_the_ramp() {
        let s = servo();
        assert_eq!(s.target(0.0), 0.0);
        // Half the rate on average over the ramp, the full rate after it.
        assert!((s.target(170e-6) - 2.0 * 85e-6).abs() < 1e-15);
        assert!((s.target(1e-3) - s.target(0.5e-3) - 2.0 * 0.5e-3).abs() < 1e-15);
        assert_eq!(s.command(0.0, 0.0), 0.0);
    }
}
