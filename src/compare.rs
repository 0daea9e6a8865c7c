//! Comparison tables across models and test sets, shaped like the paper's:
//! rows grouped by test set, one row per model, columns per class and
//! measure plus the overall mean, the best value per column marked.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::summary::Summary;

pub use crate::compare_measure::Measure;

/// One model's results on one test set.
#[derive(Debug, Clone)]
pub struct Run {
    /// Model label.
    pub model: String,
    /// Test-set label.
    pub test_set: String,
    /// The dataset-level summary.
    pub summary: Summary,
    /// Where it was read from.
    pub source: PathBuf,
    /// The test-set fingerprint recorded by `score`, when known.
    pub input_sha256: Option<String>,
}

/// One cell of a comparison table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// The value (a fraction), `None` when undefined or when the run lacks it.
    pub value: Option<f64>,
    /// Whether the run has no such class (or, for the overall column, lacks
    /// one of the classes): "not available", as opposed to a value the run
    /// has but that is undefined.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub absent: bool,
    /// Whether it is the best of its column within its test set.
    #[serde(default)]
    pub best: bool,
    /// Whether a paired test found the best value significantly better than
    /// the runner-up's (set by [`CompareTable::mark_significant`]).
    #[serde(default)]
    pub significant: bool,
    /// The paired test of this best cell against the runner-up, when one
    /// was run (`compare --paired`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired: Option<CellTest>,
}

/// A paired test of a column's best run against its runner-up.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellTest {
    /// The runner-up's model label.
    pub runner_up: String,
    /// The p-value that decides (the largest of those computed; `None` when
    /// the difference is undefined).
    pub p_value: Option<f64>,
    /// Which test gave it: `paired bootstrap`, `approximate randomisation`,
    /// or both (the largest p counts).
    pub test: String,
    /// What the test resampled when it was whole groups of images
    /// (`--group-by`: `group (dir:1)`); absent for images.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resampling_unit: Option<String>,
    /// How many groups there were (with `resampling_unit`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<usize>,
    /// `p_value` adjusted over every tested best cell of the table by
    /// [`correction`](Self::correction) ([`CompareTable::correct_tests`]);
    /// it decides `significant`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_adjusted: Option<f64>,
    /// The multiple-comparison correction applied.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub correction: Option<crate::stats::Correction>,
}

/// What a paired test of a best cell found (see
/// [`CompareTable::mark_significant`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TestOutcome {
    /// Better and significantly so at the run's level.
    pub significant: bool,
    /// The deciding p-value.
    pub p_value: Option<f64>,
    /// The test's name.
    pub test: String,
    /// What it resampled (images or groups).
    pub unit: crate::stats::ResamplingUnit,
}

/// One model's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Model label.
    pub model: String,
    /// Cells: for each class, one per measure; then the overall mean.
    pub cells: Vec<Cell>,
}

/// The rows of one test set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Group {
    /// Test-set label.
    pub test_set: String,
    /// One row per model, in the order given.
    pub rows: Vec<Row>,
}

/// A comparison table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompareTable {
    /// Class names (columns), background excluded.
    pub classes: Vec<String>,
    /// Measures shown per class.
    pub metrics: Vec<Measure>,
    /// Measure of the overall column (mean over classes).
    pub overall: Measure,
    /// Test-set groups, in order of first appearance.
    pub groups: Vec<Group>,
}

/// A model and one cell per category (`None` where the table has none).
pub(crate) type ModelCells<'t> = (String, Vec<Option<&'t Cell>>);

impl CompareTable {
    /// The rows of test set `name`, or of the first test set when `None`.
    pub fn group(&self, name: Option<&str>) -> std::result::Result<&Group, String> {
        match name {
            Some(name) => self
                .groups
                .iter()
                .find(|g| g.test_set == name)
                .ok_or_else(|| {
                    let have: Vec<&String> = self.groups.iter().map(|g| &g.test_set).collect();
                    format!("no test set {name:?} (it has {have:?})")
                }),
            None => self
                .groups
                .first()
                .ok_or_else(|| "the table is empty".into()),
        }
    }

