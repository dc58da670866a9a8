//! Controllers behind one interface: `update(input) -> output`, called at the control rate.
//!
//! - [`SmcController`] with [`DisturbanceObserver`]: the paper's law (`smc-dob`), or without compensation (`smc`);
//! - [`PidController`]: a cascaded PID with integral action, the practitioner's baseline (`pid`).
//!
//! Controllers see only what a flight computer has: time, the measured position and velocity, the reference, and the
//! force its own propulsion applied over the last interval. They know nothing of the wind model or of rapier.

pub mod attitude;
mod observer;
mod pid;
mod smc;

pub use attitude::{AttitudeCommand, GeometricAttitude};
pub use observer::DisturbanceObserver;
pub use pid::PidController;
pub use smc::SmcController;

use crate::jet::Jet3;
use crate::scenario::{ControllerConfig, ControllerKind};
use glam::DVec3;

/// What a controller is given at each update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlInput {
    /// Time.
    pub t_s: f64,
    /// Measured position of the centre of mass (world frame).
    pub position_m: DVec3,
    /// Measured velocity (world frame).
    pub velocity_mps: DVec3,
    /// The reference p_d, v_d, a_d.
    pub reference: Jet3,
    /// Mean force the propulsion applied since the last update (after lag and saturation).
    pub applied_force_n: DVec3,
}

/// What a controller answers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlOutput {
    /// The commanded control force F_c (world frame), before saturation.
    pub force_cmd_n: DVec3,
    /// The disturbance estimate F̂_d, if the controller has an observer.
    pub disturbance_estimate_n: Option<DVec3>,
    /// The sliding surface s = e_v + K_p e_p (for the PID, its equivalent e_v + K_pos e_p).
    pub sliding_surface_mps: DVec3,
}

/// A position controller: force command from state and reference.
pub trait Controller: Send {
    /// One update at the control rate.
    fn update(&mut self, input: &ControlInput) -> ControlOutput;
    /// The controller's name (`smc-dob`, `smc`, `pid`).
    fn name(&self) -> &'static str;
    /// Trims the controller, before its first update, for steady flight against `disturbance_n`: the aerodynamic
    /// force the vehicle has been flying against up to t = 0. A flight computer in steady flight has converged on it:
    /// an observer starts from it as its estimate, an integrator from the state that cancels it. The default does
    /// nothing (a law without such state meets the disturbance as it is).
    fn trim(&mut self, _disturbance_n: DVec3) {}
}

/// Builds the controller of a kind for a vehicle of `mass_kg` under gravity `gravity_mps2`, updated every `dt_s`.
pub fn make(
    kind: ControllerKind,
    c: &ControllerConfig,
    mass_kg: f64,
    gravity_mps2: f64,
    dt_s: f64,
) -> Box<dyn Controller> {
    let gravity_force_n = DVec3::new(0.0, 0.0, -mass_kg * gravity_mps2);
    let kp = DVec3::from_array(c.kp.to_array());
    let kd = DVec3::from_array(c.kd.to_array());
    match kind {
        ControllerKind::SmcDob => Box::new(SmcController::new(
            mass_kg,
            gravity_force_n,
            kp,
            kd,
            Some(DisturbanceObserver::new(
                c.observer_gain,
                mass_kg,
                gravity_force_n,
                dt_s,
            )),
        )),
        ControllerKind::Smc => Box::new(SmcController::new(mass_kg, gravity_force_n, kp, kd, None)),
        ControllerKind::Pid => Box::new(PidController::new(
            mass_kg,
            gravity_force_n,
            DVec3::from_array(c.pid.kp_pos.to_array()),
            DVec3::from_array(c.pid.kp_vel.to_array()),
            DVec3::from_array(c.pid.ki_vel.to_array()),
            c.pid.integral_limit_mps2,
            dt_s,
        )),
    }
}
