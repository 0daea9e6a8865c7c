//! Reading saved per-image results back: the tidy long CSV that `score
//! --per-image` writes and the legacy wide CSV of the paper's evaluator
//! (docs/metrics.md §6), auto-detected from the header. One concept, the
//! reader of both layouts and its checks (about 600 lines with its tests).

use std::path::Path;

use crate::error::{Error, Result};
use crate::metrics::{ClassCounts, MeasureError};
use crate::summary::{Accumulator, MetricSet};
use crate::text::csv_error;

use super::record::ImageScores;

/// Which per-image layout a file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `image,class,tp,fp,fn,tn,iou[,tpw,fpw,fnw,fwb]`, one row per image and class.
    Long,
    /// `Image,TP0,FP0,FN0,TN0,IOU0,TPw0,FPw0,FNw0,FWB0,TP1,…`, one row per image.
    Legacy,
}

/// The contents of a per-image file.
#[derive(Debug, Clone)]
pub struct PerImageTable {
    /// The detected layout.
    pub layout: Layout,
    /// Class names in id order (long layout; legacy files carry none).
    pub class_names: Option<Vec<String>>,
    /// Number of classes.
    pub classes: usize,
    /// Which measures the file holds.
    pub metrics: MetricSet,
    /// One entry per image, in file order.
    pub images: Vec<ImageScores>,
    /// Whether the file has the boundary columns (`biou`, `bf`, `hd95`,
    /// `assd`). They are not read: an image's Boundary IoU ratio does not
    /// give the band counts the dataset value sums (saved states hold them).
    pub boundary_columns: bool,
}

impl PerImageTable {
    /// Accumulates every image into a fresh [`Accumulator`]; the errors of
    /// [`accumulate_into`](Self::accumulate_into).
    pub fn accumulate(&self) -> Result<Accumulator, MeasureError> {
        self.accumulate_into(Accumulator::new(self.classes, self.metrics))
    }

    /// Adds every image to `acc` (e.g. one made
    /// [`with_image_means`](Accumulator::with_image_means)). An image
    /// without one value per class, or with an F-beta value that is
    /// negative or not finite (a table built by hand; a parsed one has
    /// none), is an error naming its key.
    pub fn accumulate_into(&self, mut acc: Accumulator) -> Result<Accumulator, MeasureError> {
        for im in &self.images {
            acc.add_image(im.counts.as_deref(), im.fwb.as_deref())
                .map_err(|e| MeasureError::Invalid(format!("image {:?}: {e}", im.key)))?;
        }
        Ok(acc)
    }
}

/// Reads a per-image CSV in either layout (detected from the header).
pub fn read_per_image_csv(path: &Path) -> Result<PerImageTable> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    parse_per_image_csv(path, std::io::BufReader::new(file))
}

/// Parses a per-image CSV in either layout from `source` (`path` names it
/// in errors).
pub fn parse_per_image_csv<R: std::io::Read>(path: &Path, source: R) -> Result<PerImageTable> {
    let mut reader = csv::ReaderBuilder::new()
        // Only the header is trimmed: an image key is kept exactly as written
        // (" a" and "a" are two images); numbers are trimmed where parsed.
        .trim(csv::Trim::Headers)
        .from_reader(crate::io::LineLimited::new(source, crate::io::MAX_CSV_LINE));
    let headers = reader.headers().map_err(|e| csv_error(path, e))?.clone();
    let first = headers.get(0).unwrap_or("");
    if first == "Image" {
        read_legacy(path, &headers, reader)
    } else if first == "image" && headers.get(1) == Some("class") {
        read_long(path, &headers, reader)
    } else {
        Err(Error::format(
            path,
            "not a per-image CSV: expected a header starting with `image,class,` (affmetrics) or `Image,TP0,` (legacy layout)",
        ))
    }
}

