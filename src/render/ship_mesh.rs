//! The ship at its pose, built on the CPU: a frigate's hull (transom stern, flared and raked bow) from the ship's
//! dimensions, the flight deck drawn as its collider's box with its markings and the red star, hangar, superstructure
//! and mast.
//!
//! **The hull form** (`HullForm`, ship frame: x forward, z up from the waterline). Each waterline runs from the
//! transom to a raked stem (the forefoot 6 % of the length aft of the deck's bow). The deck's half-breadth is the full
//! half-beam from the transom to 5 % of the length forward of amidships, then closes to the stem as
//! `(1 − s^1.6)^0.8`; the waterline's is 93 % of it amidships, 80 % at the transom, and closes as `(1 − s^1.4)`, so
//! the sides flare out above the water forward. Below the water each section is a super-ellipse of exponent 2.4 down
//! to the keel, whose depth rises from the full draft to 30 % of it over the after 30 % of the length (an immersed
//! transom). The model is the DTMB 5415 surface combatant's kind of hull (a frigate-sized transom-stern hull, block
//! coefficient Cb = 0.507 at L/B 7.5: Larsson, Stern & Visonneau (eds.), *Numerical Ship Hydrodynamics*, Springer
//! 2014), scaled to the scenario's length, beam and draft; a test checks its block coefficient against 0.45–0.56.
//! The hull is a picture, not a hydrostatic model: the ship's motion comes from its RAOs (`crate::sea`), and the
//! form is not valid for other kinds of ship (a full-bodied merchant hull has Cb 0.7–0.85).
//!
//! **What touches.** The flight deck is drawn as its collider's box (the same centre and half extents rapier is
//! given), and the hull's sides meet its edges over its whole length; the hull lies inside the collider's hull and
//! foredeck boxes everywhere (the boxes are larger forward, where only a crash would reach them).

use super::mesh::{Rgba, Triangles};
use super::palette;
use super::scene::SceneSnapshot;
use crate::ship::{ShipGeometry, ShipPartKind};
use glam::{Mat4, Vec2, Vec3};

/// `world_from_ship`, with the display scale undone about the ship's origin (true proportions in every view).
fn ship_matrix(snap: &SceneSnapshot, unscale: Vec3) -> Mat4 {
    Mat4::from_translation(snap.ship_origin_m)
        * Mat4::from_scale(unscale)
        * Mat4::from_quat(snap.world_from_ship)
}

/// The ship at its pose: hull with a pointed bow, flight deck with its markings and the red star, hangar,
/// superstructure and mast.
/// The hull's triangles of a ship, made once and reused while the ship's dimensions stay the same.
#[derive(Default)]
pub(super) struct HullCache {
    key: [u64; 4],
    tris: Vec<([Vec3; 3], HullFace)>,
}

impl HullCache {
    fn get(&mut self, form: &HullForm) -> &[([Vec3; 3], HullFace)] {
        let key = [form.stern, form.half_beam, form.draft, form.top].map(|v| v.to_bits() as u64);
        if key != self.key || self.tris.is_empty() {
            self.key = key;
            self.tris = form.triangles();
        }
        &self.tris
    }
}