    /// Per row of `group`: the model and its `metric` cell of every class
    /// (in [`CompareTable::classes`] order), then the overall cell when the
    /// overall column is `metric` (`None` otherwise).
    pub fn cells_of<'t>(
        &self,
        group: &'t Group,
        metric: Measure,
    ) -> std::result::Result<Vec<ModelCells<'t>>, String> {
        let k = self
            .metrics
            .iter()
            .position(|&m| m == metric)
            .ok_or_else(|| {
                let names: Vec<&str> = self.metrics.iter().map(|m| m.name()).collect();
                format!(
                    "the table holds no {} values (it has {})",
                    metric.name(),
                    names.join(", ")
                )
            })?;
        let per_class = self.metrics.len();
        Ok(group
            .rows
            .iter()
            .map(|row| {
                let mut cells: Vec<Option<&Cell>> = (0..self.classes.len())
                    .map(|c| row.cells.get(c * per_class + k))
                    .collect();
                let overall = row.cells.last().filter(|_| self.overall == metric);
                cells.push(overall);
                (row.model.clone(), cells)
            })
            .collect())
    }
}

/// Whether `text` is a `compare --json` document (rather than a summary);
/// an error when it is not JSON at all.
pub fn is_compare_json(text: &str) -> std::result::Result<bool, serde_json::Error> {
    Ok(serde_json::from_str::<serde_json::Value>(text)?
        .get("comparison")
        .is_some())
}

/// Reads the table of a `compare --json` document (`path` names it in
/// errors) and checks its shape: every row has one cell per class and
/// measure plus the overall one, and every value is a fraction in `[0, 1]`
/// (a distance of HD95 or ASSD: finite and at least 0) or `null`.
pub fn parse_compare_json(
    path: &std::path::Path,
    text: &str,
) -> crate::error::Result<CompareTable> {
    use crate::error::Error;
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        Error::format(
            path,
            format!("not valid JSON (line {}, column {})", e.line(), e.column()),
        )
    })?;
    let table = doc.get("comparison").ok_or_else(|| {
        Error::format(
            path,
            "no `comparison` table: not a document of `affmetrics compare --json`",
        )
    })?;
    let table: CompareTable = serde_json::from_value(table.clone())
        .map_err(|e| Error::format(path, format!("not a compare table: {e}")))?;
    let width = table.classes.len() * table.metrics.len() + 1;
    for g in &table.groups {
        for r in &g.rows {
            if r.cells.len() != width {
                return Err(Error::format(
                    path,
                    format!(
                        "test set {:?}, model {:?}: {} cells, but {} classes × {} measures + overall make {width}",
                        g.test_set,
                        r.model,
                        r.cells.len(),
                        table.classes.len(),
                        table.metrics.len()
                    ),
                ));
            }
            for (col, cell) in r.cells.iter().enumerate() {
                let (Some(v), m) = (cell.value, table.column(col).metric) else {
                    continue;
                };
                let what = match m.is_fraction() {
                    true if !(0.0..=1.0).contains(&v) => "not a fraction in [0, 1]",
                    false if !(v.is_finite() && v >= 0.0) => "not a distance (finite, at least 0)",
                    _ => continue,
                };
                return Err(Error::format(
                    path,
                    format!(
                        "test set {:?}, model {:?}: {} value {v} is {what}",
                        g.test_set,
                        r.model,
                        m.name()
                    ),
                ));
            }
        }
    }
    Ok(table)
}

