//! `affmetrics rescale` against the golden outputs of
//! `scripts/golden_rescale.py` (fixtures/rescale), and its safety refusals.

use std::fs;
use std::path::{Path, PathBuf};

use assert_cmd::Command;
use predicates::prelude::*;

use affmetrics::{
    MaskReader, io::ImageFormat, io::ImagePixels, io::MaskFormat, io::encode_image, io::read_image,
    read_mask,
};

const SETS: [&str; 5] = ["x0.5", "x0.667", "x1", "x1.5", "x2"];
const KEYS: [(&str, &str); 5] = [
    ("a", "a.png"),
    ("b", "b.png"),
    ("c", "c.png"),
    ("d", "d.npy"),
    ("e", "e.png"),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fixture(rel: &str) -> PathBuf {
    root().join("fixtures/rescale").join(rel)
}

fn bin() -> Command {
    Command::cargo_bin("affmetrics").unwrap()
}

fn rescale(out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg("rescale")
        .arg("--images")
        .arg(fixture("input/images"))
        .arg("--masks")
        .arg(fixture("input/masks"))
        .arg("--out")
        .arg(out)
        .args(extra)
        .arg("--quiet");
    c
}

fn pixels(p: &Path) -> ImagePixels {
    read_image(p).unwrap_or_else(|e| panic!("{e}")).0
}

/// Runs one configuration over the small fixtures and compares every mask and
/// image with the golden files.
fn check_golden(extra: &[&str], mask_conv: &str, image_interp: &str) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let mut args = vec!["--factors", "0.5,2/3,1,1.5,2"];
    args.extend_from_slice(extra);
    rescale(&out, &args).assert().success();
    for set in SETS {
        for (key, mask_name) in KEYS {
            let got = read_mask(&out.join(set).join("masks").join(mask_name)).unwrap();
            let want = read_mask(&fixture(&format!(
                "expected/masks/{mask_conv}/{set}/{key}.png"
            )))
            .unwrap();
            assert_eq!(got, want, "mask {set}/{mask_name} ({mask_conv})");
            let got = pixels(&out.join(set).join("images").join(format!("{key}.png")));
            let want = pixels(&fixture(&format!(
                "expected/images/{image_interp}/{set}/{key}.png"
            )));
            assert_eq!(got, want, "image {set}/{key} ({image_interp})");
        }
    }
}

#[test]
fn golden_default_bilinear_and_pixel_centre() {
    check_golden(&[], "centre", "bilinear");
}

#[test]
fn golden_area_and_opencv_nearest() {
    check_golden(
        &["--interp", "area", "--nearest-convention", "opencv"],
        "opencv",
        "area",
    );
}

#[test]
fn golden_nearest_images() {
    check_golden(&["--interp", "nearest"], "centre", "nearest");
}

#[test]
fn formats_are_kept_and_factor_one_copies_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    rescale(&out, &["--factors", "0.5,1,2"]).assert().success();
    let mut reader = MaskReader::new();
    for (_, name) in KEYS {
        let input = fixture("input/masks").join(name);
        let (_, want) = reader.read_with_format(&input).unwrap();
        for set in ["x0.5", "x2"] {
            let (_, got) = reader
                .read_with_format(&out.join(set).join("masks").join(name))
                .unwrap();
            assert_eq!(got, want, "{set}/{name}");
        }
        let copy = fs::read(out.join("x1/masks").join(name)).unwrap();
        assert_eq!(copy, fs::read(&input).unwrap(), "x1/{name} is a byte copy");
    }
    // The palette, 16-bit, 2-bit and Fortran-order NPY cases are all there.
    let formats: Vec<String> = KEYS
        .iter()
        .map(|(_, n)| {
            let (_, f) = reader
                .read_with_format(&fixture("input/masks").join(n))
                .unwrap();
            f.describe()
        })
        .collect();
    assert_eq!(
        formats,
        [
            "PNG 8-bit gray",
            "PNG 4-bit palette",
            "PNG 16-bit gray",
            "NPY <i8",
            "PNG 2-bit gray"
        ]
    );
    match reader
        .read_with_format(&fixture("input/masks/d.npy"))
        .unwrap()
        .1
    {
        MaskFormat::Npy(f) => assert!(f.fortran_order),
        other => panic!("{other:?}"),
    }
    for (key, _) in KEYS {
        let a = pixels(&fixture("input/images").join(format!("{key}.png")));
        let b = pixels(&out.join("x0.5/images").join(format!("{key}.png")));
        match (a, b) {
            (ImagePixels::U8(a), ImagePixels::U8(b)) => assert_eq!(a.dim(), b.dim()),
            other => panic!("{key}: sample type changed: {other:?}"),
        }
    }
}

