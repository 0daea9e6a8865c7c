//! The values `plot classes` and `plot sweep` draw, read from summary and
//! compare JSONs or sweep CSVs: per model a value per category, told apart
//! as a number, undefined (marked n/a) or absent (not drawn), and, with
//! `--intervals`, the bootstrap interval of each.

use std::path::{Path, PathBuf};

use affmetrics::compare::Measure;
use affmetrics::plot::{Series, Value};

use super::common::CliError;

fn data_err(path: &Path, msg: impl std::fmt::Display) -> CliError {
    CliError::Data(anyhow::anyhow!("{}: {msg}", path.display()))
}

fn percent_interval(iv: Option<[f64; 2]>) -> Option<[f64; 2]> {
    iv.map(|[a, b]| [100.0 * a, 100.0 * b])
}

/// How a measure is drawn: fractions in percent, distances as they are.
fn axis_scale(m: Measure) -> f64 {
    if m.is_fraction() { 100.0 } else { 1.0 }
}

fn scaled(v: Option<f64>, m: Measure) -> Value {
    v.map_or(Value::Undefined, |x| Value::Number(axis_scale(m) * x))
}

fn scaled_interval(iv: Option<[f64; 2]>, m: Measure) -> Option<[f64; 2]> {
    iv.map(|[a, b]| [axis_scale(m) * a, axis_scale(m) * b])
}

/// One run's values by class name, and its average.
struct RunValues {
    model: String,
    classes: Vec<(String, Value, Option<[f64; 2]>)>,
    average: (Value, Option<[f64; 2]>),
}

fn file_label(path: &Path) -> String {
    path.file_stem()
        .or_else(|| path.file_name())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// The groups (classes in order of first appearance, then `average`) and
/// one series per model, from compare JSONs and summary JSONs. A class a
/// run lacks is absent; a value the run has but that is undefined is
/// undefined. With `intervals`, every run must carry them (summary JSONs of
/// `score --bootstrap`).
pub fn class_series(
    inputs: &[(Option<String>, PathBuf)],
    metric: Measure,
    test_set: Option<&str>,
    intervals: bool,
) -> Result<(Vec<String>, Vec<Series>), CliError> {
    let wanted = Wanted {
        metric,
        test_set,
        intervals,
    };
    let mut groups: Vec<String> = Vec::new();
    let mut runs: Vec<RunValues> = Vec::new();
    for (name, input) in inputs {
        let text = affmetrics::io::read_text_limited(input, 256 << 20)?;
        let is_table = affmetrics::compare::is_compare_json(&text)
            .map_err(|e| data_err(input, format!("not valid JSON: {e}")))?;
        if is_table {
            let (table_runs, classes) = compare_table_runs(input, &text, name.as_deref(), &wanted)?;
            runs.extend(table_runs);
            merge_groups(&mut groups, &classes);
        } else {
            let (run, names) = summary_run(input, &text, name.as_deref(), &wanted)?;
            merge_groups(&mut groups, &names);
            runs.push(run);
        }
    }
    let series = runs
        .into_iter()
        .map(|r| series_of(r, &groups, intervals))
        .collect();
    let mut labels = groups;
    labels.push("average".to_string());
    Ok((labels, series))
}

/// What the series show: the measure, the compare table's test set, and
/// whether intervals are drawn.
struct Wanted<'a> {
    metric: Measure,
    test_set: Option<&'a str>,
    intervals: bool,
}

/// The runs of a compare JSON `input` (`text`), and its classes.
fn compare_table_runs(
    input: &Path,
    text: &str,
    name: Option<&str>,
    wanted: &Wanted,
) -> Result<(Vec<RunValues>, Vec<String>), CliError> {
    if wanted.intervals {
        return Err(data_err(
            input,
            "a compare table carries no intervals; for --intervals give the summary JSONs of `score --bootstrap` runs",
        ));
    }
    if let Some(name) = name {
        return Err(data_err(
            input,
            format!(
                "is a compare table, which names its own models: {name}= would name one model of several (give the file alone)"
            ),
        ));
    }
    let table = affmetrics::compare::parse_compare_json(input, text)?;
    let group = table
        .group(wanted.test_set)
        .map_err(|e| data_err(input, e))?;
    let rows = table
        .cells_of(group, wanted.metric)
        .map_err(|e| data_err(input, e))?;
    let cell_value = |c: Option<&affmetrics::compare::Cell>| match c {
        Some(c) if !c.absent => scaled(c.value, wanted.metric),
        _ => Value::Absent,
    };
    let mut runs = Vec::new();
    for (model, cells) in rows {
        let (last, per_class) = cells.split_last().unwrap_or((&None, &[]));
        runs.push(RunValues {
            model,
            classes: table
                .classes
                .iter()
                .zip(per_class)
                .map(|(n, c)| (n.clone(), cell_value(*c), None))
                .collect(),
            average: (cell_value(*last), None),
        });
    }
    Ok((runs, table.classes.clone()))
}

