//! The UAV's parameters and the models that act on its rigid body: quadratic drag on the air-relative velocity, the
//! first-order actuator lag with force saturation, and the attitude PD loop that holds it level on the ship's heading.

use crate::scenario::UavConfig;
use glam::{DQuat, DVec3};

/// The vehicle's physical parameters (from `[uav]`).
#[derive(Debug, Clone, PartialEq)]
pub struct UavParams {
    /// Mass.
    pub mass_kg: f64,
    /// Principal moments of inertia (body x, y, z).
    pub inertia_kgm2: DVec3,
    /// C_D·A per body axis.
    pub drag_area_m2: DVec3,
    /// Saturation of the control force (norm).
    pub max_control_force_n: f64,
    /// Actuator lag time constant.
    pub actuator_time_constant_s: f64,
    /// Fuselage half extents.
    pub body_half_extents_m: DVec3,
    /// Gear feet, in the body frame (centre of mass at the origin).
    pub gear_feet_body_m: [DVec3; 4],
    /// Radius of each foot.
    pub gear_foot_radius_m: f64,
    /// Height of the centre of mass above the feet's lowest points.
    pub gear_height_m: f64,
    /// Attitude loop natural frequency.
    pub attitude_wn_radps: f64,
    /// Attitude loop damping ratio.
    pub attitude_zeta: f64,
    /// Thrust after first contact as a fraction of weight.
    pub touchdown_thrust_fraction: f64,
}

impl UavParams {
    /// From the scenario's `[uav]` section.
    pub fn from_config(c: &UavConfig) -> UavParams {
        let (hx, hy) = (c.gear_wheelbase_m / 2.0, c.gear_track_m / 2.0);
        let z = -(c.gear_height_m - c.gear_foot_radius_m);
        UavParams {
            mass_kg: c.mass_kg,
            inertia_kgm2: DVec3::from_array(c.inertia_kgm2),
            drag_area_m2: DVec3::from_array(c.drag_area_m2),
            max_control_force_n: c.max_control_force_n,
            actuator_time_constant_s: c.actuator_time_constant_s,
            body_half_extents_m: DVec3::from_array(c.body_half_extents_m),
            gear_feet_body_m: [
                DVec3::new(hx, hy, z),
                DVec3::new(hx, -hy, z),
                DVec3::new(-hx, hy, z),
                DVec3::new(-hx, -hy, z),
            ],
            gear_foot_radius_m: c.gear_foot_radius_m,
            gear_height_m: c.gear_height_m,
            attitude_wn_radps: c.attitude_natural_frequency_radps,
            attitude_zeta: c.attitude_damping_ratio,
            touchdown_thrust_fraction: c.touchdown_thrust_fraction,
        }
    }
}

/// Aerodynamic drag force (world frame) on a body with attitude `world_from_body`, moving at `velocity_mps` through
/// air moving at `wind_mps`: `F = −½ ρ |v_air| (C_D A)_i v_air,i` per body axis, with `v_air = v − w`.
pub fn drag_force_n(
    world_from_body: DQuat,
    velocity_mps: DVec3,
    wind_mps: DVec3,
    drag_area_m2: DVec3,
    air_density_kgpm3: f64,
) -> DVec3 {
    let v_air_world = velocity_mps - wind_mps;
    let speed = v_air_world.length();
    let v_air_body = world_from_body.inverse() * v_air_world;
    let f_body = -0.5 * air_density_kgpm3 * speed * drag_area_m2 * v_air_body;
    world_from_body * f_body
}

/// First-order actuator lag with saturation of the command's norm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    max_force_n: f64,
    alpha: f64,
    /// The force the propulsion applies now.
    pub applied_n: DVec3,
    /// The last command after saturation.
    pub saturated_cmd_n: DVec3,
    /// Whether the last command was clipped.
    pub saturated: bool,
}

impl Actuator {
    /// An actuator stepped every `dt_s`, starting at `initial_n`.
    pub fn new(max_force_n: f64, time_constant_s: f64, dt_s: f64, initial_n: DVec3) -> Actuator {
        let alpha = if time_constant_s > 0.0 {
            1.0 - (-dt_s / time_constant_s).exp()
        } else {
            1.0
        };
        Actuator {
            max_force_n,
            alpha,
            applied_n: initial_n,
            saturated_cmd_n: initial_n,
            saturated: false,
        }
    }

    /// Sets a new command (held until the next one).
    pub fn command(&mut self, cmd_n: DVec3) {
        let norm = cmd_n.length();
        self.saturated = norm > self.max_force_n;
        self.saturated_cmd_n = if self.saturated {
            cmd_n * (self.max_force_n / norm)
        } else {
            cmd_n
        };
    }

    /// Advances the lag by one physics step (exact discretisation for a held command).
    pub fn step(&mut self) -> DVec3 {
        self.applied_n += self.alpha * (self.saturated_cmd_n - self.applied_n);
        self.applied_n
    }
}

/// Torque (world frame) of the attitude PD loop that drives `world_from_body` to `desired` (level, on a heading).
pub fn attitude_torque_nm(
    p: &UavParams,
    world_from_body: DQuat,
    angvel_world: DVec3,
    desired: DQuat,
) -> DVec3 {
    let mut q_err = desired.inverse() * world_from_body;
    if q_err.w < 0.0 {
        q_err = -q_err;
    }
    let theta_body = q_err.to_scaled_axis();
    let omega_body = world_from_body.inverse() * angvel_world;
    let wn = p.attitude_wn_radps;
    let torque_body =
        -p.inertia_kgm2 * (wn * wn * theta_body + 2.0 * p.attitude_zeta * wn * omega_body);
    world_from_body * torque_body
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drag_opposes_air_relative_velocity_with_the_quadratic_law() {
        let f = drag_force_n(
            DQuat::IDENTITY,
            DVec3::new(30.0, 0.0, 0.0),
            DVec3::new(-5.0, 0.0, 0.0),
            DVec3::new(0.1, 0.3, 0.5),
            1.225,
        );
        assert!((f.x + 0.5 * 1.225 * 35.0 * 35.0 * 0.1).abs() < 1e-9, "{f}");
        assert!(f.y.abs() < 1e-12 && f.z.abs() < 1e-12);
        // a pure crosswind on a yawed body uses the body's areas
        let q = DQuat::from_rotation_z(std::f64::consts::FRAC_PI_2);
        let f = drag_force_n(
            q,
            DVec3::ZERO,
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(0.1, 0.3, 0.5),
            1.225,
        );
        assert!((f.x - 0.5 * 1.225 * 100.0 * 0.3).abs() < 1e-9, "{f}");
    }

    #[test]
    fn actuator_lag_is_first_order_and_saturates() {
        let mut a = Actuator::new(100.0, 0.05, 0.001, DVec3::ZERO);
        a.command(DVec3::new(50.0, 0.0, 0.0));
        for _ in 0..50 {
            a.step();
        }
        // after one time constant: 1 − e^−1
        assert!((a.applied_n.x - 50.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9);
        a.command(DVec3::new(300.0, 400.0, 0.0));
        assert!(a.saturated);
        assert!((a.saturated_cmd_n.length() - 100.0).abs() < 1e-9);
    }
}
