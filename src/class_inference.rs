//! Classes inferred from the ids a run meets, in its one pass over the
//! masks: each pair is measured with the classes `0..=` its own largest id,
//! and the run's sums widen as larger ids are met. A class met late loses
//! nothing: it was in no earlier image, so there its TP, FP and FN were 0,
//! its TN was every pixel counted, and its per-image values were undefined,
//! which is what widening gives (see [`Accumulator::widen`]).

use std::path::Path;

use ndarray::ArrayView2;

use crate::classes::ClassSet;
use crate::error::{Error, Result};
use crate::metrics::{BoundaryMeasures, ClassCounts, Label};
use crate::per_image::ImageScores;
use crate::summary::Accumulator;

/// The most classes a run infers: an id of 1024 or more (other than the
/// ignore id) is refused, with the advice to name the classes. Inferring
/// them bounds the per-image work (the joint histogram has classes² cells)
/// and the memory of the sums.
pub const MAX_INFERRED_CLASSES: usize = crate::metrics::MAX_CLASSES;

/// The largest id of `mask` other than `ignore`, or `None` when every pixel
/// is the ignore id.
fn largest_id<L: Label + Ord>(mask: ArrayView2<L>, ignore: Option<u16>) -> Option<usize> {
    let ignore = ignore.map(usize::from);
    let max = mask.iter().copied().max()?.id();
    if Some(max) != ignore {
        return Some(max);
    }
    mask.iter()
        .map(|l| l.id())
        .filter(|&i| Some(i) != ignore)
        .max()
}

/// The classes a pair is measured with when the classes are inferred:
/// `0..=` the largest id of either mask (the ignore id aside), and at least
/// `least`. An id that would make more than [`MAX_INFERRED_CLASSES`]
/// classes, or that is above the ignore id, is an error naming its file.
pub(crate) fn pair_classes<L: Label + Ord>(
    pred: (ArrayView2<L>, &Path),
    gt: (ArrayView2<L>, &Path),
    least: usize,
    ignore: Option<u16>,
) -> Result<usize> {
    let mut classes = least;
    for (mask, path) in [gt, pred] {
        let Some(id) = largest_id(mask, ignore) else {
            continue;
        };
        let refuse = |reason: String| Error::ClassInference {
            path: path.to_path_buf(),
            reason,
        };
        if id >= MAX_INFERRED_CLASSES {
            return Err(refuse(format!(
                "id {id} would make {} classes, more than the {MAX_INFERRED_CLASSES} affmetrics infers from the ids seen: pass --classes N (or --ignore-index {id} if it marks pixels to ignore)",
                id + 1
            )));
        }
        if let Some(i) = ignore.filter(|&i| id > usize::from(i)) {
            return Err(refuse(format!(
                "id {id} is above the ignore id {i}: the classes inferred are 0..=the largest id, and the ignore id must be none of them; pass --classes N"
            )));
        }
        classes = classes.max(id + 1);
    }
    Ok(classes)
}

/// The counts of a class that is in neither mask of an image of `total`
/// pixels counted.
fn absent(total: u64) -> ClassCounts {
    ClassCounts {
        tn: total,
        ..ClassCounts::default()
    }
}

/// Pads an image's per-class counts to `classes` classes: the classes
/// added are in neither mask, so every pixel counted is their TN.
pub(crate) fn pad_counts(counts: &mut Option<Vec<ClassCounts>>, classes: usize) {
    if let Some(c) = counts.as_mut().filter(|c| c.len() < classes) {
        let total = c.first().map_or(0, ClassCounts::total);
        c.resize(classes, absent(total));
    }
}

/// Pads per-class values to `classes` classes with `None` (undefined).
pub(crate) fn pad_undefined<T: Clone>(values: &mut Option<Vec<Option<T>>>, classes: usize) {
    if let Some(v) = values.as_mut().filter(|v| v.len() < classes) {
        v.resize(classes, None);
    }
}

/// Pads an image's boundary measures to `classes` classes: a class in
/// neither mask has no boundary pixel and no distances.
pub(crate) fn pad_boundary(boundary: &mut Option<BoundaryMeasures>, classes: usize) {
    if let Some(b) = boundary.as_mut().filter(|b| b.counts.len() < classes) {
        b.counts.resize(classes, Default::default());
        b.distances.resize(classes, None);
        b.bf.resize(classes, None);
    }
}

