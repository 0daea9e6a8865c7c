//! The fault matrix's rows for the files read through options (label maps,
//! class name files, per-image CSVs given to `aggregate`, …): each row sets
//! up a folder, runs one command under a 2 GiB address-space limit, and
//! says the exit code and words the output must hold. A refused command
//! leaves every file of the folder as it was: same bytes, same links.

use std::path::Path;

use super::helpers::*;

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

/// What a folder holds, without following links or opening FIFOs: each
/// entry's path with its bytes (files), its target (links) or its kind.
pub fn tree_state(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    fn walk(base: &Path, d: &Path, out: &mut Vec<(String, String)>) {
        let Ok(rd) = std::fs::read_dir(d) else { return };
        for e in rd.flatten() {
            let p = e.path();
            let name = p.strip_prefix(base).unwrap().display().to_string();
            let Ok(t) = e.file_type() else { continue };
            if t.is_symlink() {
                let target = std::fs::read_link(&p).unwrap_or_default();
                out.push((name, format!("link to {}", target.display())));
            } else if t.is_dir() {
                walk(base, &p, out);
            } else if t.is_file() {
                let bytes = std::fs::read(&p).unwrap_or_default();
                out.push((name, format!("{:?}", bytes)));
            } else {
                out.push((name, "special".to_string()));
            }
        }
    }
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Runs the binary in `dir` with its address space limited to `kib` KiB
/// (`ulimit -v`), so that an allocation the input does not justify ends in
/// an abort (exit 134) instead of in the machine's memory, and for at most
/// two minutes (`timeout`: a read that blocks is exit 124); returns (exit
/// code, stdout, stderr).
pub fn run_limited(dir: &Path, args: &[String], kib: u64) -> (i32, String, String) {
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kib} && exec timeout -k 5 120 \"$0\" \"$@\""
        ))
        .arg(bin())
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .expect("sh runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// 2 GiB: far more than any row needs, far less than a runaway read.
const LIMIT_KIB: u64 = 2 << 20;

fn score(extra: &[&str]) -> Vec<String> {
    let mut a = args(&["score", "pred", "gt", "--preset", "umd"]);
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// The UMD copy and a label map `m.csv` that changes nothing (0 → 0).
fn umd_with_map(d: &Path) {
    umd(d);
    std::fs::write(d.join("m.csv"), "from,to\n0,0\n").unwrap();
}

/// The UMD copy and its class names in `names.txt`.
fn umd_with_names(d: &Path) {
    umd(d);
    let names = affmetrics::ClassSet::preset(affmetrics::Preset::Umd)
        .names()
        .join("\n");
    std::fs::write(d.join("names.txt"), names).unwrap();
}

/// A FIFO at `path` (made with `mkfifo`).
pub fn fifo(path: &Path) {
    let ok = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "mkfifo {}", path.display());
}

/// A sparse file of `len` zero bytes (nothing is written to disk).
fn sparse(path: &Path, len: u64) {
    std::fs::File::create(path).unwrap().set_len(len).unwrap();
}

/// A 16-bit grayscale PNG of one row.
fn gray16(path: &Path, row: &[u16]) {
    let bytes: Vec<u8> = row.iter().flat_map(|v| v.to_be_bytes()).collect();
    crate::common::write_png(
        path,
        row.len(),
        1,
        png::ColorType::Grayscale,
        png::BitDepth::Sixteen,
        &bytes,
    );
}

/// A PNG of `w` × `h` one-channel pixels at `depth` bits (`interlace`:
/// Adam7) whose data holds only the first `rows` rows: a header that lies
/// about the file's size. Made by encoding the rows, then raising the
/// header's height (and setting its interlace flag).
fn lying_png_of(path: &Path, w: u32, h: u32, depth: png::BitDepth, interlace: bool, rows: u32) {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, rows.max(1));
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(depth);
        let mut writer = enc.write_header().unwrap();
        let line = (w as usize * depth as usize).div_ceil(8);
        writer
            .write_image_data(&vec![1u8; line * rows.max(1) as usize])
            .unwrap();
    }
    // IHDR: bytes 8..33 (length, type, 13 bytes of data, CRC).
    let mut ihdr = bytes[16..29].to_vec();
    ihdr[4..8].copy_from_slice(&h.to_be_bytes());
    // The rows then read as the first lines of the Adam7 passes.
    ihdr[12] = u8::from(interlace);
    let mut out = bytes[..8].to_vec();
    out.extend(png_chunk(b"IHDR", &ihdr));
    out.extend(&bytes[33..]);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, out).unwrap();
}

/// `pred/a.png` a real 2 × 2 mask; `gt/a.png` made by `gt`; the command
/// scores them with the pixel limit raised to 10^10.
fn lying_gt(d: &Path, gt: impl FnOnce(&Path)) -> Vec<String> {
    gray_png(&d.join("pred/a.png"), &[vec![0, 1], vec![1, 0]]);
    gt(&d.join("gt/a.png"));
    args(&[
        "score",
        "pred",
        "gt",
        "--classes",
        "2",
        "--max-pixels",
        "10000000000",
    ])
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
