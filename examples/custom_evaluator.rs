//! A custom evaluator built from the library: pair two folders, score each
//! image with the same measures as `affmetrics score`, keep the five worst
//! images by mean IoU (the library's [`WorstImages`], as `score --worst`),
//! and print the dataset-level Jaccard per class.
//!
//! ```text
//! cargo run --release --example custom_evaluator -- fixtures/umd-mini/pred fixtures/umd-mini/gt
//! ```

use std::path::PathBuf;

use affmetrics::{ClassSet, EvalOptions, Evaluator, PairOptions, Preset, pair_directories};
use affmetrics::{Metric, MetricSet, WorstImages};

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
        ..EvalOptions::new(classes.clone())
    });

    // Per-image records stream in key order; keep the five worst.
    let mut worst = WorstImages::new(&classes, evaluator.options().metrics, 5);
    let acc = evaluator.run(&pairing.pairs, &|| {}, |rec| {
        worst.add(&rec.key, rec.counts.as_deref(), None);
        Ok(())
    })?;

    println!("worst images by mean per-image IoU:");
    if let Some(overall) = worst.lists(Metric::Jaccard).last() {
        for im in &overall.images {
            println!("  {:<40} {:6.2}", im.key, 100.0 * im.value);
        }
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
