//! The cameras: `overview` (the whole approach, as the paper's figure), `chase` (behind the UAV) and `deck` (the
//! ship's flight deck). Perspective with reversed depth (1 at the near plane, 0 at infinity) for precision over a
//! scene that spans kilometres and centimetres.

use super::scene::{Scene, SceneSnapshot};
use glam::{Mat4, Vec3, Vec4Swizzles};

/// Which camera draws the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CameraKind {
    /// The whole approach from the side, with an inset of the deck.
    Overview,
    /// Behind and above the UAV, looking towards the ship.
    Chase,
    /// Beside the flight deck, moving with the ship.
    Deck,
}

impl CameraKind {
    /// All cameras, in the order the help lists them.
    pub const ALL: [CameraKind; 3] = [CameraKind::Overview, CameraKind::Chase, CameraKind::Deck];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            CameraKind::Overview => "overview",
            CameraKind::Chase => "chase",
            CameraKind::Deck => "deck",
        }
    }

    /// The camera of a command-line name.
    pub fn from_name(s: &str) -> Option<CameraKind> {
        CameraKind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A perspective camera in the world frame (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye_m: Vec3,
    /// Point looked at.
    pub target_m: Vec3,
    /// Vertical field of view.
    pub fov_y_rad: f32,
    /// Near plane distance.
    pub near_m: f32,
    /// Display scale per world axis (the overview stretches y and z, as a 3D plot's box does); eye and target are
    /// in this display space. Markers and the ship are drawn at their true proportions inside it.
    pub exaggeration: Vec3,
}

impl Camera {
    /// `clip_from_world` for an image of aspect `width / height` (reversed, infinite depth).
    pub fn clip_from_world(&self, aspect: f32) -> Mat4 {
        let proj = glam::camera::rh::proj::directx::perspective_infinite_reverse(
            self.fov_y_rad,
            aspect,
            self.near_m,
        );
        let view = glam::camera::rh::view::look_at_mat4(self.eye_m, self.target_m, Vec3::Z);
        proj * view * Mat4::from_scale(self.exaggeration)
    }

    /// The eye in the world frame.
    pub fn eye_world_m(&self) -> Vec3 {
        self.eye_m / self.exaggeration
    }

    /// Undoes the display scale: a shape of true proportions at `anchor` is drawn through this.
    pub fn unscale(&self) -> Vec3 {
        Vec3::ONE / self.exaggeration
    }

    /// Display metres per pixel at a world point, for an image `height_px` tall (for markers of a fixed size on
    /// screen).
    pub fn metres_per_pixel(&self, p_m: Vec3, height_px: f32) -> f32 {
        let forward = (self.target_m - self.eye_m).normalize_or(Vec3::X);
        let depth = (p_m * self.exaggeration - self.eye_m)
            .dot(forward)
            .max(self.near_m);
        2.0 * depth * (self.fov_y_rad / 2.0).tan() / height_px.max(1.0)
    }

    /// The camera of `kind` for the scene at the snapshot's instant, for an image of aspect `aspect`.
    pub fn of(kind: CameraKind, scene: &Scene, snap: &SceneSnapshot, aspect: f32) -> Camera {
        match kind {
            CameraKind::Overview => overview(scene, aspect),
            CameraKind::Chase => chase(scene, snap),
            CameraKind::Deck => deck(scene, snap),
        }
    }
}

/// The overview's display scale: lateral (y) and vertical (z) distances drawn 1.5 and 4 times larger than along the
/// approach, so a 4° glide over 1.5 km reads as a descent (the paper's figure, a MATLAB 3D plot, stretches far more).
pub const OVERVIEW_EXAGGERATION: Vec3 = Vec3::new(1.0, 1.5, 4.0);

/// From the side of the approach (the start on the left, the ship on the right), elevated, framing the whole box.
fn overview(scene: &Scene, aspect: f32) -> Camera {
    let (lo, hi) = scene.bounds_m();
    let ex = OVERVIEW_EXAGGERATION;
    // corners in the world frame (clip_from_world applies the display scale); distances in display metres
    let centre = (lo + hi) / 2.0 * ex;
    let dir = Vec3::new(-0.30, -1.0, 0.22).normalize();
    let fov = 24f32.to_radians();
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    // the box fills 88 % of the width and 70 % of the height (room for the title, legend and inset)
    let camera_at = |d: f32, target: Vec3| Camera {
        eye_m: target + dir * d,
        target_m: target,
        fov_y_rad: fov,
        near_m: 1.0,
        exaggeration: ex,
    };
    let fits = |d: f32, target: Vec3| {
        let m = camera_at(d, target).clip_from_world(aspect);
        let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
        for c in &corners {
            let p = m * c.extend(1.0);
            let n = p.xy() / p.w;
            x0 = x0.min(n.x);
            x1 = x1.max(n.x);
            y0 = y0.min(n.y);
            y1 = y1.max(n.y);
        }
        (x0, x1, y0, y1)
    };
    let mut target = centre;
    let mut d = ((hi - lo) * ex).length() * 1.5;
    for _ in 0..4 {
        let (mut a, mut b) = (10.0f32, 20.0 * ((hi - lo) * ex).length());
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            let (x0, x1, y0, y1) = fits(m, target);
            if x0 > -0.90 && x1 < 0.90 && y0 > -0.80 && y1 < 0.62 {
                b = m;
            } else {
                a = m;
            }
        }
        d = b;
        // re-centre: shift the target so the box sits at the middle left-right and slightly low
        let (x0, x1, y0, y1) = fits(d, target);
        let cam = camera_at(d, target);
        let right = (cam.target_m - cam.eye_m).cross(Vec3::Z).normalize();
        let up = right.cross(cam.target_m - cam.eye_m).normalize();
        let half_h = d * (fov / 2.0).tan();
        let half_w = half_h * aspect;
        target += right * ((x0 + x1) / 2.0) * half_w + up * ((y0 + y1) / 2.0 + 0.09) * half_h;
    }
    camera_at(d, target)
}

