//! Rescaled test sets on disk: list (and pair) image and mask files, rescale
//! each item to every factor in parallel, write the results in the input's
//! format under the same relative paths, and record the object occupancy of
//! every mask.
//!
//! Output layout under the destination directory: `images/…` and `masks/…`
//! for one factor, or `x<F>/images/…`, `x<F>/masks/…` per factor (see
//! [`Factor::set_name`]). Nothing is visible in the output directory until the
//! whole set is done: files are written into a `Staging` directory inside it
//! and moved into place by `Staging::commit`.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use super::{Factor, ImageOptions, MaskOptions, rescale_image, rescale_mask};
use crate::error::{Error, Result};
use crate::io::{ImagePixels, MaskReader, decode_image_limited, encode_image, encode_mask};
use crate::occupancy::{BoxStats, ObjectSet, occupancy};
use crate::report::{CsvDoc, python_float};

pub use super::sources::{Item, Sources, list_images, list_items};
pub use super::staging::Staging;

/// What to produce.
#[derive(Debug, Clone)]
pub struct BatchOptions {
    /// The factors, in output order.
    pub factors: Vec<Factor>,
    /// Write each factor into `x<F>/` (true) or the destination itself
    /// (false; only for a single factor).
    pub per_factor_dirs: bool,
    /// How masks are rescaled.
    pub mask: MaskOptions,
    /// How images are rescaled.
    pub image: ImageOptions,
    /// JPEG quality (1–100) for rescaled JPEG images. JPEG is lossy, so a
    /// rescaled JPEG is re-encoded; at `s = 1` the file is copied byte for byte.
    pub jpeg_quality: u8,
    /// The object classes whose occupancy is recorded.
    pub objects: ObjectSet,
    /// The largest mask or image decoded, in pixels (see
    /// [`DEFAULT_MAX_PIXELS`](crate::io::DEFAULT_MAX_PIXELS)).
    pub max_pixels: u64,
}

impl BatchOptions {
    /// The set names: `original`, then one per factor (`x0.5`, …).
    pub fn set_names(&self) -> Vec<String> {
        std::iter::once("original".to_string())
            .chain(
                self.factors
                    .iter()
                    .map(|f| f.set_name().unwrap_or_else(|| format!("x{f}"))),
            )
            .collect()
    }

    /// The directory of factor `f`'s set under `dest`.
    pub fn set_dir(&self, dest: &Path, f: Factor) -> PathBuf {
        if self.per_factor_dirs {
            dest.join(f.set_name().unwrap_or_else(|| format!("x{f}")))
        } else {
            dest.to_path_buf()
        }
    }
}

/// The outcome of one item.
#[derive(Debug, Clone, PartialEq)]
pub struct ItemResult {
    /// The item's key.
    pub key: String,
    /// The mask's path relative to the mask directory (`/`-separated, with
    /// extension), if there is a mask.
    pub mask_name: Option<String>,
    /// Occupancy of the original mask, then of each rescaled one (empty
    /// without a mask; `None` for a mask with no pixels).
    pub occupancy: Vec<Option<f64>>,
}

fn relative(root: Option<&Path>, path: &Path) -> PathBuf {
    root.and_then(|r| path.strip_prefix(r).ok())
        .unwrap_or(path)
        .to_path_buf()
}

