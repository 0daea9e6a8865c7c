//! Tests of the session: the states the Python package wrote before the
//! session existed, every refusal and its words, atomic calls, thread
//! counts, and batch = one by one = merged halves.

use ndarray::{Array2, Array3, Axis, array, stack};
use proptest::prelude::*;
use serde_json::Value;

use super::*;
use crate::stats::{BootstrapOptions, GroupBy, Resampling};
use crate::summary::{PerMetric, UndefinedAs};

fn session(classes: usize, ignore: Option<u16>) -> Session {
    let classes = ClassSet::numbered(classes)
        .and_then(|c| c.with_ignore(ignore))
        .unwrap();
    Session::new(SessionOptions::new(classes)).unwrap()
}

/// A deterministic `h × w` mask of ids below `classes`.
fn mask(seed: u64, h: usize, w: usize, classes: u16) -> Array2<u16> {
    let mut x = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
    Array2::from_shape_fn((h, w), |_| {
        x = x
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((x >> 33) % u64::from(classes)) as u16
    })
}

fn batch(masks: &[Array2<u16>]) -> Array3<u16> {
    let views: Vec<_> = masks.iter().map(|m| m.view()).collect();
    stack(Axis(0), &views).unwrap()
}

fn message(r: Result<(), SessionError>) -> String {
    r.unwrap_err().to_string()
}

// -- the states of the Python package --------------------------------------

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/fixtures/session/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn json_fixture(name: &str) -> Value {
    serde_json::from_slice(&fixture(name)).unwrap()
}

#[test]
fn states_the_python_package_wrote_load_write_back_byte_identical_and_answer_the_same() {
    for name in ["mixed", "merged", "nokeep", "fwb"] {
        let bytes = fixture(&format!("{name}.state"));
        let s = Session::from_state_bytes(&bytes).unwrap();
        assert_eq!(s.to_state_bytes().unwrap(), bytes, "{name}: state bytes");
        assert_eq!(s.compute(), json_fixture(&format!("{name}.json")), "{name}");
        if name == "nokeep" {
            assert!(!s.keeps_per_image());
            continue;
        }
        let csv = String::from_utf8(fixture(&format!("{name}.csv"))).unwrap();
        assert_eq!(s.per_image_csv().unwrap(), csv, "{name}: per-image CSV");
        let opts = BootstrapOptions {
            resamples: 200,
            level: 0.9,
            seed: 3,
        };
        let boot = s
            .compute_with_bootstrap(&opts, &Resampling::Images)
            .unwrap();
        assert_eq!(boot, json_fixture(&format!("{name}.boot.json")), "{name}");
    }
    let s = Session::from_state_bytes(&fixture("fwb.state")).unwrap();
    let opts = BootstrapOptions {
        resamples: 150,
        ..BootstrapOptions::default()
    };
    let by = Resampling::Groups("dir:1".parse::<GroupBy>().unwrap());
    let grouped = s.compute_with_bootstrap(&opts, &by).unwrap();
    assert_eq!(grouped, json_fixture("fwb.grouped.json"));
}

#[test]
fn a_loaded_state_goes_on_numbering_and_refusing_its_keys() {
    let mut s = Session::from_state_bytes(&fixture("mixed.state")).unwrap();
    let m = mask(1, 9, 11, 4);
    assert_eq!(
        message(s.update(Some("k1"), m.view(), m.view())),
        "key 'k1' was already counted: each pair is counted once (keys must be unique)"
    );
    let before = s.records().unwrap().len();
    s.update(None, m.view(), m.view()).unwrap();
    // `mixed` counted five pairs without a key (000000..=000004) and
    // three with one (x, 000099, y'z): the counter goes on at 000005.
    let last = &s.records().unwrap()[before];
    assert!(last.automatic);
    assert_eq!(last.key, "000005");
    assert_eq!(
        message(s.update(Some("000003"), m.view(), m.view())),
        "key '000003' is the automatic key of an earlier pair given without a key: give every pair a key, or none"
    );
}

// -- refusals, in the words the Python package has always used -------------

