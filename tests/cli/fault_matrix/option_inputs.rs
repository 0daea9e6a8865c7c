//! The fault matrix's rows for the files read through options (label maps,
//! class name files, per-image CSVs given to `aggregate`, …): each row sets
//! up a folder, runs one command under a 2 GiB address-space limit, and
//! says the exit code and words the output must hold. A refused command
//! leaves every file of the folder as it was: same bytes, same links.

use std::path::Path;

use super::helpers::*;
use super::option_setups::*;

/// One row.
struct Row {
    /// What is being tried.
    name: &'static str,
    /// Makes the files in the (empty) folder; returns the command line.
    setup: fn(&Path) -> Vec<String>,
    /// The exit code.
    code: i32,
    /// Words that stdout + stderr must hold (case-sensitive).
    words: &'static [&'static str],
}

const ROWS: &[Row] = &[
    // ---- outputs onto files read through options ----
    Row {
        name: "--json onto the --label-map",
        setup: |d| {
            umd_with_map(d);
            score(&["--label-map", "m.csv", "--json", "m.csv"])
        },
        code: 2,
        words: &["refusing to overwrite the input m.csv"],
    },
    Row {
        name: "--per-image onto the --class-names-file",
        setup: |d| {
            umd_with_names(d);
            args(&[
                "score",
                "pred",
                "gt",
                "--class-names-file",
                "names.txt",
                "--per-image",
                "names.txt",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input names.txt"],
    },
    Row {
        name: "--save-state is a link to the --label-map",
        setup: |d| {
            umd_with_map(d);
            symlink("m.csv", &d.join("s.json"));
            score(&["--label-map", "m.csv", "--save-state", "s.json"])
        },
        code: 2,
        words: &["refusing to overwrite the input m.csv", "s.json"],
    },
    Row {
        name: "--confusion is a hard link of the --label-map",
        setup: |d| {
            umd_with_map(d);
            std::fs::hard_link(d.join("m.csv"), d.join("h.csv")).unwrap();
            score(&["--label-map", "m.csv", "--confusion", "h.csv"])
        },
        code: 2,
        words: &["refusing to overwrite the input m.csv", "h.csv"],
    },
    Row {
        name: "--label-map given through a chain of links, --json onto its target",
        setup: |d| {
            umd_with_map(d);
            symlink("l2.csv", &d.join("l1.csv"));
            symlink("m.csv", &d.join("l2.csv"));
            score(&["--label-map", "l1.csv", "--json", "m.csv"])
        },
        code: 2,
        words: &["refusing to overwrite the input l1.csv"],
    },
    Row {
        name: "--bins-csv onto the --label-map inside a folder",
        setup: |d| {
            umd(d);
            std::fs::create_dir(d.join("maps")).unwrap();
            std::fs::write(d.join("maps/m.json"), r#"{"0": 0}"#).unwrap();
            score(&[
                "--label-map",
                "maps/m.json",
                "--occupancy-bins",
                "0,50,100",
                "--bins-csv",
                "maps/../maps/m.json",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input maps/m.json"],
    },
    Row {
        name: "aggregate --json onto its --class-names-file",
        setup: |d| {
            umd_with_names(d);
            ok_in(
                d,
                &[
                    "score",
                    "pred",
                    "gt",
                    "--preset",
                    "umd",
                    "--per-image",
                    "pi.csv",
                    "-q",
                ],
            );
            args(&[
                "aggregate",
                "pi.csv",
                "--class-names-file",
                "names.txt",
                "--json",
                "names.txt",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input names.txt"],
    },
    Row {
        name: "compare --json onto its --class-names-file",
        setup: |d| {
            umd_with_names(d);
            ok_in(
                d,
                &[
                    "score", "pred", "gt", "--preset", "umd", "--json", "s.json", "-q",
                ],
            );
            args(&[
                "compare",
                "--run",
                "A=s.json",
                "--class-names-file",
                "names.txt",
                "--json",
                "names.txt",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input names.txt"],
    },
    Row {
        name: "significance --json onto its --class-names-file",
        setup: |d| {
            umd_with_names(d);
            ok_in(
                d,
                &[
                    "score",
                    "pred",
                    "gt",
                    "--preset",
                    "umd",
                    "--per-image",
                    "pi.csv",
                    "-q",
                ],
            );
            args(&[
                "significance",
                "--run",
                "A=pi.csv",
                "--run",
                "B=pi.csv",
                "--class-names-file",
                "names.txt",
                "--json",
                "names.txt",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input names.txt"],
    },
    Row {
        name: "sweep --out onto its --label-map",
        setup: |d| {
            umd_with_map(d);
            args(&[
                "sweep",
                "--gt-root",
                "gt",
                "--model",
                "A=pred",
                "--preset",
                "umd",
                "--label-map",
                "m.csv",
                "--out",
                "m.csv",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input m.csv"],
    },
    Row {
        name: "overlay --force into the folder holding its --label-map",
        setup: |d| {
            umd(d);
            std::fs::create_dir(d.join("out")).unwrap();
            std::fs::write(d.join("out/m.csv"), "0,0\n").unwrap();
            args(&[
                "overlay",
                "pred",
                "gt",
                "--preset",
                "umd",
                "--label-map",
                "out/m.csv",
                "--out",
                "out",
                "--force",
            ])
        },
        code: 2,
        words: &["out/m.csv", "lies inside the output directory out"],
    },
    Row {
        name: "report -o onto its --per-image (read with --from)",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("s.json"), "{}").unwrap();
            std::fs::write(d.join("pi.csv"), "image\n").unwrap();
            args(&[
                "report",
                "--from",
                "s.json",
                "--per-image",
                "pi.csv",
                "-o",
                "pi.csv",
            ])
        },
        code: 2,
        words: &["refusing to overwrite the input pi.csv"],
    },
    Row {
        name: "report -o inside its --images folder",
        setup: |d| {
            umd(d);
            std::fs::create_dir(d.join("img")).unwrap();
            args(&[
                "report",
                "pred",
                "gt",
                "--preset",
                "umd",
                "--images",
                "img",
                "-o",
                "img/r.html",
            ])
        },
        code: 2,
        words: &["inside the input directory img"],
    },
    Row {
        name: "rescale --pgfplots onto a mask it reads",
        setup: |d| {
            umd(d);
            args(&[
                "rescale",
                "--masks",
                "gt",
                "--factor",
                "0.5",
                "--out",
                "r",
                "--pgfplots",
                GT_FILE,
            ])
        },
        code: 2,
        words: &["inside the input directory gt"],
    },
    Row {
        name: "sod-merge --curves onto a state it reads",
        setup: |d| {
            std::fs::write(d.join("a.json"), "{}").unwrap();
            args(&["sod-merge", "a.json", "--curves", "a.json"])
        },
        code: 2,
        words: &["refusing to overwrite the input a.json"],
    },
    // ---- option files that are not regular files, or too big ----
    Row {
        name: "--label-map /dev/zero",
        setup: |d| {
            umd(d);
            score(&["--label-map", "/dev/zero"])
        },
        code: 1,
        words: &["/dev/zero", "not a regular file", "label map"],
    },
    Row {
        name: "--class-names-file /dev/zero",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--class-names-file", "/dev/zero"])
        },
        code: 1,
        words: &["/dev/zero", "not a regular file", "class name file"],
    },
    Row {
        name: "--label-map is a FIFO",
        setup: |d| {
            umd(d);
            fifo(&d.join("m.csv"));
            score(&["--label-map", "m.csv"])
        },
        code: 1,
        words: &["m.csv", "not a regular file"],
    },
    Row {
        name: "--class-names-file is a directory",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--class-names-file", "gt"])
        },
        code: 1,
        words: &["gt: is a directory", "class name file"],
    },
    Row {
        name: "--label-map of 17 MiB",
        setup: |d| {
            umd(d);
            sparse(&d.join("m.csv"), 17 << 20);
            score(&["--label-map", "m.csv"])
        },
        code: 1,
        words: &["m.csv", "larger than 16777216 bytes"],
    },
    Row {
        name: "--class-names-file of 2 MiB",
        setup: |d| {
            umd(d);
            sparse(&d.join("n.txt"), 2 << 20);
            args(&["score", "pred", "gt", "--class-names-file", "n.txt"])
        },
        code: 1,
        words: &["n.txt", "larger than 1048576 bytes"],
    },
    Row {
        name: "--class-names-file with 100000 lines",
        setup: |d| {
            umd(d);
            let names: String = (0..100_000).map(|i| format!("c{i}\n")).collect();
            std::fs::write(d.join("n.txt"), names).unwrap();
            args(&["score", "pred", "gt", "--class-names-file", "n.txt"])
        },
        code: 1,
        words: &["n.txt", "100000 classes is more than affmetrics handles"],
    },
    Row {
        name: "--label-map with a NUL byte",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.csv"), b"0,0\n\0\n").unwrap();
            score(&["--label-map", "m.csv"])
        },
        code: 1,
        words: &["m.csv", "NUL"],
    },
    Row {
        name: "a --class-names-file that does not exist",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--class-names-file", "no.txt"])
        },
        code: 2,
        words: &["no.txt does not exist"],
    },
    Row {
        name: "a --label-map that is a dangling link",
        setup: |d| {
            umd(d);
            symlink("gone.csv", &d.join("m.csv"));
            score(&["--label-map", "m.csv"])
        },
        code: 2,
        words: &["m.csv does not exist", "symbolic link"],
    },
    // ---- label maps ----
    Row {
        name: "a JSON-object label map with a repeated key",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.json"), r#"{"7": 0, "7": 3}"#).unwrap();
            score(&["--label-map", "m.json"])
        },
        code: 1,
        words: &["m.json", "id 7 is mapped twice (to 0 and to 3)"],
    },
    Row {
        name: "a JSON-object label map with a key repeated as +7",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.json"), r#"{"7": 0, "+7": 7}"#).unwrap();
            score(&["--label-map", "m.json"])
        },
        code: 1,
        words: &["m.json", "id 7 is mapped twice"],
    },
    Row {
        name: "a label map CSV with a UTF-8 byte-order mark",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.csv"), "\u{feff}from,to\r\n0,0\r\n").unwrap();
            score(&["--label-map", "m.csv", "--format", "json"])
        },
        code: 0,
        words: &["\"label_map\"", "\"pairs\": [\n"],
    },
    Row {
        name: "a label map with a negative id",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.csv"), "-1,0\n").unwrap();
            score(&["--label-map", "m.csv"])
        },
        code: 1,
        words: &["m.csv", "line 1", "\"-1\" is not a label id"],
    },
    Row {
        name: "a JSON label map with an id past 65535",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("m.json"), "[[65536, 0]]").unwrap();
            score(&["--label-map", "m.json"])
        },
        code: 1,
        words: &["m.json", "65536 is not a label id"],
    },
    // ---- reduce-zero-label ----
    Row {
        name: "--reduce-zero-label on a 16-bit annotation id 256 (lands on ignore 255)",
        setup: |d| {
            gray16(&d.join("pred/a.png"), &[0, 1]);
            gray16(&d.join("gt/a.png"), &[1, 256]);
            args(&[
                "score",
                "pred",
                "gt",
                "--classes",
                "3",
                "--background",
                "none",
                "--ignore-index",
                "255",
                "--reduce-zero-label",
            ])
        },
        code: 1,
        words: &[
            "gt/a.png",
            "label ids out of range for 3 classes",
            "id 256 (1 px)",
        ],
    },
    Row {
        name: "--label-map-strict with --reduce-zero-label names the id as written",
        setup: |d| {
            gray16(&d.join("pred/a.png"), &[0, 1]);
            gray16(&d.join("gt/a.png"), &[1, 2]);
            std::fs::write(d.join("m.csv"), "0,0\n").unwrap();
            args(&[
                "score",
                "pred",
                "gt",
                "--classes",
                "3",
                "--ignore-index",
                "255",
                "--reduce-zero-label",
                "--label-map",
                "m.csv",
                "--label-map-strict",
                "--label-map-on",
                "gt",
            ])
        },
        code: 1,
        words: &[
            "gt/a.png",
            "label id 2 (1 pixels)",
            "which reduce-zero-label made 1",
            "m.csv",
        ],
    },
    // ---- --mean-classes with numeric class names ----
    Row {
        name: "--mean-classes 1 where class 2 is named 1",
        setup: |d| {
            umd(d);
            args(&[
                "score",
                "pred",
                "gt",
                "--class-names",
                "0,2,1,3,4,5,6,7",
                "--mean-classes",
                "1",
            ])
        },
        code: 2,
        words: &[
            "\"1\" is both class id 1 (named \"2\") and the name of class 2",
            "id:1 or name:1",
        ],
    },
    Row {
        name: "--mean-classes name:1 where class 2 is named 1",
        setup: |d| {
            umd(d);
            args(&[
                "score",
                "pred",
                "gt",
                "--class-names",
                "0,2,1,3,4,5,6,7",
                "--mean-classes",
                "name:1",
                "--format",
                "json",
            ])
        },
        code: 0,
        words: &["\"mean_classes\": [\n    2\n  ]"],
    },
    Row {
        name: "--mean-classes id:1 where class 2 is named 1",
        setup: |d| {
            umd(d);
            args(&[
                "score",
                "pred",
                "gt",
                "--class-names",
                "0,2,1,3,4,5,6,7",
                "--mean-classes",
                "id:1",
                "--format",
                "json",
            ])
        },
        code: 0,
        words: &["\"mean_classes\": [\n    1\n  ]"],
    },
    // ---- class names ----
    Row {
        name: "a class name with a tab in --class-names-file",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("n.txt"), "bg\ngr\tasp\n").unwrap();
            args(&["score", "pred", "gt", "--class-names-file", "n.txt"])
        },
        code: 1,
        words: &["n.txt", "control character '\\t'"],
    },
    Row {
        name: "a class name with a right-to-left override in --class-names",
        setup: |d| {
            umd(d);
            args(&[
                "score",
                "pred",
                "gt",
                "--class-names",
                "bg,a\u{202e}b,c,d,e,f,g,h",
            ])
        },
        code: 2,
        words: &["control character '\\u{202e}'"],
    },
    Row {
        name: "a class name with an escape sequence in --class-names",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--class-names", "bg,a\u{1b}[31mred"])
        },
        code: 2,
        words: &["control character '\\u{1b}'"],
    },
    // ---- lying headers under a raised --max-pixels (2 GiB of address space) ----
    Row {
        name: "a 16-bit PNG claiming 100000x100000 with no rows, --max-pixels 1e10",
        setup: |d| {
            lying_gt(d, |p| {
                lying_png_of(p, 100_000, 100_000, png::BitDepth::Sixteen, false, 0)
            })
        },
        code: 1,
        words: &["gt/a.png", "PNG data"],
    },
    Row {
        name: "an 8-bit PNG claiming 100000x100000 holding 10 rows, --max-pixels 1e10",
        setup: |d| {
            lying_gt(d, |p| {
                lying_png_of(p, 100_000, 100_000, png::BitDepth::Eight, false, 10)
            })
        },
        code: 1,
        words: &["gt/a.png", "truncated", "PNG data"],
    },
    Row {
        name: "an interlaced 16-bit PNG claiming 100000x100000 holding 16 rows, --max-pixels 1e10",
        setup: |d| {
            lying_gt(d, |p| {
                lying_png_of(p, 100_000, 100_000, png::BitDepth::Sixteen, true, 16)
            })
        },
        code: 1,
        words: &["gt/a.png", "PNG data"],
    },
    Row {
        name: "a 1-bit PNG claiming 100000x100000 with no rows, --max-pixels 1e10",
        setup: |d| {
            lying_gt(d, |p| {
                lying_png_of(p, 100_000, 100_000, png::BitDepth::One, false, 0)
            })
        },
        code: 1,
        words: &["gt/a.png", "PNG data"],
    },
    Row {
        name: "an NPY claiming (100000, 100000) of u2 holding 4 bytes, --max-pixels 1e10",
        setup: |d| {
            gray_png(&d.join("pred/a.png"), &[vec![0, 1], vec![1, 0]]);
            npy(
                &d.join("gt/a.npy"),
                "<u2",
                "(100000, 100000)",
                &[0, 0, 1, 0],
            );
            args(&[
                "score",
                "pred",
                "gt",
                "--classes",
                "2",
                "--max-pixels",
                "10000000000",
            ])
        },
        code: 1,
        words: &["gt/a.npy", "truncated NPY data"],
    },
    // ---- what a mask folder holds ----
    Row {
        name: "a FIFO named like a mask in the annotation folder",
        setup: |d| {
            gray_png(&d.join("pred/a.png"), &[vec![0, 1]]);
            gray_png(&d.join("pred/b.png"), &[vec![0, 1]]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            fifo(&d.join("gt/b.png"));
            args(&["score", "pred", "gt", "--classes", "2"])
        },
        code: 1,
        words: &["gt/b.png", "not a regular file"],
    },
    Row {
        name: "an NPY header naming 'shape' twice",
        setup: |d| {
            gray_png(&d.join("pred/a.png"), &[vec![0, 1]]);
            npy(
                &d.join("gt/a.npy"),
                "|u1",
                "(1, 1), 'shape': (1, 2)",
                &[0, 1],
            );
            args(&["score", "pred", "gt", "--classes", "2"])
        },
        code: 1,
        words: &["gt/a.npy", "'shape' 2 times"],
    },
];

#[test]
fn every_option_input_row_of_the_fault_matrix() {
    let mut failures = Vec::new();
    for row in ROWS {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let cmd = (row.setup)(d);
        let before = tree_state(d);
        let (code, out, err) = run_limited(d, &cmd, LIMIT_KIB);
        let text = format!("{out}{err}");
        let mut problems = Vec::new();
        if code != row.code {
            problems.push(format!("exit {code}, expected {}", row.code));
        }
        for w in row.words {
            if !text.contains(w) {
                problems.push(format!("output lacks {w:?}"));
            }
        }
        if row.code != 0 && tree_state(d) != before {
            problems.push("the folder changed".to_string());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}\n    affmetrics {}\n    {}\n    output: {}",
                row.name,
                cmd.join(" "),
                problems.join("; "),
                text.chars().take(600).collect::<String>().trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} rows failed:\n{}",
        failures.len(),
        ROWS.len(),
        failures.join("\n")
    );
}
