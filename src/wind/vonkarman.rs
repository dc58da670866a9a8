//! von Kármán turbulence through the standard rational approximating filters of MIL-HDBK-1797, with the scale lengths
//! and intensities of [`super::dryden`] (MIL-F-8785C, 1×L convention: the handbook's `2L_v` and `2L_w` are this
//! module's `L_v` and `L_w`).
//!
//! Spectra (one-sided over ω ≥ 0 rad/s, `a = 1.339`, `x = L ω / V`):
//! `Φ_u = σ_u² (2L_u/πV) / (1 + (a x)²)^{5/6}`, `Φ_v = σ_v² (L_v/πV) (1 + 8/3 (a x)²) / (1 + (a x)²)^{11/6}`.
//! Filters, with `s̃ = (L/V) s`:
//! `H_u = σ_u √(2L_u/πV) (1 + 0.25 s̃) / (1 + 1.357 s̃ + 0.1987 s̃²)`,
//! `H_v = σ_v √(L_v/πV) (1 + 2.7478 s̃ + 0.3398 s̃²) / (1 + 2.9958 s̃ + 1.9754 s̃² + 0.1539 s̃³)` (and `w`).
//! These approximations integrate to 0.969 σ² (u) and 0.962 σ² (v, w), since they fall as ω⁻² where the spectra
//! fall as ω^(−5/3); their gains are divided by the square root of that so the streams' variance is σ² (see
//! [`RationalFilter::approximation_variance`]).
//!
//! Discretisation: exact for a held input (zero-order hold of the white noise over the step, the held sample having
//! the variance of the noise's mean over the step). The transition matrix and input vector come from the exponential
//! of the augmented matrix `[[A, B], [0, 0]] dt` (scaling and squaring of a Taylor series, exact to rounding), so the
//! sampled spectrum matches the continuous one far below the Nyquist frequency and the variance is exact to
//! `O(V dt / L)`. States are scaled so their stationary distribution does not depend on `V / L`.

use super::turbulence::{FormingFilters, Turbulence};
use crate::rng::Rng;
use std::f64::consts::PI;

/// The von Kármán constant of the spectra's length scaling, `a = 1.339`.
pub const VK_A: f64 = 1.339;

/// von Kármán one-sided PSD of the longitudinal component, (m/s)² per rad/s.
pub fn psd_u(omega_radps: f64, sigma_mps: f64, length_m: f64, airspeed_mps: f64) -> f64 {
    let ax = VK_A * length_m * omega_radps / airspeed_mps;
    sigma_mps * sigma_mps * 2.0 * length_m / (PI * airspeed_mps) / (1.0 + ax * ax).powf(5.0 / 6.0)
}

/// von Kármán one-sided PSD of a lateral or vertical component, (m/s)² per rad/s.
pub fn psd_vw(omega_radps: f64, sigma_mps: f64, length_m: f64, airspeed_mps: f64) -> f64 {
    let ax2 = (VK_A * length_m * omega_radps / airspeed_mps).powi(2);
    sigma_mps * sigma_mps * length_m / (PI * airspeed_mps) * (1.0 + 8.0 / 3.0 * ax2)
        / (1.0 + ax2).powf(11.0 / 6.0)
}

type M4 = [[f64; 4]; 4];