/// The run of a summary JSON `input` (`text`), and its foreground classes.
fn summary_run(
    input: &Path,
    text: &str,
    name: Option<&str>,
    wanted: &Wanted,
) -> Result<(RunValues, Vec<String>), CliError> {
    let metric = wanted.metric;
    let summary = affmetrics::summary::parse_summary_json(input, text)?.summary;
    let fg: Vec<_> = summary.classes.iter().filter(|c| !c.background).collect();
    let run = RunValues {
        model: name.map_or_else(|| file_label(input), str::to_string),
        classes: fg
            .iter()
            .map(|c| {
                let iv = scaled_interval(metric.interval_of_class(c), metric);
                (c.name.clone(), scaled(metric.of_class(c), metric), iv)
            })
            .collect(),
        average: (
            scaled(metric.of_mean(&summary.mean), metric),
            scaled_interval(metric.interval_of_mean(&summary.mean), metric),
        ),
    };
    if metric.is_boundary() && summary.mean.boundary.is_none() {
        return Err(data_err(
            input,
            format!(
                "no {} values: the summary of a `score --metrics …,boundary` run holds them",
                metric.name()
            ),
        ));
    }
    if wanted.intervals && run.average.1.is_none() && run.classes.iter().all(|c| c.2.is_none()) {
        return Err(data_err(
            input,
            format!(
                "no {} intervals (`{}_ci` keys): --intervals needs the summary of a `score --bootstrap N` run",
                metric.name(),
                metric.name()
            ),
        ));
    }
    let names: Vec<String> = fg.iter().map(|c| c.name.clone()).collect();
    Ok((run, names))
}

/// A run's series over `groups` (absent where it has no such class), then
/// its average.
fn series_of(r: RunValues, groups: &[String], intervals: bool) -> Series {
    let mut values: Vec<Value> = Vec::with_capacity(groups.len() + 1);
    let mut ivs: Vec<Option<[f64; 2]>> = Vec::with_capacity(groups.len() + 1);
    for g in groups {
        match r.classes.iter().find(|c| &c.0 == g) {
            Some((_, v, iv)) => {
                values.push(*v);
                ivs.push(*iv);
            }
            None => {
                values.push(Value::Absent);
                ivs.push(None);
            }
        }
    }
    values.push(r.average.0);
    ivs.push(r.average.1);
    let s = Series::new(r.model, values);
    if intervals { s.with_intervals(ivs) } else { s }
}

/// Adds classes not yet in `groups`, keeping the order of first appearance.
fn merge_groups(groups: &mut Vec<String>, names: &[String]) {
    for n in names {
        if !groups.contains(n) {
            groups.push(n.clone());
        }
    }
}

/// The factor labels and one series per model of a sweep CSV, in percent;
/// with `intervals`, from its `<measure>_lo`/`<measure>_hi` columns.
pub fn sweep_series(
    input: &Path,
    metric: affmetrics::sweep::CurveMeasure,
    class: &str,
    intervals: bool,
) -> Result<(Vec<String>, Vec<Series>), CliError> {
    let curves = affmetrics::sweep::read_sweep_curves(input, metric, class)?;
    let ticks: Vec<String> = curves.factors.iter().map(|f| f.1.clone()).collect();
    if intervals && curves.intervals.is_none() {
        return Err(data_err(
            input,
            format!(
                "no `{m}_lo` and `{m}_hi` columns: --intervals needs them (`sweep --bootstrap N --out FILE.csv` writes them)",
                m = metric.name()
            ),
        ));
    }
    let series = curves
        .models
        .iter()
        .enumerate()
        .map(|(k, (model, vals))| {
            let values = vals
                .iter()
                .zip(&curves.undefined[k])
                .map(|(v, undefined)| match v {
                    Some(x) => Value::Number(100.0 * x),
                    None if *undefined => Value::Undefined,
                    None => Value::Absent,
                })
                .collect();
            let s = Series::new(model.clone(), values);
            match (&curves.intervals, intervals) {
                (Some(ivs), true) => {
                    s.with_intervals(ivs[k].iter().map(|iv| percent_interval(*iv)).collect())
                }
                _ => s,
            }
        })
        .collect();
    Ok((ticks, series))
}
