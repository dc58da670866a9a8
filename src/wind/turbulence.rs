//! What the turbulence models share: the air mass's axes along the flight path, and the loop that drives a model's
//! forming filters with the altitude's scale lengths and intensities ([`Turbulence`]). A model is its filters
//! ([`FormingFilters`]): [`super::dryden::DrydenFilters`], [`super::vonkarman::VonKarmanFilters`].

use super::TurbulenceConfig;
use super::Wind;
use super::dryden::{Severity, TurbulenceScales, scales};
use crate::rng::{Rng, STREAM_TURBULENCE};
use glam::DVec3;

/// Where and how fast the vehicle flies through the air mass, as the turbulence filters need it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathFrame {
    /// Horizontal unit vector of the turbulence `u` axis.
    pub along: DVec3,
}

impl PathFrame {
    pub(crate) fn new() -> PathFrame {
        PathFrame { along: DVec3::X }
    }
    /// Turns the axes to the horizontal air-relative velocity when it is above `min_mps`.
    pub(crate) fn update(&mut self, air_velocity_mps: DVec3, min_mps: f64) {
        let h = DVec3::new(air_velocity_mps.x, air_velocity_mps.y, 0.0);
        let n = h.length();
        if n >= min_mps && n > 0.0 {
            self.along = h / n;
        }
    }
    /// A gust given in turbulence axes (u, v, w) in the world frame.
    pub(crate) fn to_world(self, uvw: [f64; 3]) -> DVec3 {
        let left = DVec3::Z.cross(self.along);
        self.along * uvw[0] + left * uvw[1] + DVec3::Z * uvw[2]
    }
}

/// The three forming filters of a turbulence model (u, v, w), in normalised time: each step covers `x = V dt / L`
/// correlation lengths, and the outputs have unit variance whatever `x`.
pub trait FormingFilters: Clone + Send + Sync {
    /// The filters' starting state, near their stationary distribution, drawn from `rng`.
    fn start(rng: &mut Rng) -> Self;
    /// Advances u, v and w by `x[i]` correlation lengths with noise from `rng`; returns the unit-variance outputs.
    fn step(&mut self, x: [f64; 3], rng: &mut Rng) -> [f64; 3];
}

/// Turbulence along the vehicle's path: forming filters `F` scaled by the MIL-F-8785C lengths and intensities of the
/// current altitude, in the path's axes (`u` along the horizontal air-relative velocity, `w` up), rotated to the
/// world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Turbulence<F> {
    severity: Severity,
    min_airspeed_mps: f64,
    min_altitude_m: f64,
    sea_level_m: f64,
    rng: Rng,
    filters: F,
    frame: PathFrame,
    scales: TurbulenceScales,
    gust_mps: DVec3,
    uvw_mps: [f64; 3],
}

impl<F: FormingFilters> Turbulence<F> {
    /// Turbulence of `severity` over a sea surface at world height `sea_level_m`, seeded by `seed` (its own stream),
    /// with the filters started by [`FormingFilters::start`]. The filters run with `V = max(|v_air|,
    /// min_airspeed_mps)` and `h = max(height above the sea, min_altitude_m)`.
    pub fn new(
        severity: Severity,
        min_airspeed_mps: f64,
        min_altitude_m: f64,
        sea_level_m: f64,
        seed: u64,
    ) -> Turbulence<F> {
        let mut rng = Rng::derive(seed, STREAM_TURBULENCE);
        let filters = F::start(&mut rng);
        Turbulence {
            severity,
            min_airspeed_mps,
            min_altitude_m,
            sea_level_m,
            rng,
            filters,
            frame: PathFrame::new(),
            scales: scales(min_altitude_m, severity),
            gust_mps: DVec3::ZERO,
            uvw_mps: [0.0; 3],
        }
    }

    /// From a scenario's `[wind.turbulence]` section.
    pub fn from_config(c: &TurbulenceConfig, sea_level_m: f64, seed: u64) -> Turbulence<F> {
        Turbulence::new(
            Severity::from_config(c),
            c.min_airspeed_mps,
            c.min_altitude_m,
            sea_level_m,
            seed,
        )
    }

    /// The last gust in turbulence axes (u, v, w).
    pub fn uvw_mps(&self) -> [f64; 3] {
        self.uvw_mps
    }

    /// The scales used at the last step.
    pub fn scales(&self) -> TurbulenceScales {
        self.scales
    }

    /// Advances the filters one step of `dt_s` for a vehicle at `position_m` moving through the air at
    /// `air_velocity_mps`.
    pub fn step(&mut self, dt_s: f64, position_m: DVec3, air_velocity_mps: DVec3) {
        let v = air_velocity_mps.length().max(self.min_airspeed_mps);
        let h = (position_m.z - self.sea_level_m).max(self.min_altitude_m);
        self.scales = scales(h, self.severity);
        self.frame.update(air_velocity_mps, self.min_airspeed_mps);
        let l = self.scales.length_m;
        let x = [v * dt_s / l[0], v * dt_s / l[1], v * dt_s / l[2]];
        let unit = self.filters.step(x, &mut self.rng);
        let s = self.scales.sigma_mps;
        self.uvw_mps = [s[0] * unit[0], s[1] * unit[1], s[2] * unit[2]];
        self.gust_mps = self.frame.to_world(self.uvw_mps);
    }
}

impl<F: FormingFilters> Wind for Turbulence<F> {
    fn velocity_mps(&self, _t_s: f64, _position_m: DVec3) -> DVec3 {
        self.gust_mps
    }
    fn advance(&mut self, _t_s: f64, dt_s: f64, position_m: DVec3, airspeed_mps: f64) {
        self.step(dt_s, position_m, self.frame.along * airspeed_mps);
    }
    fn advance_air(&mut self, _t_s: f64, dt_s: f64, position_m: DVec3, air_velocity_mps: DVec3) {
        self.step(dt_s, position_m, air_velocity_mps);
    }
}