/// Checks that per-image tables of several runs describe the same classes
/// (one count; the same names wherever a file names them) and returns the
/// names, if any file has them. The error names the file that differs.
pub fn common_class_names(tables: &[(&Path, &PerImageTable)]) -> Result<Option<Vec<String>>> {
    let Some((first_path, first)) = tables.first() else {
        return Ok(None);
    };
    for (path, t) in &tables[1..] {
        if t.classes != first.classes {
            return Err(Error::format(
                path,
                format!(
                    "{} classes, but {} has {}",
                    t.classes,
                    first_path.display(),
                    first.classes
                ),
            ));
        }
    }
    let names = tables.iter().find_map(|(_, t)| t.class_names.clone());
    for (path, t) in tables {
        if let (Some(n), Some(mine)) = (&names, &t.class_names) {
            if n != mine {
                return Err(Error::format(
                    path,
                    format!("classes {mine:?} differ from {n:?} in the other run"),
                ));
            }
        }
    }
    Ok(names)
}

/// Parses a count cell: an integer, or a float with no fraction (`225894.0`).
fn parse_count(path: &Path, line: u64, col: &str, s: &str) -> Result<u64> {
    let s = s.trim();
    if let Ok(v) = s.parse::<u64>() {
        return Ok(v);
    }
    match s.parse::<f64>() {
        Ok(v) if v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53) => Ok(v as u64),
        _ => Err(Error::format(
            path,
            format!(
                "line {line}, column {col}: {s:?} is not a pixel count (expected a whole number >= 0)"
            ),
        )),
    }
}

fn parse_float(path: &Path, line: u64, col: &str, s: &str) -> Result<f64> {
    let s = s.trim();
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(Error::format(
            path,
            format!("line {line}, column {col}: {s:?} is not a number"),
        )),
    }
}

fn check_fwb(path: &Path, line: u64, col: &str, v: f64) -> Result<f64> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(Error::format(
            path,
            format!("line {line}, column {col}: F-beta {v} is outside [0, 1]"),
        ))
    }
}

const LEGACY_FIELDS: [&str; 9] = ["TP", "FP", "FN", "TN", "IOU", "TPw", "FPw", "FNw", "FWB"];

/// The number of classes of a legacy header (`Image`, then `TP0..FWB0`,
/// `TP1..`), refusing a header that is not one.
fn legacy_classes(path: &Path, headers: &csv::StringRecord) -> Result<usize> {
    let n = headers.len().saturating_sub(1);
    if n == 0 || n % 9 != 0 {
        return Err(Error::format(
            path,
            format!("legacy layout needs 9 columns per class after `Image`, found {n} columns"),
        ));
    }
    let classes = n / 9;
    for c in 0..classes {
        for (i, f) in LEGACY_FIELDS.iter().enumerate() {
            let expected = format!("{f}{c}");
            let got = headers.get(1 + 9 * c + i).unwrap_or("");
            if got != expected {
                return Err(Error::format(
                    path,
                    format!(
                        "legacy header column {}: expected {expected}, found {got:?}",
                        2 + 9 * c + i
                    ),
                ));
            }
        }
    }
    Ok(classes)
}

fn read_legacy<R: std::io::Read>(
    path: &Path,
    headers: &csv::StringRecord,
    mut reader: csv::Reader<crate::io::LineLimited<R>>,
) -> Result<PerImageTable> {
    let classes = legacy_classes(path, headers)?;
    let mut images = Vec::new();
    let (mut any_counts, mut any_fwb) = (false, false);
    for (row, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| csv_error(path, e))?;
        let line = row as u64 + 2;
        if rec.len() != headers.len() {
            return Err(Error::format(
                path,
                format!(
                    "line {line}: {} cells, the header has {}",
                    rec.len(),
                    headers.len()
                ),
            ));
        }
        let (image, has_fwb) = legacy_image(path, line, &rec, classes)?;
        any_counts |= image.counts.is_some();
        any_fwb |= has_fwb;
        images.push(image);
    }
    finish_table(
        path,
        Layout::Legacy,
        None,
        classes,
        images,
        any_counts,
        any_fwb,
    )
}