pub(super) fn build_ship(
    t: &mut Triangles,
    cache: &mut HullCache,
    g: &ShipGeometry,
    target_radius_m: f64,
    snap: &SceneSnapshot,
    unscale: Vec3,
) {
    let m = ship_matrix(snap, unscale);
    let l = g.length_m as f32;
    let hb = (g.beam_m / 2.0) as f32;
    let f = g.freeboard_m as f32;
    let stern = -l / 2.0;
    let hull_c = Rgba::rgb(92, 100, 110).linear();
    let deck_c = Rgba::rgb(66, 70, 76).linear();
    let fore_c = Rgba::rgb(118, 122, 128).linear();
    let plate = crate::ship::DECK_PLATE_M as f32;
    let mut draft = 4.0f32;
    let mut deck_end = stern + g.deck_length_m as f32;
    for p in &g.parts {
        let c = p.center_m.as_vec3();
        let he = p.half_extents_m.as_vec3();
        match p.kind {
            ShipPartKind::Hull => draft = he.z * 2.0 - f + plate,
            ShipPartKind::FlightDeck => deck_end = c.x + he.x,
            ShipPartKind::Hangar => {
                let mm = m * Mat4::from_translation(c);
                t.cuboid(&mm, he, Rgba::rgb(186, 190, 196).linear());
                // the hangar door, facing the deck
                let door = m
                    * Mat4::from_translation(Vec3::new(c.x - he.x - 0.02, c.y, c.z - he.z * 0.2))
                    * Mat4::from_rotation_y(-std::f32::consts::FRAC_PI_2);
                t.flat_rect(
                    &door,
                    -he.z * 0.75,
                    he.z * 0.75,
                    -he.y * 0.7,
                    he.y * 0.7,
                    Rgba::rgb(120, 126, 134).linear(),
                );
            }
            ShipPartKind::Superstructure => {
                let mm = m * Mat4::from_translation(c);
                t.cuboid(&mm, he, Rgba::rgb(206, 209, 214).linear());
                // bridge windows, a mast and a funnel
                let win = m
                    * Mat4::from_translation(Vec3::new(c.x + he.x + 0.02, c.y, c.z + he.z * 0.6))
                    * Mat4::from_rotation_y(std::f32::consts::FRAC_PI_2);
                t.flat_rect(
                    &win,
                    -0.8,
                    0.8,
                    -he.y * 0.8,
                    he.y * 0.8,
                    Rgba::rgb(40, 50, 64).linear(),
                );
                let mast =
                    m * Mat4::from_translation(Vec3::new(c.x + he.x * 0.3, c.y, c.z + he.z + 5.0));
                t.cuboid(
                    &mast,
                    Vec3::new(0.4, 0.4, 5.0),
                    Rgba::rgb(80, 84, 90).linear(),
                );
                let yard =
                    m * Mat4::from_translation(Vec3::new(c.x + he.x * 0.3, c.y, c.z + he.z + 8.0));
                t.cuboid(
                    &yard,
                    Vec3::new(0.2, 3.0, 0.2),
                    Rgba::rgb(80, 84, 90).linear(),
                );
                let funnel =
                    m * Mat4::from_translation(Vec3::new(c.x - he.x * 0.45, c.y, c.z + he.z + 2.0));
                t.cuboid(
                    &funnel,
                    Vec3::new(2.5, 2.0, 2.0),
                    Rgba::rgb(60, 62, 66).linear(),
                );
            }
            _ => {}
        }
    }
    // the hull: a frigate's form from its length, beam, draft and freeboard (`frigate_hull`), under the deck plates
    let top = f - plate;
    let form = HullForm::of(g, draft);
    let boot = Rgba::rgb(150, 40, 36).linear();
    let transom_c = Rgba::rgb(84, 92, 102).linear();
    for &(tri, kind) in cache.get(&form) {
        let c = match kind {
            HullFace::Side { mid_z } if (-0.6..0.5).contains(&mid_z) => boot,
            HullFace::Side { .. } => hull_c,
            HullFace::Transom => transom_c,
        };
        t.tri(
            m.transform_point3(tri[0]),
            m.transform_point3(tri[1]),
            m.transform_point3(tri[2]),
            c,
            true,
        );
    }
    // the foredeck's plate over the hull's deck outline forward of the flight deck
    let fore = form.deck_outline_from(deck_end);
    t.prism(&m, &fore, top, f, fore_c, fore_c);
    // the flight deck: its collider's box, exactly (the surface a landing touches)
    if let Some(d) = g.parts.iter().find(|p| p.kind == ShipPartKind::FlightDeck) {
        let mm = m * Mat4::from_translation(d.center_m.as_vec3());
        t.cuboid_two_tone(&mm, d.half_extents_m.as_vec3(), hull_c, deck_c);
    }

    // deck markings: edge lines, centreline, the deck's landing circle, the red star on the target and the
    // on-target radius
    let paint = m * Mat4::from_translation(Vec3::new(0.0, 0.0, f + 0.03));
    let white = Rgba::rgb(235, 235, 235).linear();
    let yellow = Rgba::rgb(235, 200, 40).linear();
    t.flat_rect(&paint, stern + 0.3, deck_end, -hb + 0.3, -hb + 0.6, white);
    t.flat_rect(&paint, stern + 0.3, deck_end, hb - 0.6, hb - 0.3, white);
    t.flat_rect(&paint, stern + 0.3, stern + 0.6, -hb + 0.3, hb - 0.3, white);
    t.flat_rect(&paint, stern + 0.6, deck_end, -0.12, 0.12, yellow);
    let tgt = g.target_ship_m.as_vec3();
    let ring = m * Mat4::from_translation(Vec3::new(tgt.x, tgt.y, f + 0.04));
    t.ring(&ring, 3.6, 3.9, 48, yellow);
    let star = m
        * Mat4::from_translation(Vec3::new(tgt.x, tgt.y, f + 0.05))
        * Mat4::from_rotation_z(-std::f32::consts::FRAC_PI_2);
    t.star(&star, 2.0, palette::TARGET.linear());
    // the on-target radius (`touchdown.target_radius_m`; beyond it a landing is `off_target`): a white ring over
    // the star, 10 cm wide
    let r = target_radius_m as f32;
    if r > 0.05 {
        let on_target = m * Mat4::from_translation(Vec3::new(tgt.x, tgt.y, f + 0.06));
        t.ring(&on_target, r - 0.05, r + 0.05, 64, white);
    }
}

