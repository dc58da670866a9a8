//! The free camera: orbit about a target, pan, and zoom, in the renderer's display space (so a free camera taken
//! from the overview keeps its display scale, axes and markers).

use crate::render::Camera;
use glam::Vec3;

/// An orbit camera: a target, a distance, and the direction from the target to the eye (yaw about z from +x,
/// pitch above the horizon).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    /// The point orbited (display space).
    pub target_m: Vec3,
    /// Eye distance from the target (display metres).
    pub distance_m: f32,
    /// Azimuth of the eye about the target.
    pub yaw_rad: f32,
    /// Elevation of the eye above the target's horizon.
    pub pitch_rad: f32,
    /// Vertical field of view.
    pub fov_y_rad: f32,
    /// The display scale per world axis (see [`Camera::exaggeration`]).
    pub exaggeration: Vec3,
}

/// The steepest the eye may look up or down, short of the pole where "up" is undefined.
const MAX_PITCH_RAD: f32 = 1.53;

impl Default for Orbit {
    fn default() -> Self {
        Orbit {
            target_m: Vec3::ZERO,
            distance_m: 200.0,
            yaw_rad: -2.0,
            pitch_rad: 0.35,
            fov_y_rad: 40f32.to_radians(),
            exaggeration: Vec3::ONE,
        }
    }
}

impl Orbit {
    /// The follow camera's start: 10 m behind and above the UAV, true proportions.
    pub fn follow_default() -> Orbit {
        Orbit {
            distance_m: 10.0,
            yaw_rad: std::f32::consts::PI + 0.5,
            pitch_rad: 0.3,
            fov_y_rad: 45f32.to_radians(),
            ..Orbit::default()
        }
    }

    /// The orbit that sees what `cam` sees.
    pub fn from_camera(cam: &Camera) -> Orbit {
        let d = cam.eye_m - cam.target_m;
        let distance_m = d.length().max(0.5);
        let dir = d / distance_m;
        Orbit {
            target_m: cam.target_m,
            distance_m,
            yaw_rad: dir.y.atan2(dir.x),
            pitch_rad: dir
                .z
                .clamp(-1.0, 1.0)
                .asin()
                .clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD),
            fov_y_rad: cam.fov_y_rad,
            exaggeration: cam.exaggeration,
        }
    }

    /// Unit vector from the target to the eye.
    pub fn back(&self) -> Vec3 {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        Vec3::new(cp * cy, cp * sy, sp)
    }

    /// The renderer's camera.
    pub fn camera(&self) -> Camera {
        Camera {
            eye_m: self.target_m + self.back() * self.distance_m,
            target_m: self.target_m,
            fov_y_rad: self.fov_y_rad,
            near_m: (self.distance_m * 0.005).clamp(0.05, 2.0),
            exaggeration: self.exaggeration,
        }
    }

    /// Orbits by a mouse drag of `dx`, `dy` pixels (a drag across the whole view turns about half a turn).
    pub fn rotate(&mut self, dx: f32, dy: f32, view_h_px: f32) {
        let k = std::f32::consts::PI / view_h_px.max(1.0);
        self.yaw_rad -= dx * k;
        self.pitch_rad = (self.pitch_rad + dy * k).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
    }

    /// Pans by a drag of `dx`, `dy` pixels: what is under the pointer stays under it (at the target's depth).
    pub fn pan(&mut self, dx: f32, dy: f32, view_h_px: f32) {
        let back = self.back();
        let right = Vec3::Z.cross(back).normalize_or(Vec3::X);
        let up = back.cross(right);
        let mpp = 2.0 * self.distance_m * (self.fov_y_rad / 2.0).tan() / view_h_px.max(1.0);
        self.target_m += (-right * dx + up * dy) * mpp;
    }

    /// Zooms by `steps` wheel steps (positive: closer), 15 % a step.
    pub fn zoom(&mut self, steps: f32) {
        self.distance_m = (self.distance_m * 0.87f32.powf(steps)).clamp(1.0, 50_000.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_camera_round_trips_eye_and_target() {
        let cam = Camera {
            eye_m: Vec3::new(-300.0, -900.0, 400.0),
            target_m: Vec3::new(-700.0, 10.0, 80.0),
            fov_y_rad: 0.4,
            near_m: 1.0,
            exaggeration: Vec3::new(1.0, 1.5, 4.0),
        };
        let back = Orbit::from_camera(&cam).camera();
        assert!((back.eye_m - cam.eye_m).length() < 1e-2, "{:?}", back.eye_m);
        assert_eq!(back.target_m, cam.target_m);
        assert_eq!(back.exaggeration, cam.exaggeration);
    }

    #[test]
    fn rotate_pan_zoom_move_the_eye_as_a_user_expects() {
        let mut o = Orbit::default();
        let d0 = o.distance_m;
        o.zoom(1.0);
        assert!((o.distance_m / d0 - 0.87).abs() < 1e-6);
        o.rotate(0.0, 10_000.0, 500.0);
        assert!(
            o.pitch_rad <= MAX_PITCH_RAD,
            "pitch clamped short of the pole"
        );
        let t0 = o.target_m;
        o.pitch_rad = 0.0;
        o.pan(100.0, 0.0, 500.0);
        assert!(
            (o.target_m - t0).z.abs() < 1e-4,
            "a sideways pan stays level"
        );
        assert!((o.target_m - t0).length() > 1.0);
    }
}
