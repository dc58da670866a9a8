//! Where things go on the screen: [`ScreenRect`], the rectangles the labels, the legend, the readout and the title
//! band are laid out with, and the viewports of a picture (the main view and the deck inset).

use super::camera::{Camera, CameraKind};
use super::options::DrawOptions;
use super::scene::{Scene, SceneSnapshot};
use super::text::text_scale;
use glam::{Vec2, Vec3};

/// A rectangle on the screen, in pixels (x right, y down).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenRect {
    /// Top left.
    pub min: Vec2,
    /// Bottom right.
    pub max: Vec2,
}

impl ScreenRect {
    /// The rectangle with top left `(x, y)`, `w` wide and `h` tall.
    pub fn new(x: f32, y: f32, w: f32, h: f32) -> ScreenRect {
        ScreenRect {
            min: Vec2::new(x, y),
            max: Vec2::new(x + w, y + h),
        }
    }

    /// The rectangle grown by `d` on every side.
    pub fn grown(&self, d: f32) -> ScreenRect {
        ScreenRect {
            min: self.min - Vec2::splat(d),
            max: self.max + Vec2::splat(d),
        }
    }

    /// Whether the two share an area (touching edges do not).
    pub fn intersects(&self, o: &ScreenRect) -> bool {
        self.overlap_area(o) > 0.0
    }

    /// The area the two share.
    pub fn overlap_area(&self, o: &ScreenRect) -> f32 {
        let w = (self.max.x.min(o.max.x) - self.min.x.max(o.min.x)).max(0.0);
        let h = (self.max.y.min(o.max.y) - self.min.y.max(o.min.y)).max(0.0);
        w * h
    }

    /// Whether the disc of centre `c` and radius `r` reaches inside.
    pub fn hits_disc(&self, c: Vec2, r: f32) -> bool {
        c.clamp(self.min, self.max).distance(c) < r
    }

    /// Whether `o` lies wholly inside.
    pub fn contains(&self, o: &ScreenRect) -> bool {
        o.min.cmpge(self.min).all() && o.max.cmple(self.max).all()
    }

    pub(super) fn area(&self) -> f32 {
        (self.max - self.min).max(Vec2::ZERO).element_product()
    }
}

/// The viewports of a picture `size` pixels: the main one (camera, rectangle, drawn as the overview is), and with the
/// overview's inset the deck in the top right corner, moved below the title band where the band would reach it.
pub(super) fn viewports(
    scene: &Scene,
    snap: &SceneSnapshot,
    opts: &DrawOptions,
    size: (u32, u32),
    band: &[ScreenRect],
) -> Vec<(Camera, [f32; 4], bool)> {
    let (w, h) = (size.0.max(1) as f32, size.1.max(1) as f32);
    let px_scale = h / 1080.0;
    let mut views: Vec<(Camera, [f32; 4], bool)> = Vec::with_capacity(2);
    let main_cam = opts
        .camera_override
        .unwrap_or_else(|| Camera::of(opts.camera, scene, snap, w / h));
    views.push((
        main_cam,
        [0.0, 0.0, w, h],
        main_cam.exaggeration != Vec3::ONE,
    ));
    if opts.inset && opts.camera == CameraKind::Overview {
        let iw = (w * 0.30).round();
        let ih = (iw * 0.62).round();
        let m = (14.0 * px_scale).round();
        let mut rect = [w - iw - m, m + (52.0 * px_scale).round(), iw, ih];
        // the inset with its frame, clear of the title band
        let b = 3.0 * text_scale(h);
        let framed = ScreenRect::new(rect[0] - b, rect[1] - b, iw + 2.0 * b, ih + 2.0 * b);
        let below = band
            .iter()
            .filter(|r| r.intersects(&framed))
            .map(|r| r.max.y)
            .fold(f32::NEG_INFINITY, f32::max);
        if below.is_finite() {
            rect[1] = (below + b + m).round();
        }
        let cam = Camera::of(CameraKind::Deck, scene, snap, iw / ih);
        views.push((cam, rect, false));
    }

    views
}
