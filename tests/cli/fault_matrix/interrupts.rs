//! What an interrupted run leaves: `kill -9` at several moments of `score`
//! and `rescale` (no torn output, inputs unchanged, the next run cleans up
//! and gives the same bytes), a double Ctrl-C (no temporary file left), and
//! SIGTERM, SIGHUP and SIGINT sent to `score`, `overlay` and `rescale`
//! mid-run (each stops cleanly with `128 + signal`, leaving nothing).

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use super::helpers::*;

/// `dir/pred`, `dir/gt`: the UMD fixture copied `copies` times (20 pairs
/// each), so that a run lasts long enough to be interrupted.
fn big_umd(dir: &Path, copies: usize) {
    for side in ["pred", "gt"] {
        for k in 0..copies {
            copy_tree(
                &root().join("fixtures/umd-mini").join(side),
                &dir.join(side).join(format!("copy{k:03}")),
            );
        }
    }
}

/// Our temporary files and folders under `dir`.
fn leftovers(dir: &Path) -> Vec<String> {
    let mut found: Vec<String> = list_all(dir)
        .into_iter()
        .filter(|f| f.contains(".affmetrics-"))
        .collect();
    // Empty staging folders do not show in a file listing.
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let n = e.file_name().to_string_lossy().into_owned();
            if n.starts_with(".affmetrics-") {
                found.push(n);
            }
        }
    }
    found.sort();
    found.dedup();
    found
}

fn spawn(dir: &Path, args: &[&str]) -> std::process::Child {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

#[test]
fn kill_9_during_score_leaves_no_torn_output_and_the_next_run_recovers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    std::fs::create_dir_all(d.join("out")).unwrap();
    let cmd = [
        "score",
        "pred",
        "gt",
        "--preset",
        "umd",
        "--jobs",
        "2",
        "-q",
        "--json",
        "out/s.json",
        "--per-image",
        "out/pi.csv",
        "--per-image-legacy",
        "out/legacy.csv",
    ];
    let inputs = (snapshot(&d.join("pred")), snapshot(&d.join("gt")));
    ok_in(d, &cmd);
    let reference = snapshot(&d.join("out"));
    assert_eq!(reference.len(), 3);
    std::fs::remove_dir_all(d.join("out")).unwrap();
    std::fs::create_dir_all(d.join("out")).unwrap();
    for delay_ms in [5, 20, 50, 100, 150] {
        let mut child = spawn(d, &cmd);
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL
        let _ = child.wait();
        // Every output is either absent or complete.
        for (name, bytes) in &reference {
            if let Ok(now) = std::fs::read(d.join("out").join(name)) {
                assert_eq!(&now, bytes, "{name} is torn after kill -9 at {delay_ms} ms");
            }
        }
        assert_eq!(
            (snapshot(&d.join("pred")), snapshot(&d.join("gt"))),
            inputs,
            "an input changed"
        );
        // The next run completes, writes the same bytes, and removes what
        // the killed one left.
        ok_in(d, &cmd);
        assert_eq!(
            snapshot(&d.join("out")),
            reference,
            "after kill at {delay_ms} ms"
        );
        assert!(leftovers(d).is_empty(), "left: {:?}", leftovers(d));
        std::fs::remove_dir_all(d.join("out")).unwrap();
        std::fs::create_dir_all(d.join("out")).unwrap();
    }
}

#[test]
fn kill_9_during_rescale_leaves_no_partial_set_and_the_next_run_recovers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 20);
    let cmd = [
        "rescale",
        "--factors",
        "0.5,2",
        "--masks",
        "gt",
        "--out",
        "out",
        "--jobs",
        "2",
        "-q",
    ];
    ok_in(d, &cmd);
    let reference = snapshot(&d.join("out"));
    assert!(reference.len() > 800);
    let inputs = snapshot(&d.join("gt"));
    std::fs::remove_dir_all(d.join("out")).unwrap();
    for delay_ms in [5, 20, 40, 80, 110] {
        let mut child = spawn(d, &cmd);
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        // The set appears whole or not at all.
        let now = snapshot(&d.join("out"));
        assert!(
            now.is_empty() || now == reference,
            "after kill -9 at {delay_ms} ms OUT holds {} of {} files",
            now.len(),
            reference.len()
        );
        assert_eq!(snapshot(&d.join("gt")), inputs);
        if !now.is_empty() {
            std::fs::remove_dir_all(d.join("out")).unwrap();
        }
        // The next run is not fooled by the hidden staging folder.
        ok_in(d, &cmd);
        assert_eq!(
            snapshot(&d.join("out")),
            reference,
            "after kill at {delay_ms} ms"
        );
        assert!(leftovers(d).is_empty(), "left: {:?}", leftovers(d));
        std::fs::remove_dir_all(d.join("out")).unwrap();
    }
}

