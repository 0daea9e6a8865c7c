//! One table: each row sets up a folder, runs one command in it, and says
//! the exit code, words the output must hold, files that must not exist
//! afterwards, and files that must be byte-identical afterwards (the whole
//! `pred/` and `gt/` trees always are).

use std::path::Path;

use super::helpers::*;

/// One row of the fault matrix.
struct Case {
    /// What is being tried.
    name: &'static str,
    /// Makes the files in the (empty) folder; returns the command line.
    setup: fn(&Path) -> Vec<String>,
    /// The exit code.
    code: i32,
    /// Words that stdout + stderr must hold (case-sensitive).
    words: &'static [&'static str],
    /// Paths (relative to the folder) that must not exist afterwards.
    absent: &'static [&'static str],
    /// Paths that must still exist afterwards (besides `pred/` and `gt/`).
    kept: &'static [&'static str],
}

const SCORE_UMD: [&str; 5] = ["score", "pred", "gt", "--preset", "umd"];

fn score(extra: &[&str]) -> Vec<String> {
    let mut a = args(&SCORE_UMD);
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

/// Edits a JSON file in place.
fn edit_json(path: &Path, f: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    f(&mut v);
    std::fs::write(path, serde_json::to_string(&v).unwrap()).unwrap();
}

/// A legacy per-image CSV of `classes` classes and the given rows (cells
/// after the image name).
fn legacy_csv(path: &Path, classes: usize, rows: &[(&str, Vec<f64>)]) {
    let mut s = String::from("Image");
    for c in 0..classes {
        for f in ["TP", "FP", "FN", "TN", "IOU", "TPw", "FPw", "FNw", "FWB"] {
            s.push_str(&format!(",{f}{c}"));
        }
    }
    s.push('\n');
    for (name, cells) in rows {
        s.push_str(name);
        for v in cells {
            s.push_str(&format!(",{v:?}"));
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

/// Nine legacy cells of one class: counts, IoU, then F-beta not computed.
fn legacy_class(tp: f64, fp: f64, fn_: f64, tn: f64) -> Vec<f64> {
    let iou = if tp + fp + fn_ > 0.0 {
        tp / (tp + fp + fn_)
    } else {
        0.0
    };
    vec![tp, fp, fn_, tn, iou, -1.0, -1.0, -1.0, -1.0]
}

const CASES: &[Case] = &[
    // ---- 1. outputs that are symbolic links into the inputs ----
    Case {
        name: "--json is a link to an annotation",
        setup: |d| {
            umd(d);
            symlink(GT_FILE, &d.join("o.json"));
            score(&["--json", "o.json"])
        },
        code: 2,
        words: &["refusing", "o.json", "hammer_01_00000001.png", "gt"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--per-image is a relative link to an annotation",
        setup: |d| {
            umd(d);
            symlink(
                "../gt/hammer_01/hammer_01_00000001.png",
                &d.join("out/o.csv"),
            );
            score(&["--per-image", "out/o.csv"])
        },
        code: 2,
        words: &["refusing", "out/o.csv"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--per-image-legacy through a chain of two links",
        setup: |d| {
            umd(d);
            symlink("b.csv", &d.join("a.csv"));
            symlink("pred/hammer_01/hammer_01_00000001.png", &d.join("b.csv"));
            score(&["--per-image-legacy", "a.csv"])
        },
        code: 2,
        words: &["refusing", "a.csv", "pred"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--save-state is a dangling link into the annotation folder",
        setup: |d| {
            umd(d);
            symlink("gt/new.json", &d.join("s.json"));
            score(&["--save-state", "s.json"])
        },
        code: 2,
        words: &["refusing", "s.json", "inside the input directory gt"],
        absent: &["gt/new.json"],
        kept: &[],
    },
    Case {
        name: "merge --json is a link to one of the states",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 1, "s1.json");
            symlink("s1.json", &d.join("o.json"));
            args(&["merge", "s1.json", "--json", "o.json"])
        },
        code: 2,
        words: &["refusing to overwrite the input s1.json"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "rescale --pgfplots is a link to a mask",
        setup: |d| {
            umd(d);
            symlink(GT_FILE, &d.join("occ.dat"));
            args(&[
                "rescale",
                "--factor",
                "0.5",
                "--masks",
                "gt",
                "--out",
                "out",
                "--pgfplots",
                "occ.dat",
                "-q",
            ])
        },
        code: 2,
        words: &["refusing", "occ.dat"],
        absent: &["out"],
        kept: &[],
    },
    Case {
        name: "rescale --force with a subfolder of OUT linked into the input",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join("out")).unwrap();
            symlink("../gt", &d.join("out/x0.5"));
            args(&[
                "rescale",
                "--factors",
                "0.5,1",
                "--masks",
                "gt",
                "--out",
                "out",
                "--force",
                "-q",
            ])
        },
        code: 2,
        words: &["refusing to write into out/x0.5", "symbolic link"],
        absent: &["out/x1"],
        kept: &[],
    },
    Case {
        name: "OUT itself is a link to the input folder",
        setup: |d| {
            umd(d);
            symlink("gt", &d.join("out"));
            args(&[
                "rescale", "--factor", "0.5", "--masks", "gt", "--out", "out", "--force", "-q",
            ])
        },
        code: 2,
        words: &["output directory out is the input directory gt"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an output on an annotation that gt/ reaches through a linked folder",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join("ext")).unwrap();
            std::fs::rename(d.join("gt/mug_02"), d.join("ext/mug_02")).unwrap();
            symlink("../ext/mug_02", &d.join("gt/mug_02"));
            score(&["--json", "ext/mug_02/mug_02_00000001.png", "-q"])
        },
        code: 2,
        words: &["refusing", "reached through a symbolic link inside it"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "rescale --force into the folder that --masks reaches through a link",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join("X/masks")).unwrap();
            std::fs::rename(d.join("gt/mug_02"), d.join("X/masks/sub")).unwrap();
            symlink("../X/masks/sub", &d.join("gt/sub"));
            args(&[
                "rescale", "--masks", "gt", "--out", "X", "--force", "--factor", "0.5", "-q",
            ])
        },
        code: 2,
        words: &["lies inside the output directory X", "symbolic link"],
        absent: &["X/masks/hammer_01"],
        kept: &[],
    },
    // ---- 3. memory bounded by the input ----
    Case {
        name: "a 69-byte PNG claiming 100000x100000 pixels",
        setup: |d| {
            umd(d);
            lying_png(
                &d.join("pred/hammer_01/hammer_01_00000001.png"),
                100_000,
                100_000,
            );
            score(&["-q"])
        },
        code: 1,
        words: &["hammer_01_00000001.png", "100000x100000", "--max-pixels"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a real mask over a lowered --max-pixels",
        setup: |d| {
            umd(d);
            score(&["--max-pixels", "1000", "--json", "s.json"])
        },
        code: 1,
        words: &["160x120 = 19200 pixels", "limit of 1000", "--max-pixels"],
        absent: &["s.json"],
        kept: &[],
    },
    Case {
        name: "an NPY header claiming (100000, 100000)",
        setup: |d| {
            npy(&d.join("pred/a.npy"), "|u1", "(100000, 100000)", &[0; 16]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            args(&["score", "pred", "gt", "--classes", "2"])
        },
        code: 1,
        words: &["a.npy", "100000x100000", "--max-pixels"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an NPY file far larger than its pixel limit allows",
        setup: |d| {
            let mut data = vec![0u8; 4];
            data.resize(17 << 20, 0);
            npy(&d.join("pred/a.npy"), "|u1", "(2, 2)", &data);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1], vec![1, 0]]);
            args(&[
                "score",
                "pred",
                "gt",
                "--classes",
                "2",
                "--max-pixels",
                "10",
            ])
        },
        code: 1,
        words: &["a.npy", "bytes", "--max-pixels"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--max-pixels 0",
        setup: |d| {
            umd(d);
            score(&["--max-pixels", "0"])
        },
        code: 2,
        words: &["--max-pixels must be at least 1"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "rescale of an image whose header lies",
        setup: |d| {
            lying_png(&d.join("rgb/a.png"), 60_000, 60_000);
            args(&[
                "rescale", "--factor", "0.5", "--images", "rgb", "--out", "out", "-q",
            ])
        },
        code: 1,
        words: &["a.png", "60000x60000", "--max-pixels"],
        absent: &["out"],
        kept: &[],
    },
    // ---- 4. merge trusts nothing ----
    Case {
        name: "a state with the wrong class count",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 1, "s.json");
            edit_json(&d.join("s.json"), |v| {
                let c = &mut v["accumulator"]["confusion"]["counts"];
                c.as_array_mut().unwrap().truncate(3);
            });
            args(&["merge", "s.json"])
        },
        code: 1,
        words: &["s.json", "inconsistent state", "3 classes"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state of shard 3/2",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s.json");
            edit_json(&d.join("s.json"), |v| {
                v["shards"]["covered"] = serde_json::json!([3]);
            });
            args(&["merge", "s.json", "--allow-partial"])
        },
        code: 1,
        words: &["s.json", "shard 3/2 does not exist"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state whose count is u64::MAX",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s1.json");
            shard_state(d, 2, 2, "s2.json");
            edit_json(&d.join("s2.json"), |v| {
                v["accumulator"]["confusion"]["counts"][1]["tp"] = serde_json::json!(u64::MAX);
            });
            args(&["merge", "s1.json", "s2.json"])
        },
        code: 1,
        words: &["s2.json", "inconsistent state"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state that counts more images than its shard holds",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s.json");
            edit_json(&d.join("s.json"), |v| {
                v["accumulator"]["images"] = serde_json::json!(11);
            });
            args(&["merge", "s.json", "--allow-partial"])
        },
        code: 1,
        words: &["s.json", "11 image(s)", "hold 10"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state of an unknown version",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 1, "s.json");
            edit_json(&d.join("s.json"), |v| v["version"] = serde_json::json!(99));
            args(&["merge", "s.json"])
        },
        code: 1,
        words: &["s.json", "state version 99"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state that is not JSON",
        setup: |d| {
            std::fs::write(d.join("s.json"), "{\"format\": \"affmetrics-state\",").unwrap();
            args(&["merge", "s.json"])
        },
        code: 1,
        words: &["s.json", "not a JSON state file", "line 1"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state with a background outside its classes",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 1, "s.json");
            edit_json(&d.join("s.json"), |v| {
                v["classes"]["background"] = serde_json::json!(40);
            });
            args(&["merge", "s.json"])
        },
        code: 1,
        words: &["s.json", "bad state"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a state claiming 10^18 shards",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s.json");
            edit_json(&d.join("s.json"), |v| {
                v["shards"]["count"] = serde_json::json!(1_000_000_000_000_000_000u64);
                v["total_pairs"] = serde_json::json!(1_000_000_000_000_000_000u64);
            });
            args(&["merge", "s.json", "--allow-partial"])
        },
        code: 1,
        words: &["s.json", "more than a run is split into"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--shard 1/1000000000",
        setup: |d| {
            umd(d);
            score(&["--shard", "1/1000000000"])
        },
        code: 2,
        words: &["1000000000 shards"],
        absent: &[],
        kept: &[],
    },
    // ---- 5. partial merges ----
    Case {
        name: "a partial merge merged again with one of its shards",
        setup: |d| {
            umd(d);
            for k in 1..=3 {
                shard_state(d, k, 4, &format!("s{k}.json"));
            }
            ok_in(
                d,
                &[
                    "merge",
                    "s1.json",
                    "s2.json",
                    "--allow-partial",
                    "--save-state",
                    "half.json",
                    "-q",
                ],
            );
            args(&[
                "merge",
                "half.json",
                "s2.json",
                "s3.json",
                "--allow-partial",
            ])
        },
        code: 1,
        words: &["shard 2/4 is in both half.json and s2.json", "twice"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an explicit partial merge says so",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 4, "s1.json");
            shard_state(d, 2, 4, "s2.json");
            args(&[
                "merge",
                "s1.json",
                "s2.json",
                "--allow-partial",
                "--format",
                "json",
            ])
        },
        code: 0,
        words: &[
            "partial result: 2 of 4 shards merged; missing 3/4, 4/4",
            "\"complete\": false",
            "\"missing_shards\"",
        ],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a shard of another setting names the setting",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s1.json");
            ok_in(
                d,
                &[
                    "score",
                    "pred",
                    "gt",
                    "--preset",
                    "umd",
                    "--beta",
                    "0.5",
                    "--shard",
                    "2/2",
                    "--save-state",
                    "s2.json",
                    "-q",
                ],
            );
            args(&["merge", "s1.json", "s2.json"])
        },
        code: 1,
        words: &["different settings: fwb"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "shards scored with `pred/` and with `./pred` merge",
        setup: |d| {
            umd(d);
            ok_in(
                d,
                &[
                    "score",
                    "pred/",
                    "gt",
                    "--preset",
                    "umd",
                    "--shard",
                    "1/2",
                    "--save-state",
                    "s1.json",
                    "-q",
                ],
            );
            ok_in(
                d,
                &[
                    "score",
                    "./pred",
                    "gt/",
                    "--preset",
                    "umd",
                    "--shard",
                    "2/2",
                    "--save-state",
                    "s2.json",
                    "-q",
                ],
            );
            args(&["merge", "s1.json", "s2.json"])
        },
        code: 0,
        words: &["20 images"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "shards of two different test sets",
        setup: |d| {
            umd(d);
            shard_state(d, 1, 2, "s1.json");
            // The same folder names, other annotations: one mask changed.
            let p = d.join(GT_FILE);
            let mut m = affmetrics::read_mask(&p).unwrap();
            m[[0, 0]] = 1;
            let fmt = affmetrics::io::MaskFormat::Png(affmetrics::io::PngMaskFormat {
                bit_depth: 8,
                palette: None,
                trns: None,
            });
            let bytes = affmetrics::io::encode_mask(m.view(), &fmt).unwrap();
            std::fs::write(&p, [bytes, vec![0; 7]].concat()).unwrap();
            shard_state(d, 2, 2, "s2.json");
            args(&["merge", "s1.json", "s2.json"])
        },
        code: 1,
        words: &["different test sets", "input_sha256"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "shards of two models, each scored as `pred` from its own folder",
        setup: |d| {
            umd(d);
            for (m, src) in [("mA", "pred"), ("mB", "gt")] {
                copy_tree(&d.join(src), &d.join(m).join("pred"));
            }
            let shard = |m: &str, k: &str, out: &str| {
                ok_in(
                    &d.join(m),
                    &[
                        "score",
                        "pred",
                        "../gt",
                        "--preset",
                        "umd",
                        "--shard",
                        k,
                        "--save-state",
                        out,
                        "-q",
                    ],
                )
            };
            shard("mA", "1/2", "../s1.json");
            shard("mB", "2/2", "../s2.json");
            args(&["merge", "s1.json", "s2.json"])
        },
        code: 1,
        words: &["different predictions", "mA/pred", "mB/pred", "two models"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "rescale --force --pgfplots onto a file of the set itself",
        setup: |d| {
            umd(d);
            ok_in(
                d,
                &[
                    "rescale",
                    "--factors",
                    "0.5,2",
                    "--masks",
                    "gt",
                    "--out",
                    "R",
                    "-q",
                ],
            );
            args(&[
                "rescale",
                "--factors",
                "0.5,2",
                "--masks",
                "gt",
                "--out",
                "R",
                "--force",
                "-q",
                "--pgfplots",
                "R/x0.5/masks/hammer_01/hammer_01_00000001.png",
            ])
        },
        code: 2,
        words: &["--pgfplots", "lies inside the output directory R"],
        absent: &[],
        kept: &["R/x0.5/masks/hammer_01/hammer_01_00000001.png"],
    },
    Case {
        name: "sweep pairs a model's x0.50 folder with the annotations' x0.5",
        setup: |d| {
            for set in ["x0.5", "x1"] {
                copy_tree(
                    &root().join("fixtures/umd-mini/gt"),
                    &d.join("scales").join(set),
                );
            }
            copy_tree(&root().join("fixtures/umd-mini/pred"), &d.join("m/x0.50"));
            copy_tree(&root().join("fixtures/umd-mini/pred"), &d.join("m/x1"));
            args(&[
                "sweep",
                "--gt-root",
                "scales",
                "--model",
                "A=m",
                "--preset",
                "umd",
                "-q",
            ])
        },
        code: 0,
        words: &[],
        absent: &[],
        kept: &[],
    },
    // ---- 6. usage errors before any allocation ----
    Case {
        name: "--classes 10000000000",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--classes", "10000000000"])
        },
        code: 2,
        words: &["10000000000 classes", "1024"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "--classes 100000000",
        setup: |d| {
            umd(d);
            args(&["score", "pred", "gt", "--classes", "100000000"])
        },
        code: 2,
        words: &["1024"],
        absent: &[],
        kept: &[],
    },
    // ---- 7. legacy CSV with a class never counted ----
    Case {
        name: "a legacy CSV with -1 counts for one class on every row",
        setup: |d| {
            let row = |n| {
                let mut cells = legacy_class(3.0, 1.0, 0.0, 4.0);
                cells.extend([-1.0; 9]);
                cells.extend(legacy_class(1.0, 0.0, 1.0, 6.0));
                (n, cells)
            };
            legacy_csv(&d.join("l.csv"), 3, &[row("a.png"), row("b.png")]);
            args(&["aggregate", "l.csv", "--classes", "3"])
        },
        code: 1,
        words: &["l.csv", "line 2", "class 1 (TP1..TN1) is -1"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "class options that rename the classes a long CSV names",
        setup: |d| {
            umd(d);
            ok_in(
                d,
                &[
                    "score",
                    "pred",
                    "gt",
                    "--preset",
                    "umd",
                    "--per-image",
                    "p.csv",
                    "-q",
                ],
            );
            let text = std::fs::read_to_string(d.join("p.csv")).unwrap();
            let swapped = text
                .replace(",grasp,", ",TMP,")
                .replace(",cut,", ",grasp,")
                .replace(",TMP,", ",cut,");
            std::fs::write(d.join("p.csv"), swapped).unwrap();
            args(&["aggregate", "p.csv", "--preset", "umd"])
        },
        code: 2,
        words: &[
            "the classes are named [background, cut, grasp",
            "class options say",
        ],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a CSV of zeros without a line end",
        setup: |d| {
            std::fs::write(d.join("z.csv"), vec![0u8; (16 << 20) + 10]).unwrap();
            args(&["aggregate", "z.csv"])
        },
        code: 1,
        words: &["z.csv", "a line longer than"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "/dev/zero as a JSON run of compare",
        setup: |_| args(&["compare", "--run", "A:B=/dev/zero"]),
        code: 1,
        words: &["/dev/zero"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "/dev/zero as a state",
        setup: |_| args(&["merge", "/dev/zero"]),
        code: 1,
        words: &["/dev/zero", "larger than"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a long CSV with an image's rows repeated",
        setup: |d| {
            let text = "image,class,tp,fp,fn,tn,iou\na,bg,3,1,0,0,\na,cup,0,0,1,3,\na,bg,3,1,0,0,\na,cup,0,0,1,3,\n";
            std::fs::write(d.join("p.csv"), text).unwrap();
            args(&["aggregate", "p.csv"])
        },
        code: 1,
        words: &["line 4", "second row for class \"bg\""],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a full disk for the last output commits none of them",
        setup: |d| {
            umd(d);
            score(&[
                "--per-image",
                "pi.csv",
                "--per-image-legacy",
                "l.csv",
                "--json",
                "/dev/full",
                "-q",
            ])
        },
        code: 1,
        words: &["/dev/full", "No space left"],
        absent: &["pi.csv", "l.csv"],
        kept: &[],
    },
    Case {
        name: "rescale --pgfplots onto a full disk commits no set",
        setup: |d| {
            umd(d);
            args(&[
                "rescale",
                "--factors",
                "0.5,1",
                "--masks",
                "gt",
                "--out",
                "R",
                "--pgfplots",
                "/dev/full",
                "-q",
            ])
        },
        code: 1,
        words: &["/dev/full"],
        absent: &["R"],
        kept: &[],
    },
    Case {
        name: "rescale --factors 1/0",
        setup: |_| args(&["rescale", "--factors", "1/0", "--masks", "gt", "--out", "R"]),
        code: 2,
        words: &["denominator is 0"],
        absent: &["R"],
        kept: &[],
    },
    Case {
        name: "plot --width 0",
        setup: |d| {
            std::fs::write(d.join("s.csv"), "model,factor,class,jaccard\n").unwrap();
            args(&["plot", "sweep", "s.csv", "-o", "x.png", "--width", "0"])
        },
        code: 2,
        words: &["--width"],
        absent: &["x.png"],
        kept: &[],
    },
    // ---- 9. what interrupted runs leave ----
    Case {
        name: "a stale staging folder of a killed rescale is removed",
        setup: |d| {
            umd(d);
            let name = format!(
                ".affmetrics-staging-{}-4294967295-Kill9d",
                affmetrics::fuzzing::host_tag()
            );
            let stale = d.join("out").join(name);
            std::fs::create_dir_all(stale.join("x0.5/masks")).unwrap();
            std::fs::write(stale.join("x0.5/masks/a.png"), b"half").unwrap();
            args(&[
                "rescale", "--factor", "0.5", "--masks", "gt", "--out", "out",
            ])
        },
        code: 0,
        words: &["removed", "-4294967295-Kill9d", "interrupted run"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a stale temporary file of a killed score is removed",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join("res")).unwrap();
            let name = format!(
                ".affmetrics-{}-4294967295-k1ll3d.tmp",
                affmetrics::fuzzing::host_tag()
            );
            std::fs::write(d.join("res").join(name), b"{\"half").unwrap();
            score(&["--json", "res/s.json", "-q"])
        },
        code: 0,
        words: &[],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a user folder named like our temporaries is never removed",
        setup: |d| {
            umd(d);
            std::fs::rename(d.join("pred"), d.join(".affmetrics-preds.tmp")).unwrap();
            std::fs::create_dir_all(d.join(".affmetrics-staging-old")).unwrap();
            std::fs::write(d.join(".affmetrics-staging-old/f"), b"mine").unwrap();
            args(&[
                "score",
                ".affmetrics-preds.tmp",
                "gt",
                "--preset",
                "umd",
                "--json",
                "s.json",
                "-q",
            ])
        },
        code: 0,
        words: &[],
        absent: &[],
        kept: &[
            ".affmetrics-preds.tmp/hammer_01/hammer_01_00000001.png",
            ".affmetrics-staging-old/f",
        ],
    },
    Case {
        name: "a user folder named like a staging folder survives rescale",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join(".affmetrics-staging-old")).unwrap();
            std::fs::write(d.join(".affmetrics-staging-old/f"), b"mine").unwrap();
            args(&[
                "rescale", "--factor", "0.5", "--masks", "gt", "--out", "R", "-q",
            ])
        },
        code: 0,
        words: &[],
        absent: &[],
        kept: &[
            ".affmetrics-staging-old/f",
            "R/masks/hammer_01/hammer_01_00000001.png",
        ],
    },
    Case {
        name: "another machine's temporary file is left alone",
        setup: |d| {
            umd(d);
            std::fs::create_dir_all(d.join("res")).unwrap();
            std::fs::write(d.join("res/.affmetrics-othernode-1-abcdef.tmp"), b"x").unwrap();
            score(&["--json", "res/s.json", "-q"])
        },
        code: 0,
        words: &[],
        absent: &[],
        kept: &["res/.affmetrics-othernode-1-abcdef.tmp"],
    },
    // ---- 10. smaller ones ----
    Case {
        name: "a dangling link among the annotations",
        setup: |d| {
            umd(d);
            symlink("nowhere.png", &d.join("gt/hammer_01/zz.png"));
            score(&["-q"])
        },
        code: 1,
        words: &["gt/hammer_01/zz.png", "dangling", "nowhere.png"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a link loop among the annotations",
        setup: |d| {
            umd(d);
            symlink("..", &d.join("gt/hammer_01/loop"));
            score(&["-q"])
        },
        code: 1,
        words: &["loop"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "hidden folders are skipped",
        setup: |d| {
            umd(d);
            let hidden = d.join("pred/.ipynb_checkpoints");
            std::fs::create_dir_all(&hidden).unwrap();
            std::fs::copy(d.join(GT_FILE), hidden.join("extra.png")).unwrap();
            score(&["--format", "csv"])
        },
        code: 0,
        words: &["class_id,class,jaccard"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "hidden folders are read with --hidden",
        setup: |d| {
            umd(d);
            let hidden = d.join("pred/.ipynb_checkpoints");
            std::fs::create_dir_all(&hidden).unwrap();
            std::fs::copy(d.join(GT_FILE), hidden.join("extra.png")).unwrap();
            score(&["--hidden"])
        },
        code: 1,
        words: &["unpaired", ".ipynb_checkpoints/extra.png"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an NPY bool array holding the byte 2",
        setup: |d| {
            npy(&d.join("pred/a.npy"), "|b1", "(1, 2)", &[1, 2]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            args(&["score", "pred", "gt", "--classes", "3"])
        },
        code: 1,
        words: &["a.npy", "bool", "byte 2"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an NPY array of shape (0, 5)",
        setup: |d| {
            npy(&d.join("pred/a.npy"), "|u1", "(0, 5)", &[]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            args(&["score", "pred", "gt", "--classes", "3"])
        },
        code: 1,
        words: &["a.npy", "(0, 5)", "empty"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a PNG of 0x0 pixels",
        setup: |d| {
            lying_png(&d.join("pred/a.png"), 0, 0);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            args(&["score", "pred", "gt", "--classes", "3"])
        },
        code: 1,
        words: &["a.png"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "compare with class options that contradict a JSON run",
        setup: |d| {
            umd(d);
            ok_in(
                d,
                &[
                    "score", "pred", "gt", "--preset", "umd", "--json", "a.json", "-q",
                ],
            );
            args(&["compare", "--run", "A:UMD=a.json", "--preset", "choc"])
        },
        code: 2,
        words: &["a.json was scored with 8 classes", "4 classes"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "sweep with x0.5 next to x0.50",
        setup: |d| {
            for set in ["x0.5", "x0.50"] {
                copy_tree(
                    &root().join("fixtures/umd-mini/gt"),
                    &d.join("scales").join(set),
                );
                copy_tree(
                    &root().join("fixtures/umd-mini/pred"),
                    &d.join("m").join(set),
                );
            }
            args(&[
                "sweep",
                "--gt-root",
                "scales",
                "--model",
                "A=m",
                "--preset",
                "umd",
            ])
        },
        code: 1,
        words: &["two folders for the factor 0.5", "x0.5", "x0.50"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "significance on one image",
        setup: |d| {
            let one = "image,class,tp,fp,fn,tn,iou\na,bg,3,1,0,0,\na,cup,0,0,1,3,\n";
            let two = "image,class,tp,fp,fn,tn,iou\na,bg,2,1,1,0,\na,cup,1,1,0,2,\n";
            std::fs::write(d.join("a.csv"), one).unwrap();
            std::fs::write(d.join("b.csv"), two).unwrap();
            args(&[
                "significance",
                "--run",
                "A=a.csv",
                "--run",
                "B=b.csv",
                "--classes",
                "2",
            ])
        },
        code: 1,
        words: &["1 paired image(s)", "at least 2"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "score of a folder that does not exist",
        setup: |d| {
            umd(d);
            args(&["score", "nowhere", "gt", "--preset", "umd"])
        },
        code: 2,
        words: &["nowhere does not exist"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "rescale of a folder that does not exist",
        setup: |_| {
            args(&[
                "rescale", "--factor", "0.5", "--masks", "nowhere", "--out", "o",
            ])
        },
        code: 2,
        words: &["nowhere does not exist"],
        absent: &["o"],
        kept: &[],
    },
    Case {
        name: "merge of a state that does not exist",
        setup: |_| args(&["merge", "nowhere.json"]),
        code: 2,
        words: &["nowhere.json does not exist"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "aggregate of a CSV that does not exist",
        setup: |_| args(&["aggregate", "nowhere.csv", "--classes", "2"]),
        code: 2,
        words: &["nowhere.csv does not exist"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "occupancy of a folder that does not exist",
        setup: |_| args(&["occupancy", "nowhere"]),
        code: 2,
        words: &["nowhere does not exist"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a per-image CSV with a row of the wrong length",
        setup: |d| {
            let text = "image,class,tp,fp,fn,tn,iou\na,bg,3,1,0,0,\na,cup,0,0,1\n";
            std::fs::write(d.join("p.csv"), text).unwrap();
            args(&["aggregate", "p.csv"])
        },
        code: 1,
        words: &["p.csv", "line 3", "5 cells", "have 7"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a per-image CSV that is not text",
        setup: |d| {
            std::fs::write(d.join("p.csv"), b"image,class\n\xff\xfe,\x80\n").unwrap();
            args(&["aggregate", "p.csv"])
        },
        code: 1,
        words: &["p.csv"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "plot sweep of a CSV with a negative factor and a Jaccard of 7",
        setup: |d| {
            let text = "model,factor,class,jaccard,precision,recall,fwb\nA,1,mean,0.4,1,1,1\nA,-3,mean,7,1,1,1\n";
            std::fs::write(d.join("s.csv"), text).unwrap();
            args(&["plot", "sweep", "s.csv", "-o", "x.svg"])
        },
        code: 1,
        words: &["s.csv", "line 3", "not a scale factor"],
        absent: &["x.svg"],
        kept: &[],
    },
    Case {
        name: "plot sweep of a CSV with two rows for one point",
        setup: |d| {
            let text = "model,factor,class,jaccard,precision,recall,fwb\nA,1,mean,0.4,1,1,1\nA,1,mean,0.9,1,1,1\n";
            std::fs::write(d.join("s.csv"), text).unwrap();
            args(&["plot", "sweep", "s.csv", "-o", "x.svg"])
        },
        code: 1,
        words: &["line 3", "a second row for model \"A\" at factor 1"],
        absent: &["x.svg"],
        kept: &[],
    },
    Case {
        name: "plot bins of a CSV whose bins overlap",
        setup: |d| {
            let text = "bin_lo,bin_hi,images,class,jaccard\n0,5,3,mean,0.5\n2,10,4,mean,0.6\n";
            std::fs::write(d.join("b.csv"), text).unwrap();
            args(&["plot", "bins", "A=b.csv", "-o", "x.svg"])
        },
        code: 1,
        words: &["b.csv", "line 3", "does not follow the previous bin"],
        absent: &["x.svg"],
        kept: &[],
    },
    Case {
        name: "plot classes of a compare table with too few cells",
        setup: |d| {
            let text = r#"{"comparison": {"classes": ["a", "b"], "metrics": ["jaccard"], "overall": "jaccard",
                "groups": [{"test_set": "T", "rows": [{"model": "M", "cells": [{"value": 0.5}]}]}]}}"#;
            std::fs::write(d.join("c.json"), text).unwrap();
            args(&["plot", "classes", "c.json", "-o", "x.svg"])
        },
        code: 1,
        words: &["c.json", "1 cells", "make 3"],
        absent: &["x.svg"],
        kept: &[],
    },
    // ---- the bad inputs that wave 1 already refused ----
    Case {
        name: "a colour PNG as a prediction",
        setup: |d| {
            umd(d);
            let f = std::io::BufWriter::new(
                std::fs::File::create(d.join("pred/hammer_01/hammer_01_00000001.png")).unwrap(),
            );
            let mut enc = png::Encoder::new(f, 160, 120);
            enc.set_color(png::ColorType::Rgb);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&vec![7u8; 160 * 120 * 3]).unwrap();
            drop(w);
            score(&["--json", "s.json"])
        },
        code: 1,
        words: &[
            "hammer_01_00000001.png",
            "colour image",
            "grayscale or palette",
        ],
        absent: &["s.json"],
        kept: &[],
    },
    Case {
        name: "a truncated PNG",
        setup: |d| {
            umd(d);
            let p = d.join("pred/hammer_01/hammer_01_00000002.png");
            let bytes = std::fs::read(&p).unwrap();
            std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
            score(&["--per-image", "pi.csv"])
        },
        code: 1,
        words: &["hammer_01_00000002.png"],
        absent: &["pi.csv"],
        kept: &[],
    },
    Case {
        name: "prediction and annotation of different sizes",
        setup: |d| {
            gray_png(&d.join("pred/a.png"), &[vec![0, 1, 1]]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1]]);
            args(&["score", "pred", "gt", "--classes", "2"])
        },
        code: 1,
        words: &["size mismatch", "pred/a.png is 3x1", "gt/a.png is 2x1"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "a label outside the classes",
        setup: |d| {
            gray_png(&d.join("pred/a.png"), &[vec![0, 9, 9]]);
            gray_png(&d.join("gt/a.png"), &[vec![0, 1, 1]]);
            args(&["score", "pred", "gt", "--classes", "2"])
        },
        code: 1,
        words: &["pred/a.png", "id 9 (2 px)"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "unpaired files",
        setup: |d| {
            umd(d);
            std::fs::remove_file(d.join(GT_FILE)).unwrap();
            score(&[])
        },
        code: 1,
        words: &["unpaired", "hammer_01_00000001.png", "--allow-missing"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "two masks with one key",
        setup: |d| {
            umd(d);
            npy(
                &d.join("gt/hammer_01/hammer_01_00000001.npy"),
                "|u1",
                "(1, 1)",
                &[0],
            );
            score(&[])
        },
        code: 1,
        words: &["two masks", "hammer_01_00000001"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "the same output named twice (once through a link)",
        setup: |d| {
            umd(d);
            std::fs::write(d.join("a.json"), "").unwrap();
            symlink("a.json", &d.join("b.json"));
            score(&["--json", "a.json", "--save-state", "b.json"])
        },
        code: 2,
        words: &["the same file"],
        absent: &[],
        kept: &[],
    },
    Case {
        name: "an output inside the input folder",
        setup: |d| {
            umd(d);
            score(&["--json", "gt/s.json"])
        },
        code: 2,
        words: &["inside the input directory gt"],
        absent: &["gt/s.json"],
        kept: &[],
    },
    Case {
        name: "an output in a folder that does not exist",
        setup: |d| {
            umd(d);
            score(&["--json", "no/such/s.json"])
        },
        code: 2,
        words: &["directory no/such does not exist"],
        absent: &["no"],
        kept: &[],
    },
    Case {
        name: "--jobs beyond reason",
        setup: |d| {
            umd(d);
            score(&["--jobs", "100000"])
        },
        code: 2,
        words: &["--jobs 100000"],
        absent: &[],
        kept: &[],
    },
];

#[test]
fn every_case_of_the_fault_matrix() {
    assert!(CASES.len() >= 40, "the matrix has {} rows", CASES.len());
    let mut failures = Vec::new();
    for case in CASES {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let cmd = match std::panic::catch_unwind(|| (case.setup)(d)) {
            Ok(cmd) => cmd,
            Err(_) => {
                failures.push(format!("{}\n    setup failed", case.name));
                continue;
            }
        };
        let before: Vec<_> = ["pred", "gt"]
            .iter()
            .map(|s| snapshot(&d.join(s)))
            .collect();
        let (code, out, err) = run_in(d, &cmd);
        let text = format!("{out}{err}");
        let mut problems = Vec::new();
        if code != case.code {
            problems.push(format!("exit {code}, expected {}", case.code));
        }
        for w in case.words {
            if !text.contains(w) {
                problems.push(format!("output lacks {w:?}"));
            }
        }
        for a in case.absent {
            if std::fs::symlink_metadata(d.join(a)).is_ok() {
                problems.push(format!("{a} exists afterwards"));
            }
        }
        for k in case.kept {
            if std::fs::symlink_metadata(d.join(k)).is_err() {
                problems.push(format!("{k} is gone afterwards"));
            }
        }
        let after: Vec<_> = ["pred", "gt"]
            .iter()
            .map(|s| snapshot(&d.join(s)))
            .collect();
        if before != after {
            problems.push("an input file changed".to_string());
        }
        // No temporary file of ours is left anywhere in the folder.
        let leftovers: Vec<String> = list_all(d)
            .into_iter()
            .filter(|f| {
                f.rsplit('/').next().is_some_and(|n| {
                    n.starts_with(".affmetrics-") && n.contains(&affmetrics::fuzzing::host_tag())
                })
            })
            .collect();
        if !leftovers.is_empty() {
            problems.push(format!("left behind: {leftovers:?}"));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}\n    affmetrics {}\n    {}\n    output: {}",
                case.name,
                cmd.join(" "),
                problems.join("; "),
                text.trim()
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}
