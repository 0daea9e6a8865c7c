//! the statistics functions (`bootstrap`, `compare_paired`, `occupancy_bins`) against the independent NumPy implementation in
//! `scripts/golden_bootstrap.py` (outputs in `fixtures/stats/expected`).
//!
//! Seeds cannot match across languages, so resampled quantities are checked
//! statistically, with the tolerances the script derives and records next to
//! each value (see `fixtures/stats/README.md`): an interval endpoint must lie
//! in the band of NumPy's replicate quantiles whose rank is within 4.5
//! standard errors of the endpoint's level; p-values and counts of defined
//! resamples within 4.5 standard errors of a difference of two binomial
//! estimates. Point estimates and occupancy bins must agree exactly.

use std::path::PathBuf;

use serde_json::Value;

use affmetrics::BootstrapOptions;
use affmetrics::ClassSet;
use affmetrics::Metric;
use affmetrics::{
    bootstrap, stats::BinEdges, stats::Estimate, stats::PairedOptions, stats::compare_paired,
    stats::occupancy_bins,
};
use affmetrics::{per_image::PerImageTable, per_image::read_per_image_csv};

fn path(name: &str) -> PathBuf {
    crate::common::root().join("fixtures/stats").join(name)
}

fn expected(name: &str) -> Value {
    let text = std::fs::read_to_string(path(&format!("expected/{name}"))).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn table(name: &str) -> (PerImageTable, ClassSet) {
    let t = read_per_image_csv(&path(name)).unwrap();
    let classes = ClassSet::named(t.class_names.clone().unwrap()).unwrap();
    (t, classes)
}

/// A number written by the script: a string holding Python's `repr` (parsed
/// exactly here), or `null`.
fn opt(v: &Value) -> Option<f64> {
    match v {
        Value::Null => None,
        Value::String(s) => Some(s.parse().unwrap()),
        Value::Number(n) => n.as_f64(),
        other => panic!("not a number: {other}"),
    }
}

fn num(v: &Value) -> f64 {
    opt(v).unwrap()
}

fn band(v: &Value) -> (f64, f64) {
    (num(&v[0]), num(&v[1]))
}

/// Checks one estimate against a NumPy entry `{value, lo, hi, lo_band,
/// hi_band, defined, defined_tol}`; returns the number of checks made.
fn check_estimate(what: &str, got: &Estimate, want: &Value) -> usize {
    assert_eq!(got.value, opt(&want["value"]), "{what}: point estimate");
    let (d, tol) = (num(&want["defined"]), num(&want["defined_tol"]));
    assert!(
        (got.defined as f64 - d).abs() <= tol,
        "{what}: defined in {} resamples, NumPy {d} ± {tol}",
        got.defined
    );
    match (got.ci, want["lo"].is_null()) {
        (None, true) => 1,
        (Some(ci), false) => {
            let (l0, l1) = band(&want["lo_band"]);
            let (h0, h1) = band(&want["hi_band"]);
            assert!(
                l0 <= ci.lo && ci.lo <= l1,
                "{what}: lower end {} outside NumPy's band [{l0}, {l1}] (NumPy {})",
                ci.lo,
                want["lo"]
            );
            assert!(
                h0 <= ci.hi && ci.hi <= h1,
                "{what}: upper end {} outside NumPy's band [{h0}, {h1}] (NumPy {})",
                ci.hi,
                want["hi"]
            );
            3
        }
        (got, _) => panic!("{what}: interval {got:?}, NumPy {want}"),
    }
}

fn rows<'a>(classes: &'a ClassSet) -> impl Iterator<Item = (Option<usize>, &'a str, Metric)> + 'a {
    (0..classes.len())
        .map(|c| (Some(c), classes.name(c)))
        .chain([(None, "mean")])
        .flat_map(|(c, n)| Metric::ALL.iter().map(move |&m| (c, n, m)))
}

#[test]
fn bootstrap_intervals_agree_with_numpy() {
    let mut checks = 0;
    for (csv, json) in [
        ("umd_a.csv", "bootstrap_umd_a.json"),
        ("synth_a.csv", "bootstrap_synth_a.json"),
    ] {
        let (t, classes) = table(csv);
        let want = expected(json);
        let n = want["resamples"].as_u64().unwrap() as usize;
        let opts = BootstrapOptions {
            resamples: n,
            level: num(&want["level"]),
            seed: 11,
        };
        let b = bootstrap(&t.images, &classes, t.metrics, &opts).unwrap();
        assert_eq!(b.images, want["images"].as_u64().unwrap() as usize);
        // The point estimates are the summary's, which aggregate reproduces.
        assert_eq!(b.summary, t.accumulate().unwrap().finish(&classes));
        for (c, name, m) in rows(&classes) {
            let got = match c {
                Some(c) => b.class(c, m),
                None => b.mean(m),
            };
            let what = format!("{csv} {name} {}", m.name());
            checks += check_estimate(&what, got, &want["values"][name][m.name()]);
        }
    }
    assert!(checks > 150, "{checks}");
}

#[test]
fn paired_differences_and_p_values_agree_with_numpy() {
    for (a, b, json) in [
        ("umd_a.csv", "umd_b.csv", "paired_umd.json"),
        ("synth_a.csv", "synth_b.csv", "paired_synth.json"),
    ] {
        let (ta, classes) = table(a);
        let (tb, _) = table(b);
        let want = expected(json);
        let opts = PairedOptions {
            resamples: want["resamples"].as_u64().unwrap() as usize,
            permutations: want["permutations"].as_u64().unwrap() as usize,
            level: num(&want["level"]),
            seed: 5,
        };
        let r = compare_paired(&ta.images, &tb.images, &classes, ta.metrics, &opts).unwrap();
        assert_eq!(r.a, ta.accumulate().unwrap().finish(&classes));
        assert_eq!(r.b, tb.accumulate().unwrap().finish(&classes));
        let mut p_checked = 0;
        for (c, name, m) in rows(&classes) {
            let d = match c {
                Some(c) => r.class(c, m),
                None => r.mean(m),
            };
            let w = &want["values"][name][m.name()];
            let what = format!("{json} {name} {}", m.name());
            assert_eq!(d.a.value, opt(&w["a"]), "{what}: A");
            assert_eq!(d.b.value, opt(&w["b"]), "{what}: B");
            check_estimate(&what, &d.diff, &w["diff"]);
            for (got, key) in [
                (d.p_bootstrap, "p_bootstrap"),
                (d.p_permutation, "p_permutation"),
            ] {
                match (got, opt(&w[key])) {
                    (None, None) => {}
                    (Some(g), Some(e)) => {
                        let tol = num(&w[format!("{key}_tol")]);
                        assert!((g - e).abs() <= tol, "{what}: {key} {g}, NumPy {e} ± {tol}");
                        p_checked += 1;
                    }
                    other => panic!("{what}: {key} {other:?}"),
                }
            }
        }
        assert!(p_checked >= 40, "{json}: {p_checked}");
    }
}

fn occupancies(name: &str) -> Vec<(String, f64)> {
    let text = std::fs::read_to_string(path(name)).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let (k, v) = l.split_once(',').unwrap();
            (k.to_string(), v.parse::<f64>().unwrap())
        })
        .collect()
}