#[test]
fn a_second_ctrl_c_still_removes_the_temporary_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    std::fs::create_dir_all(d.join("out")).unwrap();
    for delay_ms in [20, 60, 120] {
        let mut child = spawn(
            d,
            &[
                "score",
                "pred",
                "gt",
                "--preset",
                "umd",
                "--jobs",
                "2",
                "--json",
                "out/s.json",
                "--per-image",
                "out/pi.csv",
            ],
        );
        std::thread::sleep(Duration::from_millis(delay_ms));
        let pid = child.id().to_string();
        for _ in 0..2 {
            let _ = Command::new("kill").args(["-INT", &pid]).status();
            std::thread::sleep(Duration::from_millis(2));
        }
        let status = child.wait().unwrap();
        if status.success() {
            continue; // finished before the signals arrived
        }
        assert_eq!(status.code(), Some(130), "at {delay_ms} ms");
        assert!(
            leftovers(d).is_empty(),
            "left after two Ctrl-C: {:?}",
            leftovers(d)
        );
        assert!(!d.join("out/s.json").exists() && !d.join("out/pi.csv").exists());
    }
}

#[test]
fn the_first_ctrl_c_stops_a_long_bootstrap() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    std::fs::create_dir_all(d.join("out")).unwrap();
    let mut child = spawn(
        d,
        &[
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--bootstrap",
            "1000000",
            "--json",
            "out/s.json",
            "-q",
        ],
    );
    std::thread::sleep(Duration::from_millis(400));
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let started = std::time::Instant::now();
    let status = child.wait().unwrap();
    assert_eq!(
        status.code(),
        Some(130),
        "one Ctrl-C must stop the resampling"
    );
    // Not a timing assertion on speed: a run that ignored the signal takes
    // minutes; one that heeds it ends at the next replicate.
    assert!(started.elapsed() < Duration::from_secs(60));
    assert!(!d.join("out/s.json").exists());
    assert!(leftovers(d).is_empty(), "left: {:?}", leftovers(d));
}

#[test]
fn concurrent_rescales_into_one_new_folder_leave_one_whole_set() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    let cmd = [
        "rescale",
        "--factors",
        "0.5,1,2",
        "--masks",
        "gt",
        "--out",
        "R",
        "-q",
        "-j",
        "1",
    ];
    ok_in(d, &cmd);
    let reference = snapshot(&d.join("R"));
    std::fs::remove_dir_all(d.join("R")).unwrap();
    let runs: Vec<_> = (0..3)
        .map(|_| {
            Command::new(bin())
                .args(cmd)
                .current_dir(d)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let mut ok = 0;
    for r in runs {
        let out = r.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.success() {
            ok += 1;
        } else {
            assert!(
                err.contains("filled by another process")
                    || err.contains("is not empty")
                    || err.contains("being written by another"),
                "a losing run says why: {err}"
            );
        }
    }
    assert!(ok >= 1);
    assert_eq!(snapshot(&d.join("R")), reference);
    assert!(leftovers(d).is_empty(), "left: {:?}", leftovers(d));
}

#[test]
fn an_output_through_a_bind_mount_of_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    umd(d);
    std::fs::create_dir_all(d.join("bm")).unwrap();
    let mounted = Command::new("mount")
        .args(["--bind", "gt", "bm"])
        .current_dir(d)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: bind mounts are not allowed here");
        return;
    }
    let before = snapshot(&d.join("gt"));
    let runs = [
        args(&[
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "-q",
            "--json",
            "bm/hammer_01/hammer_01_00000004.png",
        ]),
        args(&[
            "rescale", "--factor", "0.5", "--masks", "gt", "--out", "bm/new", "-q",
        ]),
        args(&["occupancy", "gt", "--per-image", "bm/o.csv", "-q"]),
    ];
    let codes: Vec<i32> = runs.iter().map(|a| run_in(d, a).0).collect();
    let _ = Command::new("umount").arg("bm").current_dir(d).status();
    assert_eq!(codes, vec![2, 2, 2]);
    assert_eq!(snapshot(&d.join("gt")), before);
}

