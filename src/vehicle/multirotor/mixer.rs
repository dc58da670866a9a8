//! The mixer: from a collective thrust and a body moment to each rotor's thrust.
//!
//! Rotor `i` at `r_i = (x_i, y_i, z_i)` in the body frame (x forward, y left, z up) pushes `f_i` along body z. Its
//! moment is `r_i × f_i e3 = (y_i f_i, −x_i f_i, 0)`, and its drag torque `k_m ω_i²` turns the body against the
//! rotor's spin: `−s_i κ f_i` about z, with `κ = k_m / k_f` and `s_i = +1` for a rotor turning counter-clockwise
//! seen from above (its angular velocity along +z). So the wrench is `w = A f` with the 4 × n allocation matrix
//!
//! ```text
//!     ⎡   1      1    …  ⎤
//! A = ⎢  y_1    y_2   …  ⎥        w = [T, M_x, M_y, M_z]
//!     ⎢ −x_1   −x_2   …  ⎥
//!     ⎣ −s_1κ  −s_2κ  …  ⎦
//! ```
//!
//! and the mixer uses its Moore–Penrose inverse `A⁺ = Aᵀ (A Aᵀ)⁻¹`, which exists when `A` has rank 4 (a layout that
//! can make every wrench direction). For n = 4 it is the exact inverse; for more rotors it is the allocation of least
//! ‖f‖².
//!
//! **Saturation priority.** Each rotor's thrust lies in `[f_min, f_max]` (from its speed limits). When `A⁺ w` does
//! not fit, the mixer gives up yaw first, then collective thrust, and keeps roll and pitch as long as it can — the
//! order of PX4's and ArduPilot's mixers, because roll and pitch point the thrust (lose them and the vehicle cannot
//! recover) while yaw is the axis with least authority and least consequence:
//! 1. roll/pitch `f_rp = A⁺ (0, M_x, M_y, 0)`, scaled by the largest `r ∈ [0, 1]` that leaves some collective shift
//!    feasible (`r = 1` unless the moment alone exceeds the rotors' range);
//! 2. collective: `f_T = A⁺ (t, 0, 0, 0)` with `t` the commanded thrust clamped to the shifts that keep every rotor in
//!    range;
//! 3. yaw `f_y = A⁺ (0, 0, 0, M_z)`, scaled by the largest `y ∈ [0, 1]` that keeps every rotor in range.

use glam::{DMat4, DVec3, DVec4};

/// Why a rotor layout cannot be mixed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MixerError {
    /// `A Aᵀ` is singular: some wrench direction cannot be produced.
    #[error(
        "the allocation matrix has rank below 4 (det(A Aᵀ) = {det:e}): the rotors cannot produce every combination \
         of thrust and roll, pitch and yaw moments (check positions and spin directions)"
    )]
    Singular {
        /// The determinant found.
        det: f64,
    },
}

/// A rotor layout's allocation and its inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct Mixer {
    /// Columns of `A` (one per rotor): `[1, y_i, −x_i, −s_i κ]`.
    allocation: Vec<DVec4>,
    /// Rows of `A⁺` (one per rotor), so `f_i = pinv[i] · w`.
    pinv: Vec<DVec4>,
    f_min_n: f64,
    f_max_n: f64,
}

/// What the mixer allotted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MixReport {
    /// Whether any axis was cut back to fit the rotors' range.
    pub saturated: bool,
    /// The fraction of the roll/pitch moment kept.
    pub roll_pitch_scale: f64,
    /// The fraction of the yaw moment kept.
    pub yaw_scale: f64,
    /// The collective thrust allotted.
    pub thrust_n: f64,
}

impl Mixer {
    /// The mixer of rotors at `positions_body_m` with spins `spins` (+1 counter-clockwise seen from above, −1
    /// clockwise), torque-to-thrust ratio `kappa_m = k_m / k_f`, each rotor's thrust in `[f_min_n, f_max_n]`.
    pub fn new(
        positions_body_m: &[DVec3],
        spins: &[f64],
        kappa_m: f64,
        f_min_n: f64,
        f_max_n: f64,
    ) -> Result<Mixer, MixerError> {
        let allocation: Vec<DVec4> = positions_body_m
            .iter()
            .zip(spins)
            .map(|(r, s)| DVec4::new(1.0, r.y, -r.x, -s * kappa_m))
            .collect();
        // A Aᵀ = Σ a_i a_iᵀ
        let mut aat = DMat4::ZERO;
        for a in &allocation {
            aat += DMat4::from_cols(a * a.x, a * a.y, a * a.z, a * a.w);
        }
        let det = aat.determinant();
        // relative to the matrix's scale (the sum of squares of its entries, to the 4th power / 4 ...): a rank-3
        // layout gives a determinant at rounding level
        let scale = (0..4).map(|i| aat.col(i)[i]).product::<f64>();
        if !det.is_finite() || det.abs() <= 1e-10 * scale.abs() || scale == 0.0 {
            return Err(MixerError::Singular { det });
        }
        let inv = aat.inverse();
        let pinv = allocation.iter().map(|a| inv * *a).collect();
        Ok(Mixer {
            allocation,
            pinv,
            f_min_n,
            f_max_n,
        })
    }

