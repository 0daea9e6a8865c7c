//! Weighted F-beta against golden values from an independent SciPy
//! implementation (`scripts/golden_fbeta.py`, outputs committed under
//! `fixtures/`): every per-image value within 1e-9, for the reference
//! `weighted_fbeta` and for the fast label-mask path.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use affmetrics::metrics::ExactSum;
use affmetrics::{
    FbetaParams, metrics::FbetaResult, metrics::FbetaScratch, metrics::weighted_fbeta,
    metrics::weighted_fbeta_all, weighted_fbeta_class,
};
use ndarray::{Array2, Zip};
use serde_json::Value;

const TOL: f64 = 1e-9;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn decode(rle: &Value, h: usize, w: usize) -> Array2<u16> {
    let runs: Vec<u64> = rle
        .as_array()
        .expect("rle array")
        .iter()
        .map(|v| v.as_u64().expect("rle int"))
        .collect();
    let mut flat = Vec::with_capacity(h * w);
    for pair in runs.chunks_exact(2) {
        let v = u16::try_from(pair[0]).expect("label fits u16");
        flat.extend(std::iter::repeat_n(v, pair[1] as usize));
    }
    Array2::from_shape_vec((h, w), flat).expect("rle length is h*w")
}

/// `Y = [gt == c]`, `Ŷ = [pred == c]` with `Ŷ = 0` under the ignore id.
fn binary(
    gt: &Array2<u16>,
    pred: &Array2<u16>,
    c: u16,
    ignore: Option<u16>,
) -> (Array2<bool>, Array2<f64>) {
    let y = gt.mapv(|g| g == c);
    let p = Zip::from(pred).and(gt).map_collect(|&p, &g| {
        if p == c && Some(g) != ignore {
            1.0
        } else {
            0.0
        }
    });
    (y, p)
}

/// Largest absolute difference over the six values, or over the four of the
/// per-image dataset CSV.
fn max_diff(a: &FbetaResult, expected: &[f64]) -> f64 {
    let got: Vec<f64> = if expected.len() == 6 {
        vec![a.tpw, a.fpw, a.fnw, a.recall, a.precision, a.fbeta]
    } else {
        vec![a.tpw, a.fpw, a.fnw, a.fbeta]
    };
    got.iter()
        .zip(expected)
        .map(|(g, e)| (g - e).abs())
        .fold(0.0, f64::max)
}

fn parse_floats(fields: &[&str]) -> Vec<f64> {
    fields
        .iter()
        .map(|f| {
            f.parse::<f64>()
                .unwrap_or_else(|_| panic!("bad float {f:?}"))
        })
        .collect()
}

#[test]
fn random_cases_match_scipy() {
    let dir = fixtures().join("fbeta");
    let cases = std::fs::read_to_string(dir.join("cases.jsonl")).expect("cases.jsonl");
    let expected = std::fs::read_to_string(dir.join("expected.csv")).expect("expected.csv");
    // (id, class, beta, legacy) -> six values
    let mut want: BTreeMap<(String, u16, u64, bool), Vec<f64>> = BTreeMap::new();
    for line in expected.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f.len(), 10, "{line}");
        let beta: f64 = f[2].parse().expect("beta");
        let key = (
            f[0].to_string(),
            f[1].parse().expect("class"),
            beta.to_bits(),
            f[3] == "true",
        );
        want.insert(key, parse_floats(&f[4..]));
    }
    let (mut n_cases, mut checked, mut worst_ref, mut worst_fast) = (0, 0, 0.0f64, 0.0f64);
    let mut kinds = BTreeSet::new();
    let mut scratch = FbetaScratch::new();
    for line in cases.lines() {
        let case: Value = serde_json::from_str(line).expect("case json");
        n_cases += 1;
        let id = case["id"].as_str().expect("id").to_string();
        kinds.insert(case["kind"].as_str().expect("kind").to_string());
        let (h, w) = (
            case["height"].as_u64().expect("height") as usize,
            case["width"].as_u64().expect("width") as usize,
        );
        let gt = decode(&case["gt"], h, w);
        let ignore = case["ignore"].as_u64().map(|v| v as u16);
        let classes = case["classes"].as_u64().expect("classes") as usize;
        for pv in case["params"].as_array().expect("params") {
            let params = FbetaParams {
                beta: pv[0].as_f64().expect("beta"),
                legacy_beta: pv[1].as_bool().expect("legacy"),
                ..FbetaParams::default()
            };
            let key = |c: u16| (id.clone(), c, params.beta.to_bits(), params.legacy_beta);
            if let Some(map) = case.get("pred_map_u8") {
                let c = case["class"].as_u64().expect("class") as u16;
                let pred = decode(map, h, w).mapv(|v| f64::from(v) / 255.0);
                let r = weighted_fbeta(gt.mapv(|g| g == c).view(), pred.view(), &params)
                    .expect("valid input")
                    .expect("class present");
                let e = &want[&key(c)];
                worst_ref = worst_ref.max(max_diff(&r, e));
                checked += 1;
                continue;
            }
            let pred = decode(&case["pred"], h, w);
            let all = weighted_fbeta_all(
                pred.view(),
                gt.view(),
                classes,
                ignore,
                &params,
                &mut scratch,
            )
            .expect("valid input");
            for c in 0..classes as u16 {
                let fast =
                    weighted_fbeta_class(pred.view(), gt.view(), c, ignore, &params, &mut scratch)
                        .expect("valid input");
                assert_eq!(fast, all[usize::from(c)], "{id} class {c}: all vs class");
                let (y, p) = binary(&gt, &pred, c, ignore);
                let reference = weighted_fbeta(y.view(), p.view(), &params).expect("valid input");
                match (want.get(&key(c)), fast, reference) {
                    (Some(e), Some(f), Some(r)) => {
                        worst_fast = worst_fast.max(max_diff(&f, e));
                        worst_ref = worst_ref.max(max_diff(&r, e));
                        checked += 1;
                    }
                    (None, None, None) => {}
                    other => panic!("{id} class {c}: presence differs: {other:?}"),
                }
            }
        }
    }
    assert!(n_cases >= 200, "only {n_cases} cases");
    assert_eq!(checked, want.len(), "every expected row checked");
    for k in [
        "blob", "border", "line", "pixel", "full", "noise", "ties", "ignore", "map", "beta",
    ] {
        assert!(kinds.contains(k), "no {k} case");
    }
    eprintln!(
        "{n_cases} cases, {checked} rows; max |diff| reference {worst_ref:e}, fast {worst_fast:e}"
    );
    assert!(
        worst_ref <= TOL && worst_fast <= TOL,
        "reference {worst_ref:e}, fast {worst_fast:e}"
    );
}

