//! PNG masks of every bit depth × colour type × interlace method, written by
//! an independent encoder (scripts/make_png_depths.py): decoded fresh, into
//! dirty reused buffers in any order, and scored end to end, each gives the
//! labels the generator wrote.

use std::collections::BTreeMap;

use affmetrics::{Mask, MaskReader};
use proptest::prelude::*;

use super::helpers::*;

struct Expected {
    name: String,
    labels: Mask,
}

fn expected() -> Vec<Expected> {
    let dir = root().join("fixtures/png-depths");
    let text = std::fs::read_to_string(dir.join("expected.json")).unwrap();
    let doc: BTreeMap<String, serde_json::Value> = serde_json::from_str(&text).unwrap();
    doc.into_iter()
        .map(|(name, v)| {
            let (h, w) = (
                v["height"].as_u64().unwrap() as usize,
                v["width"].as_u64().unwrap() as usize,
            );
            let flat: Vec<u16> = v["labels"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|row| row.as_array().unwrap().iter())
                .map(|x| x.as_u64().unwrap() as u16)
                .collect();
            Expected {
                name,
                labels: Mask::from_shape_vec((h, w), flat).unwrap(),
            }
        })
        .collect()
}

fn path_of(name: &str) -> std::path::PathBuf {
    root()
        .join("fixtures/png-depths")
        .join(format!("{name}.png"))
}

#[test]
fn every_depth_colour_and_interlace_decodes_to_its_labels() {
    let all = expected();
    assert_eq!(all.len(), 55);
    for e in &all {
        let fresh = affmetrics::read_mask(&path_of(&e.name)).unwrap();
        assert_eq!(fresh, e.labels, "{} (fresh decode)", e.name);
        // A reader whose buffer holds garbage, and an output that does too.
        let mut reader = MaskReader::new();
        reader.poison_scratch(1 << 12);
        let mut out = Mask::from_elem((3, 3), 0xFFFF);
        reader.read_into(&path_of(&e.name), &mut out).unwrap();
        assert_eq!(out, e.labels, "{} (dirty reused buffer)", e.name);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// One reader and one output mask reused over any sequence of the files
    /// (as a worker thread of `score` does) always give each file's labels.
    #[test]
    fn any_decode_order_through_one_reused_buffer(order in proptest::collection::vec(0usize..55, 1..40)) {
        let all = expected();
        let mut reader = MaskReader::new();
        let mut out = Mask::zeros((0, 0));
        for i in order {
            let e = &all[i];
            reader.read_into(&path_of(&e.name), &mut out).unwrap();
            prop_assert_eq!(&out, &e.labels, "{}", e.name);
        }
    }
}

/// End to end: each file as a prediction against an all-1 annotation, one
/// thread (so buffers are reused across pairs); the per-image counts are
/// those of the generator's labels, and two threads give the same bytes.
#[test]
fn scoring_every_depth_counts_the_true_labels() {
    let all = expected();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for e in &all {
        std::fs::create_dir_all(d.join("pred")).unwrap();
        std::fs::copy(
            path_of(&e.name),
            d.join("pred").join(format!("{}.png", e.name)),
        )
        .unwrap();
        let (h, w) = e.labels.dim();
        gray_png(
            &d.join("gt").join(format!("{}.png", e.name)),
            &vec![vec![1u8; w]; h],
        );
    }
    let classes = 301; // labels of the 16-bit files go up to 300
    for jobs in ["1", "2"] {
        ok_in(
            d,
            &[
                "score",
                "pred",
                "gt",
                "--classes",
                &classes.to_string(),
                "--background",
                "none",
                "--metrics",
                "jaccard",
                "--jobs",
                jobs,
                "--per-image",
                &format!("pi{jobs}.csv"),
                "-q",
            ],
        );
    }
    let one = std::fs::read_to_string(d.join("pi1.csv")).unwrap();
    assert_eq!(one, std::fs::read_to_string(d.join("pi2.csv")).unwrap());
    let by_name: BTreeMap<&str, &Mask> = all.iter().map(|e| (e.name.as_str(), &e.labels)).collect();
    let mut checked = 0;
    for line in one.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let labels = by_name[cells[0]];
        let class: u16 = cells[1].trim_start_matches("class").parse().unwrap();
        let n = |v: u16| labels.iter().filter(|&&x| x == v).count() as u64;
        let (tp, fp, fn_) = if class == 1 {
            (n(1), 0, labels.len() as u64 - n(1))
        } else {
            (0, n(class), 0)
        };
        let got: Vec<u64> = cells[2..5].iter().map(|c| c.parse().unwrap()).collect();
        assert_eq!(got, vec![tp, fp, fn_], "{} class {class}", cells[0]);
        checked += 1;
    }
    assert_eq!(checked, all.len() * classes);
    // The hostile review's case: all-0 prediction, all-1 annotation: J = 0.
    let zeros = one
        .lines()
        .find(|l| l.starts_with("zeros_d1_gray_adam7_8x8,class1,"))
        .unwrap();
    assert!(
        zeros.starts_with("zeros_d1_gray_adam7_8x8,class1,0,0,64,0,0"),
        "{zeros}"
    );
}
