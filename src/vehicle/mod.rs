//! The vehicle seam: what acts on the UAV's rigid body besides gravity and contacts.
//!
//! The loop knows a vehicle only through [`VehicleModel`]: it hands it the controller's command at the control rate
//! and, every physics step, the body's state and the air's velocity; the vehicle answers with the wrench on the body
//! for that step ([`VehicleStep`]) and says what it produced (propulsion and aerodynamic forces, for the log). Each
//! vehicle declares its [`ControlAbstraction`], the kind of command it takes.
//!
//! - [`PointForce`]: the paper's model, a world-frame force from a first-order lagged, saturated propulsion, quadratic
//!   drag per body axis, and an attitude PD loop that holds the body level on the ship's heading.
//! - [`aero`]: the aerodynamic models vehicles share (quadratic drag on the air-relative velocity).
//!
//! Vehicles know nothing of controllers, wind models or rapier's internals: the loop passes them states and air
//! velocities, and applies their wrenches.

pub mod aero;
mod point_force;

pub use aero::drag_force_n;
pub use point_force::{Actuator, PointForce, attitude_torque_nm};

use crate::scenario::UavConfig;
use crate::world::BodyState;
use glam::DVec3;

/// The kind of command a vehicle takes from the position controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlAbstraction {
    /// A force in the world frame (N), which the propulsion produces after its lag and saturation.
    WorldForce,
}

/// What a vehicle puts on the body over one physics step, and what produced it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleStep {
    /// Total force on the body (world frame): propulsion plus aerodynamics.
    pub force_n: DVec3,
    /// Torque on the body (world frame).
    pub torque_nm: DVec3,
    /// The force the propulsion applies (world frame).
    pub propulsion_n: DVec3,
    /// The aerodynamic force (world frame): the disturbance F_d a controller meets.
    pub aero_n: DVec3,
}

/// A vehicle model: the loop's only view of the propulsion, the aerodynamics and the attitude.
pub trait VehicleModel: Send {
    /// The kind of command the vehicle takes.
    fn control_abstraction(&self) -> ControlAbstraction;
    /// Starts the vehicle in steady flight producing `force_cmd_n` (the first command), before the first step.
    fn trim(&mut self, force_cmd_n: DVec3);
    /// Takes the controller's command, held until the next one (called at the control rate).
    fn command(&mut self, force_cmd_n: DVec3);
    /// First contact and after: the propulsion goes to its touchdown setting and the attitude loop lets go.
    /// Returns the force now commanded (logged as the command).
    fn touch_down(&mut self) -> DVec3;
    /// The aerodynamic force on a body in that state, in air moving at `wind_mps`.
    fn aero_force_n(&self, body: &BodyState, wind_mps: DVec3, air_density_kgpm3: f64) -> DVec3;
    /// Advances the vehicle by one physics step and gives the wrench for it.
    fn step(&mut self, body: &BodyState, wind_mps: DVec3, air_density_kgpm3: f64) -> VehicleStep;
    /// The force the propulsion applies now (world frame).
    fn propulsion_n(&self) -> DVec3;
    /// Whether the last command was beyond what the propulsion can produce.
    fn saturated(&self) -> bool;
}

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