/// Pads an image's scores measured with fewer classes to `classes` classes
/// (the classes it lacks are in neither of its masks), as if it had been
/// measured with them.
pub(crate) fn widen_scores(scores: &mut ImageScores, classes: usize) {
    pad_counts(&mut scores.counts, classes);
    pad_undefined(&mut scores.fwb, classes);
    pad_boundary(&mut scores.boundary, classes);
}

/// The class set of `count` inferred classes: numbered, with the background
/// and ignore id of `given`.
pub(crate) fn inferred_set(given: &ClassSet, count: usize) -> Result<ClassSet> {
    ClassSet::numbered(count)?
        .with_background(given.background())?
        .with_ignore(given.ignore())
}

/// What a run that inferred its classes found: how many classes, and which
/// ids it saw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InferredClasses {
    /// The classes inferred: `0..count`, the largest id seen plus one (or
    /// the background id plus one, when that is larger).
    pub count: usize,
    /// The ids seen, ascending: annotated or predicted somewhere when the
    /// confusion counts were computed, else annotated somewhere.
    pub seen: Vec<u16>,
}

impl InferredClasses {
    /// What the sums of a run that inferred its classes show.
    pub fn of(acc: &Accumulator) -> Self {
        let counts = acc.confusion().counts();
        let fwb = acc.fbeta_means();
        let count = counts.len().max(fwb.classes());
        let seen = (0..count)
            .filter(|&c| {
                counts.get(c).is_some_and(|k| k.tp + k.fp + k.fn_ > 0)
                    || (c < fwb.classes() && fwb.images(c) > 0)
            })
            .map(|c| c as u16)
            .collect();
        Self { count, seen }
    }

    /// The line that says what was inferred, e.g. `classes inferred from
    /// the ids seen: 0..=7 (8 classes); name them with --classes N,
    /// --class-names or --preset`.
    pub fn message(&self) -> String {
        let plural = if self.count == 1 { "" } else { "es" };
        format!(
            "classes inferred from the ids seen: 0..={} ({} class{plural}); name them with --classes N, --class-names or --preset",
            self.count.saturating_sub(1),
            self.count
        )
    }

    /// The largest id seen when it looks like an ignore label rather than a
    /// class: at least 16 and more than twice the next largest id seen plus
    /// one (255 beside 0–7), so that the ids between are classes no image
    /// holds.
    pub fn suspect_ignore(&self) -> Option<u16> {
        let (&last, rest) = self.seen.split_last()?;
        let next = rest.last().map_or(0, |&s| usize::from(s));
        (last >= 16 && usize::from(last) > 2 * next + 1).then_some(last)
    }

