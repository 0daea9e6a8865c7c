//! A custom evaluator built from the library: pair two folders, score each
//! image with the same measures as `affmetrics score`, keep the five worst
//! images by mean IoU, and print the dataset-level Jaccard per class.
//!
//! ```text
//! cargo run --release --example custom_evaluator -- fixtures/umd-mini/pred fixtures/umd-mini/gt
//! ```

use std::path::PathBuf;

use affmetrics::MetricSet;
use affmetrics::{ClassSet, EvalOptions, Evaluator, PairOptions, Preset, pair_directories};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).map(PathBuf::from);
    let (Some(pred), Some(gt)) = (args.next(), args.next()) else {
        eprintln!("usage: custom_evaluator PRED_DIR GT_DIR");
        std::process::exit(2);
    };
    let classes = ClassSet::preset(Preset::Umd);
    let pairing = pair_directories(&pred, &gt, &PairOptions::default())?;
    let evaluator = Evaluator::new(EvalOptions {
        classes: classes.clone(),
        metrics: MetricSet {
            jaccard: true,
            fwb: false,
        },
        fbeta: Default::default(),
        occupancy: None,
        max_pixels: affmetrics::DEFAULT_MAX_PIXELS,
        confusion_matrix: false,
        image_means: false,
        labels: Default::default(),
    });

    // Per-image records stream in key order; keep what this evaluator wants.
    let mut per_image: Vec<(String, f64)> = Vec::new();
    let acc = evaluator.run(&pairing.pairs, &|| {}, |rec| {
        if let Some(counts) = &rec.counts {
            let ious: Vec<f64> = classes
                .foreground()
                .filter_map(|c| counts[c].jaccard())
                .collect();
            if !ious.is_empty() {
                per_image.push((
                    rec.key.clone(),
                    ious.iter().sum::<f64>() / ious.len() as f64,
                ));
            }
        }
        Ok(())
    })?;

    per_image.sort_by(|a, b| a.1.total_cmp(&b.1));
    println!("worst images by mean per-image IoU:");
    for (key, iou) in per_image.iter().take(5) {
        println!("  {key:<40} {:6.2}", 100.0 * iou);
    }

    let summary = acc.finish(&classes);
    println!("\ndataset Jaccard per class ({} images):", summary.images);
    for c in summary.classes.iter().filter(|c| !c.background) {
        match c.values.jaccard {
            Some(j) => println!("  {:<12} {:6.2}", c.name, 100.0 * j),
            None => println!("  {:<12}    n/a", c.name),
        }
    }
    Ok(())
}
