//! What the renderer draws, as plain data: the logged trajectory, the nominal path, the markers (start point, gust
//! onsets, touchdown) and the ship's and UAV's shapes, built once from a finished run; and a [`SceneSnapshot`] of the
//! poses at one instant. The renderer reads only these, never the rapier world.

use crate::scenario::Scenario;
use crate::ship::{ShipGeometry, ShipMotion};
use crate::sim::Run;
use glam::{DQuat, DVec3, EulerRot, Vec3};

/// A gust's marker: where the UAV was at its onset and which way it blows.
#[derive(Debug, Clone, PartialEq)]
pub struct GustMarker {
    /// The gust's name from the scenario ("Gust 1").
    pub name: String,
    /// Onset time.
    pub onset_s: f64,
    /// The UAV's position at the onset.
    pub position_m: Vec3,
    /// The peak gust velocity (its direction is the arrow's).
    pub peak_mps: Vec3,
}

/// The UAV's shape for drawing (body frame: x forward, y left, z up, origin at the centre of mass).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UavShape {
    /// Half extents of the fuselage box.
    pub body_half_extents_m: Vec3,
    /// Lateral distance between the gear's feet.
    pub gear_track_m: f32,
    /// Longitudinal distance between the gear's feet.
    pub gear_wheelbase_m: f32,
    /// Centre of mass above the feet.
    pub gear_height_m: f32,
    /// A multirotor's rotor hubs (body frame); the first `rotor_count` entries are used. None for the point-force
    /// model, which is drawn with four generic arms.
    pub rotors_m: [Vec3; MAX_DRAWN_ROTORS],
    /// How many of `rotors_m` there are.
    pub rotor_count: usize,
    /// Rotor radius.
    pub rotor_radius_m: f32,
}

/// The most rotors a scene draws (the multirotor's own limit).
pub const MAX_DRAWN_ROTORS: usize = crate::vehicle::multirotor::MAX_ROTORS;

/// Everything fixed over a run that the renderer draws.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Scenario name.
    pub scenario_name: String,
    /// Controller that flew it (`smc-dob`, …).
    pub controller: String,
    /// Outcome name (`landed`, …).
    pub outcome: String,
    /// Times of the trajectory points.
    pub times_s: Vec<f64>,
    /// The actual path of the UAV's centre of mass.
    pub actual_m: Vec<Vec3>,
    /// The nominal (reference) path at the same times.
    pub nominal_m: Vec<Vec3>,
    /// Reference phase at those times (0 glide, 1 decel, 2 descent).
    pub phase: Vec<u8>,
    /// UAV attitude (`world_from_body`) at those times.
    pub attitude: Vec<DQuat>,
    /// Start point of the approach.
    pub start_m: Vec3,
    /// Gust markers, in the scenario's order.
    pub gusts: Vec<GustMarker>,
    /// End of the glide slope.
    pub glide_end_s: f64,
    /// Nominal touchdown time.
    pub nominal_touchdown_s: f64,
    /// First contact, if any: time and the UAV's position.
    pub touchdown: Option<(f64, Vec3)>,
    /// The ship's shape.
    pub ship: ShipGeometry,
    /// The ship's motion (analytic: heave, pitch, roll and forward speed).
    pub ship_motion: ShipMotion,
    /// The UAV's shape.
    pub uav: UavShape,
    /// Per logged sample, each rotor's speed fraction (empty without rotors).
    pub rotor_speed_frac: Vec<[f32; MAX_DRAWN_ROTORS]>,
    /// Height of the sea surface.
    pub sea_level_m: f32,
    /// Last logged time.
    pub end_s: f64,
}

/// The poses at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneSnapshot {
    /// Time.
    pub t_s: f64,
    /// Translation of the ship's `world_from_ship`.
    pub ship_origin_m: Vec3,
    /// Rotation of `world_from_ship`.
    pub world_from_ship: glam::Quat,
    /// Deck target position.
    pub target_m: Vec3,
    /// UAV centre of mass.
    pub uav_position_m: Vec3,
    /// UAV `world_from_body`.
    pub world_from_uav: glam::Quat,
    /// UAV velocity (from the trajectory).
    pub uav_velocity_mps: Vec3,
    /// Each rotor's speed as a fraction of the way from ω_min to ω_max (for the first `rotor_count`).
    pub rotor_speed_frac: [f32; MAX_DRAWN_ROTORS],
    /// How many trajectory points lie at or before `t_s` (the trail drawn).
    pub trail_len: usize,
}

fn v3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