    /// The warning to give when [`InferredClasses::suspect_ignore`] finds an
    /// id.
    pub fn warning(&self) -> Option<String> {
        let id = self.suspect_ignore()?;
        let below: Vec<u16> = self.seen.iter().copied().filter(|&s| s < id).collect();
        let shown: Vec<String> = below.iter().map(u16::to_string).collect();
        let first_unseen = below.last().map_or(0, |&s| s + 1);
        Some(format!(
            "id {id} is far above the other ids seen ({}), so ids {first_unseen}..={} are classes no image holds: if {id} marks pixels to ignore (void, boundary), pass --ignore-index {id}",
            shown.join(", "),
            id - 1
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn largest_id_skips_the_ignore_id() {
        let m = array![[0u8, 3], [255, 1]];
        assert_eq!(largest_id(m.view(), None), Some(255));
        assert_eq!(largest_id(m.view(), Some(255)), Some(3));
        let all_ignored = array![[255u8, 255]];
        assert_eq!(largest_id(all_ignored.view(), Some(255)), None);
    }

    #[test]
    fn pair_classes_takes_the_larger_mask_and_refuses_what_cannot_be_a_class() {
        let p = Path::new("p.png");
        let g = Path::new("g.png");
        let pred = array![[0u16, 5]];
        let gt = array![[2u16, 0]];
        assert_eq!(
            pair_classes((pred.view(), p), (gt.view(), g), 1, None).unwrap(),
            6
        );
        assert_eq!(
            pair_classes((pred.view(), p), (gt.view(), g), 9, None).unwrap(),
            9
        );
        let big = array![[1024u16, 0]];
        let e = pair_classes((pred.view(), p), (big.view(), g), 1, None).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("g.png: id 1024 would make 1025 classes"),
            "{e}"
        );
        let e = pair_classes((pred.view(), p), (gt.view(), g), 1, Some(4)).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("p.png: id 5 is above the ignore id 4"),
            "{e}"
        );
    }

    #[test]
    fn an_id_far_above_the_others_is_suspected_of_marking_ignore() {
        let of = |seen: &[u16]| InferredClasses {
            count: usize::from(*seen.last().unwrap()) + 1,
            seen: seen.to_vec(),
        };
        assert_eq!(of(&[0, 1, 7, 255]).suspect_ignore(), Some(255));
        let w = of(&[0, 1, 7, 255]).warning().unwrap();
        assert!(
            w.starts_with("id 255 is far above the other ids seen (0, 1, 7), so ids 8..=254"),
            "{w}"
        );
        // A dense range, a small gap or few classes are not suspicious.
        assert_eq!(of(&[0, 1, 2, 3]).suspect_ignore(), None);
        assert_eq!(of(&[0, 10, 21]).suspect_ignore(), None);
        assert_eq!(of(&[0, 9]).suspect_ignore(), None);
        assert_eq!(of(&(0..=255).collect::<Vec<_>>()).suspect_ignore(), None);
    }
}

#[cfg(test)]
mod widen_tests {
    use super::*;
    use crate::metrics::{BoundaryParams, class_counts, confusion_matrix};
    use crate::summary::MetricSet;
    use ndarray::array;

    /// Widening the sums of images that hold classes 0..3 to 5 classes
    /// gives the sums of the same images counted with 5 classes.
    #[test]
    fn widened_sums_equal_sums_counted_wide_from_the_start() {
        let pairs = [
            (array![[0u16, 1], [2, 2]], array![[0u16, 1], [1, 2]]),
            (array![[1u16, 1], [0, 255]], array![[1u16, 0], [0, 2]]),
        ];
        let boundary = BoundaryParams::default();
        let new = |n: usize| {
            Accumulator::new(n, MetricSet::default())
                .with_matrix()
                .with_image_means()
                .with_boundary(boundary)
        };
        let (mut narrow, mut wide) = (new(3), new(5));
        for (pred, gt) in &pairs {
            for (acc, n) in [(&mut narrow, 3), (&mut wide, 5)] {
                let counts = class_counts(pred.view(), gt.view(), n, Some(255)).unwrap();
                let fwb: Vec<Option<f64>> = (0..n).map(|c| (c < 3).then_some(0.5)).collect();
                acc.add_image(Some(&counts), Some(&fwb)).unwrap();
                let m = confusion_matrix(pred.view(), gt.view(), n, Some(255)).unwrap();
                acc.add_matrix(&m).unwrap();
            }
        }
        narrow.widen(5);
        // Boundary sums are compared empty-but-sized: no image added them.
        assert_eq!(narrow, wide);
        // Every pixel counted is a TN of a class no image holds (a predicted
        // ignore id counts; only an annotated one does not).
        assert_eq!(narrow.confusion().class(4).tn, 8);
        // Widening to fewer classes changes nothing.
        let before = narrow.clone();
        narrow.widen(2);
        assert_eq!(narrow, before);
    }

    #[test]
    fn a_padded_record_equals_one_measured_wide() {
        let pred = array![[0u16, 1], [2, 255]];
        let gt = array![[0u16, 1], [1, 2]];
        let counts = |n| Some(class_counts(pred.view(), gt.view(), n, Some(255)).unwrap());
        let mut scores = ImageScores {
            key: "a".into(),
            counts: counts(3),
            fwb: Some(vec![Some(1.0), None, Some(0.25)]),
            boundary: None,
        };
        widen_scores(&mut scores, 5);
        assert_eq!(scores.counts, counts(5));
        assert_eq!(
            scores.fwb,
            Some(vec![Some(1.0), None, Some(0.25), None, None])
        );
    }
}