/// The record of one legacy row (file line `line`) and whether it holds an
/// F-beta value (not -1).
fn legacy_image(
    path: &Path,
    line: u64,
    rec: &csv::StringRecord,
    classes: usize,
) -> Result<(ImageScores, bool)> {
    let mut any_fwb = false;
    let mut counts = Vec::with_capacity(classes);
    let mut fwb = Vec::with_capacity(classes);
    // Classes whose four counts are -1 ("not computed").
    let mut without_counts = Vec::new();
    for c in 0..classes {
        let cell = |i: usize| &rec[1 + 9 * c + i];
        let col = |i: usize| format!("{}{c}", LEGACY_FIELDS[i]);
        let raw: Vec<f64> = (0..4)
            .map(|i| parse_float(path, line, &col(i), cell(i)))
            .collect::<Result<_>>()?;
        if raw.iter().all(|&v| v == -1.0) {
            without_counts.push(c);
        } else {
            let k: Vec<u64> = (0..4)
                .map(|i| parse_count(path, line, &col(i), cell(i)))
                .collect::<Result<_>>()?;
            counts.push(ClassCounts {
                tp: k[0],
                fp: k[1],
                fn_: k[2],
                tn: k[3],
            });
        }
        let f = parse_float(path, line, &col(8), cell(8))?;
        fwb.push(if f == -1.0 {
            None
        } else {
            any_fwb = true;
            Some(check_fwb(path, line, &col(8), f)?)
        });
    }
    // -1 counts mean "J not computed": for every class or for none. A
    // class with -1 next to classes with counts would silently vanish
    // from the means, so it is refused, named.
    if !without_counts.is_empty() && without_counts.len() != classes {
        let named: Vec<String> = without_counts
            .iter()
            .map(|c| format!("class {c} (TP{c}..TN{c})"))
            .collect();
        return Err(Error::format(
            path,
            format!(
                "line {line}: {} -1 (not computed) while other classes have counts; \
                 a class either has counts on every row or the file has none",
                if named.len() == 1 {
                    format!("{} is", named[0])
                } else {
                    format!("{} are", named.join(", "))
                }
            ),
        ));
    }
    let has_counts = without_counts.is_empty();
    let image = ImageScores {
        key: crate::text::cell_text(&rec[0]).to_string(),
        counts: has_counts.then_some(counts),
        fwb: Some(fwb),
        boundary: None,
    };
    Ok((image, any_fwb))
}

/// The rows of a long-layout CSV, each checked on its own.
fn read_long_rows<R: std::io::Read>(
    path: &Path,
    headers: &csv::StringRecord,
    mut reader: csv::Reader<crate::io::LineLimited<R>>,
) -> Result<Vec<LongRow>> {
    let col = |name: &str| headers.iter().position(|h| h == name);
    let need = |name: &str| {
        col(name).ok_or_else(|| Error::format(path, format!("missing column `{name}`")))
    };
    let (i_image, i_class) = (need("image")?, need("class")?);
    let i_counts = [need("tp")?, need("fp")?, need("fn")?, need("tn")?];
    let i_fwb = col("fwb");
    let mut rows: Vec<LongRow> = Vec::new();
    for (row, rec) in reader.records().enumerate() {
        let rec = rec.map_err(|e| csv_error(path, e))?;
        let line = row as u64 + 2;
        let get = |i: usize| rec.get(i).unwrap_or("");
        let cells: Vec<&str> = i_counts.iter().map(|&i| get(i)).collect();
        let counts = if cells.iter().all(|c| c.is_empty()) {
            None
        } else {
            let k: Vec<u64> = cells
                .iter()
                .zip(["tp", "fp", "fn", "tn"])
                .map(|(c, n)| parse_count(path, line, n, c))
                .collect::<Result<_>>()?;
            Some(ClassCounts {
                tp: k[0],
                fp: k[1],
                fn_: k[2],
                tn: k[3],
            })
        };
        let fwb = match i_fwb.map(get).filter(|s| !s.is_empty()) {
            Some(s) => Some(check_fwb(
                path,
                line,
                "fwb",
                parse_float(path, line, "fwb", s)?,
            )?),
            None => None,
        };
        rows.push(LongRow {
            key: crate::text::cell_text(get(i_image)).to_string(),
            class: crate::text::cell_text(get(i_class).trim()).to_string(),
            counts,
            fwb,
            line,
        });
    }
    Ok(rows)
}