impl Scene {
    /// Builds the scene of a finished run of `scenario`.
    pub fn from_run(scenario: &Scenario, run: &Run) -> Scene {
        let ship_motion = ShipMotion::new(&scenario.ship, scenario.nominal_touchdown_s());
        let n = run.samples.len();
        let mut times_s = Vec::with_capacity(n);
        let mut actual_m = Vec::with_capacity(n);
        let mut nominal_m = Vec::with_capacity(n);
        let mut phase = Vec::with_capacity(n);
        let mut attitude = Vec::with_capacity(n);
        for s in &run.samples {
            times_s.push(s.t_s);
            actual_m.push(v3(s.position_m));
            nominal_m.push(v3(s.ref_position_m));
            phase.push(s.phase);
            let a = s.attitude_deg;
            attitude.push(DQuat::from_euler(
                EulerRot::ZYX,
                a.z.to_radians(),
                a.y.to_radians(),
                a.x.to_radians(),
            ));
        }
        let position_at = |t: f64| -> Vec3 {
            let i = times_s.partition_point(|&x| x < t).min(n.saturating_sub(1));
            actual_m.get(i).copied().unwrap_or(Vec3::ZERO)
        };
        let gusts = run
            .gusts
            .iter()
            .map(|g| GustMarker {
                name: g.name.clone(),
                onset_s: g.start_s,
                position_m: position_at(g.start_s),
                peak_mps: v3(g.peak_mps),
            })
            .collect();
        let touchdown = run.touchdown.map(|t| (t.time_s, position_at(t.time_s)));
        let u = &scenario.uav;
        let mut rotors_m = [Vec3::ZERO; MAX_DRAWN_ROTORS];
        let mut rotor_count = 0;
        let mut rotor_radius_m = 0.0;
        let mut rotor_speed_frac = Vec::new();
        if let Some(m) = &u.multirotor {
            rotor_count = m.rotors.len().min(MAX_DRAWN_ROTORS);
            rotor_radius_m = m.rotor_radius_m as f32;
            for (r, c) in rotors_m.iter_mut().zip(&m.rotors) {
                *r = Vec3::from_array(c.position_m.map(|x| x as f32));
            }
            let vt = &run.vehicle_telemetry;
            let idx: Vec<Option<usize>> = (1..=rotor_count)
                .map(|i| vt.index(&format!("rotor_{i}_radps")))
                .collect();
            let span = (m.max_rotor_speed_radps - m.min_rotor_speed_radps).max(1e-9);
            rotor_speed_frac = (0..run.samples.len())
                .map(|row| {
                    let mut f = [0.0f32; MAX_DRAWN_ROTORS];
                    for (k, c) in idx.iter().enumerate() {
                        if let Some(c) = c {
                            f[k] = ((vt.value(row, *c) - m.min_rotor_speed_radps) / span)
                                .clamp(0.0, 1.0) as f32;
                        }
                    }
                    f
                })
                .collect();
        }
        Scene {
            scenario_name: scenario.name.clone(),
            controller: run.controller.clone(),
            outcome: run.outcome.name().to_string(),
            start_m: Vec3::from_array(scenario.approach.start_m.map(|x| x as f32)),
            gusts,
            glide_end_s: run.glide_end_s,
            nominal_touchdown_s: run.nominal_touchdown_s,
            touchdown,
            ship: ship_motion.geometry.clone(),
            sea_level_m: ship_motion.sea_level_m() as f32,
            ship_motion,
            uav: UavShape {
                body_half_extents_m: Vec3::from_array(u.body_half_extents_m.map(|x| x as f32)),
                gear_track_m: u.gear_track_m as f32,
                gear_wheelbase_m: u.gear_wheelbase_m as f32,
                gear_height_m: u.gear_height_m as f32,
                rotors_m,
                rotor_count,
                rotor_radius_m,
            },
            rotor_speed_frac,
            end_s: times_s.last().copied().unwrap_or(0.0),
            times_s,
            actual_m,
            nominal_m,
            phase,
            attitude,
        }
    }

    /// The poses at time `t_s` (clamped to the logged span), the UAV's interpolated between logged samples.
    pub fn snapshot(&self, t_s: f64) -> SceneSnapshot {
        let n = self.times_s.len();
        let t = t_s.clamp(0.0, self.end_s);
        let st = self.ship_motion.state(t);
        let (pos, vel, att, trail_len) = if n == 0 {
            (Vec3::ZERO, Vec3::ZERO, glam::Quat::IDENTITY, 0)
        } else {
            let j = self.times_s.partition_point(|&x| x <= t).clamp(1, n);
            let i1 = j.min(n - 1);
            let i0 = j - 1;
            let (t0, t1) = (self.times_s[i0], self.times_s[i1]);
            let w = if t1 > t0 {
                ((t - t0) / (t1 - t0)) as f32
            } else {
                0.0
            };
            let p = self.actual_m[i0].lerp(self.actual_m[i1], w);
            let dt = (t1 - t0).max(1e-6) as f32;
            let v = if i1 > i0 {
                (self.actual_m[i1] - self.actual_m[i0]) / dt
            } else if i0 > 0 {
                (self.actual_m[i0] - self.actual_m[i0 - 1])
                    / (self.times_s[i0] - self.times_s[i0 - 1]).max(1e-6) as f32
            } else {
                Vec3::ZERO
            };
            let q = self.attitude[i0]
                .slerp(self.attitude[i1], w as f64)
                .as_quat();
            (p, v, q, j)
        };
        let rotor_speed_frac = if self.rotor_speed_frac.is_empty() || n == 0 {
            [0.0; MAX_DRAWN_ROTORS]
        } else {
            let j = self.times_s.partition_point(|&x| x <= t).clamp(1, n);
            self.rotor_speed_frac[(j - 1).min(self.rotor_speed_frac.len() - 1)]
        };
        SceneSnapshot {
            t_s: t,
            ship_origin_m: v3(st.origin_m),
            world_from_ship: st.world_from_ship.as_quat(),
            target_m: v3(st.target.p),
            uav_position_m: pos,
            world_from_uav: att,
            uav_velocity_mps: vel,
            rotor_speed_frac,
            trail_len,
        }
    }

    /// The box around the approach and the ship at the end (the overview camera frames it).
    pub fn bounds_m(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in self.nominal_m.iter().chain(&self.actual_m) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        lo = lo.min(self.start_m);
        hi = hi.max(self.start_m);
        let st = self.ship_motion.state(self.end_s);
        let half = (self.ship.length_m / 2.0) as f32;
        let c = v3(st.origin_m);
        lo = lo.min(c - Vec3::new(half, half * 0.3, 0.0));
        hi = hi.max(c + Vec3::new(half, half * 0.3, 0.0));
        lo.z = lo.z.min(self.sea_level_m);
        (lo, hi)
    }
}