#[test]
fn invalid_pairs_are_refused_naming_the_pair_and_the_mask() {
    let mut s = session(3, Some(255));
    let z = Array2::<u16>::zeros((2, 3));
    let cases = [
        (
            s.update(Some("a"), z.view(), Array2::zeros((2, 2)).view()),
            "key 'a': shape mismatch: the prediction has shape (2, 3) but the annotation (2, 2)",
        ),
        (
            s.update(
                None,
                Array2::zeros((0, 3)).view(),
                Array2::zeros((0, 3)).view(),
            ),
            "pair 0: the annotation has shape (0, 3): an empty mask has no pixels to score",
        ),
        (
            s.update(Some("p"), (&z + 5).view(), z.view()),
            "key 'p': the prediction holds label ids out of range for 3 classes (valid: 0..=2, ignore 255): id 5 (6 px)",
        ),
        (
            s.update(None, z.view(), (&z + 7).view()),
            "pair 0: the annotation holds label ids out of range for 3 classes (valid: 0..=2, ignore 255): id 7 (6 px)",
        ),
    ];
    for (r, want) in cases {
        assert_eq!(message(r), want);
    }
    assert!(s.is_empty());
}

#[test]
fn a_batch_with_one_invalid_pair_names_the_first_and_counts_nothing() {
    let mut s = session(3, None);
    let z = Array2::<u16>::zeros((2, 3));
    let (pred, gt) = (
        batch(&[z.clone(), &z + 4, &z + 5]),
        batch(&[z.clone(), z.clone(), z.clone()]),
    );
    let keys: Vec<String> = ["a", "b", "c"].map(String::from).to_vec();
    let e = message(s.update_batch(Some(&keys), pred.view(), gt.view()));
    assert!(
        e.starts_with("batch item 1 (key 'b'): the prediction holds"),
        "{e}"
    );
    let e = message(s.update_batch(None, pred.view(), gt.view()));
    assert!(e.starts_with("batch item 1: the prediction"), "{e}");
    assert!(s.is_empty());
    // Nothing was kept either: the keys and the automatic counter are free.
    s.update_batch(Some(&keys), gt.view(), gt.view()).unwrap();
    s.update(None, z.view(), z.view()).unwrap();
    assert_eq!(s.records().unwrap()[3].key, "000000");
    let e = message(s.update_batch(None, gt.view(), batch(&[z.clone(), z.clone()]).view()));
    assert_eq!(
        e,
        "pair 4: shape mismatch: the prediction has shape (3, 2, 3) but the annotation (2, 2, 3)"
    );
}

#[test]
fn keys_are_counted_once_and_never_meet_automatic_ones() {
    let mut s = session(2, None);
    let m = Array2::<u16>::zeros((2, 2));
    let two = batch(&[m.clone(), m.clone()]);
    s.update(None, m.view(), m.view()).unwrap(); // 000000
    s.update(Some("done"), m.view(), m.view()).unwrap();
    let refusals = [
        (
            s.update(Some("done"), m.view(), m.view()),
            "key 'done' was already counted: each pair is counted once (keys must be unique)",
        ),
        (
            s.update_batch(Some(&["u".into(), "u".into()]), two.view(), two.view()),
            "key 'u' was already counted: each pair is counted once (keys must be unique)",
        ),
        (
            s.update(Some("000000"), m.view(), m.view()),
            "key '000000' is the automatic key of an earlier pair given without a key: give every pair a key, or none",
        ),
        (
            s.update_batch(Some(&["a".into()]), two.view(), two.view()),
            "1 keys for a batch of 2 pairs",
        ),
    ];
    for (r, want) in refusals {
        assert_eq!(message(r), want);
    }
    assert_eq!(s.len(), 2);
    // Numbers not handed out yet are keys like any other; the counter skips them.
    s.update(Some("000001"), m.view(), m.view()).unwrap();
    s.update(None, m.view(), m.view()).unwrap();
    let keys: Vec<&str> = s
        .records()
        .unwrap()
        .iter()
        .map(|r| r.key.as_str())
        .collect();
    assert_eq!(keys, ["000000", "done", "000001", "000002"]);
}

