//! Per-image results on disk, both ways: the writers of the tidy long CSV
//! and of the legacy wide layout of the paper's evaluator
//! (docs/metrics.md §6), and the reader that detects either from its header
//! and gives back the records the accumulators and statistics take.

mod read;
mod record;
mod write;

pub use read::{
    Layout, PerImageTable, common_class_names, parse_per_image_csv, read_per_image_csv,
};
pub use record::ImageScores;
pub use write::{LegacyCsvWriter, LongCsvWriter};
