//! `affmetrics overlay`: every pixel's colour against the colour table of
//! the docs, the colour counts against the NumPy golden confusion counts
//! (fixtures/umd-mini/expected/per_image.csv), and the output-folder rules.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use predicates::prelude::*;

use crate::common::{affmetrics, files_below, root, write_gray};

pub(crate) const TP: [u8; 3] = [0, 114, 178];
pub(crate) const FP: [u8; 3] = [213, 94, 0];
pub(crate) const FN: [u8; 3] = [240, 228, 66];
const CONFUSED: [u8; 3] = [204, 121, 167];
const IGNORED: [u8; 3] = [200, 200, 200];
const CONTOUR: [u8; 3] = [255, 255, 255];

fn umd() -> PathBuf {
    root().join("fixtures/umd-mini")
}

/// Decodes an 8-bit RGB PNG: (width, height, samples).
pub(crate) fn read_rgb(path: &Path) -> (usize, usize, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width as usize, info.height as usize, buf)
}

/// The golden `(tp, fp, fn)` per image key and class id.
pub(crate) fn golden_counts() -> BTreeMap<(String, usize), [u64; 3]> {
    let mut r = csv::Reader::from_path(umd().join("expected/per_image.csv")).unwrap();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            let n = |i: usize| rec[i].parse::<u64>().unwrap();
            (
                (rec[0].to_string(), rec[1].parse().unwrap()),
                [n(2), n(3), n(4)],
            )
        })
        .collect()
}

fn overlay(out: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    affmetrics()
        .arg("overlay")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "--out"])
        .arg(out)
        .args(extra)
        .assert()
}

/// Counts the pixels of each error colour in the top `h` rows, checking on
/// the way that every pixel has the colour the table gives for its labels.
fn check_pixels(
    picture: &Path,
    gt: &ndarray::Array2<u16>,
    pred: &ndarray::Array2<u16>,
    chosen: &[u16],
    ignore: Option<u16>,
) -> [u64; 4] {
    let (w, h) = (gt.ncols(), gt.nrows());
    let (pw, ph, rgb) = read_rgb(picture);
    assert_eq!(pw, w);
    assert!(ph > h, "a legend strip under the overlay");
    let mut n = [0u64; 4];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) * 3;
            let c = [rgb[i], rgb[i + 1], rgb[i + 2]];
            let (g, p) = (gt[[y, x]], pred[[y, x]]);
            let expected = if Some(g) == ignore {
                Some(IGNORED)
            } else {
                match (chosen.contains(&g), chosen.contains(&p)) {
                    (true, _) if g == p => Some(TP),
                    (true, true) => Some(CONFUSED),
                    (true, false) => Some(FN),
                    (false, true) => Some(FP),
                    (false, false) => None,
                }
            };
            match expected {
                Some(e) => assert_eq!(c, e, "{} pixel ({x}, {y}) g={g} p={p}", picture.display()),
                None => assert!(
                    c == CONTOUR || (c[0] == c[1] && c[1] == c[2] && c[0] <= 160),
                    "{} pixel ({x}, {y}) g={g} p={p} is no error but {c:?}",
                    picture.display()
                ),
            }
            for (k, colour) in [TP, FP, FN, CONFUSED].iter().enumerate() {
                n[k] += u64::from(c == *colour);
            }
        }
    }
    n
}

fn masks(key: &str) -> (ndarray::Array2<u16>, ndarray::Array2<u16>) {
    let find = |side: &str| {
        ["png", "npy"]
            .iter()
            .map(|e| umd().join(side).join(format!("{key}.{e}")))
            .find(|p| p.exists())
            .unwrap()
    };
    (
        affmetrics::read_mask(&find("gt")).unwrap(),
        affmetrics::read_mask(&find("pred")).unwrap(),
    )
}