fn slash_name(rel: &Path) -> String {
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// Writes a file into the staging directory. It is invisible until
/// [`Staging::commit`] renames it into place, so a plain write is enough for
/// atomicity; it is not fsynced (that costs ≈ 4 ms per file, i.e. most of the
/// run time of a 10,000-file set).
fn write_file(target: &Path, bytes: &[u8]) -> Result<()> {
    crate::io::write_in_temporary(|| {
        if let Some(dir) = target.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        std::fs::write(target, bytes).map_err(|e| Error::io(target, e))
    })
}

/// Reads one item, rescales it to every factor and writes the results under
/// `dest` (see the module docs for the layout; `dest` is meant to be a
/// [`Staging`] directory: files are written in place, without a temporary
/// name).
pub fn process_item(
    item: &Item,
    sources: &Sources,
    opts: &BatchOptions,
    dest: &Path,
    reader: &mut MaskReader,
) -> Result<ItemResult> {
    let image = match &item.image {
        Some(path) => {
            let bytes = crate::io::read_limited(path, opts.max_pixels)?;
            let (pixels, format) = decode_image_limited(path, &bytes, opts.max_pixels)?;
            Some((path, bytes, pixels, format))
        }
        None => None,
    };
    let mask = match &item.mask {
        Some(path) => {
            let bytes = crate::io::read_limited(path, opts.max_pixels)?;
            let (m, format) = reader.decode_with_format(path, &bytes)?;
            Some((path, bytes, m, format))
        }
        None => None,
    };
    if let (Some((ip, _, px, _)), Some((mp, _, m, _))) = (&image, &mask) {
        let (w, h) = px.size();
        if (w, h) != (m.ncols(), m.nrows()) {
            return Err(Error::SizeMismatch {
                pred: ip.to_path_buf(),
                pred_w: w,
                pred_h: h,
                gt: mp.to_path_buf(),
                gt_w: m.ncols(),
                gt_h: m.nrows(),
            });
        }
    }
    let mut result = ItemResult {
        key: item.key.clone(),
        mask_name: None,
        occupancy: Vec::new(),
    };
    if let Some((path, _, m, _)) = &mask {
        result.mask_name = Some(slash_name(&relative(sources.masks.as_deref(), path)));
        result.occupancy.push(occupancy(m.view(), &opts.objects));
    }
    for &f in &opts.factors {
        let dir = opts.set_dir(dest, f);
        if let Some((path, bytes, pixels, format)) = &image {
            let target = dir
                .join("images")
                .join(relative(sources.images.as_deref(), path));
            if f.is_one() {
                write_file(&target, bytes)?;
            } else {
                let out = match pixels {
                    ImagePixels::U8(a) => ImagePixels::U8(rescale_image(a.view(), f, &opts.image)),
                    ImagePixels::U16(a) => {
                        ImagePixels::U16(rescale_image(a.view(), f, &opts.image))
                    }
                };
                let encoded = encode_image(&out, *format, opts.jpeg_quality).map_err(|r| {
                    Error::format(path, format!("cannot write the rescaled image: {r}"))
                })?;
                write_file(&target, &encoded)?;
            }
        }
        if let Some((path, bytes, m, format)) = &mask {
            let target = dir
                .join("masks")
                .join(relative(sources.masks.as_deref(), path));
            if f.is_one() {
                result.occupancy.push(occupancy(m.view(), &opts.objects));
                write_file(&target, bytes)?;
            } else {
                let out = rescale_mask(m.view(), f, &opts.mask);
                result.occupancy.push(occupancy(out.view(), &opts.objects));
                let encoded = encode_mask(out.view(), format).map_err(|r| {
                    Error::format(
                        path,
                        format!(
                            "cannot write the rescaled mask as {}: {r}",
                            format.describe()
                        ),
                    )
                })?;
                write_file(&target, &encoded)?;
            }
        }
    }
    Ok(result)
}

/// What [`run`] produced.
#[derive(Debug, Default)]
pub struct BatchOutcome {
    /// Results of the items that succeeded, in key order.
    pub results: Vec<ItemResult>,
    /// Items that failed (only with `keep_going`), in key order.
    pub failures: Vec<(Item, Error)>,
}

/// Processes every item on the current rayon pool, calling `progress` once
/// per finished item and `check` before each item (an `Err` from it, e.g.
/// [`Error::Interrupted`], stops the run and is returned, even with
/// `keep_going`). Without `keep_going` the run stops at the first error (the
/// first in key order among the items processed); with it, failed items are
/// returned in [`BatchOutcome::failures`] and the others still written.
pub fn run(
    items: &[Item],
    sources: &Sources,
    opts: &BatchOptions,
    dest: &Path,
    keep_going: bool,
    progress: &(dyn Fn() + Sync),
    check: &(dyn Fn() -> Result<()> + Sync),
) -> Result<BatchOutcome> {
    let stop = AtomicBool::new(false);
    let cancelled: Mutex<Option<Error>> = Mutex::new(None);
    let results: Vec<Option<Result<ItemResult>>> = items
        .par_iter()
        .map_init(
            || MaskReader::with_max_pixels(opts.max_pixels),
            |reader, item| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                if let Err(e) = check() {
                    stop.store(true, Ordering::Relaxed);
                    if let Ok(mut slot) = cancelled.lock() {
                        slot.get_or_insert(e);
                    }
                    return None;
                }
                let r = process_item(item, sources, opts, dest, reader);
                if r.is_err() && !keep_going {
                    stop.store(true, Ordering::Relaxed);
                }
                progress();
                Some(r)
            },
        )
        .collect();
    if let Some(e) = cancelled.into_inner().ok().flatten() {
        return Err(e);
    }
    let mut outcome = BatchOutcome::default();
    for (item, r) in items.iter().zip(results) {
        match r {
            Some(Ok(res)) => outcome.results.push(res),
            Some(Err(e)) if keep_going => outcome.failures.push((item.clone(), e)),
            Some(Err(e)) => return Err(e),
            None => {}
        }
    }
    Ok(outcome)
}

