//! The legend strip under an overlay: the colour key, then the image's IoU
//! per chosen class, set in the bundled font and wrapped to the width.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};

use super::{CONFUSED, FN, FP, IGNORED, OverlayOptions, Picture, TP};
use crate::metrics::ClassCounts;

const TEXT: [u8; 3] = [34, 34, 34];
const PAPER: [u8; 3] = [255, 255, 255];

/// One legend entry: an optional colour swatch and its text.
struct Entry {
    swatch: Option<[u8; 3]>,
    text: String,
}

/// A laid-out legend strip.
pub(super) struct Legend {
    font: Option<FontRef<'static>>,
    size: f32,
    /// Panel names centred under their panels, on the first line:
    /// `(centre x, text)` (side-by-side pictures only).
    captions: Vec<(f32, &'static str)>,
    /// `(x, line, entry)`.
    placed: Vec<(f32, usize, Entry)>,
    lines: usize,
}

/// The panels of a side-by-side picture, left to right.
pub(super) const PANEL_NAMES: [&str; 3] = ["annotation", "prediction", "errors"];

impl Legend {
    /// Lays out the key and the chosen classes' IoU for a picture `width` wide;
    /// `panels` gives the left edge and width of each side-by-side panel,
    /// whose names then head the strip.
    pub(super) fn new(
        width: usize,
        counts: &[ClassCounts],
        opts: &OverlayOptions,
        panels: &[(usize, usize)],
    ) -> Self {
        let mut entries = vec![
            (TP, "TP"),
            (FP, "FP"),
            (FN, "FN"),
            (CONFUSED, "FN+FP (confused)"),
        ]
        .into_iter()
        .map(|(c, t)| Entry {
            swatch: Some(c),
            text: t.to_string(),
        })
        .collect::<Vec<_>>();
        if opts.classes.ignore().is_some() {
            entries.push(Entry {
                swatch: Some(IGNORED),
                text: "ignored".into(),
            });
        }
        // The chosen classes this image annotates or predicts.
        let present: Vec<(usize, f64)> = opts
            .chosen
            .iter()
            .filter_map(|&c| Some((c, counts.get(c)?.jaccard()?)))
            .collect();
        for &(c, iou) in &present {
            entries.push(Entry {
                swatch: None,
                text: format!("{} J {:.1}", opts.classes.name(c), 100.0 * iou),
            });
        }
        if present.is_empty() {
            entries.push(Entry {
                swatch: None,
                text: "no chosen class in this image".into(),
            });
        }
        let font = FontRef::try_from_slice(crate::plot::DEJAVU_SANS).ok();
        let size = (width as f32 / 45.0).clamp(11.0, 40.0);
        let mut legend = Self {
            font,
            size,
            captions: Vec::new(),
            placed: Vec::new(),
            lines: 1,
        };
        let pad = size * 0.5;
        let (mut x, mut line) = (pad, 0usize);
        if panels.len() == PANEL_NAMES.len() {
            for (&(x0, w), name) in panels.iter().zip(PANEL_NAMES) {
                let centre = x0 as f32 + w as f32 / 2.0 - legend.text_width(name) / 2.0;
                legend.captions.push((centre.max(x0 as f32), name));
            }
            line = 1;
        }
        for e in entries {
            let w = legend.entry_width(&e);
            if x > pad && x + w > width as f32 - pad {
                line += 1;
                x = pad;
            }
            legend.placed.push((x, line, e));
            x += w + size;
        }
        legend.lines = line + 1;
        legend
    }

    fn swatch_side(&self) -> f32 {
        self.size * 0.9
    }

    fn text_width(&self, text: &str) -> f32 {
        let Some(font) = &self.font else { return 0.0 };
        let scaled = font.as_scaled(PxScale::from(self.size));
        text.chars()
            .map(|c| scaled.h_advance(scaled.glyph_id(c)))
            .sum()
    }

    fn entry_width(&self, e: &Entry) -> f32 {
        let swatch = e
            .swatch
            .map_or(0.0, |_| self.swatch_side() + self.size * 0.3);
        swatch + self.text_width(&e.text)
    }

    fn line_height(&self) -> f32 {
        self.size * 1.5
    }

    /// The strip's height in pixels.
    pub(super) fn height(&self) -> usize {
        (self.lines as f32 * self.line_height() + self.size * 0.5).ceil() as usize
    }

    /// Draws the strip into `pic` from row `top` down.
    pub(super) fn draw(&self, pic: &mut Picture, top: usize) {
        for y in top..pic.height {
            for x in 0..pic.width {
                pic.put(x, y, PAPER);
            }
        }
        let lh = self.line_height();
        for (x, name) in &self.captions {
            let y = top as f32 + self.size * 0.25;
            self.draw_text(pic, *x, y + lh * 0.72, name);
        }
        for (x, line, e) in &self.placed {
            let y = top as f32 + self.size * 0.25 + *line as f32 * lh;
            let mut pen = *x;
            if let Some(c) = e.swatch {
                let side = self.swatch_side();
                let sy = y + (lh - side) / 2.0;
                fill(pic, pen, sy, side, side, c);
                pen += side + self.size * 0.3;
            }
            self.draw_text(pic, pen, y + lh * 0.72, &e.text);
        }
    }

    fn draw_text(&self, pic: &mut Picture, x: f32, baseline: f32, text: &str) {
        let Some(font) = &self.font else { return };
        let scale = PxScale::from(self.size);
        let scaled = font.as_scaled(scale);
        let mut pen = x;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            let glyph = id.with_scale_and_position(scale, point(pen, baseline));
            pen += scaled.h_advance(id);
            let Some(outline) = font.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let (px, py) = (
                    b.min.x as i64 + i64::from(gx),
                    b.min.y as i64 + i64::from(gy),
                );
                if px < 0 || py < 0 || px as usize >= pic.width || py as usize >= pic.height {
                    return;
                }
                let (px, py) = (px as usize, py as usize);
                let under = pic.get(px, py);
                let a = coverage.clamp(0.0, 1.0);
                let mix =
                    |t: u8, u: u8| (f32::from(t) * a + f32::from(u) * (1.0 - a)).round() as u8;
                pic.put(
                    px,
                    py,
                    [
                        mix(TEXT[0], under[0]),
                        mix(TEXT[1], under[1]),
                        mix(TEXT[2], under[2]),
                    ],
                );
            });
        }
    }
}

/// Fills a rectangle (clipped to the picture).
fn fill(pic: &mut Picture, x: f32, y: f32, w: f32, h: f32, c: [u8; 3]) {
    let (x0, y0) = (x.round().max(0.0) as usize, y.round().max(0.0) as usize);
    let (x1, y1) = (
        ((x + w).round() as usize).min(pic.width),
        ((y + h).round() as usize).min(pic.height),
    );
    for yy in y0..y1 {
        for xx in x0..x1 {
            pic.put(xx, yy, c);
        }
    }
}
