//! `score` on bad input: exit code 1 for data errors, 2 for usage errors, a
//! message naming the file and the problem, and no partial output files.

use crate::common::{affmetrics, files_below, tiny_dataset, write_gray, write_png};
use predicates::prelude::*;

fn score_in(dir: &std::path::Path) -> assert_cmd::Command {
    let mut c = affmetrics();
    c.current_dir(dir)
        .args(["score", "pred", "gt", "--classes", "3", "--quiet"]);
    c
}

#[test]
fn tiny_dataset_scores_perfectly() {
    let d = tiny_dataset();
    score_in(d.path())
        .args(["--format", "csv", "--metrics", "jaccard"])
        .assert()
        .success()
        .stdout(predicate::str::contains("1,class1,1,1,1,1,"));
}

#[test]
fn colour_png_is_refused_with_a_hint() {
    let d = tiny_dataset();
    let p = d.path().join("pred/a.png");
    write_png(
        &p,
        2,
        2,
        png::ColorType::Rgb,
        png::BitDepth::Eight,
        &[0; 12],
    );
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("pred/a.png"))
        .stderr(predicate::str::contains("colour image"))
        .stderr(predicate::str::contains("palette"));
}

#[test]
fn truncated_and_garbage_files_name_the_file() {
    let d = tiny_dataset();
    let p = d.path().join("gt/a.png");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() - 20]).unwrap();
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("gt/a.png"));
    std::fs::write(&p, b"this is not a png").unwrap();
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("gt/a.png"))
        .stderr(predicate::str::contains("not a valid PNG"));
    std::fs::remove_file(&p).unwrap();
    std::fs::write(d.path().join("gt/a.npy"), b"\x93NUMPY\x01\x00garbage").unwrap();
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("gt/a.npy"));
}

#[test]
fn size_mismatch_names_both_files_and_sizes() {
    let d = tiny_dataset();
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 1, 2]]);
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("pred/a.png is 2x2"))
        .stderr(predicate::str::contains("gt/a.png is 3x1"));
}

#[test]
fn out_of_range_labels_name_ids_and_counts() {
    let d = tiny_dataset();
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 7], vec![7, 9]]);
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("gt/a.png"))
        .stderr(predicate::str::contains("id 7 (2 px), id 9 (1 px)"));
    // With an ignore id, that id is allowed.
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 255], vec![255, 1]]);
    score_in(d.path())
        .args(["--ignore-index", "255"])
        .assert()
        .success();
}

#[test]
fn unpaired_files_are_listed_unless_allowed() {
    let d = tiny_dataset();
    write_gray(&d.path().join("pred/extra.png"), &[vec![0]]);
    write_gray(&d.path().join("gt/sub/only_gt.png"), &[vec![0]]);
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("1 prediction file(s)"))
        .stderr(predicate::str::contains("extra.png"))
        .stderr(predicate::str::contains("only_gt.png"))
        .stderr(predicate::str::contains("--allow-missing"));
    affmetrics()
        .current_dir(d.path())
        .args([
            "score",
            "pred",
            "gt",
            "--classes",
            "3",
            "--allow-missing",
            "--format",
            "json",
        ])
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "skipped 1 unpaired prediction(s) and 1 unpaired annotation(s)",
        ))
        .stdout(predicate::str::contains("\"images\": 1"));
}

#[test]
fn suffixes_pair_umd_style_names() {
    let d = tempfile::tempdir().unwrap();
    write_gray(&d.path().join("pred/obj/0001.png"), &[vec![1]]);
    write_gray(&d.path().join("gt/obj/0001_label.png"), &[vec![1]]);
    score_in(d.path()).assert().code(1);
    score_in(d.path())
        .args(["--gt-suffix", "_label"])
        .assert()
        .success();
}

#[test]
fn empty_directory_and_duplicate_stems_are_errors() {
    let d = tiny_dataset();
    std::fs::create_dir_all(d.path().join("empty")).unwrap();
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "empty", "--classes", "3"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("empty holds no mask files"));
    let npy = {
        let mut header = "{'descr': '|u1', 'fortran_order': False, 'shape': (2, 2), }".to_string();
        while (10 + header.len() + 1) % 64 != 0 {
            header.push(' ');
        }
        header.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend((header.len() as u16).to_le_bytes());
        b.extend(header.as_bytes());
        b.extend([0u8, 1, 1, 2]);
        b
    };
    std::fs::write(d.path().join("pred/a.npy"), npy).unwrap();
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("two masks"))
        .stderr(predicate::str::contains("a.npy"));
    affmetrics()
        .args([
            "score",
            "/nonexistent/pred",
            "/nonexistent/gt",
            "--classes",
            "3",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("/nonexistent/pred"));
}

