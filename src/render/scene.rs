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
    /// Travel of each leg's spring-damper (0: rigid gear, drawn as skids).
    pub gear_stroke_m: f32,
}

/// Distances from the deck target (m) within which a path is drawn in the ship's frame, blending to the world's
/// frame at the second: near the ship a landed UAV's path stays on the deck instead of trailing back along the
/// ship's course.
pub const DECK_FRAME_BLEND_M: (f32, f32) = (40.0, 120.0);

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
    /// `touchdown.target_radius_m`: a first contact farther from the target is `off_target` (drawn on the deck).
    pub target_radius_m: f64,
    /// The ship's motion (analytic: heave, pitch, roll and forward speed).
    pub ship_motion: ShipMotion,
    /// The UAV's shape.
    pub uav: UavShape,
    /// Per logged sample, each rotor's speed fraction (empty without rotors).
    pub rotor_speed_frac: Vec<[f32; MAX_DRAWN_ROTORS]>,
    /// Per logged sample: how much the paths are drawn in the ship's frame there (1 within
    /// `DECK_FRAME_BLEND_M.0` of the deck target, 0 beyond `.1`).
    pub deck_frame_weight: Vec<f32>,
    /// Per logged sample: the gear's height above the deck (the log's `gear_above_deck_m`).
    pub gear_above_deck_m: Vec<f32>,
    /// Per logged sample: the sink rate relative to the deck along its normal (positive down), from the UAV's and
    /// the deck's velocities.
    pub sink_rate_mps: Vec<f32>,
    /// Per logged sample: the body's tilt from the vertical.
    pub tilt_deg: Vec<f32>,
    /// Height of the sea surface (its mean, where there are waves).
    pub sea_level_m: f32,
    /// The seaway's waves as drawn (none for a calm sea).
    pub waves: super::sea_surface::WaveField,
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
    /// Each leg's compression (front left, front right, rear left, rear right as `gear_feet_body_m`), up to the
    /// stroke: how far the extended foot would reach below the deck, from the body's pose and the deck's.
    pub leg_compression_m: [f32; 4],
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
        let mut deck_frame_weight = Vec::with_capacity(n);
        let mut gear_above_deck_m = Vec::with_capacity(n);
        let mut sink_rate_mps = Vec::with_capacity(n);
        let mut tilt_deg = Vec::with_capacity(n);
        for s in &run.samples {
            let st = ship_motion.state(s.t_s);
            let p_ship = st.world_from_ship.inverse() * (s.position_m - st.origin_m);
            let d = (s.position_m - st.target.p).truncate().length() as f32;
            let (a, b) = DECK_FRAME_BLEND_M;
            let x = ((d - a) / (b - a)).clamp(0.0, 1.0);
            deck_frame_weight.push(1.0 - x * x * (3.0 - 2.0 * x));
            gear_above_deck_m.push(s.gear_height_above_deck_m as f32);
            let deck_v = ship_motion.point_jet(s.t_s, p_ship).v;
            let normal = st.world_from_ship * DVec3::Z;
            sink_rate_mps.push(-(s.velocity_mps - deck_v).dot(normal) as f32);
            tilt_deg.push(s.tilt_deg as f32);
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
            target_radius_m: scenario.touchdown.target_radius_m(),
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
            waves: super::sea_surface::WaveField::of_motion(&ship_motion),
            ship_motion,
            uav: UavShape {
                body_half_extents_m: Vec3::from_array(u.body_half_extents_m.map(|x| x as f32)),
                gear_track_m: u.gear_track_m as f32,
                gear_wheelbase_m: u.gear_wheelbase_m as f32,
                gear_height_m: u.gear_height_m as f32,
                rotors_m,
                rotor_count,
                rotor_radius_m,
                gear_stroke_m: u.gear_stroke_m as f32,
            },
            rotor_speed_frac,
            deck_frame_weight,
            gear_above_deck_m,
            sink_rate_mps,
            tilt_deg,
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
        let leg_compression_m = self.leg_compression(&st, pos, att);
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
            leg_compression_m,
        }
    }

    /// Each leg's compression for the body at `pos`, `att` over the deck of `st`: the depth of its extended foot
    /// below the deck plane, within [0, stroke] (a rigid gear, or a foot over the sea, does not compress).
    fn leg_compression(&self, st: &crate::ship::ShipState, pos: Vec3, att: glam::Quat) -> [f32; 4] {
        let u = &self.uav;
        let mut out = [0.0; 4];
        if u.gear_stroke_m <= 0.0 {
            return out;
        }
        let ship_from_world = st.world_from_ship.as_quat().inverse();
        let origin = v3(st.origin_m);
        let deck_z = self.ship.freeboard_m as f32;
        let (hx, hy) = (u.gear_wheelbase_m / 2.0, u.gear_track_m / 2.0);
        for (k, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .into_iter()
            .enumerate()
        {
            let foot = pos + att * Vec3::new(sx * hx, sy * hy, -u.gear_height_m);
            let f_ship = ship_from_world * (foot - origin);
            if self.ship.over_flight_deck(f_ship.as_dvec3()) {
                out[k] = (deck_z - f_ship.z).clamp(0.0, u.gear_stroke_m);
            }
        }
        out
    }

    /// A path's point `world_m` of logged sample `i` as drawn at `snap`: in the world's frame far from the ship, in
    /// the ship's mean frame near it (moved on with the ship's course and speed to now: `+ U (t_now − t_i)`),
    /// blended between (`DECK_FRAME_BLEND_M`). The mean frame, not the heaving, pitching, rolling deck's: a hover
    /// held over the deck stays a point rather than the deck's motion drawn around it, and a landed UAV's path
    /// ends on the deck where it touched down (up to the deck's heave since).
    pub fn path_point(&self, i: usize, world_m: Vec3, snap: &SceneSnapshot) -> Vec3 {
        let w = self.deck_frame_weight.get(i).copied().unwrap_or(0.0);
        if w <= 0.0 {
            return world_m;
        }
        let dt = (snap.t_s - self.times_s[i]) as f32;
        world_m + self.ship_motion.mean_velocity_mps().as_vec3() * (w * dt)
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