/// `set,image,occupancy` rows for every mask and set (`original` first);
/// numbers as Python's `repr(float)`, empty for a mask without pixels.
pub fn occupancy_csv(set_names: &[String], results: &[ItemResult]) -> String {
    let mut doc = CsvDoc::new(["set", "image", "occupancy"]);
    for (k, set) in set_names.iter().enumerate() {
        for r in results {
            if let (Some(name), Some(v)) = (&r.mask_name, r.occupancy.get(k)) {
                let v = v.map(python_float).unwrap_or_default();
                doc.row([set.as_str(), name.as_str(), v.as_str()]);
            }
        }
    }
    doc.finish()
}

/// The box statistics of each set's occupancies (`None` for a set without
/// masks).
pub fn occupancy_stats(set_names: &[String], results: &[ItemResult]) -> Vec<Option<BoxStats>> {
    (0..set_names.len())
        .map(|k| {
            let values: Vec<f64> = results
                .iter()
                .filter_map(|r| r.occupancy.get(k).copied().flatten())
                .collect();
            BoxStats::from_values(&values)
        })
        .collect()
}

/// `set,n,min,q1,median,q3,max,mean` rows, one per set with masks.
pub fn occupancy_summary_csv(set_names: &[String], stats: &[Option<BoxStats>]) -> String {
    let mut doc = CsvDoc::new(["set", "n", "min", "q1", "median", "q3", "max", "mean"]);
    for (set, b) in set_names.iter().zip(stats) {
        if let Some(b) = b {
            let mut row = vec![set.clone(), b.n.to_string()];
            row.extend([b.min, b.q1, b.median, b.q3, b.max, b.mean].map(python_float));
            doc.row(row);
        }
    }
    doc.finish()
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_module() {
        use crate::occupancy::ObjectSet;
        use crate::rescale::batch::{self, BatchOptions, Sources, Staging};
        use crate::{io::MaskFormat, io::PngMaskFormat, io::encode_mask, io::read_mask};

        let tmp = tempfile::tempdir().unwrap();
        let (gt, out) = (tmp.path().join("gt"), tmp.path().join("out"));
        std::fs::create_dir(&gt).unwrap();
        let m = ndarray::Array2::from_shape_fn((4, 4), |(y, x)| u16::from(y >= 1 && x >= 1));
        let gray8 = MaskFormat::Png(PngMaskFormat {
            bit_depth: 8,
            palette: None,
            trns: None,
        });
        std::fs::write(gt.join("a.png"), encode_mask(m.view(), &gray8).unwrap()).unwrap();

        let sources = Sources {
            masks: Some(gt),
            ..Default::default()
        };
        let opts = BatchOptions {
            factors: vec!["0.5".parse().unwrap()],
            per_factor_dirs: true,
            mask: Default::default(),
            image: Default::default(),
            jpeg_quality: 95,
            objects: ObjectSet::non_background(Some(0), None),
            max_pixels: crate::io::DEFAULT_MAX_PIXELS,
        };
        let items = batch::list_items(&sources).unwrap().items;
        let staging = Staging::new(&out).unwrap();
        let done = batch::run(
            &items,
            &sources,
            &opts,
            staging.path(),
            false,
            &|| {},
            &|| Ok(()),
        )
        .unwrap();
        staging.commit().unwrap();
        // 9 of 16 object pixels; at 0.5 the centred 2×2 content reads source rows and
        // columns 1 and 3, all object: 4 of 16.
        assert_eq!(done.results[0].occupancy, vec![Some(56.25), Some(25.0)]);
        let half = read_mask(&out.join("x0.5/masks/a.png")).unwrap();
        assert_eq!(
            half,
            ndarray::array![[0, 0, 0, 0], [0, 1, 1, 0], [0, 1, 1, 0], [0, 0, 0, 0]]
        );
    }
}