#[test]
fn umd_mini_masks_and_occupancy_match_numpy() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("scales");
    let gt = root().join("fixtures/umd-mini/gt");
    let pgf = tmp.path().join("occ.dat");
    bin()
        .args(["rescale", "--factors", "0.5,2/3,1,1.5,2", "--masks"])
        .arg(&gt)
        .arg("--out")
        .arg(&out)
        .arg("--pgfplots")
        .arg(&pgf)
        .args(["--jobs", "2"])
        .assert()
        .success()
        .stdout(predicate::str::contains("x0.667"));
    let expected = fixture("expected/umd-mini");
    let mut n = 0;
    for entry in walkdir::WalkDir::new(&gt) {
        let entry = entry.unwrap();
        if !entry.file_type().is_file() {
            continue;
        }
        let rel = entry.path().strip_prefix(&gt).unwrap();
        for set in SETS {
            let got = read_mask(&out.join(set).join("masks").join(rel)).unwrap();
            let want = read_mask(&expected.join(set).join(rel.with_extension("png"))).unwrap();
            assert_eq!(got, want, "{set}/{}", rel.display());
            n += 1;
        }
    }
    assert_eq!(n, 100);
    assert_eq!(
        fs::read_to_string(out.join("occupancy.csv")).unwrap(),
        fs::read_to_string(expected.join("occupancy.csv")).unwrap()
    );
    // Quartiles bit-identical to numpy.percentile; the mean is within rounding
    // of numpy's pairwise sum (ours is the exactly rounded sum).
    let got = fs::read_to_string(out.join("occupancy_summary.csv")).unwrap();
    let want = fs::read_to_string(expected.join("occupancy_summary.csv")).unwrap();
    assert_eq!(got.lines().count(), 7);
    for (g, w) in got.lines().zip(want.lines()) {
        let (g, w): (Vec<&str>, Vec<&str>) = (g.split(',').collect(), w.split(',').collect());
        assert_eq!(g[..7], w[..7]);
        if let (Ok(a), Ok(b)) = (g[7].parse::<f64>(), w[7].parse::<f64>()) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "mean {a} vs {b}");
        }
    }
    let table = fs::read_to_string(pgf).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines[0], "lw uw lq uq med");
    assert_eq!(lines.len(), 7);
    // original: min 0, max 15.85…, q1, q3, median in that column order.
    let w: Vec<&str> = want.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(
        lines[1],
        format!("{} {} {} {} {}", 0, w[6], w[3], w[5], w[4])
    );
    // `--pgfplots -`: the same table on stdout, in place of the box table.
    let again = tmp.path().join("again");
    let printed = bin()
        .args(["rescale", "--factors", "0.5,2/3,1,1.5,2", "--masks"])
        .arg(&gt)
        .arg("--out")
        .arg(&again)
        .args(["--pgfplots", "-", "-q"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    assert_eq!(String::from_utf8(printed).unwrap(), table);
    assert!(!std::path::Path::new("-").exists());
}

#[test]
fn single_factor_layout_and_jpeg_images() {
    let tmp = tempfile::tempdir().unwrap();
    let (imgs, masks) = (tmp.path().join("rgb"), tmp.path().join("gt"));
    fs::create_dir_all(imgs.join("sub")).unwrap();
    fs::create_dir_all(masks.join("sub")).unwrap();
    let px = ImagePixels::U8(ndarray::Array3::from_shape_fn((30, 40, 3), |(y, x, c)| {
        (y * 5 + x * 3 + c * 40) as u8
    }));
    let jpeg = encode_image(&px, ImageFormat::Jpeg, 90).unwrap();
    fs::write(imgs.join("sub/0001_rgb.jpg"), &jpeg).unwrap();
    fs::copy(
        fixture("input/masks/a.png"),
        masks.join("sub/0001_label.png"),
    )
    .unwrap();
    // a.png is 9×7, the image 40×30: a size mismatch naming both files.
    let out = tmp.path().join("out");
    let args = [
        "--image-suffix",
        "_rgb",
        "--mask-suffix",
        "_label",
        "--factor",
        "0.5",
    ];
    let mut c = bin();
    c.arg("rescale")
        .arg("--images")
        .arg(&imgs)
        .arg("--masks")
        .arg(&masks)
        .arg("--out")
        .arg(&out)
        .args(args);
    c.assert().code(1).stderr(
        predicate::str::contains("0001_rgb.jpg").and(predicate::str::contains("size mismatch")),
    );
    assert!(!out.exists(), "nothing is left behind on an error");

    let m = ndarray::Array2::from_shape_fn((30, 40), |(y, x)| u16::from(y > 10 && x > 10));
    let m8 = m.mapv(|v| v as u8);
    let png = encode_image(
        &ImagePixels::U8(m8.into_shape_with_order((30, 40, 1)).unwrap()),
        ImageFormat::Png,
        90,
    )
    .unwrap();
    fs::write(masks.join("sub/0001_label.png"), png).unwrap();
    let mut c = bin();
    c.arg("rescale")
        .arg("--images")
        .arg(&imgs)
        .arg("--masks")
        .arg(&masks)
        .arg("--out")
        .arg(&out)
        .args(args)
        .arg("--quiet");
    c.assert().success();
    let (rescaled, format) = read_image(&out.join("images/sub/0001_rgb.jpg")).unwrap();
    assert_eq!(format, ImageFormat::Jpeg);
    assert_eq!(rescaled.size(), (40, 30));
    let mask = read_mask(&out.join("masks/sub/0001_label.png")).unwrap();
    assert_eq!(mask.dim(), (30, 40));
    let occ = fs::read_to_string(out.join("occupancy.csv")).unwrap();
    assert!(occ.starts_with("set,image,occupancy\noriginal,sub/0001_label.png,"));
    assert!(occ.contains("\nx0.5,sub/0001_label.png,"));
}

fn refused(out: &Path, extra: &[&str], code: i32, needle: &str) {
    rescale(out, extra)
        .assert()
        .code(code)
        .stderr(predicate::str::contains(needle));
}

#[test]
fn refuses_output_inside_or_around_the_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("data");
    fs::create_dir_all(data.join("gt")).unwrap();
    fs::copy(fixture("input/masks/a.png"), data.join("gt/a.png")).unwrap();
    for (out, msg) in [
        (data.join("gt"), "is the input directory"),
        (data.join("gt/scaled"), "lies inside the input directory"),
        (data.clone(), "lies inside the output directory"),
    ] {
        bin()
            .args(["rescale", "--factor", "0.5", "--masks"])
            .arg(data.join("gt"))
            .arg("--out")
            .arg(&out)
            .assert()
            .code(2)
            .stderr(predicate::str::contains(msg));
    }
    // A relative spelling of the same directory is caught too.
    bin()
        .current_dir(&data)
        .args([
            "rescale",
            "--factor",
            "0.5",
            "--masks",
            "gt",
            "--out",
            "./gt/../gt/x",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("inside the input"));
    assert!(!data.join("gt/scaled").exists() && !data.join("gt/x").exists());
}

#[test]
fn refuses_a_non_empty_output_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    fs::create_dir_all(&out).unwrap();
    fs::write(out.join("notes.txt"), "keep me").unwrap();
    refused(&out, &["--factor", "0.5"], 2, "is not empty (use --force");
    rescale(&out, &["--factor", "0.5", "--force"])
        .assert()
        .success();
    assert_eq!(
        fs::read_to_string(out.join("notes.txt")).unwrap(),
        "keep me"
    );
    assert!(out.join("masks/a.png").is_file() && out.join("images/a.png").is_file());
    let leftovers: Vec<_> = fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "no staging or temporary files remain");
}

