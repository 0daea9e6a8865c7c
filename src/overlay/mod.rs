//! Error overlays (feature `plot`): one RGB picture per image pair whose
//! pixel colours say exactly what the confusion counts say.
//!
//! For the chosen classes `C`, a pixel with annotation `g` and prediction
//! `p` is drawn as
//!
//! | colour | when | counts as |
//! |---|---|---|
//! | [`TP`] blue | `g == p`, `g ∈ C` | TP of `g` |
//! | [`FP`] vermillion | `p ∈ C`, `g ∉ C`, `g` not ignored | FP of `p` |
//! | [`FN`] yellow | `g ∈ C`, `p ≠ g`, `p ∉ C` | FN of `g` |
//! | [`CONFUSED`] reddish purple | `g ∈ C`, `p ∈ C`, `p ≠ g` | FN of `g` and FP of `p` |
//! | [`IGNORED`] light grey | `g` is the ignore id | nothing |
//! | [`CONTOUR`] white | none of the above, on an annotation boundary | TN |
//! | grey, at most [`MAX_BASE`] | none of the above | TN |
//!
//! so, summed over `C`, TP = blue pixels, FP = vermillion + purple, FN =
//! yellow + purple (Okabe–Ito colours, distinct in the common colour-vision
//! deficiencies). The remaining pixels show the RGB image converted to grey
//! and darkened (or, without an image, the annotation in shades of grey), so
//! they never take one of the colours above. The picture is the overlay
//! (or, side by side, annotation | prediction | errors, the errors panel
//! last) in its top `height` rows, over a legend strip with the colour key
//! and the image's IoU per chosen class.

mod legend;
mod pair;

pub use pair::overlay_pair;

use ndarray::ArrayView2;

use crate::classes::ClassSet;
use crate::io::ImagePixels;
use crate::metrics::{ClassCounts, MeasureError};

/// True positives: annotated and predicted as a chosen class.
pub const TP: [u8; 3] = [0, 114, 178];
/// False positives: predicted as a chosen class the annotation does not hold.
pub const FP: [u8; 3] = [213, 94, 0];
/// False negatives: annotated as a chosen class, predicted as an unchosen one.
pub const FN: [u8; 3] = [240, 228, 66];
/// Annotated as one chosen class, predicted as another: an FN and an FP.
pub const CONFUSED: [u8; 3] = [204, 121, 167];
/// Annotation pixels holding the ignore id.
pub const IGNORED: [u8; 3] = [200, 200, 200];
/// Annotation boundaries on pixels that are no error.
pub const CONTOUR: [u8; 3] = [255, 255, 255];
/// The brightest grey of the pixels that are no error.
pub const MAX_BASE: u8 = 160;

/// Gap in pixels between side-by-side panels.
const GAP: usize = 4;
const GAP_COLOUR: [u8; 3] = [255, 255, 255];

/// What to draw.
#[derive(Debug, Clone)]
pub struct OverlayOptions {
    /// The class set (names for the legend, the ignore id).
    pub classes: ClassSet,
    /// The chosen class ids (whose TP, FP and FN are coloured).
    pub chosen: Vec<usize>,
    /// Annotation | prediction | errors panels instead of the errors alone.
    pub side_by_side: bool,
}

/// An 8-bit RGB picture, row-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Picture {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels (the overlay, then the legend strip).
    pub height: usize,
    /// `width × height × 3` samples.
    pub rgb: Vec<u8>,
}

impl Picture {
    fn new(width: usize, height: usize, fill: [u8; 3]) -> Self {
        Self {
            width,
            height,
            rgb: fill.repeat(width * height),
        }
    }

    fn put(&mut self, x: usize, y: usize, c: [u8; 3]) {
        let i = (y * self.width + x) * 3;
        self.rgb[i..i + 3].copy_from_slice(&c);
    }

