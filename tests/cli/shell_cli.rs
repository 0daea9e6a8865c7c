//! `completions` and `man`: generated from the clap definitions, so every
//! option (the newest included) appears; bash's parser accepts the script.

use crate::common::affmetrics;

fn stdout_of(args: &[&str]) -> String {
    let out = affmetrics().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn completions_for_every_shell_name_the_commands_and_options() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let s = stdout_of(&["completions", shell]);
        for needle in ["score", "label-map", "confusion", "cityscapes"] {
            assert!(s.contains(needle), "{shell}: no {needle}");
        }
    }
    let script = stdout_of(&["completions", "bash"]);
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("affmetrics.bash");
    std::fs::write(&f, script).unwrap();
    if let Ok(st) = std::process::Command::new("bash")
        .arg("-n")
        .arg(&f)
        .status()
    {
        assert!(st.success(), "bash -n rejects the completion script");
    }
    let out = affmetrics().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn man_pages_for_the_tool_and_each_command() {
    let main = stdout_of(&["man"]);
    assert!(
        main.contains(".TH affmetrics 1"),
        "{}",
        &main[..200.min(main.len())]
    );
    assert!(main.contains("score"));
    let score = stdout_of(&["man", "score"]);
    assert!(score.contains(".TH affmetrics-score 1"));
    assert!(
        score.contains("reduce\\-zero\\-label"),
        "roff escapes dashes"
    );
    let out = affmetrics().args(["man", "nope"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the commands are score"));
}