#[test]
fn occupancy_bins_agree_with_numpy_exactly() {
    for (csv, occ, json) in [
        ("umd_a.csv", "umd_occupancy.csv", "bins_umd.json"),
        ("synth_a.csv", "synth_occupancy.csv", "bins_synth.json"),
    ] {
        let (t, classes) = table(csv);
        let occ = occupancies(occ);
        let keys: Vec<&str> = t.images.iter().map(|im| im.key.as_str()).collect();
        assert_eq!(keys, occ.iter().map(|o| o.0.as_str()).collect::<Vec<_>>());
        let values: Vec<f64> = occ.iter().map(|o| o.1).collect();
        let want = expected(json);
        let edges: Vec<f64> = want["edges"].as_array().unwrap().iter().map(num).collect();
        let r = occupancy_bins(
            &t.images,
            &values,
            &BinEdges::new(edges).unwrap(),
            &classes,
            t.metrics,
        )
        .unwrap();
        let outside: Vec<&str> = r.outside.iter().map(|o| o.0.as_str()).collect();
        let want_outside: Vec<&str> = want["outside"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        assert_eq!(outside, want_outside, "{json}");
        let total: usize = r.bins.iter().map(|b| b.images).sum();
        assert_eq!(total + r.outside.len(), t.images.len());
        for (bin, w) in r.bins.iter().zip(want["bins"].as_array().unwrap()) {
            assert_eq!(bin.images as u64, w["images"].as_u64().unwrap());
            let members: Vec<&str> = bin.members.iter().map(|&i| keys[i]).collect();
            let want_keys: Vec<&str> = w["keys"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap())
                .collect();
            assert_eq!(members, want_keys);
            for (c, name, m) in rows(&classes) {
                let got = match c {
                    Some(c) => bin.summary.classes[c].value(m),
                    None => bin.summary.mean.value(m),
                };
                assert_eq!(
                    got,
                    opt(&w["values"][name][m.name()]),
                    "{json} bin [{}, {}] {name} {}",
                    bin.lo,
                    bin.hi,
                    m.name()
                );
            }
        }
    }
}

#[test]
fn occupancy_of_the_fixture_annotations_matches_numpy() {
    // The occupancies the bins above use, recomputed from the annotation
    // masks with `affmetrics::occupancy` (the function; object set: every class but 0).
    use affmetrics::{occupancy, occupancy::ObjectSet};
    let objects = ObjectSet::non_background(Some(0), None);
    for (key, want) in occupancies("umd_occupancy.csv") {
        let gt = crate::common::root()
            .join("fixtures/umd-mini/gt")
            .join(format!("{key}.png"));
        let mask = affmetrics::read_mask(&gt).unwrap();
        assert_eq!(occupancy(mask.view(), &objects), Some(want), "{key}");
    }
}

/// `adjust_p_values` against statsmodels' `multipletests`
/// (`scripts/golden_multipletests.py`): equal to the last bit.
#[test]
fn adjusted_p_values_equal_statsmodels() {
    let doc = expected("multipletests.json");
    let parse = |v: &Value| -> Vec<Option<f64>> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().map(|s| s.parse::<f64>().unwrap()))
            .collect()
    };
    let families = doc["families"].as_array().unwrap();
    assert!(families.len() >= 9);
    for f in families {
        let p = parse(&f["p"]);
        for (key, c) in [
            ("holm", affmetrics::stats::Correction::Holm),
            ("bonferroni", affmetrics::stats::Correction::Bonferroni),
        ] {
            assert_eq!(
                affmetrics::stats::adjust_p_values(&p, c),
                parse(&f[key]),
                "{key} of {p:?}"
            );
        }
        assert_eq!(
            affmetrics::stats::adjust_p_values(&p, affmetrics::stats::Correction::None),
            p
        );
    }
}