#[test]
fn merging_refuses_other_settings_and_shared_keys_and_changes_nothing() {
    let m = Array2::<u16>::zeros((2, 3));
    let mut a = session(3, Some(255));
    a.update(Some("done"), m.view(), m.view()).unwrap();
    let before = a.to_state_bytes().unwrap();
    let mut b = session(3, Some(255));
    b.update(Some("done"), m.view(), m.view()).unwrap();
    assert!(
        message(a.merge(&b))
            .starts_with("key 'done' was counted by both evaluators: merging would count it twice")
    );
    assert_eq!(
        message(a.merge(&session(4, None))),
        "cannot merge evaluators of different classes: ['class0', 'class1', 'class2'] (background=0, ignore_index=255) and ['class0', 'class1', 'class2', 'class3'] (background=0, ignore_index=None)"
    );
    let jaccard_only = Session::new(SessionOptions {
        metrics: MetricSet {
            jaccard: true,
            fwb: false,
        },
        ..a.options()
    })
    .unwrap();
    assert_eq!(
        message(a.merge(&jaccard_only)),
        "cannot merge evaluators that compute different measures (metrics, beta)"
    );
    assert_eq!(a.to_state_bytes().unwrap(), before);
}

#[test]
fn settings_outside_their_domain_are_refused_even_for_measures_not_computed() {
    for beta in [0.0, -2.0, f64::NAN, 1e101] {
        let mut o = SessionOptions::new(ClassSet::numbered(2).unwrap());
        o.metrics.fwb = false;
        o.fbeta.beta = beta;
        let e = Session::new(o).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("beta must be a positive number up to 1e100, not {beta}")
        );
    }
}

#[test]
fn without_per_image_values_the_csv_and_the_bootstrap_say_so() {
    let o = SessionOptions {
        keep_per_image: false,
        ..SessionOptions::new(ClassSet::numbered(2).unwrap())
    };
    let mut s = Session::new(o).unwrap();
    let m = Array2::<u16>::zeros((2, 2));
    s.update(Some("a"), m.view(), m.view()).unwrap();
    assert!(
        s.per_image_csv()
            .unwrap_err()
            .to_string()
            .contains("not kept")
    );
    let e = s.compute_with_bootstrap(&BootstrapOptions::default(), &Resampling::Images);
    assert!(e.unwrap_err().to_string().contains("keep_per_image=True"));
    // The keys are kept without records: a repeat is refused.
    assert!(message(s.update(Some("a"), m.view(), m.view())).contains("already counted"));
}

#[test]
fn reset_forgets_the_pairs_and_keeps_the_settings() {
    let mut s = session(3, Some(255));
    let m = mask(3, 4, 5, 3);
    s.update(Some("a"), m.view(), m.view()).unwrap();
    let first = s.compute();
    s.reset();
    assert!(s.is_empty() && s.records() == Some(&[][..]));
    assert_eq!(s.classes().ignore(), Some(255));
    s.update(Some("a"), m.view(), m.view()).unwrap();
    assert_eq!(s.compute(), first);
}

// -- states -----------------------------------------------------------------

#[test]
fn a_session_with_other_fbeta_settings_round_trips() {
    let o = SessionOptions {
        fbeta: FbetaParams {
            kernel_size: 5,
            sigma: 2.0,
            ..FbetaParams::default()
        },
        ..SessionOptions::new(ClassSet::numbered(3).unwrap())
    };
    let mut s = Session::new(o).unwrap();
    let (p, g) = (mask(1, 12, 10, 3), mask(2, 12, 10, 3));
    s.update(Some("a"), p.view(), g.view()).unwrap();
    let back = Session::from_state_bytes(&s.to_state_bytes().unwrap()).unwrap();
    assert_eq!(back.options(), s.options());
    assert_eq!(back.compute(), s.compute());
}