fn mat_mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..4 {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// Matrix exponential of a 4×4 matrix by scaling and squaring of an 18-term Taylor series.
pub fn expm4(m: &M4) -> M4 {
    let norm = m
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut squarings = 0;
    let mut scale = 1.0;
    while norm * scale > 0.25 {
        scale *= 0.5;
        squarings += 1;
    }
    let mut a = *m;
    for r in a.iter_mut() {
        for v in r.iter_mut() {
            *v *= scale;
        }
    }
    let mut result = [[0.0; 4]; 4];
    let mut term = [[0.0; 4]; 4];
    for i in 0..4 {
        result[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..18 {
        term = mat_mul(&term, &a);
        for r in term.iter_mut() {
            for v in r.iter_mut() {
                *v /= k as f64;
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        result = mat_mul(&result, &result);
    }
    result
}

/// A rational shaping filter in controllable canonical form, in normalised time `τ = t V / L`, driven by white
/// noise whose intensity is scaled so its states' stationary covariance is independent of `V / L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RationalFilter {
    order: usize,
    /// Monic denominator coefficients d₀ … d_{n−1} (s̃ⁿ + d_{n−1} s̃^{n−1} + … + d₀).
    den: [f64; 3],
    /// Numerator coefficients c₀ … c_{n−1}.
    num: [f64; 3],
    /// Output gain: √2 for u, 1 for v and w, divided by the square root of the approximation's variance.
    gain: f64,
    /// Variance of the unit-σ output with the handbook's gain, before the correction.
    raw_variance: f64,
    x: [f64; 3],
}

impl RationalFilter {
    /// The MIL-HDBK-1797 approximation of the longitudinal von Kármán filter.
    pub fn von_karman_u() -> RationalFilter {
        let a2 = 0.1987;
        RationalFilter {
            order: 2,
            den: [1.0 / a2, 1.357 / a2, 0.0],
            num: [1.0 / a2, 0.25 / a2, 0.0],
            gain: 2.0f64.sqrt(),
            raw_variance: 1.0,
            x: [0.0; 3],
        }
        .normalised()
    }
    /// The MIL-HDBK-1797 approximation of the lateral and vertical von Kármán filters.
    pub fn von_karman_vw() -> RationalFilter {
        let a3 = 0.1539;
        RationalFilter {
            order: 3,
            den: [1.0 / a3, 2.9958 / a3, 1.9754 / a3],
            num: [1.0 / a3, 2.7478 / a3, 0.3398 / a3],
            gain: 1.0,
            raw_variance: 1.0,
            x: [0.0; 3],
        }
        .normalised()
    }

    fn normalised(mut self) -> RationalFilter {
        let v = self.stationary_output_variance();
        self.raw_variance = v;
        self.gain /= v.sqrt();
        self
    }

    /// The variance of the handbook's filter at unit σ (the integral of its PSD): 0.969 for u and 0.962 for v and w,
    /// short of 1 because the approximations fall as ω⁻² where the spectra fall as ω^(−5/3). The filters' gains are
    /// divided by its square root so the streams' variance is σ², the standard's definition of the intensity.
    pub fn approximation_variance(&self) -> f64 {
        self.raw_variance
    }

    /// Transition matrix Φ and input vector Γ over a step of `x = V dt / L` normalised time.
    #[allow(clippy::needless_range_loop)] // small fixed-size matrices, indexed as in the formulas
    pub fn discretise(&self, x: f64) -> ([[f64; 3]; 3], [f64; 3]) {
        let n = self.order;
        let mut m = [[0.0; 4]; 4];
        for i in 0..n - 1 {
            m[i][i + 1] = x;
        }
        for j in 0..n {
            m[n - 1][j] = -self.den[j] * x;
        }
        m[n - 1][n] = x; // B = e_n
        let e = expm4(&m);
        let mut phi = [[0.0; 3]; 3];
        let mut gamma = [0.0; 3];
        for i in 0..n {
            for j in 0..n {
                phi[i][j] = e[i][j];
            }
            gamma[i] = e[i][n];
        }
        (phi, gamma)
    }

    /// One step: the held white-noise sample has variance 1/x (`n` a standard normal draw), which makes the states'
    /// stationary covariance the solution of `A₀P + PA₀ᵀ + B₀B₀ᵀ = 0` whatever `x`.
    pub fn step(&mut self, x: f64, n: f64) {
        let (phi, gamma) = self.discretise(x);
        let eta = n / x.sqrt();
        let old = self.x;
        for i in 0..self.order {
            let mut v = gamma[i] * eta;
            for j in 0..self.order {
                v += phi[i][j] * old[j];
            }
            self.x[i] = v;
        }
    }

    /// The output at unit σ, `gain · C x`, whose one-sided PSD over ω is `gain² (T/π) |H̃(jωT)|²` with `T = L/V`.
    pub fn output(&self) -> f64 {
        let mut y = 0.0;
        for i in 0..self.order {
            y += self.num[i] * self.x[i];
        }
        self.gain * y
    }

    /// Sets the state.
    pub fn set_state(&mut self, x: [f64; 3]) {
        self.x = x;
    }

    /// Stationary variance of the unit-σ output of the continuous filter (the integral of its PSD), computed by the
    /// doubling sum of the discrete covariance recursion at a small step.
    #[allow(clippy::needless_range_loop)]
    pub fn stationary_output_variance(&self) -> f64 {
        let x = 1e-4;
        let (phi, gamma) = self.discretise(x);
        let n = self.order;
        let mut s = [[0.0; 3]; 3];
        for i in 0..n {
            for j in 0..n {
                s[i][j] = gamma[i] * gamma[j] / x;
            }
        }
        let mut f = phi;
        for _ in 0..48 {
            // s ← s + F s Fᵀ; F ← F F
            let mut fs = [[0.0; 3]; 3];
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        fs[i][j] += f[i][k] * s[k][j];
                    }
                }
            }
            let mut next = s;
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        next[i][j] += fs[i][k] * f[j][k];
                    }
                }
            }
            s = next;
            let mut ff = [[0.0; 3]; 3];
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        ff[i][j] += f[i][k] * f[k][j];
                    }
                }
            }
            f = ff;
        }
        let mut v = 0.0;
        for i in 0..n {
            for j in 0..n {
                v += self.num[i] * s[i][j] * self.num[j];
            }
        }
        // noise of unit intensity in normalised time: the one-sided PSD of the output over ω is gain² (T/π) |H̃(jωT)|²
        self.gain * self.gain * v
    }
}

/// von Kármán's forming filters (u, v, w): they start at rest and are run for 20 correlation lengths so the record
/// starts near stationarity.
#[derive(Debug, Clone, PartialEq)]
pub struct VonKarmanFilters([RationalFilter; 3]);

impl FormingFilters for VonKarmanFilters {
    fn start(rng: &mut Rng) -> VonKarmanFilters {
        let mut f = [
            RationalFilter::von_karman_u(),
            RationalFilter::von_karman_vw(),
            RationalFilter::von_karman_vw(),
        ];
        // warm-up in normalised time: 400 steps of 0.05 correlation lengths
        for _ in 0..400 {
            for fi in f.iter_mut() {
                fi.step(0.05, rng.normal());
            }
        }
        VonKarmanFilters(f)
    }
    fn step(&mut self, x: [f64; 3], rng: &mut Rng) -> [f64; 3] {
        let mut out = [0.0; 3];
        for i in 0..3 {
            self.0[i].step(x[i], rng.normal());
            out[i] = self.0[i].output();
        }
        out
    }
}

/// von Kármán turbulence along the vehicle's path.
pub type VonKarmanTurbulence = Turbulence<VonKarmanFilters>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_generator() {
        let th = 1.3;
        let mut m = [[0.0; 4]; 4];
        m[0][1] = -th;
        m[1][0] = th;
        let e = expm4(&m);
        assert!((e[0][0] - th.cos()).abs() < 1e-14);
        assert!((e[1][0] - th.sin()).abs() < 1e-14);
        assert!((e[2][2] - 1.0).abs() < 1e-14);
    }
}
