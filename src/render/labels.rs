//! The labels drawn over the picture, laid out on the CPU: axis tick labels and titles, the target's star, the marker
//! labels, the title and subtitle, the deck inset's frame and caption, and the legend ([`super::legend`]).
//!
//! The layout keeps each label legible and clear of the others, and [`build_labels`] returns what it placed
//! ([`LabelLayout`]) so the rules can be checked without a GPU:
//! - an axis title is pushed outward along its axis's label direction until it clears the tick labels;
//! - a tick label that would cover a marker is left out;
//! - a marker label (start point, gusts, touchdown, glide slope, ITP) takes the first of its candidate places (its
//!   preferred one, then eight around its anchor at growing distances) that covers no marker disc or gust arrow, no
//!   other label, no tick label or axis title, and stays in the frame, out of the title band, the legend and the
//!   inset; where none is clear, the one with the least overlap;
//! - a gust's label appears from its onset on, as its marker does;
//! - the title names the outcome only once it has happened (at touchdown, or at the end of a run without one), and
//!   the phase of the approach before that;
//! - the title band (title and subtitle, each on an opaque box) is drawn last, over the scene and every label.

use super::axes::Axes;
use super::camera::Camera;
use super::layout::ScreenRect;
use super::legend::draw_legend;
use super::markers::gust_arrow_len;
use super::mesh::{OverlayVertex, Rgba};
use super::options::DrawOptions;
use super::overlay::Overlay;
use super::palette;
use super::readout::{draw_readout, readout_lines, readout_rect};
use super::scene::{Scene, SceneSnapshot};
use super::text::{TextAtlas, TextSize, text_scale};
use super::title::{TitleBand, title_band};
use glam::{Vec2, Vec3, Vec4Swizzles};

/// A marker's disc on the screen (the start point, a gust, the target's star, the points along a gust's arrow).
#[derive(Debug, Clone, PartialEq)]
pub struct ScreenDisc {
    /// What it marks (`Start point`, the gust's name, `Target`, `Gust 1 arrow`).
    pub name: String,
    /// Centre, pixels.
    pub centre: Vec2,
    /// Radius, pixels.
    pub radius_px: f32,
}

/// Where the labels of one picture went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LabelLayout {
    /// The picture's size, pixels.
    pub size_px: Vec2,
    /// The title band's boxes (title lines and subtitle).
    pub title_band: Vec<ScreenRect>,
    /// The title's lines and the subtitle, as drawn.
    pub title_lines: Vec<String>,
    /// The tick labels drawn.
    pub tick_labels: Vec<ScreenRect>,
    /// The axis titles (`x (m)`, …) and their rectangles.
    pub axis_titles: Vec<(String, ScreenRect)>,
    /// The markers' discs.
    pub markers: Vec<ScreenDisc>,
    /// The marker labels (with their boxes) and their text.
    pub marker_labels: Vec<(String, ScreenRect)>,
    /// The legend's box.
    pub legend: Option<ScreenRect>,
    /// The deck inset with its frame.
    pub inset: Option<ScreenRect>,
}

/// The least gap between an axis title and any tick label, in pixels at 1080p.
const AXIS_TITLE_GAP_PX: f32 = 8.0;

/// Places labels one after another, each where it covers the least of what is already there.
struct Placer {
    frame: ScreenRect,
    rects: Vec<ScreenRect>,
    discs: Vec<(Vec2, f32)>,
}

impl Placer {
    /// How much of what is there `r` covers (zero: nothing), with what lies outside the frame counted too.
    fn cost(&self, r: &ScreenRect) -> f32 {
        let mut c = r.area() - r.overlap_area(&self.frame);
        for o in &self.rects {
            c += r.overlap_area(o);
        }
        for (centre, radius) in &self.discs {
            if r.hits_disc(*centre, *radius) {
                c += 4.0 * radius * radius;
            }
        }
        c
    }

    /// The first of `candidates` (top lefts) of a box `size` that covers nothing, else the one covering least.
    fn place(&mut self, candidates: &[Vec2], size: Vec2) -> ScreenRect {
        let mut best: Option<(f32, ScreenRect)> = None;
        for c in candidates {
            let r = ScreenRect::new(c.x, c.y, size.x, size.y);
            let cost = self.cost(&r);
            if cost <= 0.0 {
                best = Some((0.0, r));
                break;
            }
            if best.is_none_or(|(b, _)| cost < b) {
                best = Some((cost, r));
            }
        }
        let r = best.map_or(ScreenRect::new(0.0, 0.0, 0.0, 0.0), |(_, r)| r);
        self.rects.push(r);
        r
    }
}