/// What a hull triangle is part of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum HullFace {
    /// The sides and bottom (with the height of the face's middle, for the waterline stripe).
    Side {
        /// Mean height of the face's corners above the waterline.
        mid_z: f32,
    },
    /// The flat transom at the stern.
    Transom,
}

/// Stations from the transom to the stem along each waterline.
const HULL_STATIONS: usize = 48;

/// A frigate's hull form scaled to a ship's dimensions (see the module's documentation).
#[derive(Debug, Clone, Copy)]
pub(super) struct HullForm {
    stern: f32,
    bow: f32,
    half_beam: f32,
    draft: f32,
    /// Height of the hull's top (under the deck plates).
    top: f32,
    /// Where the deck starts to narrow towards the bow.
    shoulder: f32,
}

impl HullForm {
    /// The form of `g`'s hull, `draft` deep.
    pub(super) fn of(g: &ShipGeometry, draft: f32) -> HullForm {
        let l = g.length_m as f32;
        HullForm {
            stern: -l / 2.0,
            bow: l / 2.0,
            half_beam: (g.beam_m / 2.0) as f32,
            draft,
            top: (g.freeboard_m - crate::ship::DECK_PLATE_M) as f32,
            shoulder: 0.05 * l,
        }
    }

    /// The stem's x at height z: raked, 6 % of the length aft of the bow at the keel.
    fn stem_x(&self, z: f32) -> f32 {
        let rake = 0.06 * (self.bow - self.stern);
        self.bow - rake * (self.top - z) / (self.top + self.draft)
    }

    /// The deck's half-breadth at x.
    fn deck_half_breadth(&self, x: f32) -> f32 {
        if x <= self.shoulder {
            return self.half_beam;
        }
        let s = ((x - self.shoulder) / (self.stem_x(self.top) - self.shoulder)).clamp(0.0, 1.0);
        self.half_beam * (1.0 - s.powf(1.6)).max(0.0).powf(0.8)
    }

    /// The waterline's half-breadth at x.
    fn waterline_half_breadth(&self, x: f32) -> f32 {
        let aft = ((x - self.stern) / (0.2 * (self.bow - self.stern))).clamp(0.0, 1.0);
        let full = self.half_beam * (0.80 + 0.13 * aft);
        if x <= self.shoulder {
            return full;
        }
        let s = ((x - self.shoulder) / (self.stem_x(0.0) - self.shoulder)).clamp(0.0, 1.0);
        full * (1.0 - s.powf(1.4)).max(0.0)
    }

    /// The keel's depth at x: the full draft, rising to 30 % of it at the transom.
    fn depth(&self, x: f32) -> f32 {
        let s = ((x - self.stern) / (0.3 * (self.bow - self.stern))).clamp(0.0, 1.0);
        self.draft * (0.3 + 0.7 * s * s * (3.0 - 2.0 * s))
    }

    /// The hull's half-breadth at (x, z): zero below the keel and beyond the stem.
    pub(super) fn half_breadth(&self, x: f32, z: f32) -> f32 {
        if x > self.stem_x(z) + 1e-4 || z > self.top + 1e-4 {
            return 0.0;
        }
        let wl = self.waterline_half_breadth(x);
        if z >= 0.0 {
            let deck = self.deck_half_breadth(x);
            let w = (z / self.top).clamp(0.0, 1.0);
            return wl + (deck - wl) * w.powf(1.5);
        }
        let d = self.depth(x);
        if -z >= d {
            return 0.0;
        }
        let p = 2.4;
        wl * (1.0 - (-z / d).powf(p)).max(0.0).powf(1.0 / p)
    }

