//! The figures' audit (issue 15, section 6): text drawn with the font's own advances and bearings, legends off the
//! data, equal-aspect deck plots, and the other placement and scale fixes; each checked on rendered pixels or on
//! the figure's data against what the font or the geometry says it must be.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use plotters::prelude::*;
use shipland::report::plots::{FONT_TTF, draw_err, font, render_png};

/// Decodes a PNG into (width, height, RGB bytes).
fn decode(png: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut reader = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("a decodable size")];
    let info = reader.next_frame(&mut buf).expect("a frame");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// The left ink edge of each glyph of a line of black text on white: the columns where some pixel is at least
/// `ink` dark, grouped into runs.
fn ink_runs(w: u32, h: u32, rgb: &[u8], ink: f64) -> Vec<(u32, u32)> {
    let dark = |x: u32| {
        (0..h).any(|y| {
            let i = ((y * w + x) * 3) as usize;
            1.0 - rgb[i] as f64 / 255.0 >= ink
        })
    };
    let mut runs = Vec::new();
    let mut start = None;
    for x in 0..w {
        match (dark(x), start) {
            (true, None) => start = Some(x),
            (false, Some(s)) => {
                runs.push((s, x - 1));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        runs.push((s, w - 1));
    }
    runs
}

/// Where each glyph's ink must start, from the font's tables alone: the pen moves by the advance plus the pair
/// kerning, and the ink starts one left side bearing after the pen.
fn font_ink_starts(text: &str, size_px: f32, x0: f32) -> Vec<f32> {
    let font = FontRef::try_from_slice(FONT_TTF).unwrap();
    let sf = font.as_scaled(PxScale::from(size_px));
    let mut pen = x0;
    let mut prev = None;
    let mut out = Vec::new();
    for ch in text.chars() {
        let id = sf.glyph_id(ch);
        if let Some(p) = prev {
            pen += sf.kern(p, id);
        }
        out.push(pen + sf.h_side_bearing(id));
        pen += sf.h_advance(id);
        prev = Some(id);
    }
    out
}

#[test]
fn figure_text_is_spaced_by_the_fonts_advances_and_bearings() {
    let size_px = 64u32;
    let x0 = 20;
    for text in ["time", "smc-dob", "commanded"] {
        let png = render_png(text, (640, 110), |root| {
            root.draw(&Text::new(text, (x0, 15), font(size_px)))
                .map_err(draw_err(text))?;
            Ok(())
        })
        .unwrap();
        let (w, h, rgb) = decode(&png);
        let runs = ink_runs(w, h, &rgb, 0.5);
        let expected = font_ink_starts(text, size_px as f32, x0 as f32);
        // at 64 px every pair of these glyphs is at least 3 px apart in the font, so each glyph is one run of ink
        assert_eq!(
            runs.len(),
            expected.len(),
            "{text}: ink runs {runs:?}, the font's glyph starts {expected:?}"
        );
        for (k, ((start, _), want)) in runs.iter().zip(&expected).enumerate() {
            // The first column at least half covered lies within a pixel of the outline's leftmost point: half a
            // pixel for the coverage threshold on a stem, half a pixel more where a round's extreme only grazes its
            // column. plotters 0.3.7's own path draws these glyphs 1.5 to 5 px left of this (it drops the bearing).
            let err = *start as f32 - want;
            assert!(
                err.abs() <= 1.0,
                "{text}: glyph {k} ('{}') starts at x = {start}, the font puts it at {want:.2} ({err:+.2} px)",
                text.chars().nth(k).unwrap()
            );
        }
    }
}

#[test]
fn text_boxes_are_the_fonts_advance_width_and_line_height() {
    // Anchors and legend boxes are sized from the estimate: it is the sum of advances and kerning (the pen's end),
    // and the line box's ascent plus descent, both rounded up to whole pixels.
    let size_px = 40.0f32;
    let font_ref = FontRef::try_from_slice(FONT_TTF).unwrap();
    let sf = font_ref.as_scaled(PxScale::from(size_px));
    for text in ["time (s)", "‖e‖ − 5 (N)"] {
        let ends = font_ink_starts(text, size_px, 0.0);
        let last = text.chars().last().unwrap();
        let width = ends.last().unwrap() - sf.h_side_bearing(sf.glyph_id(last))
            + sf.h_advance(sf.glyph_id(last));
        let mut measured = (0, 0);
        render_png(text, (100, 100), |root| {
            measured = root
                .estimate_text_size(text, &font(size_px as u32))
                .map_err(draw_err(text))?;
            Ok(())
        })
        .unwrap();
        assert_eq!(measured.0, width.ceil() as u32, "{text}");
        assert_eq!(measured.1, (sf.ascent() - sf.descent()).ceil() as u32, "{text}");
    }
}

/// The ink bounding box (x0, y0, x1, y1) of pixels at least half dark within columns `cols`.
fn ink_box(w: u32, h: u32, rgb: &[u8], cols: std::ops::Range<u32>) -> (u32, u32, u32, u32) {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for y in 0..h {
        for x in cols.clone() {
            let i = ((y * w + x) * 3) as usize;
            if rgb[i] < 128 {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
    }
    (x0, y0, x1, y1)
}

#[test]
fn subscripts_are_smaller_and_lower_and_marks_sit_over_their_letter() {
    use shipland::report::text::{SCRIPT_SCALE, SUBSCRIPT_DROP, SUPERSCRIPT_RISE};
    let size = 80u32;
    let draw = |text: &'static str| {
        let png = render_png(text, (400, 160), |root| {
            root.draw(&Text::new(text, (20, 30), font(size)))
                .map_err(draw_err(text))?;
            Ok(())
        })
        .unwrap();
        decode(&png)
    };
    // "Fd" against "F_{d}" and "F^{d}": the d's ink is SCRIPT_SCALE as tall, and its bottom moves by the drop or
    // the rise (a d sits on the baseline); one pixel for each edge's coverage threshold.
    let (w, h, plain) = draw("Fd");
    let runs = ink_runs(w, h, &plain, 0.5);
    let d_plain = ink_box(w, h, &plain, runs[1].0..w);
    for (text, shift) in [
        ("F_{d}", SUBSCRIPT_DROP * size as f32),
        ("F^{d}", -SUPERSCRIPT_RISE * size as f32),
    ] {
        let (w, h, rgb) = draw(text);
        let runs = ink_runs(w, h, &rgb, 0.5);
        assert_eq!(runs.len(), 2, "{text}: {runs:?}");
        let d = ink_box(w, h, &rgb, runs[1].0..w);
        let (hp, hs) = ((d_plain.3 - d_plain.1) as f32, (d.3 - d.1) as f32);
        assert!(
            (hs - SCRIPT_SCALE * hp).abs() <= 2.0,
            "{text}: d is {hs} px tall, {SCRIPT_SCALE} × {hp} expected"
        );
        let moved = d.3 as f32 - d_plain.3 as f32;
        assert!(
            (moved - shift).abs() <= 1.5,
            "{text}: the d's bottom moved {moved} px, {shift} expected"
        );
    }
    // "F̂": the circumflex is one run with the F (centred over it) and clear of the F's top
    let (w, h, hat) = draw("F\u{0302}");
    let runs = ink_runs(w, h, &hat, 0.5);
    assert_eq!(runs.len(), 1, "{runs:?}");
    let (_, _, f_only) = draw("F");
    let f = ink_box(w, h, &f_only, 0..w);
    let all = ink_box(w, h, &hat, 0..w);
    assert!(all.1 + 2 < f.1, "the mark's top {} is above the F's {}", all.1, f.1);
    // no dark pixel in the row just above the F: the mark clears it
    let gap_row = f.1 - 1;
    let dark_in_gap = (0..w).any(|x| hat[((gap_row * w + x) * 3) as usize] < 128);
    assert!(!dark_in_gap, "the circumflex touches the F");
}

#[test]
fn svg_labels_carry_their_scripts_as_tspans() {
    use shipland::report::text::{plain, svg_with_scripts};
    let svg = r#"<svg><text x="1" y="2">‖F_{d} − F̂_{d}‖ (N)</text><text x="3">a_b.c_mps</text></svg>"#;
    let out = svg_with_scripts(svg);
    assert_eq!(
        out,
        r#"<svg><text x="1" y="2">‖F<tspan baseline-shift="sub" font-size="70%">d</tspan> − F̂<tspan baseline-shift="sub" font-size="70%">d</tspan>‖ (N)</text><text x="3">a_b.c_mps</text></svg>"#
    );
    assert_eq!(plain("e^{−λ t} and x_{1}"), "e−λ t and x1");
    assert_eq!(plain("key_path_{unclosed"), "key_path_{unclosed");
}