#[test]
fn bad_factors_and_arguments_are_usage_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    for (args, needle) in [
        (vec!["--factor", "0"], "greater than 0"),
        (vec!["--factor", "abc"], "bad scale factor"),
        (vec!["--factors", "0.5,1/2"], "given twice"),
        (vec!["--factors", "0.6667,2/3"], "x0.667"),
        (
            vec!["--factor", "0.5", "--factors", "2"],
            "cannot be used with",
        ),
        (
            vec!["--factor", "0.5", "--jpeg-quality", "0"],
            "jpeg-quality",
        ),
    ] {
        refused(&out, &args, 2, needle);
    }
    bin()
        .args(["rescale", "--factor", "2", "--out"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("--images DIR and/or --masks DIR"));
    bin()
        .args(["rescale", "--factor", "2", "--masks"])
        .arg(tmp.path().join("missing"))
        .arg("--out")
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("missing"));
    assert!(!out.exists());
}

/// A copy of the small fixtures with one corrupt mask.
fn corrupt_copy(tmp: &Path) -> (PathBuf, PathBuf) {
    let (imgs, masks) = (tmp.join("rgb"), tmp.join("gt"));
    fs::create_dir_all(&imgs).unwrap();
    fs::create_dir_all(&masks).unwrap();
    for (key, name) in KEYS {
        fs::copy(
            fixture("input/images").join(format!("{key}.png")),
            imgs.join(format!("{key}.png")),
        )
        .unwrap();
        fs::copy(fixture("input/masks").join(name), masks.join(name)).unwrap();
    }
    let bytes = fs::read(masks.join("c.png")).unwrap();
    fs::write(masks.join("c.png"), &bytes[..bytes.len() / 2]).unwrap();
    (imgs, masks)
}