#[test]
fn one_class_overlay_colours_are_its_numpy_counts_pixel_by_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ov");
    overlay(&out, &["--class", "grasp"]).success();
    let golden = golden_counts();
    let keys: Vec<String> = golden.keys().map(|(k, _)| k.clone()).collect();
    assert_eq!(files_below(&out).len(), 20);
    for key in keys.iter().step_by(8) {
        let (gt, pred) = masks(key);
        let n = check_pixels(&out.join(format!("{key}.png")), &gt, &pred, &[1], None);
        let [tp, fp, fn_] = golden[&(key.clone(), 1)];
        assert_eq!(n, [tp, fp, fn_, 0], "{key}");
    }
}

#[test]
fn all_class_overlay_colours_sum_to_the_numpy_counts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ov");
    overlay(&out, &["--side-by-side", "--jobs", "2"]).success();
    let golden = golden_counts();
    let mut keys: Vec<String> = golden.keys().map(|(k, _)| k.clone()).collect();
    keys.dedup();
    for key in &keys {
        let (gt, _) = masks(key);
        let (w, h) = (gt.ncols(), gt.nrows());
        let (pw, _, rgb) = read_rgb(&out.join(format!("{key}.png")));
        assert_eq!(pw, 3 * w + 8, "three panels and two gaps");
        let mut n = [0u64; 4];
        for y in 0..h {
            for x in 2 * (w + 4)..pw {
                let i = (y * pw + x) * 3;
                let c = [rgb[i], rgb[i + 1], rgb[i + 2]];
                for (k, colour) in [TP, FP, FN, CONFUSED].iter().enumerate() {
                    n[k] += u64::from(c == *colour);
                }
            }
        }
        let sum = |j: usize| (1..8).map(|c| golden[&(key.clone(), c)][j]).sum::<u64>();
        assert_eq!(n[0], sum(0), "{key}: TP");
        assert_eq!(n[1] + n[3], sum(1), "{key}: FP");
        assert_eq!(n[2] + n[3], sum(2), "{key}: FN");
    }
}

/// A 6×4 pair with an ignore region, a confusion and an image.
fn small_set(dir: &Path) {
    let gt = vec![
        vec![0, 0, 1, 1, 255, 255],
        vec![0, 1, 1, 1, 255, 255],
        vec![0, 2, 2, 1, 0, 0],
        vec![0, 2, 2, 0, 0, 0],
    ];
    let pred = vec![
        vec![1, 0, 1, 1, 1, 0],
        vec![0, 1, 2, 0, 0, 0],
        vec![0, 2, 2, 1, 0, 2],
        vec![0, 0, 2, 0, 255, 0],
    ];
    write_gray(&dir.join("gt/a.png"), &gt);
    write_gray(&dir.join("pred/a.png"), &pred);
    let rgb: Vec<u8> = (0..24u8)
        .flat_map(|i| [i * 10, 255 - i * 10, 128])
        .collect();
    crate::common::write_png(
        &dir.join("rgb/a.png"),
        6,
        4,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &rgb,
    );
}

#[test]
fn ignored_pixels_are_grey_and_the_image_never_takes_an_error_colour() {
    let dir = tempfile::tempdir().unwrap();
    small_set(dir.path());
    let out = dir.path().join("ov");
    affmetrics()
        .current_dir(dir.path())
        .args([
            "overlay", "pred", "gt", "--images", "rgb", "--out", "ov", "-q",
        ])
        .args(["--classes", "3", "--ignore-index", "255"])
        .assert()
        .success();
    let gt = affmetrics::read_mask(&dir.path().join("gt/a.png")).unwrap();
    let pred = affmetrics::read_mask(&dir.path().join("pred/a.png")).unwrap();
    let n = check_pixels(&out.join("a.png"), &gt, &pred, &[1, 2], Some(255));
    // By hand: TP 4 (class 1) + 3 (class 2); FP at (0,0) and (5,2); FN at
    // (3,1) and (1,3); annotated 1, predicted 2 at (2,1).
    assert_eq!(n, [7, 2, 2, 1]);
}