    /// The number of rotors.
    pub fn rotors(&self) -> usize {
        self.allocation.len()
    }

    /// The wrench `[T, M_x, M_y, M_z]` of rotor thrusts `f` (`A f`).
    pub fn wrench(&self, f: &[f64]) -> DVec4 {
        self.allocation.iter().zip(f).map(|(a, f)| *a * *f).sum()
    }

    /// The unconstrained allocation `A⁺ w` into `out`.
    pub fn allocate_exact(&self, w: DVec4, out: &mut [f64]) {
        for (o, p) in out.iter_mut().zip(&self.pinv) {
            *o = p.dot(w);
        }
    }

    /// Rotor thrusts for collective `thrust_n` and body moment `moment_nm`, within the rotors' range, by the
    /// priority of the module docs. Writes one thrust per rotor into `out`.
    pub fn mix(&self, thrust_n: f64, moment_nm: DVec3, out: &mut [f64]) -> MixReport {
        let (lo, hi) = (self.f_min_n, self.f_max_n);
        let rp = DVec4::new(0.0, moment_nm.x, moment_nm.y, 0.0);
        let yaw = DVec4::new(0.0, 0.0, 0.0, moment_nm.z);
        // the feasible collective shifts for roll/pitch scaled by r: t u_i + r d_i in [lo, hi], u_i = A⁺_i e1 > 0
        let shift_range = |r: f64| -> (f64, f64) {
            let mut t_lo = f64::NEG_INFINITY;
            let mut t_hi = f64::INFINITY;
            for p in &self.pinv {
                let (u, d) = (p.x, r * p.dot(rp));
                t_lo = t_lo.max((lo - d) / u);
                t_hi = t_hi.min((hi - d) / u);
            }
            (t_lo, t_hi)
        };
        let mut r = 1.0;
        let (mut t_lo, mut t_hi) = shift_range(r);
        if t_lo > t_hi {
            // the moment alone spans more than the rotors' range: bisect for the largest scale that fits
            let (mut a, mut b) = (0.0, 1.0);
            for _ in 0..40 {
                let m = 0.5 * (a + b);
                let (l, h) = shift_range(m);
                if l <= h { a = m } else { b = m }
            }
            r = a;
            (t_lo, t_hi) = shift_range(r);
        }
        let t = thrust_n.clamp(t_lo, t_hi.max(t_lo));
        for (o, p) in out.iter_mut().zip(&self.pinv) {
            *o = t * p.x + r * p.dot(rp);
        }
        // yaw: the largest y in [0, 1] keeping every rotor in range
        let mut y = 1.0f64;
        for (o, p) in out.iter().zip(&self.pinv) {
            let d = p.dot(yaw);
            if d > 0.0 {
                y = y.min((hi - o) / d);
            } else if d < 0.0 {
                y = y.min((lo - o) / d);
            }
        }
        let y = y.clamp(0.0, 1.0);
        for (o, p) in out.iter_mut().zip(&self.pinv) {
            *o = (*o + y * p.dot(yaw)).clamp(lo, hi);
        }
        MixReport {
            saturated: r < 1.0 || y < 1.0 || (t - thrust_n).abs() > 1e-9 * thrust_n.abs().max(1.0),
            roll_pitch_scale: r,
            yaw_scale: y,
            thrust_n: t,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An X8 coaxial octocopter: four arms at 45°, an upper and a lower rotor of opposite spin on each.
    fn x8() -> (Vec<DVec3>, Vec<f64>) {
        let mut p = Vec::new();
        let mut s = Vec::new();
        for (k, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)]
            .iter()
            .enumerate()
        {
            let spin_upper = if k % 2 == 0 { 1.0 } else { -1.0 };
            p.push(DVec3::new(0.53 * sx, 0.53 * sy, 0.15));
            s.push(spin_upper);
            p.push(DVec3::new(0.53 * sx, 0.53 * sy, -0.05));
            s.push(-spin_upper);
        }
        (p, s)
    }

    /// A w = w for A = the allocation of A⁺ w: the inverse round-trips every wrench (rank 4), to rounding.
    #[test]
    fn the_allocation_round_trips() {
        let (p, s) = x8();
        let m = Mixer::new(&p, &s, 0.02, 0.0, 1e9).unwrap();
        let mut f = [0.0; 8];
        for w in [
            DVec4::new(392.0, 0.0, 0.0, 0.0),
            DVec4::new(400.0, 12.0, -7.0, 1.5),
            DVec4::new(0.0, 0.0, 0.0, 1.0),
        ] {
            m.allocate_exact(w, &mut f);
            assert!((m.wrench(&f) - w).length() < 1e-9 * w.length(), "{w}");
        }
        // hover: each rotor carries an eighth of the weight
        m.allocate_exact(DVec4::new(392.0, 0.0, 0.0, 0.0), &mut f);
        assert!(f.iter().all(|x| (x - 49.0).abs() < 1e-9), "{f:?}");
        // a quadrotor's allocation is square: A⁺ is A⁻¹, and A⁻¹ A = I as well
        let q: Vec<DVec3> = p.iter().step_by(2).copied().collect();
        let qs: Vec<f64> = s.iter().step_by(2).copied().collect();
        let mq = Mixer::new(&q, &qs, 0.02, 0.0, 1e9).unwrap();
        let mut fq = [0.0; 4];
        mq.allocate_exact(mq.wrench(&[1.0, 2.0, 3.0, 4.0]), &mut fq);
        for (a, b) in fq.iter().zip([1.0, 2.0, 3.0, 4.0]) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    /// All rotors turning the same way cannot make a yaw moment independent of thrust; coaxial pairs at the centre
    /// cannot make roll or pitch.
    #[test]
    fn a_layout_that_cannot_make_every_wrench_is_refused() {
        let (p, _) = x8();
        assert!(matches!(
            Mixer::new(&p, &[1.0; 8], 0.02, 0.0, 1e9),
            Err(MixerError::Singular { .. })
        ));
        let centre = [DVec3::ZERO, DVec3::new(0.0, 0.0, 0.2)];
        assert!(Mixer::new(&centre, &[1.0, -1.0], 0.02, 0.0, 1e9).is_err());
    }

    /// Within range the mix is exact; beyond it yaw goes first, then collective thrust, and roll/pitch last.
    #[test]
    fn saturation_gives_up_yaw_then_thrust_then_roll_and_pitch() {
        let (p, s) = x8();
        let m = Mixer::new(&p, &s, 0.02, 2.0, 98.0).unwrap();
        let mut f = [0.0; 8];
        let r = m.mix(392.0, DVec3::new(10.0, -5.0, 1.0), &mut f);
        assert!(!r.saturated);
        assert!((m.wrench(&f) - DVec4::new(392.0, 10.0, -5.0, 1.0)).length() < 1e-9);
        // a large yaw moment is cut, roll/pitch and thrust kept
        let r = m.mix(392.0, DVec3::new(10.0, 0.0, 50.0), &mut f);
        let w = m.wrench(&f);
        assert!(r.saturated && r.yaw_scale < 1.0 && r.roll_pitch_scale == 1.0);
        assert!((w.x - 392.0).abs() < 1e-9 && (w.y - 10.0).abs() < 1e-9 && w.w < 50.0);
        assert!(f.iter().all(|x| (2.0 - 1e-12..=98.0 + 1e-12).contains(x)));
        // full thrust with a roll moment: the collective gives way, the roll moment is kept
        let r = m.mix(8.0 * 98.0, DVec3::new(40.0, 0.0, 0.0), &mut f);
        let w = m.wrench(&f);
        assert!(r.saturated && r.roll_pitch_scale == 1.0 && w.x < 8.0 * 98.0);
        assert!((w.y - 40.0).abs() < 1e-9, "{w}");
        // a roll moment beyond what the rotors can make is scaled to the most they can
        let r = m.mix(392.0, DVec3::new(1000.0, 0.0, 0.0), &mut f);
        let max_roll = 4.0 * 0.53 * (98.0 - 2.0);
        assert!(r.roll_pitch_scale < 1.0);
        assert!(
            (m.wrench(&f).y - max_roll).abs() < 1e-6 * max_roll,
            "{}",
            m.wrench(&f).y
        );
    }
}
