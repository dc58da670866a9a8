//! The discrete 1-cosine gust of MIL-F-8785C, in time: it rises as `(1 − cos(π t / T_rise)) / 2`, holds its peak,
//! and decays as the mirror image of a 1-cosine over `T_decay`. The profile and its slope are continuous.

use super::GustConfig;
use super::Wind;
use glam::DVec3;
use std::f64::consts::PI;

/// A time-based 1-cosine gust with a 3-D peak vector.
#[derive(Debug, Clone, PartialEq)]
pub struct OneMinusCosineGust {
    /// Label ("Gust 1").
    pub name: String,
    /// Onset time.
    pub start_s: f64,
    /// Peak air velocity (world frame).
    pub peak_mps: DVec3,
    /// Rise time.
    pub rise_s: f64,
    /// Hold time at the peak.
    pub hold_s: f64,
    /// Decay time.
    pub decay_s: f64,
}

impl OneMinusCosineGust {
    /// From a scenario's `[[wind.gusts]]` entry.
    pub fn from_config(c: &GustConfig) -> Self {
        OneMinusCosineGust {
            name: c.name.clone(),
            start_s: c.start_s,
            peak_mps: DVec3::from_array(c.peak_mps),
            rise_s: c.rise_s,
            hold_s: c.hold_s,
            decay_s: c.decay_s,
        }
    }

    /// End of the decay.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.rise_s + self.hold_s + self.decay_s
    }

    /// The profile's shape in [0, 1] at time `t_s`.
    pub fn shape(&self, t_s: f64) -> f64 {
        let t = t_s - self.start_s;
        if t <= 0.0 {
            0.0
        } else if t < self.rise_s {
            0.5 * (1.0 - (PI * t / self.rise_s).cos())
        } else if t <= self.rise_s + self.hold_s {
            1.0
        } else if t < self.rise_s + self.hold_s + self.decay_s {
            let u = t - self.rise_s - self.hold_s;
            0.5 * (1.0 + (PI * u / self.decay_s).cos())
        } else {
            0.0
        }
    }
}

impl Wind for OneMinusCosineGust {
    fn velocity_mps(&self, t_s: f64, _position_m: DVec3) -> DVec3 {
        self.peak_mps * self.shape(t_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gust() -> OneMinusCosineGust {
        OneMinusCosineGust {
            name: "g".into(),
            start_s: 15.0,
            peak_mps: DVec3::new(0.0, 9.0, -4.0),
            rise_s: 1.5,
            hold_s: 1.0,
            decay_s: 1.5,
        }
    }

    #[test]
    fn values_follow_the_formula() {
        let g = gust();
        assert_eq!(g.shape(14.9), 0.0);
        assert!((g.shape(15.75) - 0.5).abs() < 1e-12); // half-way up the rise: (1 − cos(π/2))/2
        assert!((g.shape(15.0 + 0.375) - 0.5 * (1.0 - (PI / 4.0).cos())).abs() < 1e-12);
        assert_eq!(g.shape(16.5), 1.0);
        assert_eq!(g.shape(17.5), 1.0);
        assert!((g.shape(18.25) - 0.5).abs() < 1e-12);
        assert_eq!(g.shape(19.0), 0.0);
        assert_eq!(
            g.velocity_mps(17.0, DVec3::ZERO),
            DVec3::new(0.0, 9.0, -4.0)
        );
    }

    #[test]
    fn profile_and_slope_are_continuous() {
        let g = gust();
        let h = 1e-7;
        for tb in [15.0, 16.5, 17.5, 19.0] {
            let (a, b) = (g.shape(tb - h), g.shape(tb + h));
            assert!((a - b).abs() < 1e-6, "jump at {tb}");
            let sa = (g.shape(tb - h) - g.shape(tb - 2.0 * h)) / h;
            let sb = (g.shape(tb + 2.0 * h) - g.shape(tb + h)) / h;
            assert!((sa - sb).abs() < 1e-4, "kink at {tb}: {sa} vs {sb}");
        }
        // peak slope of the rise is π / (2 T_rise)
        let s = (g.shape(15.75 + h) - g.shape(15.75 - h)) / (2.0 * h);
        assert!((s - PI / (2.0 * 1.5)).abs() < 1e-6);
    }
}
