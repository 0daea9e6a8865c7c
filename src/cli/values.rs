//! The value enums of the options (`--format`, `--metrics`, `--preset`,
//! `--average`, …) and their library counterparts.

use clap::ValueEnum;

use affmetrics::Preset;
use affmetrics::report::Format;
use affmetrics::run::MeasureList;

/// Output formats on stdout.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Aligned text table, percent with two decimals.
    Table,
    /// Markdown table, percent with two decimals.
    Markdown,
    /// CSV with fractions at full precision.
    Csv,
    /// The JSON summary document.
    Json,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Self {
        match f {
            FormatArg::Table => Format::Table,
            FormatArg::Markdown => Format::Markdown,
            FormatArg::Csv => Format::Csv,
            FormatArg::Json => Format::Json,
        }
    }
}

/// A dataset-level measure, by the names users type (`iou` and `miou` are
/// the Jaccard index, `fbw` and `wfm` the weighted F-beta, as other
/// evaluators call them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MetricArg {
    /// Jaccard index (IoU).
    #[value(alias = "iou", alias = "miou", alias = "j")]
    Jaccard,
    /// Precision.
    #[value(alias = "p")]
    Precision,
    /// Recall.
    #[value(alias = "r")]
    Recall,
    /// Dice (F1).
    #[value(alias = "f1")]
    Dice,
    /// Weighted F-beta.
    #[value(alias = "fbw", alias = "wfm", alias = "fbeta", alias = "wfb")]
    Fwb,
}

/// A measure of a comparison table or a per-class plot: the region
/// measures of [`MetricArg`] and the boundary measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MeasureArg {
    /// Jaccard index (IoU).
    #[value(alias = "iou", alias = "miou", alias = "j")]
    Jaccard,
    /// Precision.
    #[value(alias = "p")]
    Precision,
    /// Recall.
    #[value(alias = "r")]
    Recall,
    /// Dice (F1).
    #[value(alias = "f1")]
    Dice,
    /// Weighted F-beta.
    #[value(alias = "fbw", alias = "wfm", alias = "fbeta", alias = "wfb")]
    Fwb,
    /// Boundary IoU (summaries of `--metrics …,boundary` runs).
    #[value(name = "boundary-iou", alias = "biou", alias = "boundary_iou")]
    BoundaryIou,
    /// Boundary F-score (likewise).
    #[value(alias = "boundary-f")]
    Bf,
    /// HD95, a distance: the smallest is best (likewise).
    Hd95,
    /// ASSD, a distance: the smallest is best (likewise).
    Assd,
}

impl From<MeasureArg> for affmetrics::compare::Measure {
    fn from(m: MeasureArg) -> Self {
        use affmetrics::compare::Measure;
        use affmetrics::summary::Metric;
        match m {
            MeasureArg::Jaccard => Measure::Region(Metric::Jaccard),
            MeasureArg::Precision => Measure::Region(Metric::Precision),
            MeasureArg::Recall => Measure::Region(Metric::Recall),
            MeasureArg::Dice => Measure::Region(Metric::Dice),
            MeasureArg::Fwb => Measure::Region(Metric::Fwb),
            MeasureArg::BoundaryIou => Measure::BoundaryIou,
            MeasureArg::Bf => Measure::Bf,
            MeasureArg::Hd95 => Measure::Hd95,
            MeasureArg::Assd => Measure::Assd,
        }
    }
}

/// A measure a sweep tabulates and `plot sweep` draws against scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CurveArg {
    /// Jaccard index (IoU).
    #[value(alias = "iou", alias = "miou", alias = "j")]
    Jaccard,
    /// Precision.
    #[value(alias = "p")]
    Precision,
    /// Recall.
    #[value(alias = "r")]
    Recall,
    /// Dice (F1).
    #[value(alias = "f1")]
    Dice,
    /// Weighted F-beta.
    #[value(alias = "fbeta", alias = "wfb", alias = "fbw", alias = "wfm")]
    Fwb,
    /// Boundary IoU (needs boundary in --metrics).
    #[value(name = "boundary-iou", alias = "biou", alias = "boundary_iou")]
    BoundaryIou,
    /// Boundary F-score (needs boundary in --metrics).
    #[value(alias = "boundary-f")]
    Bf,
}

impl From<CurveArg> for affmetrics::sweep::CurveMeasure {
    fn from(m: CurveArg) -> Self {
        use affmetrics::summary::Metric;
        use affmetrics::sweep::CurveMeasure;
        match m {
            CurveArg::Jaccard => CurveMeasure::Measure(Metric::Jaccard),
            CurveArg::Precision => CurveMeasure::Measure(Metric::Precision),
            CurveArg::Recall => CurveMeasure::Measure(Metric::Recall),
            CurveArg::Dice => CurveMeasure::Measure(Metric::Dice),
            CurveArg::Fwb => CurveMeasure::Measure(Metric::Fwb),
            CurveArg::BoundaryIou => CurveMeasure::BoundaryIou,
            CurveArg::Bf => CurveMeasure::BoundaryF,
        }
    }
}

