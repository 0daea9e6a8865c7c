//! `affmetrics sod` and `sod-merge`: inputs refused with the file named,
//! options, shards, thread counts and output guards.

use std::path::Path;

use serde_json::Value;

use crate::common::{affmetrics, files_below, root, write_gray, write_png};

/// A 2-D little-endian NPY array of `descr` holding `data`.
fn npy(descr: &str, h: usize, w: usize, data: &[u8]) -> Vec<u8> {
    let mut header =
        format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': ({h}, {w}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(data);
    out
}

fn f64_npy(values: &[f64], h: usize, w: usize) -> Vec<u8> {
    let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    npy("<f8", h, w, &data)
}

/// A folder pair holding one 2×3 annotation `a` and nothing else yet.
fn dataset() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    write_gray(
        &dir.path().join("gt/a.png"),
        &[vec![0, 255, 255], vec![0, 0, 255]],
    );
    std::fs::create_dir_all(dir.path().join("pred")).unwrap();
    dir
}

fn sod(dir: &Path) -> assert_cmd::Command {
    let mut cmd = affmetrics();
    cmd.arg("sod")
        .arg(dir.join("pred"))
        .arg(dir.join("gt"))
        .arg("-q");
    cmd
}

fn json_of(out: &std::process::Output) -> Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn sod_refuses_float_maps_outside_0_1_and_nan_naming_the_file() {
    for (bad, what) in [(1.5, "1.5"), (-0.25, "-0.25"), (f64::NAN, "NaN")] {
        let dir = dataset();
        let p = dir.path().join("pred/a.npy");
        std::fs::write(&p, f64_npy(&[0.0, 0.5, bad, 0.0, 0.1, 1.0], 2, 3)).unwrap();
        let json = dir.path().join("out.json");
        let out = sod(dir.path()).arg("--json").arg(&json).output().unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("a.npy") && err.contains(what) && err.contains("[0, 1]"),
            "{err}"
        );
        assert!(err.contains("row 0, column 2"), "{err}");
        assert!(!json.exists(), "no partial output");
    }
}

#[test]
fn sod_refuses_palette_and_wide_integer_predictions() {
    let dir = dataset();
    write_png(
        &dir.path().join("pred/a.png"),
        3,
        2,
        png::ColorType::Indexed,
        png::BitDepth::Eight,
        &[0, 1, 2, 3, 4, 5],
    );
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a.png") && err.contains("palette"), "{err}");

    let dir = dataset();
    let ints: Vec<u8> = [0i32, 1, 2, 3, 4, 5]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    std::fs::write(dir.path().join("pred/a.npy"), npy("<i4", 2, 3, &ints)).unwrap();
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a.npy") && err.contains("uint8"), "{err}");
}

#[test]
fn sod_refuses_a_size_mismatch() {
    let dir = dataset();
    write_gray(&dir.path().join("pred/a.png"), &[vec![0, 255], vec![0, 0]]);
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("size mismatch") && err.contains("a.png"),
        "{err}"
    );
}

#[test]
fn sod_reads_the_same_map_from_8_bit_16_bit_and_float_files() {
    // 0, 51, 255 on the 8-bit scale; 16-bit ×257 and float /255 are the
    // same values in [0, 1], so every measure is equal.
    let levels = [0u8, 51, 255, 0, 102, 255];
    let dir8 = dataset();
    write_gray(
        &dir8.path().join("pred/a.png"),
        &[levels[..3].to_vec(), levels[3..].to_vec()],
    );
    let dir16 = dataset();
    let wide: Vec<u8> = levels
        .iter()
        .flat_map(|&v| (u16::from(v) * 257).to_be_bytes())
        .collect();
    write_png(
        &dir16.path().join("pred/a.png"),
        3,
        2,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &wide,
    );
    let dirf = dataset();
    let floats: Vec<f64> = levels.iter().map(|&v| f64::from(v) / 255.0).collect();
    std::fs::write(dirf.path().join("pred/a.npy"), f64_npy(&floats, 2, 3)).unwrap();
    let docs: Vec<Value> = [&dir8, &dir16, &dirf]
        .iter()
        .map(|d| {
            json_of(
                &sod(d.path())
                    .args(["--format", "json", "--no-normalize"])
                    .output()
                    .unwrap(),
            )
        })
        .collect();
    for d in &docs[1..] {
        for key in ["mae", "smeasure", "wfmeasure", "fmeasure", "emeasure"] {
            assert_eq!(d[key], docs[0][key], "{key}");
        }
    }
}