    /// The heights of the waterlines the hull is built on, keel to deck (one at each edge of the boot-topping).
    fn levels(&self) -> Vec<f32> {
        let d = self.draft;
        let mut z: Vec<f32> = [1.0, 0.9, 0.75, 0.6, 0.45, 0.3, 0.15]
            .iter()
            .map(|f| -d * f)
            .filter(|z| *z < -0.6)
            .collect();
        z.extend([-0.6, 0.0, 0.5]);
        for f in [0.25, 0.5, 0.75, 1.0] {
            z.push(0.5 + (self.top - 0.5) * f);
        }
        z.dedup_by(|a, b| (*a - *b).abs() < 1e-3);
        z
    }

    /// The point of the hull at station `i` (0 the transom, `HULL_STATIONS` the stem) on waterline `z`, port side.
    fn point(&self, i: usize, z: f32) -> Vec3 {
        let u = i as f32 / HULL_STATIONS as f32;
        // finer stations towards the bow, where the form closes
        let u = 1.0 - (1.0 - u) * (1.0 - u) * 0.35 - (1.0 - u) * 0.65;
        let x = self.stern + u * (self.stem_x(z) - self.stern);
        Vec3::new(x, self.half_breadth(x, z), z)
    }

    /// The hull's triangles in the ship frame (both sides, the bottom to the keel, the transom).
    pub(super) fn triangles(&self) -> Vec<([Vec3; 3], HullFace)> {
        let levels = self.levels();
        let mut out = Vec::with_capacity(HULL_STATIONS * levels.len() * 4 + levels.len() * 2);
        let mirror = |p: Vec3| Vec3::new(p.x, -p.y, p.z);
        for w in levels.windows(2) {
            let (z0, z1) = (w[0], w[1]);
            let mid_z = 0.5 * (z0 + z1);
            for i in 0..HULL_STATIONS {
                let (a, b) = (self.point(i, z0), self.point(i + 1, z0));
                let (c, d) = (self.point(i + 1, z1), self.point(i, z1));
                // port side, outward normal +y (counter-clockwise seen from port)
                for tri in [[a, b, c], [a, c, d]] {
                    out.push((tri, HullFace::Side { mid_z }));
                    out.push((
                        [mirror(tri[0]), mirror(tri[2]), mirror(tri[1])],
                        HullFace::Side { mid_z },
                    ));
                }
            }
            // the transom: the section at the stern, port to starboard
            let (a, d) = (self.point(0, z0), self.point(0, z1));
            out.push(([a, mirror(a), mirror(d)], HullFace::Transom));
            out.push(([a, mirror(d), d], HullFace::Transom));
        }
        out
    }