impl From<MetricArg> for affmetrics::summary::Metric {
    fn from(m: MetricArg) -> Self {
        use affmetrics::summary::Metric;
        match m {
            MetricArg::Jaccard => Metric::Jaccard,
            MetricArg::Precision => Metric::Precision,
            MetricArg::Recall => Metric::Recall,
            MetricArg::Dice => Metric::Dice,
            MetricArg::Fwb => Metric::Fwb,
        }
    }
}

/// Preset class sets, each with its dataset's conventions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// UMD: 8 classes (background, grasp, cut, scoop, contain, pound,
    /// support, wrap-grasp); background 0 left out of the mean; no ignore id.
    Umd,
    /// CHOC-AFF / hand-occluded sets: 4 classes (background, graspable,
    /// contain, arm); background 0 left out of the mean; no ignore id.
    Choc,
    /// Cityscapes: the 19 train ids (road … bicycle); ignore 255; no
    /// background: every class, road included, counts in the mean. Masks
    /// hold train ids (`*_labelTrainIds.png`); annotations in label ids need
    /// `--label-map` (it rewrites annotations only, by default); add
    /// `--label-map-on both` when the predictions are in label ids too, as
    /// cityscapesScripts expects them (see docs/metrics.md).
    Cityscapes,
    /// ADE20K: 150 classes (wall … flag); reduce-zero-label (annotation 0
    /// becomes the ignore id 255, every other id − 1, as mmseg reads
    /// ADE20K; predictions are taken as already in 0..=149); no background.
    Ade20k,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Umd => Preset::Umd,
            PresetArg::Choc => Preset::Choc,
            PresetArg::Cityscapes => Preset::Cityscapes,
            PresetArg::Ade20k => Preset::Ade20k,
        }
    }
}

/// `--average`: dataset-level values, means over images, or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum AverageArg {
    /// Sum the counts over images, then divide (the paper's and mmseg's
    /// numbers).
    Dataset,
    /// The mean of each image's value over the images where it is defined
    /// (e.g. J over the images that annotate or predict the class).
    Images,
    /// Both, each under its own name.
    Both,
}

/// `--undefined-as`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UndefinedArg {
    /// Left out (n/a).
    Skip,
    /// Counted as 0.
    Zero,
}

/// A measure name of `--metrics`: clap's spelling of the library's
/// vocabulary ([`affmetrics::run::MeasureList`], which gives the meaning;
/// a test holds the two lists of names and aliases equal).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MetricSetArg {
    /// Jaccard index, precision, recall, Dice, confusion counts.
    #[value(alias = "j", alias = "iou", alias = "miou")]
    Jaccard,
    /// Weighted F-beta.
    #[value(alias = "fbeta", alias = "fbw", alias = "wfb", alias = "wfm")]
    Fwb,
    /// Jaccard and F-beta (not the boundary measures).
    All,
    /// The boundary measures: Boundary IoU, boundary F, HD95, ASSD.
    Boundary,
    /// Boundary IoU alone, of the boundary measures (`boundary` includes it).
    #[value(name = "boundary-iou", alias = "biou")]
    BoundaryIou,
    /// Nothing: read and validate only.
    None,
}

/// What a `--metrics` list asks for, read by the library.
pub fn measure_list(list: &[MetricSetArg]) -> MeasureList {
    let names = list
        .iter()
        .filter_map(|m| m.to_possible_value())
        .map(|v| v.get_name().to_string());
    // Every clap name is one of the library's (`metric_names_are_the_library_s`).
    MeasureList::parse(names).unwrap_or_else(|e| unreachable!("{e:?}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--metrics` accepts exactly the library's names and aliases, each
    /// meaning what the library reads it as.
    #[test]
    fn metric_names_are_the_library_s() {
        let spelled = |v: &clap::builder::PossibleValue| {
            let mut names: Vec<String> = v.get_name_and_aliases().map(str::to_string).collect();
            names.sort();
            names
        };
        let clap: Vec<Vec<String>> = MetricSetArg::value_variants()
            .iter()
            .filter_map(|m| m.to_possible_value())
            .map(|v| spelled(&v))
            .collect();
        let library: Vec<Vec<String>> = MeasureList::vocabulary()
            .map(|n| {
                let mut names: Vec<String> = std::iter::once(n.name)
                    .chain(n.aliases.iter().copied())
                    .map(str::to_string)
                    .collect();
                names.sort();
                names
            })
            .collect();
        assert_eq!(clap, library);
        for m in MetricSetArg::value_variants() {
            let v = m.to_possible_value().unwrap();
            for alias in v.get_name_and_aliases() {
                let by_clap = MetricSetArg::from_str(alias, false).unwrap();
                assert_eq!(by_clap, *m);
                assert_eq!(
                    measure_list(&[by_clap]),
                    MeasureList::parse([alias]).unwrap()
                );
            }
        }
    }
}
