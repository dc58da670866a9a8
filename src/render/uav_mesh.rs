//! The UAV built on the CPU: fuselage, arms and rotors (a multirotor's at their real positions, each disc translucent
//! with an opacity and a colour that grow with its speed), landing gear (a stroking gear's four legs, each piston
//! showing its compression); enlarged about its feet for far cameras.

use super::camera::Camera;
use super::mesh::{Rgba, Triangles, z_to};
use super::palette;
use super::scene::{Scene, SceneSnapshot, UavShape};
use glam::{Mat4, Quat, Vec3};

/// The UAV at its pose in the view of `cam` (`vh` pixels tall): with `overview`, enlarged to at least 16 pixels.
pub(super) fn build_uav_in_view(
    t: &mut Triangles,
    discs: &mut Triangles,
    scene: &Scene,
    snap: &SceneSnapshot,
    cam: &Camera,
    vh: f32,
    overview: bool,
) {
    let span = 2.0
        * (scene
            .uav
            .body_half_extents_m
            .x
            .max(scene.uav.body_half_extents_m.y));
    let mpp_uav = cam.metres_per_pixel(snap.uav_position_m, vh);
    let min_px = if overview { 16.0 } else { 0.0 };
    let scale = (min_px * mpp_uav / span).max(1.0);
    let inv = cam.unscale();
    build_uav(
        t,
        discs,
        scene,
        snap,
        scale,
        inv,
        &snap.rotor_speed_frac[..scene.uav.rotor_count],
    );
}

/// The generic airframe's rotor discs (the point-force body, which has no rotors of its own): a light grey that
/// stands out on the dark deck, the red target star and the sea.
const GENERIC_ROTOR: Rgba = Rgba::rgb(205, 208, 216);