#[test]
fn a_size_mismatch_names_both_files_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    small_set(dir.path());
    write_gray(&dir.path().join("rgb/a.png"), &vec![vec![0u8; 5]; 4]);
    affmetrics()
        .current_dir(dir.path())
        .args(["overlay", "pred", "gt", "--images", "rgb", "--out", "ov"])
        .args(["--classes", "3", "--ignore-index", "255"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("rgb/a.png").and(predicate::str::contains("gt/a.png")));
    assert!(!dir.path().join("ov").exists());
    // A missing image is named too.
    std::fs::remove_file(dir.path().join("rgb/a.png")).unwrap();
    write_gray(&dir.path().join("rgb/b.png"), &vec![vec![0u8; 6]; 4]);
    affmetrics()
        .current_dir(dir.path())
        .args(["overlay", "pred", "gt", "--images", "rgb", "--out", "ov"])
        .args(["--classes", "3", "--ignore-index", "255"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("no image for the pair \"a\""));
    assert!(!dir.path().join("ov").exists());
}

#[test]
fn output_folder_follows_the_rescale_convention() {
    let dir = tempfile::tempdir().unwrap();
    small_set(dir.path());
    let run = |out: &str, extra: &[&str]| {
        affmetrics()
            .current_dir(dir.path())
            .args([
                "overlay",
                "pred",
                "gt",
                "--classes",
                "3",
                "--ignore-index",
                "255",
            ])
            .args(["-q", "--out", out])
            .args(extra)
            .assert()
    };
    run("gt/ov", &[])
        .code(2)
        .stderr(predicate::str::contains("inside the input directory"));
    run(".", &[])
        .code(2)
        .stderr(predicate::str::contains("lies inside the output directory"));
    std::os::unix::fs::symlink(dir.path().join("pred"), dir.path().join("link")).unwrap();
    run("link", &["--force"])
        .code(2)
        .stderr(predicate::str::contains("is the input directory"));
    std::fs::create_dir(dir.path().join("full")).unwrap();
    std::fs::write(dir.path().join("full/notes.txt"), "mine").unwrap();
    run("full", &[])
        .code(2)
        .stderr(predicate::str::contains("not empty (use --force"));
    run("full", &["--force"]).success();
    assert!(dir.path().join("full/a.png").is_file());
    assert_eq!(
        std::fs::read_to_string(dir.path().join("full/notes.txt")).unwrap(),
        "mine"
    );
    assert!(!dir.path().join("gt/ov").exists());
}

#[test]
fn overlays_are_byte_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    overlay(&a, &["--jobs", "1", "--side-by-side"]).success();
    overlay(&b, &["--jobs", "2", "--side-by-side"]).success();
    let (fa, fb) = (files_below(&a), files_below(&b));
    assert_eq!(fa.len(), 20);
    for (x, y) in fa.iter().zip(&fb) {
        assert_eq!(
            std::fs::read(x).unwrap(),
            std::fs::read(y).unwrap(),
            "{}",
            x.display()
        );
    }
}