    /// The colour at `(x, y)`.
    pub fn get(&self, x: usize, y: usize) -> [u8; 3] {
        let i = (y * self.width + x) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// The picture shrunk by the smallest whole factor that makes it at
    /// most `max_width` wide (each pixel the mean of a factor × factor
    /// block, edges clipped); unchanged when it is narrow enough.
    pub fn shrunk_to(&self, max_width: usize) -> Picture {
        let f = self.width.div_ceil(max_width.max(1)).max(1);
        if f == 1 {
            return self.clone();
        }
        let (w, h) = (self.width.div_ceil(f), self.height.div_ceil(f));
        let mut out = Picture::new(w, h, [0, 0, 0]);
        for y in 0..h {
            for x in 0..w {
                let (mut sum, mut n) = ([0u32; 3], 0u32);
                for yy in y * f..((y + 1) * f).min(self.height) {
                    for xx in x * f..((x + 1) * f).min(self.width) {
                        let c = self.get(xx, yy);
                        for k in 0..3 {
                            sum[k] += u32::from(c[k]);
                        }
                        n += 1;
                    }
                }
                let avg = |k: usize| ((sum[k] + n / 2) / n) as u8;
                out.put(x, y, [avg(0), avg(1), avg(2)]);
            }
        }
        out
    }

    /// PNG bytes (8-bit RGB, strongly compressed: overlays are mostly flat
    /// colour, and the report embeds many of them).
    ///
    /// # Errors
    /// A picture too large for PNG (over 2^31 pixels a side).
    pub fn to_png(&self) -> std::io::Result<Vec<u8>> {
        let side = |n: usize| u32::try_from(n).map_err(std::io::Error::other);
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, side(self.width)?, side(self.height)?);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        enc.write_header()
            .and_then(|mut w| w.write_image_data(&self.rgb))
            .map_err(std::io::Error::other)?;
        Ok(out)
    }
}

/// The grey (0..=[`MAX_BASE`]) of an image pixel, darkened.
fn image_grey(image: &ImagePixels, y: usize, x: usize) -> u8 {
    let luma = |s: [f64; 3]| 0.299 * s[0] + 0.587 * s[1] + 0.114 * s[2];
    let v = match image {
        ImagePixels::U8(a) => {
            let s = |c: usize| f64::from(a[[y, x, c.min(a.dim().2 - 1)]]);
            if a.dim().2 >= 3 {
                luma([s(0), s(1), s(2)])
            } else {
                s(0)
            }
        }
        ImagePixels::U16(a) => {
            let s = |c: usize| f64::from(a[[y, x, c.min(a.dim().2 - 1)]]) / 257.0;
            if a.dim().2 >= 3 {
                luma([s(0), s(1), s(2)])
            } else {
                s(0)
            }
        }
    };
    (v.clamp(0.0, 255.0) * f64::from(MAX_BASE) / 255.0).round() as u8
}

/// The grey of an annotation label when no image is given.
fn label_grey(label: u16, background: Option<u16>) -> u8 {
    if Some(label) == background {
        30
    } else {
        60 + ((u32::from(label) * 37) % 100) as u8
    }
}

/// Class colours of the annotation and prediction panels: Paul Tol's
/// "muted" scheme less its sand, rose and purple (too close to FN yellow, FP
/// vermillion and the confused purple), so that no class reads as an error
/// colour of the errors panel.
const CLASS_COLOURS: [[u8; 3]; 6] = [
    [51, 34, 136],   // indigo
    [136, 204, 238], // cyan
    [68, 170, 153],  // teal
    [17, 119, 51],   // green
    [153, 153, 51],  // olive
    [136, 34, 85],   // wine
];

/// The colour of a label in the annotation and prediction panels: never
/// one of the error colours ([`TP`], [`FP`], [`FN`], [`CONFUSED`]), the
/// contour white, or (but for the ignore id) the ignored grey.
fn label_colour(label: u16, classes: &ClassSet) -> [u8; 3] {
    if Some(label) == classes.ignore() {
        IGNORED
    } else if Some(label) == classes.background() {
        [30, 30, 30]
    } else {
        CLASS_COLOURS[usize::from(label) % CLASS_COLOURS.len()]
    }
}