#[test]
fn sod_gt_threshold_moves_the_foreground() {
    let dir = dataset();
    write_gray(
        &dir.path().join("gt/a.png"),
        &[vec![100, 129, 200], vec![0, 0, 150]],
    );
    write_gray(
        &dir.path().join("pred/a.png"),
        &[vec![255, 255, 255], vec![0, 0, 255]],
    );
    let mae = |t: &str| {
        json_of(
            &sod(dir.path())
                .args(["--format", "json", "--gt-threshold", t])
                .output()
                .unwrap(),
        )["mae"]
            .as_f64()
            .unwrap()
    };
    // > 99: the prediction is perfect; > 128 (default): pixel 100 is a false positive.
    assert_eq!(mae("99"), 0.0);
    assert_eq!(mae("128"), 1.0 / 6.0);
    let out = sod(dir.path())
        .args(["--gt-threshold", "256"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn sod_wfm_empty_gt_skip_leaves_empty_annotations_out() {
    let dir = dataset();
    write_gray(
        &dir.path().join("pred/a.png"),
        &[vec![0, 255, 255], vec![0, 0, 255]],
    );
    write_gray(
        &dir.path().join("gt/b.png"),
        &[vec![0, 0, 0], vec![0, 0, 0]],
    );
    write_gray(
        &dir.path().join("pred/b.png"),
        &[vec![0, 9, 0], vec![0, 0, 0]],
    );
    let wfm = |how: &str| {
        json_of(
            &sod(dir.path())
                .args(["--format", "json", "--wfm-empty-gt", how])
                .output()
                .unwrap(),
        )["wfmeasure"]
            .as_f64()
            .unwrap()
    };
    let perfect = wfm("skip");
    assert!((perfect - 1.0).abs() < 1e-12, "{perfect}");
    assert!((wfm("zero") - perfect / 2.0).abs() < 1e-15);
}

#[test]
fn sod_is_the_same_for_any_thread_count_and_for_merged_shards() {
    let fixtures = root().join("fixtures/sod");
    let dir = tempfile::tempdir().unwrap();
    let whole = |jobs: &str| {
        affmetrics()
            .arg("sod")
            .arg(fixtures.join("pred"))
            .arg(fixtures.join("gt"))
            .args(["-q", "--format", "json", "--jobs", jobs])
            .output()
            .unwrap()
    };
    let one = whole("1");
    assert!(one.status.success());
    assert_eq!(one.stdout, whole("2").stdout);
    let mut states = Vec::new();
    for k in 1..=3 {
        let state = dir.path().join(format!("s{k}.json"));
        let out = affmetrics()
            .arg("sod")
            .arg(fixtures.join("pred"))
            .arg(fixtures.join("gt"))
            .args(["-q", "--shard", &format!("{k}/3"), "--save-state"])
            .arg(&state)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        states.push(state);
    }
    let merged = affmetrics()
        .arg("sod-merge")
        .args(&states)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    assert_eq!(
        String::from_utf8_lossy(&merged.stdout),
        String::from_utf8_lossy(&one.stdout)
    );
    // A shard missing, or given twice: refused.
    let out = affmetrics()
        .arg("sod-merge")
        .args(&states[..2])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("shard 3/3 is missing"));
    let out = affmetrics()
        .arg("sod-merge")
        .args([&states[0], &states[0], &states[1]])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    // A corrupt state names its file.
    std::fs::write(&states[2], "{\"format\": 3}").unwrap();
    let out = affmetrics()
        .arg("sod-merge")
        .args(&states)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("s3.json"));
}

#[test]
fn sod_never_writes_onto_an_input() {
    let dir = dataset();
    write_gray(
        &dir.path().join("pred/a.png"),
        &[vec![0, 255, 255], vec![0, 0, 255]],
    );
    let target = dir.path().join("pred/a.png");
    let before = std::fs::read(&target).unwrap();
    // Directly, and through a symbolic link.
    let link = dir.path().join("link.csv");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&target, &link).unwrap();
    for out_path in [&target, &link] {
        if !out_path.exists() {
            continue;
        }
        for flag in ["--json", "--per-image", "--curves", "--save-state"] {
            let out = sod(dir.path()).arg(flag).arg(out_path).output().unwrap();
            assert_eq!(out.status.code(), Some(2), "{flag}");
        }
    }
    assert_eq!(std::fs::read(&target).unwrap(), before);
    assert_eq!(files_below(&dir.path().join("pred")).len(), 1);
}