impl CompareTable {
    /// Builds the table. Classes are the union (by name, in order of first
    /// appearance) of the runs' non-background classes. A run that lacks a
    /// class shows `None` in its cells, and `None` overall too (its mean is
    /// over fewer classes, so it is not comparable). Best cells are the
    /// largest values of a column within a test set (the smallest for the
    /// distances HD95 and ASSD), compared at the two decimals the tables
    /// print (of percent for the fractions; ties are all marked), among the
    /// defined values only: a column with fewer than two defined values (a
    /// test set with a single run, or one value beside n/a) marks nothing.
    pub fn build(runs: &[Run], metrics: &[Measure], overall: Measure) -> Self {
        let mut classes: Vec<String> = Vec::new();
        for r in runs {
            for c in r.summary.classes.iter().filter(|c| !c.background) {
                if !classes.contains(&c.name) {
                    classes.push(c.name.clone());
                }
            }
        }
        let mut groups: Vec<Group> = Vec::new();
        for r in runs {
            let mut cells = Vec::with_capacity(classes.len() * metrics.len() + 1);
            let mut complete = true;
            for name in &classes {
                let c = r
                    .summary
                    .classes
                    .iter()
                    .find(|c| !c.background && &c.name == name);
                complete &= c.is_some();
                for m in metrics {
                    cells.push(Cell {
                        value: c.and_then(|c| m.of_class(c)),
                        absent: c.is_none(),
                        best: false,
                        significant: false,
                        paired: None,
                    });
                }
            }
            cells.push(Cell {
                value: overall.of_mean(&r.summary.mean).filter(|_| complete),
                absent: !complete,
                best: false,
                significant: false,
                paired: None,
            });
            let row = Row {
                model: r.model.clone(),
                cells,
            };
            match groups.iter_mut().find(|g| g.test_set == r.test_set) {
                Some(g) => g.rows.push(row),
                None => groups.push(Group {
                    test_set: r.test_set.clone(),
                    rows: vec![row],
                }),
            }
        }
        let column_measure = |col: usize| match col / metrics.len().max(1) < classes.len() {
            true => metrics[col % metrics.len()],
            false => overall,
        };
        for g in groups.iter_mut().filter(|g| g.rows.len() > 1) {
            let ncols = g.rows.first().map_or(0, |r| r.cells.len());
            for col in 0..ncols {
                let m = column_measure(col);
                let defined: Vec<i64> = g
                    .rows
                    .iter()
                    .filter_map(|r| r.cells[col].value)
                    .map(|v| shown(m, v))
                    .collect();
                // A value is best only against another defined one: a 0.00
                // beside n/a is no win.
                let best = match m.lower_is_better() {
                    true => defined.iter().copied().min(),
                    false => defined.iter().copied().max(),
                };
                let best = best.filter(|_| defined.len() > 1);
                if let Some(b) = best {
                    for r in &mut g.rows {
                        let cell = &mut r.cells[col];
                        cell.best = cell.value.map(|v| shown(m, v)) == Some(b);
                    }
                }
            }
        }
        Self {
            classes,
            metrics: metrics.to_vec(),
            overall,
            groups,
        }
    }
}

/// A value as the tables print it, as an integer: hundredths of percent
/// for a fraction, hundredths of a distance.
fn shown(m: Measure, v: f64) -> i64 {
    let scale = if m.is_fraction() { 10000.0 } else { 100.0 };
    (v * scale).round() as i64
}

/// What the significance marking needs to know about a column.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnRef {
    /// The class name, or `None` for the overall column.
    pub class: Option<String>,
    /// The measure.
    pub metric: Measure,
}

impl CompareTable {
    /// The class and measure of column `col`.
    pub fn column(&self, col: usize) -> ColumnRef {
        let k = self.metrics.len();
        if col < self.classes.len() * k {
            ColumnRef {
                class: Some(self.classes[col / k].clone()),
                metric: self.metrics[col % k],
            }
        } else {
            ColumnRef {
                class: None,
                metric: self.overall,
            }
        }
    }