    /// The deck's outline (counter-clockwise from above) at the hull's top from `x0` forward to the stem.
    pub(super) fn deck_outline_from(&self, x0: f32) -> Vec<Vec2> {
        let mut port = Vec::new();
        for i in 0..=HULL_STATIONS {
            let p = self.point(i, self.top);
            if p.x >= x0 {
                port.push(Vec2::new(p.x, p.y));
            }
        }
        let mut out = vec![Vec2::new(x0, -self.deck_half_breadth(x0))];
        out.extend(
            port.iter()
                .rev()
                .skip(1)
                .rev()
                .map(|p| Vec2::new(p.x, -p.y)),
        );
        if let Some(stem) = port.last() {
            out.push(Vec2::new(stem.x, 0.0));
        }
        out.extend(port.iter().rev().skip(1).map(|p| Vec2::new(p.x, p.y)));
        out.push(Vec2::new(x0, self.deck_half_breadth(x0)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn paper_form() -> (ShipGeometry, HullForm) {
        let s = Scenario::paper();
        let g = ShipGeometry::new(&s.ship);
        let form = HullForm::of(&g, s.ship.draft_m as f32);
        (g, form)
    }

    fn part(g: &ShipGeometry, kind: ShipPartKind) -> crate::ship::ShipPart {
        *g.parts.iter().find(|p| p.kind == kind).expect("the part")
    }

    #[test]
    fn the_drawn_flight_deck_is_its_colliders_box() {
        let (g, _) = paper_form();
        let mut t = Triangles::default();
        // at the world origin with no rotation, the ship frame is the world frame
        let snap = SceneSnapshot {
            t_s: 0.0,
            ship_origin_m: Vec3::ZERO,
            world_from_ship: glam::Quat::IDENTITY,
            target_m: Vec3::ZERO,
            uav_position_m: Vec3::ZERO,
            world_from_uav: glam::Quat::IDENTITY,
            uav_velocity_mps: Vec3::ZERO,
            rotor_speed_frac: [0.0; crate::render::scene::MAX_DRAWN_ROTORS],
            trail_len: 0,
            leg_compression_m: [0.0; 4],
        };
        build_ship(&mut t, &mut HullCache::default(), &g, 1.0, &snap, Vec3::ONE);
        let d = part(&g, ShipPartKind::FlightDeck);
        let (c, h) = (d.center_m.as_vec3(), d.half_extents_m.as_vec3());
        let top = c.z + h.z;
        // the lit, upward faces at the deck's height: exactly the collider's top face, corner for corner
        let mut corners = std::collections::BTreeSet::new();
        let mut area = 0.0f32;
        for tri in t.verts.chunks_exact(3) {
            let n = Vec3::from_array(tri[0].normal);
            let p: Vec<Vec3> = tri.iter().map(|v| Vec3::from_array(v.pos)).collect();
            // (the foredeck's plate, at the same height, starts where the flight deck ends)
            let aft = p.iter().all(|q| q.x <= c.x + h.x + 1e-4);
            if n.z > 0.99 && aft && p.iter().all(|q| (q.z - top).abs() < 1e-4) {
                area += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                for q in &p {
                    corners.insert(((q.x * 1000.0).round() as i64, (q.y * 1000.0).round() as i64));
                }
            }
        }
        let want: std::collections::BTreeSet<_> = [-1.0f32, 1.0]
            .iter()
            .flat_map(|sx| [-1.0f32, 1.0].map(|sy| (sx, sy)))
            .map(|(sx, sy)| {
                (
                    ((c.x + sx * h.x) * 1000.0).round() as i64,
                    ((c.y + sy * h.y) * 1000.0).round() as i64,
                )
            })
            .collect();
        assert_eq!(corners, want, "the deck's top face corners");
        // its area is the collider's top face (24 m x 14 m), to rounding
        assert!((area - 4.0 * h.x * h.y).abs() < 1e-3, "deck area {area}");
    }

    #[test]
    fn the_hull_meets_the_deck_edge_and_stays_inside_the_colliders() {
        let (g, form) = paper_form();
        let hull = part(&g, ShipPartKind::Hull);
        let deck = part(&g, ShipPartKind::FlightDeck);
        let (hc, hh) = (hull.center_m.as_vec3(), hull.half_extents_m.as_vec3());
        for (tri, _) in form.triangles() {
            for p in tri {
                // inside the hull collider's box (to float rounding): what is drawn never reaches past what collides
                assert!(
                    (p - hc).abs().cmple(hh + Vec3::splat(1e-4)).all(),
                    "{p} outside the hull box {hc} ± {hh}"
                );
            }
        }
        // along the flight deck the hull's top edge is the deck box's lower edge: full half-beam at its bottom face
        let (dc, dh) = (deck.center_m.as_vec3(), deck.half_extents_m.as_vec3());
        let bottom = dc.z - dh.z;
        for i in 0..=20 {
            let x = dc.x - dh.x + 2.0 * dh.x * i as f32 / 20.0;
            let b = form.half_breadth(x, bottom);
            assert!(
                (b - dh.y).abs() < 1e-5,
                "at x = {x} the hull's top is {b} m wide of {}",
                dh.y
            );
        }
    }

    #[test]
    fn the_hull_is_a_frigates_form() {
        // block coefficient: displaced volume / (L B T); DTMB 5415's is 0.507 (Larsson et al. 2014). Integrated
        // over the waterlines with Simpson's rule on a fine grid of the half-breadth function.
        let (g, form) = paper_form();
        let (l, b, t) = (g.length_m as f32, g.beam_m as f32, form.draft);
        let (nx, nz) = (600, 200);
        let mut vol = 0.0f64;
        for i in 0..nx {
            let x = form.stern + (i as f32 + 0.5) / nx as f32 * l;
            for k in 0..nz {
                let z = -t + (k as f32 + 0.5) / nz as f32 * t;
                vol += 2.0
                    * form.half_breadth(x, z) as f64
                    * (l / nx as f32) as f64
                    * (t / nz as f32) as f64;
            }
        }
        let cb = vol / (l * b * t) as f64;
        // 0.45 to 0.56: a fine combatant's hull, not a box (1.0) nor a wedge (0.3)
        assert!((0.45..0.56).contains(&cb), "block coefficient {cb:.3}");
        // the bow flares: above the water the deck is wider than the waterline forward of the shoulder
        let x = form.shoulder + 0.6 * (form.bow - form.shoulder);
        assert!(form.half_breadth(x, form.top) > 1.15 * form.half_breadth(x, 0.0));
        // and the stem rakes: at the keel it is aft of where it is at the deck
        assert!(form.stem_x(-t) < form.stem_x(form.top) - 0.05 * l);
    }
}