#[test]
fn tampered_states_are_refused_naming_what_is_wrong() {
    let mut s = session(3, None);
    let (p, g) = (mask(5, 6, 7, 3), mask(6, 6, 7, 3));
    s.update(None, p.view(), g.view()).unwrap();
    s.update(Some("a"), g.view(), p.view()).unwrap();
    let doc: Value = serde_json::from_slice(&s.to_state_bytes().unwrap()).unwrap();
    type Change = fn(&mut Value);
    let cases: [(Change, &str); 7] = [
        (|d| d["fbeta"]["kernel_size"] = 0.into(), "kernel size 0"),
        (|d| d["fbeta"]["beta"] = (-1.0).into(), "beta must be"),
        (|d| d["next_auto"] = u64::MAX.into(), "automatic counter"),
        (
            |d| d["keys"] = serde_json::json!(["a", "a"]),
            "a key appears twice",
        ),
        (
            |d| d["records"][0]["counts"][1]["tp"] = 1_000_000.into(),
            "do not add up to the counts",
        ),
        (
            |d| {
                d["records"][0]["key"] = "a".into();
                d["records"][0]["auto"] = false.into();
            },
            "key 'a' appears twice",
        ),
        (
            |d| d["records"][1]["fwb"][1]["fbeta"] = (-1.0).into(),
            "the record of key 'a'",
        ),
    ];
    for (change, want) in cases {
        let mut d = doc.clone();
        change(&mut d);
        let e = Session::from_state_bytes(&serde_json::to_vec(&d).unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("not an affmetrics evaluator state: "), "{e}");
        assert!(e.contains(want), "{want:?} not in {e}");
    }
    // A folder run's state (shards, a confusion matrix) inside the wrapper.
    let run = crate::state::SavedState::new(
        s.classes().clone(),
        Value::Null,
        Default::default(),
        Some("1/2".parse().unwrap()),
        4,
        s.accumulator().clone(),
    );
    let mut d = doc.clone();
    d["state"] = serde_json::to_value(&run).unwrap();
    let e = Session::from_state_bytes(&serde_json::to_vec(&d).unwrap()).unwrap_err();
    assert!(e.to_string().contains("a shard of a folder run"), "{e}");
    let mut d = doc.clone();
    let matrix = |p: &Array2<u16>, g: &Array2<u16>| {
        crate::metrics::confusion_matrix(p.view(), g.view(), 3, None).unwrap()
    };
    // A confusion matrix of one of the two pairs: not the counts' matrix.
    d["state"]["accumulator"]["matrix"] = serde_json::to_value(matrix(&p, &g)).unwrap();
    let e = Session::from_state_bytes(&serde_json::to_vec(&d).unwrap()).unwrap_err();
    assert!(
        e.to_string()
            .contains("its confusion matrix does not add up to its per-class counts"),
        "{e}"
    );
    let e = Session::from_state_bytes(b"{}").unwrap_err().to_string();
    assert!(
        e.starts_with("not an affmetrics evaluator state: missing field"),
        "{e}"
    );
}

// -- batches, threads, merges -----------------------------------------------

fn batch_in_pool(threads: usize, pred: &Array3<u16>, gt: &Array3<u16>) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut s = session(4, Some(255));
    pool.install(|| s.update_batch(None, pred.view(), gt.view()))
        .unwrap();
    s.to_state_bytes().unwrap()
}

#[test]
fn a_batch_gives_the_same_bytes_whatever_the_thread_count() {
    let preds: Vec<_> = (0..24).map(|i| mask(i, 17, 13, 4)).collect();
    let gts: Vec<_> = (0..24).map(|i| mask(100 + i, 17, 13, 4)).collect();
    let (pred, gt) = (batch(&preds), batch(&gts));
    let one = batch_in_pool(1, &pred, &gt);
    assert_eq!(batch_in_pool(2, &pred, &gt), one);
    assert_eq!(batch_in_pool(3, &pred, &gt), one);
}

#[test]
fn the_module_example_holds() {
    let mut s = session(3, None);
    let gt = array![[0u16, 1, 1], [0, 2, 2]];
    let pred = array![[0u16, 1, 0], [0, 2, 2]];
    s.update(Some("a"), pred.view(), gt.view()).unwrap();
    let doc = s.compute();
    assert_eq!(doc["classes"][1]["tp"], 1);
    assert_eq!(doc["classes"][1]["fn"], 1);
    assert_eq!(
        doc["config"]["classes"],
        serde_json::json!(["class0", "class1", "class2"])
    );
}