#[test]
fn sod_writes_per_image_and_curves_and_formats() {
    let dir = dataset();
    write_gray(
        &dir.path().join("pred/a.png"),
        &[vec![0, 200, 255], vec![30, 0, 255]],
    );
    let out = sod(dir.path()).args(["--per-image", "-"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with(
        "image,mae,smeasure,wfmeasure,fm_adaptive,fm_mean,fm_max,em_adaptive,em_mean,em_max\na,"
    ));
    let out = sod(dir.path()).args(["--curves", "-"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().count(), 257);
    assert!(text.starts_with("threshold,precision,recall,fmeasure,emeasure\n0,"));
    let out = sod(dir.path()).args(["--format", "csv"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with(
        "images,mae,smeasure,wfmeasure,fm_adaptive,fm_mean,fm_max,em_adaptive,em_mean,em_max\n1,"
    ));
    let out = sod(dir.path())
        .args(["--format", "markdown"])
        .output()
        .unwrap();
    assert!(
        String::from_utf8(out.stdout)
            .unwrap()
            .contains("| S-measure |")
    );
    let out = sod(dir.path())
        .args(["--json", "-", "--curves", "-"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn sod_reads_gray_saved_as_rgb_and_refuses_real_colour() {
    // PySODMetrics' own test set has an annotation saved as RGB with equal
    // channels: it reads as its gray levels; differing channels or
    // transparency are refused with the file named.
    let rows = [vec![0u8, 200, 255], vec![30, 0, 255]];
    let gray = dataset();
    write_gray(&gray.path().join("pred/a.png"), &rows);
    let rgb = dataset();
    let triple: Vec<u8> = rows.concat().iter().flat_map(|&v| [v, v, v]).collect();
    write_png(
        &rgb.path().join("pred/a.png"),
        3,
        2,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &triple,
    );
    let a = json_of(
        &sod(gray.path())
            .args(["--format", "json"])
            .output()
            .unwrap(),
    );
    let b = json_of(&sod(rgb.path()).args(["--format", "json"]).output().unwrap());
    assert_eq!(a["mae"], b["mae"]);
    assert_eq!(a["smeasure"], b["smeasure"]);
    let mut colour = triple.clone();
    colour[1] = 7;
    write_png(
        &rgb.path().join("pred/a.png"),
        3,
        2,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &colour,
    );
    let out = sod(rgb.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("a.png") && err.contains("differ"), "{err}");
    let rgba: Vec<u8> = rows.concat().iter().flat_map(|&v| [v, v, v, 128]).collect();
    write_png(
        &rgb.path().join("pred/a.png"),
        3,
        2,
        png::ColorType::Rgba,
        png::BitDepth::Eight,
        &rgba,
    );
    let out = sod(rgb.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("transparent"));
}

#[test]
fn sod_refuses_a_lying_npy_header_before_allocating() {
    // 40 bytes of data behind a header that claims 10^10 float64 values,
    // then one that claims more data than the file holds.
    let dir = dataset();
    let p = dir.path().join("pred/a.npy");
    std::fs::write(&p, npy("<f8", 100_000, 100_000, &[0u8; 40])).unwrap();
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("a.npy") && err.contains("--max-pixels"),
        "{err}"
    );
    std::fs::write(&p, npy("<f8", 2, 3, &[0u8; 40])).unwrap();
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("truncated"));
    std::fs::write(&p, npy("<f8", 2, 0, &[])).unwrap();
    let out = sod(dir.path()).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
}

/// `sod --curves` of the fixtures, into `dir/<name>.csv`.
fn fixture_curves(dir: &Path, name: &str, extra: &[&str]) -> std::path::PathBuf {
    let fixtures = root().join("fixtures/sod");
    let out = dir.join(format!("{name}.csv"));
    let run = affmetrics()
        .arg("sod")
        .arg(fixtures.join("pred"))
        .arg(fixtures.join("gt"))
        .args(["-q", "--curves"])
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

#[cfg(feature = "plot")]
#[test]
fn plot_pr_and_fcurve_draw_png_svg_and_tex() {
    let dir = tempfile::tempdir().unwrap();
    let a = fixture_curves(dir.path(), "a", &[]);
    let b = fixture_curves(dir.path(), "b", &["--no-normalize"]);
    for (kind, ext) in [
        ("pr", "png"),
        ("pr", "svg"),
        ("pr", "tex"),
        ("fcurve", "png"),
        ("fcurve", "svg"),
        ("fcurve", "tex"),
    ] {
        let out = dir.path().join(format!("{kind}.{ext}"));
        let run = affmetrics()
            .args([
                "plot",
                kind,
                &format!("norm={}", a.display()),
                &format!("raw={}", b.display()),
                "-o",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{kind} {ext}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        let bytes = std::fs::read(&out).unwrap();
        match ext {
            "png" => {
                let img = image::load_from_memory(&bytes).unwrap();
                assert!(img.width() > 300 && img.height() > 200);
            }
            "svg" => {
                let text = String::from_utf8(bytes).unwrap();
                roxmltree::Document::parse(&text).unwrap();
                assert!(text.contains("norm") && text.contains("raw"));
            }
            _ => {
                let text = String::from_utf8(bytes).unwrap();
                assert_eq!(text.matches("\\addplot").count(), 2, "{text}");
                assert!(text.contains("\\addlegendentry{raw}"));
            }
        }
    }
    // The F curve has the 256 thresholds of the file, x from 0 to 5 ticks.
    let tex = std::fs::read_to_string(dir.path().join("fcurve.tex")).unwrap();
    assert!(
        tex.contains("xticklabels={{0},{51},{102},{153},{204},{255}}"),
        "{tex}"
    );
}

#[cfg(feature = "plot")]
#[test]
fn plot_pr_refuses_a_bad_curves_file_and_an_output_on_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let a = fixture_curves(dir.path(), "a", &[]);
    let text = std::fs::read_to_string(&a).unwrap();
    let cut = dir.path().join("cut.csv");
    std::fs::write(&cut, text.lines().take(100).collect::<Vec<_>>().join("\n")).unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, text.replacen("\n3,", "\n3,NaN", 1)).unwrap();
    for (file, words) in [(&cut, "256"), (&bad, "line 5")] {
        let out = affmetrics()
            .args(["plot", "pr"])
            .arg(file)
            .arg("-o")
            .arg(dir.path().join("x.png"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(file.file_name().unwrap().to_str().unwrap()) && err.contains(words),
            "{err}"
        );
        assert!(!dir.path().join("x.png").exists());
    }
    let before = std::fs::read(&a).unwrap();
    let out = affmetrics()
        .args(["plot", "fcurve"])
        .arg(&a)
        .arg("-o")
        .arg(&a)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&a).unwrap(), before);
}

/// The per-image CSV of `sod` neutralises an image key a spreadsheet would
/// run as a formula, as every other CSV writer does (it wrote it verbatim).
#[test]
fn sod_per_image_keys_are_safe_csv_cells() {
    let dir = tempfile::tempdir().unwrap();
    let rows = [vec![0u8, 255, 255], vec![0, 0, 255]];
    for side in ["gt", "pred"] {
        write_gray(&dir.path().join(side).join("=cmd.png"), &rows);
    }
    let csv = dir.path().join("per_image.csv");
    let out = sod(dir.path())
        .arg("--per-image")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let row = text.lines().nth(1).unwrap();
    assert!(row.starts_with("'=cmd,"), "{text}");
}

/// The soft-map NPY reader shares the mask reader's header checks: a key
/// named twice is refused (it took the first, NumPy the last), and so is a
/// `fortran_order` that is neither True nor False (it read as False).
#[test]
fn sod_refuses_npy_headers_the_mask_reader_refuses() {
    let data: Vec<u8> = [0.0f64, 0.5, 1.0, 0.0, 0.1, 1.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let twice = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), 'shape': (2, 3), }";
    let odd = "{'descr': '<f8', 'fortran_order': Maybe, 'shape': (2, 3), }";
    for (header, words) in [(twice, "'shape' 2 times"), (odd, "fortran_order")] {
        let dir = dataset();
        let mut h = header.to_string();
        while (10 + h.len() + 1) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
        bytes.extend((h.len() as u16).to_le_bytes());
        bytes.extend(h.as_bytes());
        bytes.extend(&data);
        std::fs::write(dir.path().join("pred/a.npy"), bytes).unwrap();
        let out = sod(dir.path()).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{header}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("a.npy") && err.contains(words), "{err}");
    }
}