#[test]
fn usage_errors_exit_2() {
    let d = tiny_dataset();
    // No class option names the classes that --mean-classes picks from.
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "gt", "--mean-classes", "1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains(
            "--mean-classes picks among named classes",
        ));
    // Two class options.
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "gt", "--classes", "3", "--preset", "umd"])
        .assert()
        .code(2);
    score_in(d.path())
        .args(["--ignore-index", "1"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("ignore id 1 is also class 1"));
    score_in(d.path())
        .args(["--background", "5"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("background id 5"));
    score_in(d.path())
        .args(["--format", "xml"])
        .assert()
        .code(2);
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "gt", "--class-names", "a,a"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("appears twice"));
    score_in(d.path())
        .args(["--json", "out.json", "--per-image", "out.json"])
        .assert()
        .code(2);
    score_in(d.path())
        .args(["--json", "missing_dir/out.json"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("does not exist"));
}

#[test]
fn no_partial_output_on_error() {
    let d = tiny_dataset();
    // Many good pairs, then a bad one late in key order.
    for i in 0..600 {
        let m = vec![vec![0u8, 1], vec![1, 2]];
        write_gray(&d.path().join(format!("pred/b{i:04}.png")), &m);
        write_gray(&d.path().join(format!("gt/b{i:04}.png")), &m);
    }
    write_gray(&d.path().join("gt/z.png"), &[vec![0, 1], vec![1, 9]]);
    write_gray(&d.path().join("pred/z.png"), &[vec![0, 1], vec![1, 2]]);
    std::fs::create_dir_all(d.path().join("out")).unwrap();
    score_in(d.path())
        .args([
            "--per-image",
            "out/pi.csv",
            "--per-image-legacy",
            "out/lg.csv",
            "--json",
            "out/s.json",
        ])
        .assert()
        .code(1)
        .stderr(predicate::str::contains("gt/z.png"));
    assert!(
        files_below(&d.path().join("out")).is_empty(),
        "{:?}",
        files_below(&d.path().join("out"))
    );
}

#[test]
fn an_input_is_never_overwritten() {
    let d = tiny_dataset();
    let before = std::fs::read(d.path().join("gt/a.png")).unwrap();
    score_in(d.path())
        .args(["--json", "gt/a.png"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("inside the input directory"));
    assert_eq!(std::fs::read(d.path().join("gt/a.png")).unwrap(), before);
}

#[test]
fn other_mask_encodings_read_as_ids() {
    // 16-bit gray, palette (indices, not colours), 4-bit palette.
    let d = tempfile::tempdir().unwrap();
    let ids = [0u8, 1, 2, 1];
    write_gray(
        &d.path().join("gt/a.png"),
        &[ids[..2].to_vec(), ids[2..].to_vec()],
    );
    let sixteen: Vec<u8> = ids.iter().flat_map(|&v| [0u8, v]).collect();
    write_png(
        &d.path().join("pred/a.png"),
        2,
        2,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &sixteen,
    );
    write_gray(
        &d.path().join("gt/b.png"),
        &[ids[..2].to_vec(), ids[2..].to_vec()],
    );
    write_png(
        &d.path().join("pred/b.png"),
        2,
        2,
        png::ColorType::Indexed,
        png::BitDepth::Eight,
        &ids,
    );
    write_gray(
        &d.path().join("gt/c.png"),
        &[ids[..2].to_vec(), ids[2..].to_vec()],
    );
    // 4-bit: two pixels per byte, rows padded to a byte.
    write_png(
        &d.path().join("pred/c.png"),
        2,
        2,
        png::ColorType::Indexed,
        png::BitDepth::Four,
        &[0x01, 0x21],
    );
    score_in(d.path())
        .args(["--format", "csv", "--metrics", "jaccard"])
        .assert()
        .success()
        .stdout(predicate::str::contains(",mean,1,1,1,1,"));
}

#[test]
fn extreme_arguments_are_refused_up_front() {
    let d = tiny_dataset();
    for extra in [
        vec!["--beta", "1e160"],
        vec!["--jobs", "100000"],
        vec!["--bootstrap", "1000000000"],
        vec!["--bootstrap", "5"],
    ] {
        score_in(d.path()).args(&extra).assert().code(2);
    }
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "gt", "--classes", "60000"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("more than affmetrics handles"));
}

#[test]
fn an_unwritable_output_fails_before_any_output_is_written() {
    let d = tiny_dataset();
    score_in(d.path())
        .args([
            "--per-image",
            "pi.csv",
            "--save-state",
            "st.json",
            "--json",
            "/proc/x.json",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("cannot write /proc/x.json"));
    assert!(!d.path().join("pi.csv").exists() && !d.path().join("st.json").exists());
}

#[cfg(unix)]
#[test]
fn symlinked_and_special_outputs_are_written_through() {
    let d = tiny_dataset();
    std::fs::write(d.path().join("real.json"), "old").unwrap();
    std::os::unix::fs::symlink(d.path().join("real.json"), d.path().join("link.json")).unwrap();
    score_in(d.path())
        .args(["--json", "link.json"])
        .assert()
        .success();
    assert!(
        std::fs::symlink_metadata(d.path().join("link.json"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(d.path().join("real.json"))
            .unwrap()
            .contains("affmetrics_version")
    );
    score_in(d.path())
        .args(["--json", "/dev/stdout", "--format", "csv"])
        .assert()
        .success()
        .stdout(predicate::str::contains("\"affmetrics_version\""));
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
}

#[test]
fn a_suffix_that_matches_no_file_is_an_error_or_with_allow_missing_a_warning() {
    let d = tiny_dataset();
    score_in(d.path())
        .args(["--gt-suffix", "_label"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "--gt-suffix \"_label\" matches no file name in gt",
        ));
    affmetrics()
        .current_dir(d.path())
        .args(["score", "pred", "gt", "--classes", "3"])
        .args(["--pred-suffix", "_pred", "--allow-missing"])
        .assert()
        .success()
        .stderr(predicate::str::contains(
            "warning: --pred-suffix \"_pred\" matches no file name in pred",
        ));
}

#[test]
fn an_unknown_id_suggests_the_ignore_index_and_the_ignore_suggestion_is_free() {
    let d = tiny_dataset();
    write_gray(&d.path().join("gt/a.png"), &[vec![0, 255], vec![1, 2]]);
    score_in(d.path())
        .assert()
        .code(1)
        .stderr(predicate::str::contains("id 255 (1 px)"))
        .stderr(predicate::str::contains("pass --ignore-index 255"));
    // With the ignore id set the hint is not given.
    score_in(d.path())
        .args(["--ignore-index", "255"])
        .assert()
        .success();
    affmetrics()
        .current_dir(d.path())
        .args([
            "score",
            "pred",
            "gt",
            "--classes",
            "256",
            "--ignore-index",
            "255",
        ])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("(e.g. 256)"));
}

#[test]
fn json_dash_writes_the_document_to_stdout_and_no_file_named_dash() {
    let d = tiny_dataset();
    let out = score_in(d.path())
        .args(["--json", "-"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let doc: serde_json::Value = serde_json::from_slice(&out).expect("stdout is the JSON document");
    assert_eq!(doc["images"], 1);
    assert!(!d.path().join("-").exists());
    // Only one output can take standard output: refused before anything
    // is written.
    score_in(d.path())
        .args(["--json", "-", "--per-image", "-"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("both ask for standard output"));
    assert!(!d.path().join("-").exists());
}

#[test]
fn help_examples_fit_80_columns_one_command_a_line() {
    for cmd in [
        "score",
        "aggregate",
        "compare",
        "sweep",
        "plot",
        "merge",
        "rescale",
        "occupancy",
        "significance",
        "overlay",
        "report",
        "completions",
        "man",
    ] {
        let out = affmetrics().args([cmd, "--help"]).output().unwrap();
        let text = String::from_utf8(out.stdout).unwrap();
        let examples = text.split_once("Example").map_or("", |(_, e)| e);
        for line in examples.lines() {
            assert!(
                line.chars().count() <= 78,
                "{cmd} --help: {line:?} is too wide"
            );
        }
        // A wrapped command continues with `\` and an indented line.
        let lines: Vec<&str> = examples.lines().collect();
        for pair in lines.windows(2) {
            if pair[1].starts_with("      ") {
                assert!(
                    pair[0].ends_with(" \\"),
                    "{cmd} --help: {:?} continues without `\\`",
                    pair[0]
                );
            }
        }
    }
}