/// The class order of a long-layout CSV: the order of the first image's
/// rows, each class once.
fn long_class_names(path: &Path, rows: &[LongRow]) -> Result<Vec<String>> {
    // Every image has one row per class, consecutive, in that order.
    let names: Vec<String> = match rows.first() {
        Some(first) => rows
            .iter()
            .take_while(|r| r.key == first.key)
            .map(|r| r.class.clone())
            .collect(),
        None => Vec::new(),
    };
    for (i, name) in names.iter().enumerate() {
        if names[..i].contains(name) {
            return Err(Error::format(
                path,
                format!(
                    "line {}: image {:?} has a second row for class {name:?} (each image has one row per class)",
                    rows[i].line, rows[i].key
                ),
            ));
        }
    }
    Ok(names)
}

fn read_long<R: std::io::Read>(
    path: &Path,
    headers: &csv::StringRecord,
    reader: csv::Reader<crate::io::LineLimited<R>>,
) -> Result<PerImageTable> {
    let rows = read_long_rows(path, headers, reader)?;
    let names = long_class_names(path, &rows)?;
    let classes = names.len();
    if classes > 0 && rows.len() % classes != 0 {
        return Err(Error::format(
            path,
            "the last image has rows for only some classes",
        ));
    }
    let (any_counts, any_fwb) = (
        rows.iter().any(|r| r.counts.is_some()),
        rows.iter().any(|r| r.fwb.is_some()),
    );
    let mut images = Vec::with_capacity(rows.len() / classes.max(1));
    for chunk in rows.chunks(classes.max(1)) {
        let key = &chunk[0].key;
        for (r, name) in chunk.iter().zip(&names) {
            if &r.key != key || &r.class != name {
                return Err(Error::format(
                    path,
                    format!(
                        "line {}: expected image {key:?} class {name:?}, found image {:?} class {:?} (each image needs one row per class, in class order)",
                        r.line, r.key, r.class
                    ),
                ));
            }
        }
        images.push(long_image(
            path,
            key.clone(),
            chunk.iter().map(|r| r.counts).collect(),
            chunk.iter().map(|r| r.fwb).collect(),
        )?);
    }
    let table = finish_table(
        path,
        Layout::Long,
        Some(names),
        classes,
        images,
        any_counts,
        any_fwb,
    )?;
    Ok(PerImageTable {
        boundary_columns: headers.iter().any(|h| h == "biou"),
        ..table
    })
}

/// One row of the long layout.
struct LongRow {
    key: String,
    class: String,
    counts: Option<ClassCounts>,
    fwb: Option<f64>,
    line: u64,
}

fn long_image(
    path: &Path,
    key: String,
    counts: Vec<Option<ClassCounts>>,
    fwb: Vec<Option<f64>>,
) -> Result<ImageScores> {
    let counts = if counts.iter().all(Option::is_some) {
        Some(counts.into_iter().flatten().collect())
    } else if counts.iter().all(Option::is_none) {
        None
    } else {
        return Err(Error::format(
            path,
            format!("image {key:?}: some classes have counts and others are empty"),
        ));
    };
    Ok(ImageScores {
        key,
        counts,
        fwb: Some(fwb),
        boundary: None,
    })
}

