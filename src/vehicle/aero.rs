//! Aerodynamic forces on the vehicle's body.

use glam::{DQuat, DVec3};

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
}