/// The UAV: fuselage, four arms with rotors, landing gear. `scale` enlarges it about its feet (for far cameras).
#[allow(clippy::too_many_arguments)]
fn build_uav(
    t: &mut Triangles,
    discs: &mut Triangles,
    scene: &Scene,
    snap: &SceneSnapshot,
    scale: f32,
    unscale: Vec3,
    rotor_speed_frac: &[f32],
) {
    let (pos, q): (Vec3, Quat) = (snap.uav_position_m, snap.world_from_uav);
    let u = &scene.uav;
    let lift = q * Vec3::Z * (u.gear_height_m * (scale - 1.0));
    let m = Mat4::from_translation(pos)
        * Mat4::from_scale(unscale)
        * Mat4::from_scale_rotation_translation(Vec3::splat(scale), q, lift);
    let he = u.body_half_extents_m;
    let body_c = palette::UAV.linear();
    let dark = Rgba::rgb(45, 46, 52).linear();
    t.cuboid(&m, Vec3::new(he.x * 0.55, he.y * 0.35, he.z), body_c);
    let canopy = m * Mat4::from_translation(Vec3::new(he.x * 0.2, 0.0, he.z));
    t.cuboid(
        &canopy,
        Vec3::new(he.x * 0.25, he.y * 0.2, he.z * 0.5),
        dark,
    );
    let arm_len = (he.x * he.x + he.y * he.y).sqrt();
    if u.rotor_count > 0 {
        build_rotors(t, discs, &m, u, rotor_speed_frac, dark);
    }
    let generic_arms: &[(f32, f32)] = if u.rotor_count > 0 {
        &[]
    } else {
        &[(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
    };
    for &(sx, sy) in generic_arms {
        let dir = Vec3::new(sx * he.x, sy * he.y, 0.0) / arm_len;
        let yaw = dir.y.atan2(dir.x);
        let arm = m
            * Mat4::from_translation(dir * arm_len * 0.5 + Vec3::Z * he.z * 0.5)
            * Mat4::from_rotation_z(yaw);
        t.cuboid(&arm, Vec3::new(arm_len * 0.5, 0.05, 0.04), dark);
        let hub = m * Mat4::from_translation(dir * arm_len + Vec3::Z * he.z * 0.5);
        t.cylinder(&hub, 0.08, 0.16, 8, dark);
        let rotor = m * Mat4::from_translation(dir * arm_len + Vec3::Z * (he.z * 0.5 + 0.16));
        // light discs: the dark arms alone left the UAV invisible on the dark deck and the red star in the inset
        t.cylinder(&rotor, arm_len * 0.42, 0.02, 20, GENERIC_ROTOR.linear());
    }
    if u.gear_stroke_m > 0.0 {
        build_legs(t, &m, u, he, &snap.leg_compression_m, dark);
        return;
    }
    // gear: two skids on struts
    let foot_z = -u.gear_height_m;
    for sy in [-1.0f32, 1.0] {
        let y = sy * u.gear_track_m / 2.0;
        let skid = m * Mat4::from_translation(Vec3::new(0.0, y, foot_z + 0.03));
        t.cuboid(
            &skid,
            Vec3::new(u.gear_wheelbase_m * 0.65, 0.035, 0.03),
            dark,
        );
        for sx in [-1.0f32, 1.0] {
            let x = sx * u.gear_wheelbase_m / 2.0 * 0.7;
            let top = Vec3::new(x * 0.6, y * 0.45, -he.z);
            let bottom = Vec3::new(x, y, foot_z + 0.03);
            let mid = (top + bottom) / 2.0;
            let d = bottom - top;
            let strut = m * Mat4::from_rotation_translation(z_to(d), mid);
            t.cuboid(&strut, Vec3::new(0.03, 0.03, d.length() / 2.0), dark);
        }
    }
}

/// A stroking gear's four legs at the feet's positions: a dark sleeve fixed to the body and a light piston below it
/// whose exposed length is the stroke left, so a leg visibly shortens by its compression; a foot at its end.
fn build_legs(
    t: &mut Triangles,
    m: &Mat4,
    u: &UavShape,
    he: Vec3,
    compression: &[f32; 4],
    dark: [f32; 4],
) {
    let (hx, hy) = (u.gear_wheelbase_m / 2.0, u.gear_track_m / 2.0);
    let piston_c = Rgba::rgb(200, 204, 210).linear();
    let top_z = -he.z;
    // the sleeve ends where the piston's extended travel starts
    let sleeve_end = -u.gear_height_m + u.gear_stroke_m + 0.04;
    for (k, (sx, sy)) in [(1.0f32, 1.0f32), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .into_iter()
        .enumerate()
    {
        let c = compression[k].clamp(0.0, u.gear_stroke_m);
        let foot = Vec3::new(sx * hx, sy * hy, -u.gear_height_m + c);
        let hip = Vec3::new(sx * hx * 0.55, sy * hy * 0.55, top_z);
        let knee = Vec3::new(foot.x, foot.y, sleeve_end.max(foot.z + 0.02));
        let d = knee - hip;
        let strut = *m * Mat4::from_rotation_translation(z_to(d), (hip + knee) / 2.0);
        t.cuboid(&strut, Vec3::new(0.035, 0.035, d.length() / 2.0), dark);
        let sleeve = *m * Mat4::from_translation(knee);
        t.cylinder(&sleeve, 0.045, 0.10, 10, dark);
        let piston = *m * Mat4::from_translation(foot);
        t.cylinder(&piston, 0.025, (knee.z - foot.z).max(0.0), 10, piston_c);
        t.sphere(m.transform_point3(foot), 0.05, dark);
    }
}

/// A multirotor's arms, hubs and rotor discs at their real positions and radius; each disc's opacity and colour grow
/// with its speed (from 15 % opaque grey at idle to 70 % opaque orange at top speed), so the discs show what the
/// mixer asks of each rotor. The discs go into `discs`, drawn with the translucent meshes.
fn build_rotors(
    t: &mut Triangles,
    discs: &mut Triangles,
    m: &Mat4,
    u: &UavShape,
    speed_frac: &[f32],
    dark: [f32; 4],
) {
    let idle = Vec3::new(0.30, 0.31, 0.34);
    let top = Vec3::new(0.95, 0.45, 0.05);
    for (k, hub_pos) in u.rotors_m[..u.rotor_count].iter().enumerate() {
        let r = Vec3::new(hub_pos.x, hub_pos.y, 0.0);
        let len = r.length();
        if len > 1e-3 {
            let arm = *m * Mat4::from_translation(r * 0.5) * Mat4::from_rotation_z(r.y.atan2(r.x));
            t.cuboid(&arm, Vec3::new(len * 0.5, 0.04, 0.03), dark);
        }
        let hub = *m * Mat4::from_translation(*hub_pos - Vec3::Z * 0.03);
        t.cylinder(&hub, 0.06, 0.06, 8, dark);
        let f = speed_frac.get(k).copied().unwrap_or(0.0).clamp(0.0, 1.0);
        let c = idle.lerp(top, f);
        let disc = *m * Mat4::from_translation(*hub_pos + Vec3::Z * 0.03);
        discs.cylinder(
            &disc,
            u.rotor_radius_m,
            0.01,
            24,
            Rgba(
                (c.x * 255.0) as u8,
                (c.y * 255.0) as u8,
                (c.z * 255.0) as u8,
                rotor_disc_alpha(f),
            )
            .linear(),
        );
    }
}

/// A rotor disc's opacity at speed fraction `f` (0 idle, 1 top speed): 0.15 to 0.70, linear.
pub(super) fn rotor_disc_alpha(f: f32) -> f32 {
    0.15 + 0.55 * f.clamp(0.0, 1.0)
}