/// Candidate top lefts for a box `size` labelling the point `q`: `preferred` first, then eight places around `q`
/// (right and left below, above and level, straight above and below) at six growing distances.
fn candidates(q: Vec2, size: Vec2, preferred: Vec2, s: f32) -> Vec<Vec2> {
    let mut v = vec![preferred];
    for ring in [1.0f32, 2.2, 3.6, 5.5, 8.0, 11.0] {
        let g = 14.0 * s * ring;
        let (bw, bh) = (size.x, size.y);
        for off in [
            Vec2::new(g, g),
            Vec2::new(g, -g - bh),
            Vec2::new(-g - bw, g),
            Vec2::new(-g - bw, -g - bh),
            Vec2::new(g + 4.0 * s, -bh / 2.0),
            Vec2::new(-g - 4.0 * s - bw, -bh / 2.0),
            Vec2::new(-bw / 2.0, -g - bh),
            Vec2::new(-bw / 2.0, g),
        ] {
            v.push(q + off);
        }
    }
    v
}

/// Appends the labels of `snap` to `out` and returns where they went. `views` are the main view (camera, rectangle,
/// overview-like) and the inset; `band` the title band ([`title_band`]).
#[allow(clippy::too_many_arguments)]
pub(super) fn build_labels(
    out: &mut Vec<OverlayVertex>,
    atlas: &TextAtlas,
    scene: &Scene,
    snap: &SceneSnapshot,
    views: &[(Camera, [f32; 4], bool)],
    size: (u32, u32),
    opts: &DrawOptions,
    band: &TitleBand,
) -> LabelLayout {
    let (w, h) = (size.0 as f32, size.1 as f32);
    let s = text_scale(h);
    let mut layout = LabelLayout {
        size_px: Vec2::new(w, h),
        title_band: band.boxes.clone(),
        title_lines: band.lines.iter().map(|(l, _, _)| l.clone()).collect(),
        ..LabelLayout::default()
    };
    let mut o = Overlay {
        out,
        atlas,
        white: atlas.white_uv(),
    };
    let (main_cam, rect, overview) = views[0];
    let k = rect[3] / 1080.0;
    let m = main_cam.clip_from_world(rect[2] / rect[3]);
    let project = |p: Vec3| -> Option<Vec2> {
        let c = m * p.extend(1.0);
        if c.w <= 0.0 {
            return None;
        }
        let n = c.xy() / c.w;
        let q = Vec2::new(
            (n.x + 1.0) * 0.5 * rect[2] + rect[0],
            (1.0 - n.y) * 0.5 * rect[3] + rect[1],
        );
        (q.x > -50.0 && q.x < w + 50.0 && q.y > -50.0 && q.y < h + 50.0).then_some(q)
    };
    let text_c = palette::TEXT.linear();

    // what the labels must keep clear of: the markers (and the gusts' arrows), the band, the inset, the legend
    let mut disc = |name: String, centre: Vec2, radius_px: f32| {
        layout.markers.push(ScreenDisc {
            name,
            centre,
            radius_px,
        })
    };
    if let Some(q) = project(scene.start_m) {
        disc("Start point".into(), q, 9.0 * k + 2.0);
    }
    let inv = main_cam.unscale();
    let gusts_shown: Vec<_> = scene
        .gusts
        .iter()
        .filter(|g| opts.layers.gusts && g.onset_s <= snap.t_s + 1e-9)
        .collect();
    for g in &gusts_shown {
        let Some(q) = project(g.position_m) else {
            continue;
        };
        disc(g.name.clone(), q, 8.0 * k + 2.0);
        let mpp = main_cam.metres_per_pixel(g.position_m, rect[3]);
        let tip = g.position_m + g.peak_mps.normalize_or(Vec3::X) * gust_arrow_len(g, mpp, k) * inv;
        if let Some(p) = project(tip) {
            for i in 1..=8 {
                let f = i as f32 / 8.0;
                disc(
                    format!("{} arrow", g.name),
                    q.lerp(p, f),
                    (4.0 + 8.0 * f) * k + 1.0,
                );
            }
        }
    }
    if overview && let Some(q) = project(snap.target_m) {
        disc("Target".into(), q, 14.0 * s);
    }
    let inset = views.get(1).map(|(_, r, _)| {
        let b = 3.0 * s;
        ScreenRect::new(r[0] - b, r[1] - b, r[2] + 2.0 * b, r[3] + 2.0 * b)
    });
    layout.inset = inset;
    let legend = legend_rect(atlas, scene, (w, h), s);
    layout.legend = Some(legend);
    let mut readout = Vec::new();
    let readout_box = opts.readout.then(|| {
        readout_lines(scene, snap, &mut readout);
        readout_rect(atlas, &readout, (w, h), s)
    });
    let mut placer = Placer {
        frame: ScreenRect::new(0.0, 0.0, w, h),
        rects: band
            .boxes
            .iter()
            .copied()
            .chain(inset)
            .chain([legend])
            .chain(readout_box)
            .collect(),
        discs: layout
            .markers
            .iter()
            .map(|d| (d.centre, d.radius_px))
            .collect(),
    };

    if overview {
        // axes: tick labels (where they cover no marker), then the titles pushed clear of them
        let ax = Axes::of(scene);
        for (p, label, dir) in ax.ticks() {
            if let Some(q) = project(p) {
                let tw = o.atlas.width_of(&label, TextSize::Tick);
                let lh = o.atlas.line_height(TextSize::Tick);
                let pos = q + dir * 16.0 * s
                    - Vec2::new(tw * (0.5 - 0.5 * dir.x), lh * (0.5 - 0.5 * dir.y));
                let r = ScreenRect::new(pos.x, pos.y, tw, lh);
                if layout
                    .markers
                    .iter()
                    .any(|d| r.hits_disc(d.centre, d.radius_px))
                {
                    continue;
                }
                o.text(&label, pos, TextSize::Tick, text_c);
                layout.tick_labels.push(r);
            }
        }
        for (p, label, dir) in ax.titles() {
            if let Some(q) = project(p) {
                let tw = o.atlas.width_of(label, TextSize::Label);
                let lh = o.atlas.line_height(TextSize::Label);
                let mut pos = q + dir * 44.0 * s - Vec2::new(tw * 0.5, lh * 0.5);
                let step = dir.normalize_or(Vec2::Y) * 3.0 * s;
                // a gap of a space's width from every tick label: a title that only touched one read as one word
                // with it ("-100y (m)")
                let gap = AXIS_TITLE_GAP_PX * s;
                for _ in 0..60 {
                    let r = ScreenRect::new(pos.x, pos.y, tw, lh).grown(gap);
                    if !layout.tick_labels.iter().any(|t| t.intersects(&r)) {
                        break;
                    }
                    pos += step;
                }
                o.text(label, pos, TextSize::Label, text_c);
                layout
                    .axis_titles
                    .push((label.to_string(), ScreenRect::new(pos.x, pos.y, tw, lh)));
            }
        }
        placer.rects.extend(layout.tick_labels.iter().copied());
        placer
            .rects
            .extend(layout.axis_titles.iter().map(|(_, r)| *r));
        // the target, as a red star that stays visible at this scale
        if let Some(q) = project(snap.target_m) {
            o.star(q, 14.0 * s, Rgba::rgb(255, 255, 255).linear());
            o.star(q, 11.0 * s, palette::TARGET.linear());
        }
    }

    // marker labels, each placed clear of everything placed before it
    let mut label = |o: &mut Overlay, p: Vec3, text: &str, off: Vec2| {
        if let Some(q) = project(p) {
            let size = TextSize::Label;
            let pad = 5.0 * s;
            let bsize = Vec2::new(
                o.atlas.width_of(text, size) + 2.0 * pad,
                o.atlas.line_height(size) + 1.2 * pad,
            );
            let preferred = q + off * s - Vec2::new(pad, 0.6 * pad);
            let r = placer.place(&candidates(q, bsize, preferred, s), bsize);
            o.boxed_text(text, r.min + Vec2::new(pad, 0.6 * pad), size, text_c, s);
            layout.marker_labels.push((text.to_string(), r));
        }
    };
    let start = scene.start_m;
    label(
        &mut o,
        start,
        &format!(
            "Start point ({:.0}, {:.0}, {:.0}) m",
            start.x, start.y, start.z
        ),
        Vec2::new(16.0, -44.0),
    );
    for g in &gusts_shown {
        let text = format!(
            "{} (t = {:.0} s, {:.1} m/s)",
            g.name,
            g.onset_s,
            g.peak_mps.length()
        );
        label(&mut o, g.position_m, &text, Vec2::new(14.0, 14.0));
    }
    if let Some((t, p)) = scene.touchdown
        && snap.t_s >= t
    {
        label(
            &mut o,
            p,
            &format!("Touchdown t = {t:.2} s"),
            Vec2::new(-110.0, 30.0),
        );
    }
    if overview {
        if let Some(p) =
            point_at_time(scene, scene.glide_end_s * 0.72).filter(|_| opts.layers.glide_slope)
        {
            label(&mut o, p, "Glide slope", Vec2::new(-40.0, 40.0));
        }
        if let Some(p) = point_at_time(scene, (scene.glide_end_s + scene.nominal_touchdown_s) / 2.0)
            .filter(|_| opts.layers.nominal)
        {
            label(&mut o, p, "ITP", Vec2::new(-20.0, -48.0));
        }
    }

    // the inset's frame and caption
    if let Some((_, r, _)) = views.get(1) {
        let b = 3.0 * s;
        let frame = palette::AXIS.linear();
        o.rect(r[0] - b, r[1] - b, r[2] + 2.0 * b, b, frame);
        o.rect(r[0] - b, r[1] + r[3], r[2] + 2.0 * b, b, frame);
        o.rect(r[0] - b, r[1], b, r[3], frame);
        o.rect(r[0] + r[2], r[1], b, r[3], frame);
        let cap = format!("Flight deck at t = {:.2} s", snap.t_s);
        o.boxed_text(
            &cap,
            Vec2::new(r[0] + 8.0 * s, r[1] + r[3] - 38.0 * s),
            TextSize::Legend,
            text_c,
            s,
        );
    }

    // the legend, bottom right
    draw_legend(&mut o, scene, (w, h), s);
    // the video's readout, bottom left
    if let Some(r) = &readout_box {
        draw_readout(&mut o, &readout, r, s);
    }

    // the title band last: over the scene and every other label
    for ((text, size, at), r) in band.lines.iter().zip(&band.boxes) {
        o.rect(
            r.min.x,
            r.min.y,
            r.max.x - r.min.x,
            r.max.y - r.min.y,
            Rgba::rgb(255, 255, 255).linear(),
        );
        o.text(text, *at, *size, text_c);
    }
    layout
}

