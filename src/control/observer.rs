//! The nonlinear disturbance observer in W.-H. Chen's form, which needs no acceleration measurement:
//! `ż = −L z − L(L m v + F_c + F_g)`, `F̂_d = z + L m v`, so that `dF̂_d/dt = L (F_d − F̂_d)`.
//!
//! Discretised exactly for the control period h: with `φ = e^{−L h}` and `λ = (1 − φ)/h` in place of L in the
//! `L m v` term, `z_{k+1} = φ z_k − (1 − φ)(λ m v_k + F̄_c + F_g)` gives `F̂_{k+1} = φ F̂_k + (1 − φ) F̄_d`, where the
//! bars are means over the interval: the estimation error of a constant disturbance decays exactly as `e^{−L t}` and
//! a ramp `ḋ` leaves a steady lag of `ḋ/L` (to first order in h).

use glam::DVec3;

/// Chen's nonlinear disturbance observer for `m v̇ = F_c + F_g + F_d`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisturbanceObserver {
    gain: f64,
    phi: f64,
    lambda: f64,
    mass_kg: f64,
    gravity_force_n: DVec3,
    z: DVec3,
    last_velocity_mps: Option<DVec3>,
    initial_estimate_n: DVec3,
}

impl DisturbanceObserver {
    /// An observer of bandwidth `gain` (1/s) updated every `dt_s`, with a zero initial estimate (see
    /// [`DisturbanceObserver::set_initial_estimate`]).
    pub fn new(gain: f64, mass_kg: f64, gravity_force_n: DVec3, dt_s: f64) -> Self {
        let phi = (-gain * dt_s).exp();
        DisturbanceObserver {
            gain,
            phi,
            lambda: (1.0 - phi) / dt_s,
            mass_kg,
            gravity_force_n,
            z: DVec3::ZERO,
            last_velocity_mps: None,
            initial_estimate_n: DVec3::ZERO,
        }
    }

    /// The estimate the first update returns (zero unless set): the disturbance of a trimmed start, on which an
    /// observer that has run before t = 0 has converged. Call before the first update.
    pub fn set_initial_estimate(&mut self, estimate_n: DVec3) {
        self.initial_estimate_n = estimate_n;
    }

    /// The bandwidth L (1/s).
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// Takes the velocity measured now and the mean control force applied since the last update; returns F̂_d.
    pub fn update(&mut self, velocity_mps: DVec3, applied_force_n: DVec3) -> DVec3 {
        let lm = self.lambda * self.mass_kg;
        match self.last_velocity_mps {
            None => self.z = self.initial_estimate_n - lm * velocity_mps,
            Some(v_prev) => {
                self.z = self.phi * self.z
                    - (1.0 - self.phi) * (lm * v_prev + applied_force_n + self.gravity_force_n);
            }
        }
        self.last_velocity_mps = Some(velocity_mps);
        self.z + lm * velocity_mps
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrates m v̇ = Fc + Fg + d(t) exactly for a held force over h, with a fixed control force.
    fn run(d: impl Fn(f64) -> DVec3, t_end: f64) -> Vec<(f64, DVec3, DVec3)> {
        let (m, h, l) = (40.0, 0.002, 20.0);
        let fg = DVec3::new(0.0, 0.0, -m * 9.80665);
        let mut obs = DisturbanceObserver::new(l, m, fg, h);
        let mut v = DVec3::new(30.0, 2.0, -1.0);
        let fc = DVec3::new(5.0, -3.0, m * 9.80665);
        let mut out = Vec::new();
        let n = (t_end / h).round() as usize;
        let sub = 100;
        for k in 0..=n {
            let t = k as f64 * h;
            let est = obs.update(v, fc);
            out.push((t, est, d(t)));
            // fine integration of the plant over [t, t + h], and the mean disturbance
            for j in 0..sub {
                let tt = t + (j as f64 + 0.5) * h / sub as f64;
                v += (fc + fg + d(tt)) / m * (h / sub as f64);
            }
        }
        out
    }

    #[test]
    fn constant_disturbance_error_decays_as_exp_minus_lt() {
        let d0 = DVec3::new(60.0, -25.0, 10.0);
        let out = run(|_| d0, 1.0);
        for &(t, est, d) in out.iter().skip(1) {
            let expected = d0.length() * (-20.0 * t).exp();
            let err = (d - est).length();
            assert!(
                (err - expected).abs() < 1e-6 * d0.length() + 1e-9,
                "t={t}: {err} vs {expected}"
            );
        }
    }

    #[test]
    fn ramp_disturbance_settles_at_rate_over_gain() {
        let rate = DVec3::new(40.0, -10.0, 5.0); // N/s
        let out = run(|t| rate * t, 2.0);
        let &(_, est, d) = out.last().unwrap();
        let lag = d - est;
        let expected = rate / 20.0;
        // the mean over an interval lags the end value by h/2 of ramp: exact value rate·(1/L − h/2 + …)
        assert!(
            (lag - expected).length() < 0.02 * expected.length() + 0.002 * rate.length(),
            "{lag} vs {expected}"
        );
    }
}