#[test]
fn only_worst_draws_the_worst_list_of_the_class() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ov");
    overlay(&out, &["--only-worst", "2", "--class", "grasp"]).success();
    // The two worst grasp images of fixtures/umd-mini/expected/worst_k3.json,
    // named by rank (worst first) so that a file browser lists them in
    // order, with an index saying which is which.
    let names: Vec<String> = files_below(&out)
        .iter()
        .map(|p| p.strip_prefix(&out).unwrap().display().to_string())
        .collect();
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("fixtures/umd-mini/expected/worst_k3.json")).unwrap(),
    )
    .unwrap();
    let grasp = &golden["jaccard"][0];
    assert_eq!(grasp["class"], "grasp");
    let keys: Vec<&str> = grasp["images"].as_array().unwrap()[..2]
        .iter()
        .map(|i| i["key"].as_str().unwrap())
        .collect();
    assert_eq!(
        keys,
        ["knife_01/knife_01_00000004", "mug_02/mug_02_00000002"]
    );
    assert_eq!(
        names,
        [
            "001_knife_01__knife_01_00000004.png",
            "002_mug_02__mug_02_00000002.png",
            "worst.csv"
        ]
    );
    let index = std::fs::read_to_string(out.join("worst.csv")).unwrap();
    assert_eq!(
        index,
        "rank,key,ranked_by,value,file\n\
         1,knife_01/knife_01_00000004,grasp jaccard,0,001_knife_01__knife_01_00000004.png\n\
         2,mug_02/mug_02_00000002,grasp jaccard,0,002_mug_02__mug_02_00000002.png\n"
    );
    overlay(
        &dir.path().join("x"),
        &["--only-worst", "2", "--class", "grasp,cut"],
    )
    .code(2)
    .stderr(predicate::str::contains("at most one --class"));
    overlay(&dir.path().join("x"), &["--class", "handle"])
        .code(2)
        .stderr(predicate::str::contains("not one of the classes"));
}

#[test]
fn images_of_any_depth_and_format_stay_grey_and_hidden_folders_are_skipped() {
    use affmetrics::{io::ImageFormat, io::ImagePixels, io::encode_image};
    let dir = tempfile::tempdir().unwrap();
    small_set(dir.path());
    // The same masks under keys b and c: b with a 16-bit RGB PNG, c with an
    // 8-bit gray JPEG (upper-case extension); a keeps its 8-bit RGB PNG.
    for k in ["b", "c"] {
        for side in ["gt", "pred"] {
            std::fs::copy(
                dir.path().join(format!("{side}/a.png")),
                dir.path().join(format!("{side}/{k}.png")),
            )
            .unwrap();
        }
    }
    let deep = ImagePixels::U16(ndarray::Array3::from_shape_fn((4, 6, 3), |(y, x, c)| {
        (y * 16000 + x * 9000 + c * 3000) as u16
    }));
    std::fs::write(
        dir.path().join("rgb/b.png"),
        encode_image(&deep, ImageFormat::Png, 90).unwrap(),
    )
    .unwrap();
    let gray = ImagePixels::U8(ndarray::Array3::from_elem((4, 6, 1), 250u8));
    std::fs::write(
        dir.path().join("rgb/c.JPEG"),
        encode_image(&gray, ImageFormat::Jpeg, 90).unwrap(),
    )
    .unwrap();
    // A notebook checkpoint with the same key is skipped (hidden folder).
    std::fs::create_dir_all(dir.path().join("rgb/.ipynb_checkpoints")).unwrap();
    std::fs::write(dir.path().join("rgb/.ipynb_checkpoints/a.png"), b"junk").unwrap();
    affmetrics()
        .current_dir(dir.path())
        .args([
            "overlay", "pred", "gt", "--images", "rgb", "--out", "ov", "-q",
        ])
        .args(["--classes", "3", "--ignore-index", "255"])
        .assert()
        .success();
    let gt = affmetrics::read_mask(&dir.path().join("gt/a.png")).unwrap();
    let pred = affmetrics::read_mask(&dir.path().join("pred/a.png")).unwrap();
    for k in ["a", "b", "c"] {
        let n = check_pixels(
            &dir.path().join(format!("ov/{k}.png")),
            &gt,
            &pred,
            &[1, 2],
            Some(255),
        );
        assert_eq!(n, [7, 2, 2, 1], "{k}");
    }
    // Two images with one key are an error naming both.
    std::fs::write(dir.path().join("rgb/a.jpg"), b"x").unwrap();
    affmetrics()
        .current_dir(dir.path())
        .args(["overlay", "pred", "gt", "--images", "rgb", "--out", "ov2"])
        .args(["--classes", "3", "--ignore-index", "255"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("a.jpg").and(predicate::str::contains("a.png")));
    assert!(!dir.path().join("ov2").exists());
}