/// The legend's box (as [`draw_legend`] draws it).
fn legend_rect(atlas: &TextAtlas, scene: &Scene, size: (f32, f32), s: f32) -> ScreenRect {
    let mut scratch = Vec::new();
    let mut o = Overlay {
        out: &mut scratch,
        atlas,
        white: atlas.white_uv(),
    };
    draw_legend(&mut o, scene, size, s)
}

/// Where the nominal path is at time `t`.
fn point_at_time(scene: &Scene, t: f64) -> Option<Vec3> {
    let i = scene.times_s.partition_point(|&x| x < t);
    scene.nominal_m.get(i).copied()
}

/// Lays out the labels of `snap` for a picture `size` pixels as [`super::Renderer::draw`] does, on the CPU: the
/// overlay's vertices and where each label went. `atlas` is made for the picture's height
/// (`TextAtlas::new(text_scale(height))`).
pub fn lay_out(
    atlas: &TextAtlas,
    scene: &Scene,
    snap: &SceneSnapshot,
    opts: &DrawOptions,
    size: (u32, u32),
) -> (Vec<OverlayVertex>, LabelLayout) {
    let band = title_band(atlas, scene, snap, opts, size);
    let views = super::layout::viewports(scene, snap, opts, size, &band.boxes);
    let mut out = Vec::new();
    let layout = build_labels(&mut out, atlas, scene, snap, &views, size, opts, &band);
    (out, layout)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::CameraKind;
    use crate::render::text::MIN_TEXT_PX;
    use crate::scenario::{ControllerKind, Scenario};
    use std::sync::OnceLock;

    fn paper() -> &'static Scene {
        static S: OnceLock<Scene> = OnceLock::new();
        S.get_or_init(|| {
            let s = Scenario::paper();
            let run = crate::sim::run(&s, ControllerKind::SmcDob).expect("the paper preset flies");
            Scene::from_run(&s, &run)
        })
    }

    fn layout(camera: CameraKind, w: u32, h: u32, t_s: f64) -> LabelLayout {
        let scene = paper();
        let atlas = TextAtlas::new(text_scale(h as f32));
        lay_out(
            &atlas,
            scene,
            &scene.snapshot(t_s),
            &DrawOptions::new(camera),
            (w, h),
        )
        .1
    }

    /// Every rule of the layout, for one picture (`what` names it in the messages).
    fn assert_clear(l: &LabelLayout, what: &str) {
        let frame = ScreenRect::new(0.0, 0.0, l.size_px.x, l.size_px.y);
        let fixed: Vec<(&str, ScreenRect)> = l
            .tick_labels
            .iter()
            .map(|r| ("a tick label", *r))
            .chain(l.axis_titles.iter().map(|(_, r)| ("an axis title", *r)))
            .chain(l.title_band.iter().map(|r| ("the title band", *r)))
            .chain(l.legend.iter().map(|r| ("the legend", *r)))
            .chain(l.inset.iter().map(|r| ("the inset", *r)))
            .collect();
        for (i, (name, r)) in l.marker_labels.iter().enumerate() {
            assert!(frame.contains(r), "{what}: `{name}` {r:?} leaves the frame");
            for (other, o) in &l.marker_labels[i + 1..] {
                assert!(!r.intersects(o), "{what}: `{name}` covers `{other}`");
            }
            for (other, o) in &fixed {
                assert!(!r.intersects(o), "{what}: `{name}` covers {other} {o:?}");
            }
            for d in &l.markers {
                assert!(
                    !r.hits_disc(d.centre, d.radius_px),
                    "{what}: `{name}` {r:?} covers the marker {} at {}",
                    d.name,
                    d.centre
                );
            }
        }
        for (name, r) in &l.axis_titles {
            for t in &l.tick_labels {
                assert!(
                    !r.intersects(t),
                    "{what}: axis title `{name}` covers a tick label"
                );
            }
        }
        for t in &l.tick_labels {
            for d in &l.markers {
                assert!(
                    !t.hits_disc(d.centre, d.radius_px),
                    "{what}: a tick label covers {}",
                    d.name
                );
            }
        }
        for b in &l.title_band {
            assert!(
                frame.contains(b),
                "{what}: the title band {b:?} leaves the frame"
            );
            for (other, o) in &fixed[l.tick_labels.len() + l.axis_titles.len()..] {
                if *other != "the title band" {
                    assert!(!b.intersects(o), "{what}: the title band covers {other}");
                }
            }
        }
    }

    #[test]
    fn overview_labels_cover_no_marker_and_no_other_label() {
        // the gusts' onsets (15 s, 20 s), between them and the touchdown, and the end; at the golden's size, at the
        // video's internal size for 1080p, and at the smallest video size the issue names
        let end = paper().end_s;
        for (w, h) in [(1920, 1080), (1280, 720), (640, 360)] {
            for t in [15.0, 20.0, 25.0, end] {
                let l = layout(CameraKind::Overview, w, h, t);
                assert_clear(&l, &format!("overview {w}x{h} at {t} s"));
                assert!(!l.tick_labels.is_empty() && l.axis_titles.len() == 3);
            }
        }
    }

    #[test]
    fn issue_15s_overlaps_are_gone() {
        // the two the audit found in the 1080p overview at the end: the y title printed over the tick label
        // "-10" ("-1y0(m)"), and Gust 1's label over Gust 2's marker (the gusts at 15 s and 20 s are close on
        // screen)
        let l = layout(CameraKind::Overview, 1920, 1080, paper().end_s);
        let y = &l.axis_titles.iter().find(|(n, _)| n == "y (m)").unwrap().1;
        assert!(l.tick_labels.iter().all(|t| !t.intersects(y)));
        // and not touching either: "-100y (m)" read as one word (a gap of AXIS_TITLE_GAP_PX at 1080p, less a
        // pixel of rounding)
        for (name, r) in &l.axis_titles {
            assert!(
                l.tick_labels
                    .iter()
                    .all(|t| !t.intersects(&r.grown(AXIS_TITLE_GAP_PX - 1.0))),
                "{name} touches a tick label"
            );
        }
        let g1 = &l
            .marker_labels
            .iter()
            .find(|(n, _)| n.starts_with("Gust 1"))
            .unwrap()
            .1;
        let g2 = l.markers.iter().find(|d| d.name == "Gust 2").unwrap();
        assert!(!g1.hits_disc(g2.centre, g2.radius_px), "{g1:?} {g2:?}");
    }

    #[test]
    fn chase_and_deck_labels_clear_the_title_band() {
        for (w, h) in [(1000, 560), (640, 360)] {
            assert_clear(
                &layout(CameraKind::Chase, w, h, 30.0),
                &format!("chase {w}x{h}"),
            );
            assert_clear(
                &layout(CameraKind::Deck, w, h, 50.0),
                &format!("deck {w}x{h}"),
            );
        }
    }

    #[test]
    fn a_gusts_marker_and_label_appear_at_its_onset() {
        // frames 0.05 s before and after each onset (a frame apart at 20 fps): the label and its marker come
        // together, with the gust
        for g in &paper().gusts {
            let before = layout(CameraKind::Overview, 1280, 720, g.onset_s - 0.05);
            let after = layout(CameraKind::Overview, 1280, 720, g.onset_s + 0.05);
            let has = |l: &LabelLayout| {
                (
                    l.marker_labels.iter().any(|(n, _)| n.starts_with(&g.name)),
                    l.markers.iter().any(|d| d.name == g.name),
                )
            };
            assert_eq!(has(&before), (false, false), "{} before its onset", g.name);
            assert_eq!(has(&after), (true, true), "{} after its onset", g.name);
        }
    }

    #[test]
    fn the_title_names_the_outcome_only_from_touchdown_on() {
        let scene = paper();
        let (t_td, _) = scene.touchdown.expect("the paper preset touches down");
        assert_eq!(scene.outcome, "landed");
        let title = |t: f64| {
            layout(CameraKind::Overview, 1280, 720, t)
                .title_lines
                .join(" ")
        };
        let first = title(0.0);
        assert!(
            first.contains("glide slope") && !first.contains("landed"),
            "{first}"
        );
        let just_before = title(t_td - 0.05);
        assert!(
            just_before.contains("ITP descent") && !just_before.contains("landed"),
            "{just_before}"
        );
        assert!(title(t_td).contains("landed"), "{}", title(t_td));
        assert!(title(scene.end_s).contains("landed"));
    }

    #[test]
    fn text_stays_legible_in_a_640x360_frame() {
        // at 1080 rows the sizes are as designed (17 px ticks); at 360 rows they would be a third of that (5.7 px,
        // unreadable), and are kept at MIN_TEXT_PX instead, the other sizes in proportion
        let big = TextAtlas::new(text_scale(1080.0));
        let small = TextAtlas::new(text_scale(360.0));
        assert_eq!(big.px(TextSize::Tick), 17.0);
        assert_eq!(small.px(TextSize::Tick), MIN_TEXT_PX);
        assert!((small.px(TextSize::Title) / small.px(TextSize::Tick) - 31.0 / 17.0).abs() < 1e-5);
        // a capital drawn at tick size: DejaVu Sans's cap height is 0.729 em, 8.0 px at 11 px, and the glyph's
        // bitmap is at least that tall
        let mut v = Vec::new();
        small.layout(&mut v, "H", Vec2::ZERO, TextSize::Tick, [0.0; 4]);
        let ys: Vec<f32> = v.iter().map(|q| q.pos[1]).collect();
        let height = ys.iter().copied().fold(f32::MIN, f32::max)
            - ys.iter().copied().fold(f32::MAX, f32::min);
        assert!(height >= 8.0, "an H at tick size is {height} px tall");
        // and the title still fits the frame: broken onto lines, each inside the width
        let l = layout(CameraKind::Overview, 640, 360, 30.0);
        assert!(l.title_lines.len() >= 3, "{:?}", l.title_lines);
        assert!(
            l.title_band
                .iter()
                .all(|b| b.min.x >= 0.0 && b.max.x <= 640.0)
        );
    }
}
