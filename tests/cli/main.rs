//! Every integration test in one binary (one link instead of fourteen), one
//! module per area, as ripgrep does; `common` holds the shared helpers.

mod common;

mod aggregate_merge;
mod api_accumulate;
mod api_errors;
mod boundary_golden;
mod boundary_iou_only;
mod boundary_outputs;
mod compare_sweep;
mod confusion_cli;
mod fault_matrix;
mod fbeta_parity;
mod groups_cli;
mod groups_golden;
mod merge_content;
mod occupancy_cli;
#[cfg(feature = "plot")]
mod overlay_cli;
#[cfg(feature = "plot")]
mod plot_cli;
#[cfg(feature = "plot")]
mod plot_outputs;
#[cfg(feature = "plot")]
mod plot_render;
#[cfg(feature = "plot")]
mod plot_tex;
#[cfg(feature = "plot")]
mod report_cli;
mod rescale_cli;
mod score_errors;
mod score_golden;
mod score_infer;
mod score_stats;
mod semseg_golden;
mod shell_cli;
mod sod_cli;
mod sod_golden;
mod stats_cli;
mod stats_golden;
mod stats_properties;
mod worst_cli;
