//! The fault matrix's rows for standard output: every document a command
//! prints, written to a full device (`> /dev/full`), must end in exit 1
//! with a message, never in a silent success; a closed pipe (`| head`)
//! ends the output quietly with exit 0.

use std::path::Path;
use std::process::{Command, Stdio};

use super::helpers::*;

/// Command lines run in a folder holding the UMD copy, `s1.json` (a saved
/// state), `pi.csv` (per-image CSV), `s.json` (summary) and `cm.csv` (a
/// confusion matrix).
const COMMANDS: &[&[&str]] = &[
    &["score", "pred", "gt", "--preset", "umd"],
    &["score", "pred", "gt", "--preset", "umd", "--format", "csv"],
    &["score", "pred", "gt", "--preset", "umd", "--format", "json"],
    &[
        "score", "pred", "gt", "--preset", "umd", "--format", "markdown",
    ],
    &["score", "pred", "gt", "--preset", "umd", "--json", "-"],
    &["score", "pred", "gt", "--preset", "umd", "--confusion", "-"],
    &["score", "pred", "gt", "--preset", "umd", "--per-image", "-"],
    &["score", "pred", "gt", "--preset", "umd", "--worst", "2"],
    &["merge", "s1.json"],
    &["merge", "s1.json", "--json", "-"],
    &["aggregate", "pi.csv"],
    &["aggregate", "pi.csv", "--json", "-"],
    &["compare", "--run", "A=s.json"],
    &["compare", "--run", "A=s.json", "--json", "-"],
    &[
        "significance",
        "--run",
        "A=pi.csv",
        "--run",
        "B=pi.csv",
        "--bootstrap",
        "100",
    ],
    &["occupancy", "gt"],
    &["occupancy", "gt", "--format", "json"],
    &["completions", "bash"],
    &["man"],
    &["sod", "sod_pred", "sod_gt"],
    &["sod", "sod_pred", "sod_gt", "--format", "json"],
    #[cfg(feature = "plot")]
    &["plot", "confusion", "cm.csv", "-o", "-", "--format", "svg"],
];

fn setup(d: &Path) {
    umd(d);
    let sod = crate::common::root().join("fixtures/sod");
    copy_tree(&sod.join("pred"), &d.join("sod_pred"));
    copy_tree(&sod.join("gt"), &d.join("sod_gt"));
    shard_state(d, 1, 1, "s1.json");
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
            "--json",
            "s.json",
            "--confusion",
            "cm.csv",
            "-q",
        ],
    );
}

fn command(d: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(bin());
    c.args(args)
        .current_dir(d)
        .stdin(Stdio::null())
        .stderr(Stdio::piped());
    c
}

#[test]
fn every_stdout_document_on_a_full_disk_is_exit_1_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let mut failures = Vec::new();
    for args in COMMANDS {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = command(d, args).stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(1) || !err.contains("standard output") {
            failures.push(format!(
                "affmetrics {}: {:?}, stderr {}",
                args.join(" "),
                out.status,
                err.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_closed_pipe_ends_the_output_quietly_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    setup(d);
    let mut failures = Vec::new();
    for args in COMMANDS {
        let mut child = command(d, args).stdout(Stdio::piped()).spawn().unwrap();
        // The reader goes away before anything is written.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.code() != Some(0) || err.contains("error") {
            failures.push(format!(
                "affmetrics {}: {:?}, stderr {}",
                args.join(" "),
                out.status,
                err.trim()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_full_stderr_never_turns_a_run_into_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    // Progress lines and notes cannot be written: the run still succeeds.
    let out = Command::new(bin())
        .args(["score", "pred", "gt", "--preset", "umd", "--json", "s.json"])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(full())
        .status()
        .unwrap();
    assert_eq!(out.code(), Some(0));
    assert!(d.join("s.json").is_file());
    // The error message cannot be written: the exit code still says it.
    let out = Command::new(bin())
        .args([
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--label-map",
            "no.csv",
        ])
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(full())
        .status()
        .unwrap();
    assert_eq!(out.code(), Some(2));
}
