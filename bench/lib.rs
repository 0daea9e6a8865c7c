//! Criterion benchmarks of affmetrics: `cargo bench -p affmetrics-bench`
//! (`--bench kernels` for the per-image measures, `--bench stats` for the
//! bootstrap and paired tests). This crate has no code of its own.
