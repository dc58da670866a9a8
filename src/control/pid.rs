//! A cascaded PID with integral action, the baseline a practitioner would fly: the outer loop turns the position error
//! into a velocity command `v_r = v_d − K_pos e_p`, the inner PI loop turns the velocity error into an acceleration
//! `a_c = a_d − K_vel (v − v_r) − K_i ∫(v − v_r) dt` (integral clamped for anti-windup), and `F_c = m a_c − F_g`.

use super::{ControlInput, ControlOutput, Controller, SLIDING_SURFACE_MPS, names3};
use glam::DVec3;

/// Cascaded position-velocity PID.
#[derive(Debug, Clone, PartialEq)]
pub struct PidController {
    mass_kg: f64,
    gravity_force_n: DVec3,
    kp_pos: DVec3,
    kp_vel: DVec3,
    ki_vel: DVec3,
    integral_limit_mps2: f64,
    dt_s: f64,
    integral: DVec3,
}

impl PidController {
    /// A PID updated every `dt_s`.
    pub fn new(
        mass_kg: f64,
        gravity_force_n: DVec3,
        kp_pos: DVec3,
        kp_vel: DVec3,
        ki_vel: DVec3,
        integral_limit_mps2: f64,
        dt_s: f64,
    ) -> Self {
        PidController {
            mass_kg,
            gravity_force_n,
            kp_pos,
            kp_vel,
            ki_vel,
            integral_limit_mps2,
            dt_s,
            integral: DVec3::ZERO,
        }
    }
}

impl Controller for PidController {
    /// The surface-like e_v + K_pos e_p, in the sliding surface's columns.
    fn channels(&self) -> Vec<String> {
        names3(&SLIDING_SURFACE_MPS).collect()
    }

    fn update(&mut self, input: &ControlInput, telemetry: &mut [f64]) -> ControlOutput {
        let e_p = input.position_m - input.reference.p;
        let e_v = input.velocity_mps - input.reference.v;
        let e_vr = e_v + self.kp_pos * e_p;
        self.integral += e_vr * self.dt_s;
        // anti-windup: the integral's acceleration contribution stays inside the limit on each axis
        let lim = self.integral_limit_mps2;
        for i in 0..3 {
            if self.ki_vel[i] > 0.0 {
                let bound = lim / self.ki_vel[i];
                self.integral[i] = self.integral[i].clamp(-bound, bound);
            }
        }
        let a_c = input.reference.a - self.kp_vel * e_vr - self.ki_vel * self.integral;
        let force = self.mass_kg * a_c - self.gravity_force_n;
        for (slot, v) in telemetry.iter_mut().zip(e_vr.to_array()) {
            *slot = v;
        }
        ControlOutput { force_cmd_n: force }
    }

    /// The integral that cancels `disturbance_n` at zero error: `m K_i ∫ = F_d` per axis (within the anti-windup
    /// bound).
    fn trim(&mut self, disturbance_n: DVec3) {
        for i in 0..3 {
            if self.ki_vel[i] > 0.0 {
                let bound = self.integral_limit_mps2 / self.ki_vel[i];
                self.integral[i] =
                    (disturbance_n[i] / (self.mass_kg * self.ki_vel[i])).clamp(-bound, bound);
            }
        }
    }

    fn name(&self) -> &str {
        "pid"
    }
}