/// Pairs of one shape with an optional key each.
fn pairs() -> impl Strategy<Value = Vec<(Option<u8>, u64, u64)>> {
    prop::collection::vec(
        (prop::option::of(0u8..40), any::<u64>(), any::<u64>()),
        1..12,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// One batch, the pairs one by one, and two halves merged give the same
    /// state bytes, document and CSV (keys given to some pairs, automatic
    /// for the others).
    #[test]
    fn batch_equals_one_by_one_equals_merged_halves(pairs in pairs(), cut in 0usize..12) {
        let mut seen = std::collections::HashSet::new();
        // Given keys that repeat are left automatic (a repeat is refused).
        let keys: Vec<Option<String>> = pairs
            .iter()
            .map(|(k, _, _)| k.filter(|k| seen.insert(*k)).map(|k| format!("k{k}")))
            .collect();
        let preds: Vec<_> = pairs.iter().map(|(_, p, _)| mask(*p, 5, 6, 3)).collect();
        let gts: Vec<_> = pairs.iter().map(|(_, _, g)| mask(*g, 5, 6, 3)).collect();
        let mut one = session(3, None);
        for i in 0..pairs.len() {
            one.update(keys[i].as_deref(), preds[i].view(), gts[i].view()).unwrap();
        }
        let cut = cut.min(pairs.len());
        let mut halves = [session(3, None), session(3, None)];
        for i in 0..pairs.len() {
            halves[usize::from(i >= cut)]
                .update(keys[i].as_deref(), preds[i].view(), gts[i].view())
                .unwrap();
        }
        let [mut merged, second] = halves;
        merged.merge(&second).unwrap();
        prop_assert_eq!(merged.compute(), one.compute());
        prop_assert_eq!(merged.per_image_csv().unwrap(), one.per_image_csv().unwrap());
        prop_assert_eq!(merged.to_state_bytes().unwrap(), one.to_state_bytes().unwrap());
        // A batch takes keys for all pairs or for none.
        let (pred, gt) = (batch(&preds), batch(&gts));
        let all: Option<Vec<String>> = keys.iter().cloned().collect();
        let mut batched = session(3, None);
        batched.update_batch(all.as_deref(), pred.view(), gt.view()).unwrap();
        let mut single = session(3, None);
        for i in 0..pairs.len() {
            let key = all.as_ref().map(|k| k[i].as_str());
            single.update(key, preds[i].view(), gts[i].view()).unwrap();
        }
        prop_assert_eq!(batched.to_state_bytes().unwrap(), single.to_state_bytes().unwrap());
        prop_assert_eq!(batched.compute(), single.compute());
    }
}

// -- found by a hostile pass --------------------------------------------------

#[test]
fn views_of_any_layout_give_the_numbers_of_their_standard_copies() {
    let (p, g) = (mask(11, 7, 9, 3), mask(12, 7, 9, 3));
    let mut strided = session(3, None);
    strided.update(Some("t"), p.t(), g.t()).unwrap();
    let every_other = ndarray::s![.., ..;2];
    strided
        .update(Some("s"), p.slice(every_other), g.slice(every_other))
        .unwrap();
    let mut copied = session(3, None);
    let (pt, gt) = (p.t().to_owned(), g.t().to_owned());
    copied.update(Some("t"), pt.view(), gt.view()).unwrap();
    let (ps, gs) = (
        p.slice(every_other).to_owned(),
        g.slice(every_other).to_owned(),
    );
    copied.update(Some("s"), ps.view(), gs.view()).unwrap();
    assert_eq!(
        strided.to_state_bytes().unwrap(),
        copied.to_state_bytes().unwrap()
    );
}

#[test]
fn a_batch_whose_second_pair_would_overflow_the_counts_counts_nothing() {
    // A state one pixel short of 2⁶⁴ per class (Jaccard only, no records).
    let o = SessionOptions {
        metrics: MetricSet {
            jaccard: true,
            fwb: false,
        },
        keep_per_image: false,
        ..SessionOptions::new(ClassSet::numbered(2).unwrap())
    };
    let mut s = Session::new(o).unwrap();
    let m = Array2::<u16>::zeros((1, 1));
    s.update(Some("big"), m.view(), m.view()).unwrap();
    let mut doc: Value = serde_json::from_slice(&s.to_state_bytes().unwrap()).unwrap();
    let big = u64::MAX - 2;
    let counts = &mut doc["state"]["accumulator"]["confusion"]["counts"];
    counts[0] = serde_json::json!({"tp": big, "fp": 0, "fn": 0, "tn": 0});
    counts[1] = serde_json::json!({"tp": 0, "fp": 0, "fn": 0, "tn": big});
    // The confusion matrix the counts imply (the state is checked against it).
    doc["state"]["accumulator"]["matrix"]["cells"] = serde_json::json!([big, 0, 0, 0, 0, 0]);
    let mut s = Session::from_state_bytes(&serde_json::to_vec(&doc).unwrap()).unwrap();
    let before = s.to_state_bytes().unwrap();
    let two = Array2::<u16>::zeros((1, 2));
    let pair = batch(&[two.clone(), two.clone()]);
    let e = message(s.update_batch(None, pair.view(), pair.view()));
    assert!(e.starts_with("key '000001': "), "{e}");
    assert_eq!(s.to_state_bytes().unwrap(), before);
    // One pair still fits, exactly.
    s.update(None, two.view(), two.view()).unwrap();
    assert_eq!(s.len(), 2);
}

#[test]
fn the_matrix_and_the_means_over_images_are_those_of_the_library_and_merge_and_save() {
    let (gts, preds): (Vec<_>, Vec<_>) = (0..6)
        .map(|i| (mask(i, 5, 7, 4), mask(i + 100, 5, 7, 4)))
        .unzip();
    let mut whole = session(4, Some(255));
    let (mut a, mut b) = (session(4, Some(255)), session(4, Some(255)));
    let mut matrix = crate::metrics::ConfusionMatrix::new(4);
    let mut acc = Accumulator::new(4, MetricSet::default()).with_image_means();
    for (i, (p, g)) in preds.iter().zip(&gts).enumerate() {
        whole.update(None, p.view(), g.view()).unwrap();
        let half = if i % 2 == 0 { &mut a } else { &mut b };
        half.update(Some(&format!("k{i}")), p.view(), g.view())
            .unwrap();
        let m = crate::metrics::confusion_matrix(p.view(), g.view(), 4, Some(255)).unwrap();
        acc.add_image(m.class_counts().as_deref(), None).unwrap();
        matrix.add(&m).unwrap();
    }
    assert_eq!(whole.confusion_matrix().unwrap(), &matrix);
    let over = whole.summary_averaged(Average::Images).unwrap();
    let expected = acc.finish(whole.classes());
    // J, P, R and Dice (the session's F-beta is a mean over images anyway).
    let jprd = |m: &Option<PerMetric<Option<f64>>>| {
        m.as_ref()
            .map(|m| [m.jaccard, m.precision, m.recall, m.dice])
    };
    assert_eq!(
        jprd(&over.mean.mean_over_images),
        jprd(&expected.mean.mean_over_images)
    );
    for (ours, theirs) in over.classes.iter().zip(&expected.classes) {
        assert_eq!(jprd(&ours.mean_over_images), jprd(&theirs.mean_over_images));
    }
    assert!(over.mean.mean_over_images.is_some());
    assert_eq!(whole.summary().mean.mean_over_images, None);
    a.merge(&b).unwrap();
    assert_eq!(a.confusion_matrix().unwrap(), &matrix);
    let doc = |s: &Session| {
        s.compute_averaged(Average::Images, UndefinedAs::Skip, None)
            .unwrap()
    };
    assert_eq!(doc(&a)["mean"], doc(&whole)["mean"]);
    let back = Session::from_state_bytes(&a.to_state_bytes().unwrap()).unwrap();
    assert_eq!(back.confusion_matrix().unwrap(), &matrix);
    assert_eq!(doc(&back), doc(&a));
    // Means over images that the records do not add up to are refused.
    let mut state: Value = serde_json::from_slice(&a.to_state_bytes().unwrap()).unwrap();
    let means = &mut state["state"]["accumulator"]["image_means"]["jaccard"]["fwb_images"];
    let n = means[0].as_u64().unwrap();
    means[0] = serde_json::json!(n - 1);
    let e = Session::from_state_bytes(&serde_json::to_vec(&state).unwrap()).unwrap_err();
    assert!(
        e.to_string().contains("not an affmetrics evaluator state"),
        "{e}"
    );
}

#[test]
fn the_matrix_and_the_means_over_images_need_the_jaccard_family_and_a_session_that_counted_them() {
    let fwb_only = Session::new(SessionOptions {
        metrics: MetricSet {
            jaccard: false,
            fwb: true,
        },
        ..SessionOptions::new(ClassSet::numbered(3).unwrap())
    })
    .unwrap();
    assert_eq!(
        fwb_only.confusion_matrix().unwrap_err().to_string(),
        "the confusion matrix needs the confusion counts: include 'jaccard' in metrics="
    );
    let old = Session::from_state_bytes(&fixture("mixed.state")).unwrap();
    assert!(
        old.summary_averaged(Average::Images)
            .unwrap_err()
            .to_string()
            .starts_with("the means over images was not counted")
    );
    assert!(old.confusion_matrix().is_err());
    assert!(
        old.compute_averaged(Average::Dataset, UndefinedAs::Skip, None)
            .is_ok()
    );
}