/// The errors panel's colour of one pixel, `None` when it is no error
/// (nor ignored).
fn error_colour(g: u16, p: u16, chosen: &[bool], ignore: Option<u16>) -> Option<[u8; 3]> {
    if Some(g) == ignore {
        return Some(IGNORED);
    }
    let is = |l: u16| chosen.get(usize::from(l)).copied().unwrap_or(false);
    match (is(g), is(p)) {
        (true, _) if g == p => Some(TP),
        (true, true) => Some(CONFUSED),
        (true, false) => Some(FN),
        (false, true) => Some(FP),
        (false, false) => None,
    }
}

/// Draws the overlay of one pair of equal size (`image`, when given, of the
/// same size too; callers check sizes with file names). `counts` are the
/// pair's per-class counts (for the legend).
///
/// Masks of different sizes, or an image of another size, are an error.
pub fn render_overlay(
    pred: ArrayView2<u16>,
    gt: ArrayView2<u16>,
    image: Option<&ImagePixels>,
    counts: &[ClassCounts],
    opts: &OverlayOptions,
) -> Result<Picture, MeasureError> {
    if pred.dim() != gt.dim() {
        return Err(MeasureError::SizeMismatch {
            pred: pred.dim(),
            gt: gt.dim(),
        });
    }
    let (h, w) = gt.dim();
    if let Some(im) = image.filter(|im| im.size() != (w, h)) {
        let (iw, ih) = im.size();
        return Err(MeasureError::Invalid(format!(
            "the image is {iw}x{ih} but the annotation {w}x{h} (width x height)"
        )));
    }
    let classes = &opts.classes;
    let mut chosen = vec![false; classes.len()];
    for &c in &opts.chosen {
        if let Some(slot) = chosen.get_mut(c) {
            *slot = true;
        }
    }
    let ignore = classes.ignore();
    let panels = if opts.side_by_side { 3 } else { 1 };
    let width = panels * w + (panels - 1) * GAP;
    let edges: Vec<(usize, usize)> = (0..panels)
        .filter(|_| opts.side_by_side)
        .map(|i| (i * (w + GAP), w))
        .collect();
    let strip = legend::Legend::new(width, counts, opts, &edges);
    let mut pic = Picture::new(width, h + strip.height(), GAP_COLOUR);
    let x0 = (panels - 1) * (w + GAP);
    for y in 0..h {
        for x in 0..w {
            let (g, p) = (gt[[y, x]], pred[[y, x]]);
            if opts.side_by_side {
                pic.put(x, y, label_colour(g, classes));
                pic.put(w + GAP + x, y, label_colour(p, classes));
            }
            let colour = error_colour(g, p, &chosen, ignore).unwrap_or_else(|| {
                let boundary = [(0, -1), (0, 1), (-1, 0), (1, 0)].iter().any(|(dy, dx)| {
                    let (ny, nx) = (y as isize + dy, x as isize + dx);
                    if ny < 0 || nx < 0 || ny >= h as isize || nx >= w as isize {
                        return false;
                    }
                    let n = gt[[ny as usize, nx as usize]];
                    n != g && Some(n) != ignore
                });
                if boundary {
                    CONTOUR
                } else {
                    let v = match image {
                        Some(im) => image_grey(im, y, x),
                        None => label_grey(g, classes.background()),
                    };
                    [v, v, v]
                }
            });
            pic.put(x0 + x, y, colour);
        }
    }
    strip.draw(&mut pic, h);
    Ok(pic)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_pair_has_the_colour_of_its_counts() {
        let chosen = [false, true, true, false];
        let ignore = Some(255);
        assert_eq!(error_colour(1, 1, &chosen, ignore), Some(TP));
        assert_eq!(error_colour(1, 2, &chosen, ignore), Some(CONFUSED));
        assert_eq!(error_colour(1, 0, &chosen, ignore), Some(FN));
        // A prediction of the ignore id predicts no class: an FN.
        assert_eq!(error_colour(1, 255, &chosen, ignore), Some(FN));
        assert_eq!(error_colour(3, 2, &chosen, ignore), Some(FP));
        assert_eq!(error_colour(0, 3, &chosen, ignore), None);
        assert_eq!(error_colour(255, 1, &chosen, ignore), Some(IGNORED));
    }

    #[test]
    fn shrinking_averages_blocks_and_keeps_narrow_pictures() {
        let mut p = Picture::new(5, 2, [0, 0, 0]);
        p.put(0, 0, [200, 100, 3]);
        p.put(4, 1, [90, 90, 90]);
        let s = p.shrunk_to(2);
        // Factor 3: blocks of 3×2 (the last one 2×2, clipped at the edge).
        assert_eq!((s.width, s.height), (2, 1));
        assert_eq!(s.get(0, 0), [33, 17, 1]);
        assert_eq!(s.get(1, 0), [23, 23, 23]);
        assert_eq!(p.shrunk_to(5), p);
    }

    #[test]
    fn class_colours_are_never_error_colours() {
        let classes = ClassSet::numbered(200)
            .unwrap()
            .with_ignore(Some(255))
            .unwrap();
        let reserved = [TP, FP, FN, CONFUSED, CONTOUR];
        for l in (0..200u16).chain([255]) {
            let c = label_colour(l, &classes);
            assert!(!reserved.contains(&c), "label {l}: {c:?}");
            assert_eq!(c == IGNORED, l == 255, "label {l}");
        }
        // Far from the error colours, not just different (squared RGB
        // distance, at least 40 per channel on average).
        for c in CLASS_COLOURS {
            for r in [TP, FP, FN, CONFUSED] {
                let d: i32 = (0..3)
                    .map(|i| (i32::from(c[i]) - i32::from(r[i])).pow(2))
                    .sum();
                assert!(d >= 3 * 40 * 40, "{c:?} vs {r:?}: {d}");
            }
        }
    }

    #[test]
    fn side_by_side_panels_are_named_under_each_panel() {
        let classes = ClassSet::numbered(3).unwrap();
        let gt = ndarray::Array2::from_shape_fn((40, 120), |(y, x)| u16::from(x > 60 && y > 10));
        let pred = gt.clone();
        let counts = crate::metrics::class_counts(pred.view(), gt.view(), 3, None).unwrap();
        let draw = |side_by_side| {
            let opts = OverlayOptions {
                classes: classes.clone(),
                chosen: vec![1, 2],
                side_by_side,
            };
            render_overlay(pred.view(), gt.view(), None, &counts, &opts).unwrap()
        };
        let (single, panels) = (draw(false), draw(true));
        // The first strip line (11 px text, 16 px line) holds the names:
        // dark text under each panel, and no colour swatch.
        let line = 40..56;
        let first_line_dark = |pic: &Picture| {
            line.clone()
                .flat_map(|y| (0..pic.width).map(move |x| (x, y)))
                .filter(|&(x, y)| pic.get(x, y)[0] < 128)
                .count()
        };
        assert!(first_line_dark(&single) > 0, "the key is on the first line");
        for y in line.clone() {
            for x in 0..panels.width {
                assert!(
                    ![TP, FP, FN, CONFUSED].contains(&panels.get(x, y)),
                    "swatch at {x},{y}"
                );
            }
        }
        for p in 0..3 {
            let xs = p * (120 + GAP)..p * (120 + GAP) + 120;
            let dark = line
                .clone()
                .flat_map(|y| xs.clone().map(move |x| (x, y)))
                .filter(|&(x, y)| panels.get(x, y)[0] < 128)
                .count();
            assert!(dark > 20, "panel {p}: {dark} text pixels");
        }
    }

    #[test]
    fn greys_never_reach_the_reserved_colours() {
        let white = ImagePixels::U16(ndarray::Array3::from_elem((1, 1, 3), u16::MAX));
        assert_eq!(image_grey(&white, 0, 0), MAX_BASE);
        for l in 0..=u16::MAX {
            assert!(label_grey(l, Some(0)) <= MAX_BASE);
        }
    }
}
