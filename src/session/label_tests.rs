//! Tests of a session's label conventions: the transforms applied on
//! update give the numbers of masks transformed beforehand, refusals name
//! the pair, the mask and the id, and the conventions survive the state.

use std::path::PathBuf;

use ndarray::{Array2, Axis, array, stack};
use serde_json::Value;

use super::*;
use crate::labels::{LabelMap, LabelOptions, MapSide};

/// 4 classes, ignore 255, no background: the session applying `opts`.
fn with_labels(opts: &LabelOptions) -> Session {
    let classes = ClassSet::numbered(4)
        .and_then(|c| c.with_background(None))
        .and_then(|c| c.with_ignore(Some(255)))
        .unwrap();
    let (labels, labels_config) = opts.resolve(&classes).unwrap();
    Session::new(SessionOptions {
        labels,
        labels_config,
        ..SessionOptions::new(classes)
    })
    .unwrap()
}

fn plain() -> Session {
    with_labels(&LabelOptions::default())
}

fn map(pairs: &[(u16, u16)], strict: bool, on: MapSide) -> LabelOptions {
    LabelOptions {
        reduce_zero_label: false,
        map: Some((
            PathBuf::from("m.csv"),
            LabelMap::from_pairs(pairs.iter().copied(), strict).unwrap(),
        )),
        map_on: on,
    }
}

/// The document without its config (which records the conventions).
fn numbers(s: &Session) -> Value {
    let mut doc = s.compute();
    doc.as_object_mut().unwrap().remove("config");
    doc
}

#[test]
fn reduce_zero_label_then_the_map_equals_masks_reduced_and_mapped_beforehand() {
    let opts = LabelOptions {
        reduce_zero_label: true,
        ..map(&[(3, 0), (0, 3)], false, MapSide::Gt)
    };
    let mut s = with_labels(&opts);
    // Raw annotations in ids 0..=4 (0: unlabelled), predictions reduced.
    let gt_raw = array![[0u16, 1, 2], [3, 4, 255]];
    let pred = array![[1u16, 3, 1], [2, 0, 0]];
    s.update(Some("a"), pred.view(), gt_raw.view()).unwrap();
    // By hand: 0 → 255, v → v − 1, then 3 ↔ 0.
    let gt_done = array![[255u16, 3, 1], [2, 0, 255]];
    let mut p = plain();
    p.update(Some("a"), pred.view(), gt_done.view()).unwrap();
    assert_eq!(numbers(&s), numbers(&p));
    let config = &s.compute()["config"];
    assert_eq!(config["reduce_zero_label"], true);
    assert_eq!(config["label_map"]["on"], "gt");
    assert_eq!(
        config["label_map"]["pairs"],
        serde_json::json!([[0, 3], [3, 0]])
    );
    assert!(p.compute()["config"].get("reduce_zero_label").is_none());
    assert!(s.remaps(MaskRole::Annotation) && !s.remaps(MaskRole::Prediction));
}

#[test]
fn a_map_on_both_sides_rewrites_the_predictions_too_in_batches_as_one_by_one() {
    let opts = map(&[(7, 1), (9, 255)], false, MapSide::Both);
    let gts = [
        array![[7u16, 0, 9], [2, 3, 7]],
        array![[9u16, 9, 1], [0, 7, 2]],
    ];
    let preds = [
        array![[7u16, 7, 0], [2, 9, 3]],
        array![[1u16, 9, 7], [0, 0, 2]],
    ];
    let stacked = |m: &[Array2<u16>; 2]| stack(Axis(0), &[m[0].view(), m[1].view()]).unwrap();
    let mut s = with_labels(&opts);
    s.update_batch(None, stacked(&preds).view(), stacked(&gts).view())
        .unwrap();
    let mut one = with_labels(&opts);
    let mut p = plain();
    let fix = |m: &Array2<u16>| {
        m.mapv(|v| match v {
            7 => 1,
            9 => 255,
            v => v,
        })
    };
    for (pr, g) in preds.iter().zip(&gts) {
        one.update(None, pr.view(), g.view()).unwrap();
        p.update(None, fix(pr).view(), fix(g).view()).unwrap();
    }
    assert_eq!(s.to_state_bytes().unwrap(), one.to_state_bytes().unwrap());
    assert_eq!(numbers(&s), numbers(&p));
    assert!(s.remaps(MaskRole::Prediction));
}