/// `gt/<key>.png` with its `pred/<key>.(png|npy)`, sorted by key.
fn umd_pairs() -> Vec<(String, PathBuf, PathBuf)> {
    let root = fixtures().join("umd-mini");
    let mut out = Vec::new();
    let mut stack = vec![root.join("gt")];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("read_dir") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let rel = path
                .strip_prefix(root.join("gt"))
                .expect("under gt")
                .with_extension("");
            let key = rel.to_string_lossy().replace('\\', "/");
            let pred = ["png", "npy"]
                .iter()
                .map(|e| root.join("pred").join(&rel).with_extension(e))
                .find(|p| p.exists())
                .unwrap_or_else(|| panic!("no prediction for {key}"));
            out.push((key, path, pred));
        }
    }
    out.sort();
    out
}

#[test]
fn umd_mini_matches_scipy() {
    let expected_dir = fixtures().join("umd-mini").join("expected");
    let csv = std::fs::read_to_string(expected_dir.join("fbeta_per_image.csv")).expect("csv");
    let mut want: BTreeMap<(String, u16), Vec<f64>> = BTreeMap::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        want.insert(
            (f[0].to_string(), f[1].parse().expect("class")),
            parse_floats(&f[2..]),
        );
    }
    let params = FbetaParams::default();
    let mut scratch = FbetaScratch::new();
    let mut per_class: Vec<Vec<f64>> = vec![Vec::new(); 8];
    let (mut rows, mut worst) = (0, 0.0f64);
    let pairs = umd_pairs();
    assert_eq!(pairs.len(), 20);
    for (key, gt_path, pred_path) in &pairs {
        let gt = affmetrics::read_mask(gt_path).expect("gt");
        let pred = affmetrics::read_mask(pred_path).expect("pred");
        let all = weighted_fbeta_all(pred.view(), gt.view(), 8, None, &params, &mut scratch)
            .expect("valid input");
        for (c, fast) in all.iter().enumerate() {
            let c16 = c as u16;
            let (y, p) = binary(&gt, &pred, c16, None);
            let reference = weighted_fbeta(y.view(), p.view(), &params).expect("valid input");
            match (want.get(&(key.clone(), c16)), fast, reference) {
                (Some(e), Some(f), Some(r)) => {
                    worst = worst.max(max_diff(f, e)).max(max_diff(&r, e));
                    per_class[c].push(f.fbeta);
                    rows += 1;
                }
                (None, None, None) => {}
                other => panic!("{key} class {c}: presence differs: {other:?}"),
            }
        }
    }
    assert_eq!(rows, want.len());
    eprintln!("umd-mini: {rows} rows, max |diff| {worst:e}");
    assert!(worst <= TOL, "max |diff| {worst:e}");

    // Dataset means: exact sum of the per-image values, divided once.
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(expected_dir.join("fbeta_summary.json")).expect("summary"),
    )
    .expect("json");
    let mean = |vals: &[f64]| {
        (!vals.is_empty()).then(|| {
            let mut s = ExactSum::default();
            vals.iter().for_each(|&v| s.add(v).expect("a finite value"));
            s.value() / vals.len() as f64
        })
    };
    let class_means: Vec<Option<f64>> = per_class.iter().map(|v| mean(v)).collect();
    for (c, got) in class_means.iter().enumerate() {
        let entry = &summary["classes"][c];
        assert_eq!(entry["images"].as_u64(), Some(per_class[c].len() as u64));
        match (got, entry["fwb"].as_f64()) {
            (Some(g), Some(e)) => assert!((g - e).abs() <= TOL, "class {c}: {g} vs {e}"),
            (None, None) => {}
            other => panic!("class {c}: {other:?}"),
        }
    }
    let defined: Vec<f64> = class_means[1..].iter().flatten().copied().collect();
    let overall = mean(&defined).expect("some class defined");
    let e = summary["mean"]["fwb"].as_f64().expect("mean");
    assert!((overall - e).abs() <= TOL, "mean {overall} vs {e}");
}