    /// For every column of every test set with a single best run, asks
    /// `test(group, best_row, runner_up_row, column)` whether the best is
    /// significantly better than the runner-up (the next-largest value), and
    /// marks the cell when it says so. Errors from `test` stop the marking.
    pub fn mark_significant<E>(
        &mut self,
        mut test: impl FnMut(usize, usize, usize, &ColumnRef) -> Result<Option<TestOutcome>, E>,
    ) -> Result<(), E> {
        let ncols = self.classes.len() * self.metrics.len() + 1;
        for gi in 0..self.groups.len() {
            for col in 0..ncols {
                let rows = &self.groups[gi].rows;
                let best: Vec<usize> = (0..rows.len())
                    .filter(|&r| rows[r].cells[col].best)
                    .collect();
                if best.len() != 1 {
                    continue;
                }
                let column = self.column(col);
                let order = |v: f64| match column.metric.lower_is_better() {
                    true => -v,
                    false => v,
                };
                let runner = (0..rows.len())
                    .filter(|&r| r != best[0])
                    .filter_map(|r| rows[r].cells[col].value.map(|v| (r, order(v))))
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(r, _)| r);
                let Some(runner) = runner else { continue };
                if let Some(t) = test(gi, best[0], runner, &column)? {
                    let runner_up = self.groups[gi].rows[runner].model.clone();
                    let cell = &mut self.groups[gi].rows[best[0]].cells[col];
                    cell.significant = t.significant;
                    cell.paired = Some(CellTest {
                        runner_up,
                        p_value: t.p_value,
                        test: t.test,
                        resampling_unit: t.unit.groups.map(|_| t.unit.unit.clone()),
                        groups: t.unit.groups,
                        p_adjusted: None,
                        correction: None,
                    });
                }
            }
        }
        Ok(())
    }

    /// Corrects the paired tests of [`mark_significant`](Self::mark_significant)
    /// for their number: the p-values of every tested best cell, over all
    /// test sets, form one family adjusted by `correction`; a cell stays
    /// significant only when its adjusted p-value is below `alpha`. Returns
    /// the number of tests.
    pub fn correct_tests(&mut self, correction: crate::stats::Correction, alpha: f64) -> usize {
        let mut cells: Vec<&mut Cell> = self
            .groups
            .iter_mut()
            .flat_map(|g| g.rows.iter_mut())
            .flat_map(|r| r.cells.iter_mut())
            .filter(|c| c.paired.is_some())
            .collect();
        let raw: Vec<Option<f64>> = cells
            .iter()
            .map(|c| c.paired.as_ref().and_then(|t| t.p_value))
            .collect();
        let adjusted = crate::stats::adjust_p_values(&raw, correction);
        for (cell, p) in cells.iter_mut().zip(adjusted) {
            if let Some(t) = cell.paired.as_mut() {
                t.p_adjusted = p;
                t.correction = Some(correction);
            }
            cell.significant = cell.significant && p.is_some_and(|p| p < alpha);
        }
        raw.iter().flatten().count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::classes::ClassSet;
    use crate::metrics::ClassCounts;
    use crate::summary::{Accumulator, MetricSet};

    fn run(model: &str, set: &str, names: &[&str], tps: &[u64]) -> Run {
        let classes = ClassSet::named(names.iter().map(|s| s.to_string()).collect()).unwrap();
        let mut acc = Accumulator::new(
            names.len(),
            MetricSet {
                jaccard: true,
                fwb: false,
            },
        );
        let counts: Vec<ClassCounts> = tps
            .iter()
            .map(|&tp| ClassCounts {
                tp,
                fp: 10 - tp,
                fn_: 10 - tp,
                tn: 0,
            })
            .collect();
        acc.add_image(Some(&counts), None).unwrap();
        Run {
            model: model.into(),
            test_set: set.into(),
            summary: acc.finish(&classes),
            source: PathBuf::new(),
            input_sha256: None,
        }
    }

    #[test]
    fn best_per_column_within_a_test_set_and_missing_classes() {
        let runs = vec![
            run("A", "S1", &["bg", "x", "y"], &[5, 8, 2]),
            run("B", "S1", &["bg", "x", "y"], &[5, 6, 4]),
            run("C", "S1", &["bg", "x"], &[5, 9]),
            run("A", "S2", &["bg", "x", "y"], &[5, 1, 1]),
        ];
        let j = Measure::Region(crate::summary::Metric::Jaccard);
        let t = CompareTable::build(&runs, &[j], j);
        assert_eq!(t.classes, vec!["x", "y"]);
        assert_eq!(t.groups.len(), 2);
        let g = &t.groups[0];
        // x: C has the best J; y: B; overall: C lacks y, so it is '-' and not best.
        assert!(g.rows[2].cells[0].best && !g.rows[0].cells[0].best);
        assert!(g.rows[1].cells[1].best);
        assert_eq!(g.rows[2].cells[1].value, None);
        assert_eq!(g.rows[2].cells[2].value, None);
        assert!(!g.rows[2].cells[2].best);
        assert_eq!(g.rows.iter().filter(|r| r.cells[2].best).count(), 1);
        // A single row has nothing to be best against.
        assert!(t.groups[1].rows[0].cells.iter().all(|c| !c.best));
    }
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_parse_compare_json() {
        let e = crate::compare::parse_compare_json("c.json".as_ref(), "{}").unwrap_err();
        assert!(e.to_string().contains("compare --json"));
    }
}