/// Starts `cmd` in `d`, waits until its temporary files or staging folder
/// exist (so the run is caught mid-way, not before or after), sends it each
/// of `signals` (names for `kill -s`, `gap_ms` apart), and checks that it
/// exits with `code`,
/// leaving no temporary file, no staging folder and none of `outputs`.
fn stop_mid_run(
    d: &Path,
    cmd: &[&str],
    (signals, gap_ms, code): (&[&str], u64, i32),
    outputs: &[&str],
) {
    let mut child = spawn(d, cmd);
    let started = std::time::Instant::now();
    while leftovers(d).is_empty() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{cmd:?} ended ({status}) before its temporary files were seen");
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "{cmd:?} never started"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let pid = child.id().to_string();
    for signal in signals {
        let sent = Command::new("kill").args(["-s", signal, &pid]).status();
        assert!(sent.unwrap().success(), "kill -s {signal}");
        std::thread::sleep(Duration::from_millis(gap_ms));
    }
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(code), "{cmd:?} after {signals:?}");
    assert!(
        leftovers(d).is_empty(),
        "left after {signals:?}: {:?}",
        leftovers(d)
    );
    for o in outputs {
        assert!(!d.join(o).exists(), "{o} was written after {signals:?}");
    }
}

/// Each way a run is stopped (signals, milliseconds between them) and the
/// exit code it must give: one signal (stop at the next batch), two at once
/// (clean up and exit at once), and a different second signal once the
/// first was surely delivered (the first one's code stays; two different
/// signals both pending at once have no order).
const STOPS: [(&[&str], u64, i32); 5] = [
    (&["TERM"], 0, 143),
    (&["HUP"], 0, 129),
    (&["INT"], 0, 130),
    (&["TERM", "TERM"], 2, 143),
    (&["HUP", "INT"], 100, 129),
];

#[test]
fn sigterm_and_sighup_stop_score_like_ctrl_c() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    std::fs::create_dir_all(d.join("out")).unwrap();
    let cmd = [
        "score",
        "pred",
        "gt",
        "--preset",
        "umd",
        "--jobs",
        "1",
        "-q",
        "--json",
        "out/s.json",
        "--per-image",
        "out/pi.csv",
        "--save-state",
        "out/state.json",
    ];
    for stop in STOPS {
        stop_mid_run(
            d,
            &cmd,
            stop,
            &["out/s.json", "out/pi.csv", "out/state.json"],
        );
    }
}

#[test]
fn sigterm_and_sighup_stop_overlay_like_ctrl_c() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    let cmd = [
        "overlay", "pred", "gt", "--preset", "umd", "--jobs", "1", "-q", "--out", "ov",
    ];
    for stop in STOPS {
        stop_mid_run(d, &cmd, stop, &["ov"]);
    }
}

#[test]
fn sigterm_and_sighup_stop_rescale_like_ctrl_c() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    let cmd = [
        "rescale",
        "--factors",
        "0.5,2",
        "--masks",
        "gt",
        "--out",
        "out",
        "--jobs",
        "1",
        "-q",
    ];
    for stop in STOPS {
        stop_mid_run(d, &cmd, stop, &["out"]);
    }
}

#[test]
fn a_sighup_ignored_by_the_parent_stays_ignored() {
    // `nohup affmetrics score …`: the run must survive the terminal closing.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    big_umd(d, 25);
    std::fs::create_dir_all(d.join("out")).unwrap();
    let mut child = Command::new("nohup")
        .arg(bin())
        .args([
            "score",
            "pred",
            "gt",
            "--preset",
            "umd",
            "--jobs",
            "1",
            "-q",
            "--per-image",
            "out/pi.csv",
        ])
        .current_dir(d)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while leftovers(d).is_empty() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before its temporaries were seen"
        );
        assert!(started.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(1));
    }
    let sent = Command::new("kill")
        .args(["-s", "HUP", &child.id().to_string()])
        .status();
    assert!(sent.unwrap().success());
    assert_eq!(
        child.wait().unwrap().code(),
        Some(0),
        "SIGHUP stopped a nohup run"
    );
    assert!(d.join("out/pi.csv").exists());
    assert!(leftovers(d).is_empty(), "left: {:?}", leftovers(d));
}