fn finish_table(
    path: &Path,
    layout: Layout,
    class_names: Option<Vec<String>>,
    classes: usize,
    mut images: Vec<ImageScores>,
    any_counts: bool,
    any_fwb: bool,
) -> Result<PerImageTable> {
    if images.is_empty() {
        return Err(Error::format(path, "no image rows"));
    }
    if classes > crate::classes::MAX_CLASSES {
        return Err(Error::format(
            path,
            format!(
                "{classes} classes, more than affmetrics handles ({})",
                crate::classes::MAX_CLASSES
            ),
        ));
    }
    // Summed over the images, the pixel totals must fit in 64 bits, so that
    // accumulating the file cannot overflow.
    let mut pixels = 0u64;
    let metrics = MetricSet {
        jaccard: any_counts,
        fwb: any_fwb,
    };
    for im in &mut images {
        // Every class of an image counts the same pixels: TP+FP+FN+TN is the
        // number of pixels not ignored, whatever the class.
        if let Some(c) = &im.counts {
            let total = c.first().map_or(0, |k| k.total_checked());
            pixels = pixels.checked_add(total).ok_or_else(|| {
                Error::format(
                    path,
                    format!(
                        "image {:?}: the pixel counts of the file add up to more than 2^64",
                        im.key
                    ),
                )
            })?;
            if c.iter().any(|k| k.total_checked() != total) || total > 1 << 53 {
                return Err(Error::format(
                    path,
                    format!(
                        "image {:?}: tp+fp+fn+tn differs between classes (or overflows); every class must count the same pixels",
                        im.key
                    ),
                ));
            }
        }
        if metrics.jaccard && im.counts.is_none() {
            return Err(Error::format(
                path,
                format!("image {:?} has no confusion counts while others do", im.key),
            ));
        }
        if !metrics.fwb {
            im.fwb = None;
        }
    }
    Ok(PerImageTable {
        layout,
        class_names,
        classes,
        metrics,
        images,
        boundary_columns: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::io::text_file as write;

    #[test]
    fn reads_both_layouts_to_the_same_values() {
        let long = write(
            "image,class,tp,fp,fn,tn,iou,tpw,fpw,fnw,fwb\n\
             a,bg,3,1,0,0,0.75,,,,0.5\n\
             a,cup,0,0,1,3,0,,,,0.25\n\
             b,bg,4,0,0,0,1,,,,1\n\
             b,cup,0,0,0,4,,,,,\n",
        );
        let legacy = write(
            "Image,TP0,FP0,FN0,TN0,IOU0,TPw0,FPw0,FNw0,FWB0,TP1,FP1,FN1,TN1,IOU1,TPw1,FPw1,FNw1,FWB1\n\
             a,3.0,1.0,0.0,0.0,0.75,1.0,1.0,1.0,0.5,0.0,0.0,1.0,3.0,0.0,1.0,1.0,1.0,0.25\n\
             b,4.0,0.0,0.0,0.0,1.0,1.0,1.0,1.0,1.0,0.0,0.0,0.0,4.0,0.0,-1.0,-1.0,-1.0,-1.0\n",
        );
        let a = read_per_image_csv(long.path()).unwrap();
        let b = read_per_image_csv(legacy.path()).unwrap();
        assert_eq!(a.layout, Layout::Long);
        assert_eq!(b.layout, Layout::Legacy);
        assert_eq!(
            a.class_names.as_deref(),
            Some(&["bg".to_string(), "cup".to_string()][..])
        );
        assert_eq!(a.images, b.images);
        assert_eq!(
            a.metrics,
            MetricSet {
                jaccard: true,
                fwb: true
            }
        );
        assert_eq!(a.images[1].fwb, Some(vec![Some(1.0), None]));
    }

    #[test]
    fn jaccard_only_and_errors() {
        let legacy = write(
            "Image,TP0,FP0,FN0,TN0,IOU0,TPw0,FPw0,FNw0,FWB0\nx.png,2.0,0.0,0.0,0.0,1.0,-1.0,-1.0,-1.0,-1.0\n",
        );
        let t = read_per_image_csv(legacy.path()).unwrap();
        assert_eq!(
            t.metrics,
            MetricSet {
                jaccard: true,
                fwb: false
            }
        );
        assert_eq!(t.images[0].fwb, None);
        let bad = write("Image,TP0,FP0\nx,1,2\n");
        let e = read_per_image_csv(bad.path()).unwrap_err().to_string();
        assert!(e.contains("9 columns per class"), "{e}");
        let bad = write("image,class,tp,fp,fn,tn,iou\na,bg,1,x,0,0,\n");
        let e = read_per_image_csv(bad.path()).unwrap_err().to_string();
        assert!(e.contains("line 2, column fp"), "{e}");
        let bad =
            write("image,class,tp,fp,fn,tn,iou\na,bg,1,0,0,0,\na,cup,1,0,0,0,\nb,bg,1,0,0,0,\n");
        let e = read_per_image_csv(bad.path()).unwrap_err().to_string();
        assert!(e.contains("only some classes"), "{e}");
        let bad = write("hello,world\n1,2\n");
        assert!(read_per_image_csv(bad.path()).is_err());
    }
}

#[cfg(test)]
mod consistency_tests {
    use super::*;

    #[test]
    fn inconsistent_counts_are_refused() {
        let f = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(
            f.path(),
            "image,class,tp,fp,fn,tn,iou\na,bg,3,1,0,0,\na,cup,611000,0,1,3,\n",
        )
        .unwrap();
        let e = read_per_image_csv(f.path()).unwrap_err().to_string();
        assert!(e.contains("differs between classes"), "{e}");
    }
}
