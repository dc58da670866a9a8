//! The paper's sliding-mode law: `s = e_v + K_p e_p` and
//! `F_c = −F_g + m a_d − m K_p e_v − m K_d s − F̂_d`, which gives the closed loop `ṡ = (F_d − F̂_d)/m − K_d s`.
//! With the observer it is `smc-dob`; with `F̂_d = 0` it is `smc`, the paper's "without compensation", whose steady
//! error under a constant disturbance d is `d / (m K_p K_d)` per axis.

use super::{
    ControlInput, ControlOutput, Controller, DISTURBANCE_ESTIMATE_N, DisturbanceObserver,
    OBSERVER_GAIN_PER_S, SLIDING_SURFACE_MPS, names3,
};
use glam::DVec3;

/// Sliding-mode trajectory tracking with optional disturbance compensation.
#[derive(Debug, Clone, PartialEq)]
pub struct SmcController {
    mass_kg: f64,
    gravity_force_n: DVec3,
    kp: DVec3,
    kd: DVec3,
    observer: Option<DisturbanceObserver>,
}

impl SmcController {
    /// The law with gains `kp`, `kd` (1/s, per axis) and an optional observer.
    pub fn new(
        mass_kg: f64,
        gravity_force_n: DVec3,
        kp: DVec3,
        kd: DVec3,
        observer: Option<DisturbanceObserver>,
    ) -> Self {
        SmcController {
            mass_kg,
            gravity_force_n,
            kp,
            kd,
            observer,
        }
    }
}

impl Controller for SmcController {
    /// With the observer: F̂_d, then s; without: s.
    fn channels(&self) -> Vec<String> {
        let dhat = self.observer.is_some().then_some(&DISTURBANCE_ESTIMATE_N);
        dhat.into_iter()
            .flat_map(names3)
            .chain(names3(&SLIDING_SURFACE_MPS))
            .collect()
    }

    fn update(&mut self, input: &ControlInput, telemetry: &mut [f64]) -> ControlOutput {
        let e_p = input.position_m - input.reference.p;
        let e_v = input.velocity_mps - input.reference.v;
        let s = e_v + self.kp * e_p;
        let estimate = self
            .observer
            .as_mut()
            .map(|o| o.update(input.velocity_mps, input.applied_force_n));
        let m = self.mass_kg;
        let force = -self.gravity_force_n + m * input.reference.a
            - m * self.kp * e_v
            - m * self.kd * s
            - estimate.unwrap_or(DVec3::ZERO);
        let values = estimate.into_iter().chain([s]).flat_map(|v| v.to_array());
        for (slot, v) in telemetry.iter_mut().zip(values) {
            *slot = v;
        }
        ControlOutput { force_cmd_n: force }
    }

    fn trim(&mut self, disturbance_n: DVec3) {
        if let Some(o) = self.observer.as_mut() {
            o.set_initial_estimate(disturbance_n);
        }
    }

    fn name(&self) -> &str {
        if self.observer.is_some() {
            "smc-dob"
        } else {
            "smc"
        }
    }

    fn parameters(&self) -> Vec<(String, f64)> {
        self.observer
            .iter()
            .map(|o| (OBSERVER_GAIN_PER_S.to_string(), o.gain()))
            .collect()
    }
}