/// Behind the UAV, on the line from the deck target through the UAV, so the ship is ahead.
fn chase(scene: &Scene, snap: &SceneSnapshot) -> Camera {
    let to_ship = snap.target_m - snap.uav_position_m;
    let horizontal = Vec3::new(to_ship.x, to_ship.y, 0.0);
    let ahead = if horizontal.length() > 30.0 {
        horizontal.normalize()
    } else {
        // close to the ship: look along its course
        (snap.world_from_ship * Vec3::X)
            .with_z(0.0)
            .normalize_or(Vec3::X)
    };
    let size = scene.uav.body_half_extents_m.x.max(0.5);
    let eye = snap.uav_position_m - ahead * 22.0 * size + Vec3::Z * 6.0 * size;
    let target = snap.uav_position_m + ahead * 20.0 * size - Vec3::Z * 2.0 * size;
    Camera {
        eye_m: eye,
        target_m: target,
        fov_y_rad: 50f32.to_radians(),
        near_m: 0.2,
        exaggeration: Vec3::ONE,
    }
}

/// Beside and behind the flight deck, fixed to the ship's course (not its roll and pitch, so the deck is seen to move).
fn deck(scene: &Scene, snap: &SceneSnapshot) -> Camera {
    let heading = scene.ship_motion.heading_rad() as f32;
    let rot = glam::Quat::from_rotation_z(heading);
    let mean = scene.ship_motion.target_mean(snap.t_s).p.as_vec3();
    let eye = mean + rot * Vec3::new(-15.0, -11.0, 6.5);
    Camera {
        eye_m: eye,
        target_m: mean + rot * Vec3::new(2.0, 0.0, 1.5),
        fov_y_rad: 38f32.to_radians(),
        near_m: 0.2,
        exaggeration: Vec3::ONE,
    }
}