#[test]
fn a_bad_file_stops_the_run_and_leaves_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let (imgs, masks) = corrupt_copy(tmp.path());
    let out = tmp.path().join("out");
    bin()
        .args(["rescale", "--factors", "0.5,2", "--images"])
        .arg(&imgs)
        .arg("--masks")
        .arg(&masks)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1)
        .stderr(predicate::str::contains("c.png").and(predicate::str::contains("corrupt")));
    assert!(!out.exists(), "no partial output");
    // An existing (empty) output directory stays empty.
    fs::create_dir_all(&out).unwrap();
    bin()
        .args(["rescale", "--factors", "0.5,2", "--masks"])
        .arg(&masks)
        .arg("--out")
        .arg(&out)
        .assert()
        .code(1);
    assert_eq!(fs::read_dir(&out).unwrap().count(), 0);
}

#[test]
fn keep_going_skips_and_reports_bad_files() {
    let tmp = tempfile::tempdir().unwrap();
    let (imgs, masks) = corrupt_copy(tmp.path());
    let out = tmp.path().join("out");
    bin()
        .args(["rescale", "--factors", "0.5,2", "--keep-going", "--images"])
        .arg(&imgs)
        .arg("--masks")
        .arg(&masks)
        .arg("--out")
        .arg(&out)
        .assert()
        .success()
        .stderr(
            predicate::str::contains("skipped 1 bad item").and(predicate::str::contains("c.png")),
        );
    assert!(out.join("x0.5/masks/a.png").is_file());
    assert!(out.join("x2/images/e.png").is_file());
    assert!(!out.join("x0.5/masks/c.png").exists());
    assert!(
        !out.join("x0.5/images/c.png").exists(),
        "the pair is skipped whole"
    );
    let occ = fs::read_to_string(out.join("occupancy.csv")).unwrap();
    assert_eq!(occ.lines().count(), 1 + 3 * 4);
}

#[test]
fn unpaired_files_are_named_unless_allowed() {
    let tmp = tempfile::tempdir().unwrap();
    let (imgs, masks) = corrupt_copy(tmp.path());
    fs::remove_file(masks.join("c.png")).unwrap();
    let out = tmp.path().join("out");
    let run = |extra: &[&str]| {
        let mut c = bin();
        c.args(["rescale", "--factor", "2", "--images"])
            .arg(&imgs)
            .arg("--masks")
            .arg(&masks)
            .arg("--out")
            .arg(&out)
            .args(extra);
        c
    };
    run(&[])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("unpaired").and(predicate::str::contains("c.png")));
    run(&["--allow-missing"])
        .assert()
        .success()
        .stderr(predicate::str::contains("skipped 1 unpaired image"));
    assert!(out.join("images/a.png").is_file() && !out.join("images/c.png").exists());
}

#[test]
fn a_pad_label_that_the_format_cannot_hold_names_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // b.png has an 8-entry palette: pad label 200 is not one of its indices.
    refused(
        &out,
        &["--factor", "0.5", "--pad-label", "200"],
        1,
        "cannot write the rescaled mask",
    );
    assert!(!out.exists());
    // Zoom-in pads nothing, so the same label is fine there.
    rescale(&out, &["--factor", "1.5", "--pad-label", "200"])
        .assert()
        .success();
}
