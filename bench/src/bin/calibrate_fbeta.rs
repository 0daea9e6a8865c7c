//! `calibrate_fbeta PRED_DIR GT_DIR CLASSES [PAIRS] [REPEATS]`
//!
//! Times the two exact evaluations of weighted F-beta — dense (distance
//! transform and filter over the crop) and sparse (only at the disagreeing
//! pixels) — on every class-image of the first PAIRS pairs (default 300),
//! each the fastest of REPEATS runs (default 3), one thread, and prints one
//! CSV row per class-image: `missed,false_pos,crop_area,sparse_ns,dense_ns`.
//! `scripts/bench/calibrate.py` fits the cost model's constants to them.

use std::path::{Path, PathBuf};
use std::time::Instant;

use affmetrics::{
    FbetaParams, metrics::FbetaPath, metrics::FbetaScratch, metrics::fbeta_cost_inputs, read_mask,
    weighted_fbeta_class,
};

fn masks(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: calibrate_fbeta PRED_DIR GT_DIR CLASSES [PAIRS] [REPEATS]");
        std::process::exit(2);
    }
    let (pred_dir, gt_dir) = (PathBuf::from(&args[1]), PathBuf::from(&args[2]));
    let classes: u16 = args[3].parse().expect("CLASSES is a number");
    let pairs: usize = args
        .get(4)
        .map_or(300, |a| a.parse().expect("PAIRS is a number"));
    let repeats: usize = args
        .get(5)
        .map_or(3, |a| a.parse().expect("REPEATS is a number"));
    let params = FbetaParams::default();
    let mut scratch = FbetaScratch::new();
    println!("missed,false_pos,crop_area,sparse_ns,dense_ns");
    for gt_path in masks(&gt_dir).into_iter().take(pairs) {
        let pred_path = pred_dir.join(gt_path.file_name().expect("a file name"));
        let gt = read_mask(&gt_path).unwrap_or_else(|e| panic!("{e}"));
        let pred = read_mask(&pred_path).unwrap_or_else(|e| panic!("{e}"));
        for class in 0..classes {
            let (pv, gv) = (pred.view(), gt.view());
            let Some((missed, false_pos, area)) =
                fbeta_cost_inputs(pv, gv, class, None, &params, &mut scratch)
            else {
                continue;
            };
            let mut time = |path| {
                scratch.set_path(path);
                (0..repeats)
                    .map(|_| {
                        let t = Instant::now();
                        let r = weighted_fbeta_class(pv, gv, class, None, &params, &mut scratch)
                            .expect("valid input");
                        let ns = t.elapsed().as_nanos();
                        std::hint::black_box(r);
                        ns
                    })
                    .min()
                    .unwrap_or(0)
            };
            let (sparse, dense) = (time(FbetaPath::Sparse), time(FbetaPath::Dense));
            println!("{missed},{false_pos},{area},{sparse},{dense}");
        }
    }
}