#[test]
fn refused_ids_name_the_pair_the_mask_and_the_id_and_count_nothing() {
    let mut s = with_labels(&map(&[(7, 1), (8, 2)], true, MapSide::Gt));
    let e = message(s.update(
        Some("x"),
        array![[1u16, 2]].view(),
        array![[7u16, 5]].view(),
    ));
    assert!(
        e.contains("key 'x'") && e.contains("annotation") && e.contains("id 5 (1 px)"),
        "{e}"
    );
    assert!(e.contains("strict label map"), "{e}");
    let (ok, bad, pred) = (array![[7u16, 8]], array![[7u16, 6]], array![[1u16, 2]]);
    let e = s
        .update_batch(
            None,
            stack(Axis(0), &[pred.view(), pred.view()]).unwrap().view(),
            stack(Axis(0), &[ok.view(), bad.view()]).unwrap().view(),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("batch item 1") && e.contains("id 6 (1 px)"),
        "{e}"
    );
    assert_eq!(s.len(), 0);
    // Reduce-zero-label refuses 256 (it would become the ignore id 255).
    let mut r = with_labels(&LabelOptions {
        reduce_zero_label: true,
        ..Default::default()
    });
    let e = message(r.update(None, array![[0u16, 1]].view(), array![[1u16, 256]].view()));
    assert!(
        e.contains("id 256 (1 px)") && e.contains("ignore id"),
        "{e}"
    );
    // With a strict map after it, the reduced id is named too.
    let mut r = with_labels(&LabelOptions {
        reduce_zero_label: true,
        ..map(&[(0, 0)], true, MapSide::Gt)
    });
    let e = message(r.update(None, array![[0u16, 0]].view(), array![[1u16, 3]].view()));
    assert!(
        e.contains("id 3 (1 px), which reduce-zero-label made 2"),
        "{e}"
    );
    assert_eq!(r.len(), 0);
}

#[test]
fn the_conventions_survive_the_state_and_other_conventions_do_not_merge() {
    let opts = LabelOptions {
        reduce_zero_label: true,
        ..map(&[(0, 0), (3, 0)], true, MapSide::Gt)
    };
    let mut s = with_labels(&opts);
    s.update(
        Some("a"),
        array![[0u16, 1]].view(),
        array![[1u16, 4]].view(),
    )
    .unwrap();
    let bytes = s.to_state_bytes().unwrap();
    let mut back = Session::from_state_bytes(&bytes).unwrap();
    assert_eq!(back.to_state_bytes().unwrap(), bytes);
    // The loaded session applies them (4 → 3 → 0; strict: 5 → 4 refused).
    back.update(Some("b"), array![[0u16]].view(), array![[4u16]].view())
        .unwrap();
    s.update(Some("b"), array![[0u16]].view(), array![[4u16]].view())
        .unwrap();
    assert_eq!(back.to_state_bytes().unwrap(), s.to_state_bytes().unwrap());
    assert!(
        back.update(None, array![[0u16]].view(), array![[5u16]].view())
            .is_err()
    );
    // Merging with a session of other conventions is refused.
    let mut p = plain();
    let e = message(p.merge(&s));
    assert!(e.contains("label conventions"), "{e}");
    // A state whose conventions were edited into something a session never
    // records (reduce-zero-label without its effect on the config) is refused.
    let text = String::from_utf8(bytes).unwrap();
    let tampered = text.replace("\"strict\":true", "\"strict\":\"yes\"");
    assert_ne!(tampered, text);
    assert!(Session::from_state_bytes(tampered.as_bytes()).is_err());
    let twice = text.replace("[[0,0],[3,0]]", "[[0,0],[3,0],[3,1]]");
    assert_ne!(twice, text);
    let e = Session::from_state_bytes(twice.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(e.contains("mapped twice"), "{e}");
}

fn message(r: Result<(), SessionError>) -> String {
    r.unwrap_err().to_string()
}
