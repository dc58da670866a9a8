//! The ship's steady airwake: the "burble" in the lee of the hangar, where the flight deck is.
//!
//! A documented simple model with the structure of the steady component of MIL-F-8785C's carrier airwake (a velocity
//! deficit along the wind over the deck and a vertical component, both proportional to the wind-over-deck speed and
//! shaped by the position relative to the ship). In the ship frame (x forward, y to port, z up), with `ξ` the distance
//! aft of the hangar's aft face, `ζ = max(z − deck, 0)` the height above the flight deck, `y` the lateral offset, `H`
//! and `W` the hangar's height and width, and `V_wod` the speed of the mean relative wind along the ship's axis
//! (positive when it blows from ahead, over the hangar and onto the deck):
//!
//! `s(ξ, ζ, y) = exp(−ξ / (k_x H)) · exp(−ζ / (k_z H)) · exp(−(2y / W)²)` for `ξ ≥ 0`; over the hangar's roof
//! (`ξ < 0`) the first factor becomes `exp(ξ / (H/4))`, so the wake fades within a few metres forward of the face
//! instead of jumping to zero,
//! `Δu = deficit_fraction · V_wod · s` (along +x: it slows the relative wind, which blows aft),
//! `Δw = −downwash_fraction · V_wod · s` (down).
//!
//! Both grow towards the deck and towards the hangar face, so the last metres of the approach feel the ship. The
//! wake moves, heaves, pitches and rolls with the ship: the vehicle's position is taken to the ship frame with the
//! ship's pose at the time asked, and the velocity rotated back to the world. There is no wake when the relative wind
//! blows from astern.

use super::AirwakeConfig;
use super::Wind;
use crate::ship::{ShipMotion, ShipPartKind};
use glam::{DQuat, DVec3};

/// e-folding distance of the wake forward of the hangar's aft face (over its roof), in hangar heights.
pub const FORWARD_FADE_HANGAR_HEIGHTS: f64 = 0.25;

/// The steady hangar wake of one ship.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipAirwake {
    ship: ShipMotion,
    /// Wind-over-deck speed along the ship's axis (positive from ahead).
    pub wind_over_deck_mps: f64,
    /// The hangar's aft face, x in the ship frame.
    pub hangar_face_x_m: f64,
    /// Flight-deck height in the ship frame.
    pub deck_z_m: f64,
    /// Hangar height.
    pub hangar_height_m: f64,
    /// Hangar width.
    pub hangar_width_m: f64,
    config: AirwakeConfig,
}

impl ShipAirwake {
    /// The wake of `ship` in the steady wind `steady_wind_mps` (world frame).
    pub fn new(c: &AirwakeConfig, ship: &ShipMotion, steady_wind_mps: DVec3) -> ShipAirwake {
        let g = &ship.geometry;
        let hangar = g
            .parts
            .iter()
            .find(|p| p.kind == ShipPartKind::Hangar)
            .copied()
            .unwrap_or(g.parts[0]);
        let axis = DQuat::from_rotation_z(ship.heading_rad()) * DVec3::X;
        let relative = steady_wind_mps - ship.mean_velocity_mps();
        ShipAirwake {
            ship: ship.clone(),
            wind_over_deck_mps: -relative.dot(axis),
            hangar_face_x_m: hangar.center_m.x - hangar.half_extents_m.x,
            deck_z_m: g.freeboard_m,
            hangar_height_m: 2.0 * hangar.half_extents_m.z,
            hangar_width_m: 2.0 * hangar.half_extents_m.y,
            config: c.clone(),
        }
    }

    /// The wake in the ship frame at a point given in the ship frame: (Δu along x, 0, Δw along z).
    pub fn velocity_ship_frame_mps(&self, p_ship_m: DVec3) -> DVec3 {
        if self.wind_over_deck_mps <= 0.0 {
            return DVec3::ZERO;
        }
        let xi = self.hangar_face_x_m - p_ship_m.x;
        let zeta = (p_ship_m.z - self.deck_z_m).max(0.0);
        let h = self.hangar_height_m;
        let c = &self.config;
        let lat = 2.0 * p_ship_m.y / self.hangar_width_m;
        let along = if xi >= 0.0 {
            (-xi / (c.decay_length_hangar_heights * h)).exp()
        } else {
            (xi / (FORWARD_FADE_HANGAR_HEIGHTS * h)).exp()
        };
        let s = along * (-zeta / (c.height_scale_hangar_heights * h)).exp() * (-lat * lat).exp();
        let v = self.wind_over_deck_mps * s;
        DVec3::new(c.deficit_fraction * v, 0.0, -c.downwash_fraction * v)
    }

    /// Whether a ship-frame point is far enough from the wake (more than 1e-4 of its peak) to skip.
    fn negligible(&self, p_ship_m: DVec3) -> bool {
        let c = &self.config;
        let h = self.hangar_height_m;
        let margin = 2.0;
        let xi = self.hangar_face_x_m - p_ship_m.x;
        let zeta = p_ship_m.z - self.deck_z_m;
        let lat = 2.0 * p_ship_m.y.abs() / self.hangar_width_m;
        xi < -9.2 * FORWARD_FADE_HANGAR_HEIGHTS * h - margin
            || xi > 9.2 * c.decay_length_hangar_heights * h + margin
            || zeta > 9.2 * c.height_scale_hangar_heights * h + margin
            || lat > 3.1 + margin
    }
}

impl Wind for ShipAirwake {
    fn velocity_mps(&self, t_s: f64, position_m: DVec3) -> DVec3 {
        if self.wind_over_deck_mps <= 0.0 {
            return DVec3::ZERO;
        }
        // cheap test in the ship's mean frame first (no heave, pitch, roll)
        let rot_mean = DQuat::from_rotation_z(self.ship.heading_rad());
        let origin_mean =
            self.ship.target_mean(t_s).p - rot_mean * self.ship.geometry.target_ship_m;
        if self.negligible(rot_mean.inverse() * (position_m - origin_mean)) {
            return DVec3::ZERO;
        }
        let st = self.ship.state(t_s);
        let p_ship = st.world_from_ship.inverse() * (position_m - st.origin_m);
        st.world_from_ship * self.velocity_ship_frame_mps(p_ship)
    }
}
