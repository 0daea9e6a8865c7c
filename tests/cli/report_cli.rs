//! `affmetrics report`: a self-contained page whose worst-image thumbnails
//! are the lists of `score --worst`, byte-identical for any thread count;
//! and, when Chromium is on the machine, the page opened in it.

use std::path::{Path, PathBuf};

use predicates::prelude::*;

use crate::common::{affmetrics, root};

fn umd() -> PathBuf {
    root().join("fixtures/umd-mini")
}

fn report(out: &Path, extra: &[&str]) -> assert_cmd::assert::Assert {
    affmetrics()
        .arg("report")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "-o"])
        .arg(out)
        .args(extra)
        .assert()
}

/// The values of `attr="…"` on every tag starting with `tag_start`.
fn attributes(html: &str, tag_start: &str, attr: &str) -> Vec<String> {
    html.match_indices(tag_start)
        .filter_map(|(i, _)| {
            let tag = &html[i..i + html[i..].find('>')?];
            let at = tag.find(&format!(" {attr}=\""))? + attr.len() + 3;
            Some(tag[at..at + tag[at..].find('"')?].to_string())
        })
        .collect()
}

/// The worst lists of `score --worst 5` (J), as `(class, keys)`.
fn score_worst_lists() -> Vec<(String, Vec<String>)> {
    let worst = crate::worst_cli::score_worst("5", &[]);
    worst["jaccard"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            let keys = l["images"].as_array().unwrap();
            (
                l["class"].as_str().unwrap().to_string(),
                keys.iter()
                    .map(|i| i["key"].as_str().unwrap().to_string())
                    .collect(),
            )
        })
        .collect()
}

#[test]
fn the_page_is_self_contained_and_its_thumbnails_are_the_worst_lists() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report.html");
    report(&out, &["--bootstrap", "200"]).success();
    let html = std::fs::read_to_string(&out).unwrap();
    // Nothing is fetched: no external script, style sheet, font or image.
    for bad in [
        "<link",
        "<script src",
        "src=\"http",
        "href=\"http",
        "url(",
        "@import",
    ] {
        assert!(!html.contains(bad), "the page holds {bad:?}");
    }
    for src in attributes(&html, "<img", "src") {
        assert!(
            src.starts_with("data:image/"),
            "{}",
            &src[..40.min(src.len())]
        );
    }
    // Every image has a text alternative, every header cell a scope.
    assert_eq!(
        attributes(&html, "<img", "alt").len(),
        html.matches("<img").count()
    );
    assert_eq!(
        attributes(&html, "<th ", "scope").len(),
        html.matches("<th ").count() + html.matches("<th>").count()
    );
    // Sorting is done by buttons (focusable, Enter/Space) in the headers.
    assert_eq!(
        html.matches("aria-sort=\"none\"><button type=\"button\">")
            .count(),
        html[html.find("id=\"per-image\"").unwrap()..]
            .matches("<th ")
            .count()
    );
    // Intervals in the summary table; provenance from the run.
    assert!(html.contains("<span class=\"ci\">["), "bootstrap intervals");
    assert!(html.contains("200 resamples, level 0.95, seed 0"));
    assert!(html.contains("input SHA-256</dt><dd>"));
    // The thumbnails, list by list, are score --worst's lists.
    let alts = attributes(&html, "<img class=\"thumb\"", "alt");
    let mut expected = Vec::new();
    for (class, keys) in score_worst_lists() {
        for k in keys {
            expected.push(format!("Overlay of {k} for {class}"));
        }
    }
    assert_eq!(alts, expected);
    // One row per image in the per-image table.
    let table = &html[html.find("id=\"per-image\"").unwrap()..];
    assert_eq!(table.matches("<tr><td>").count(), 20);
}

#[test]
fn the_page_is_byte_identical_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.html"), dir.path().join("b.html"));
    report(&a, &["--jobs", "1", "--bootstrap", "100"]).success();
    report(&b, &["--jobs", "2", "--bootstrap", "100"]).success();
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
}

#[test]
fn a_run_read_back_gives_the_same_tables_and_thumbnails() {
    let dir = tempfile::tempdir().unwrap();
    let (json, pi) = (dir.path().join("s.json"), dir.path().join("pi.csv"));
    affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "--json"])
        .arg(&json)
        .arg("--per-image")
        .arg(&pi)
        .assert()
        .success();
    let out = dir.path().join("r.html");
    affmetrics()
        .args(["report", "-q", "--from"])
        .arg(&json)
        .arg("--per-image")
        .arg(&pi)
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let from = std::fs::read_to_string(&out).unwrap();
    let direct = dir.path().join("d.html");
    report(&direct, &[]).success();
    let direct = std::fs::read_to_string(&direct).unwrap();
    let section = |h: &str, id: &str| {
        let start = h.find(&format!("<section id=\"{id}\"")).unwrap();
        h[start..start + h[start..].find("</section>").unwrap()].to_string()
    };
    for id in ["summary", "counts", "worst"] {
        // The counts table is the same; only a scored run has the matrix
        // (the files read back hold per-class counts only).
        let cut = |s: String| match s.find("<div id=\"confusion-matrix\"") {
            Some(i) => s[..i].to_string(),
            None => s,
        };
        assert_eq!(
            cut(section(&from, id)),
            cut(section(&direct, id)),
            "section {id}"
        );
    }
    assert!(section(&from, "counts").contains("No confusion matrix"));
    assert!(section(&direct, "counts").contains("<figure>"));
    // Without the folders: no overlays, the lists still there.
    let bare = dir.path().join("bare.html");
    affmetrics()
        .args(["report", "-q", "--from"])
        .arg(&json)
        .arg("--per-image")
        .arg(&pi)
        .arg("-o")
        .arg(&bare)
        .assert()
        .success();
    let bare = std::fs::read_to_string(&bare).unwrap();
    assert!(!bare.contains("class=\"thumb\""));
    assert!(bare.contains("knife_01/knife_01_00000004: J 0.00"));
}

#[test]
fn an_fwb_only_run_ranks_and_draws_by_fbeta() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    report(&out, &["--metrics", "fwb"]).success();
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.contains("the lowest F-beta among those where the class is annotated"));
    assert!(html.contains("mug_02/mug_02_00000002: F-beta 0.00"));
    assert!(html.contains("class=\"thumb\""));
    report(&dir.path().join("n.html"), &["--metrics", "none"])
        .code(2)
        .stderr(predicate::str::contains("needs measures"));
}

#[test]
fn bad_arguments_are_usage_errors_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    report(&out, &["--worst", "0"])
        .code(2)
        .stderr(predicate::str::contains("--worst"));
    report(&out, &["--max-images", "100000"])
        .code(2)
        .stderr(predicate::str::contains("--max-images"));
    report(&umd().join("gt/r.html"), &[])
        .code(2)
        .stderr(predicate::str::contains("inside the input directory"));
    affmetrics()
        .args(["report", "only_one_dir/", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("PRED_DIR and GT_DIR"));
    // A per-image file of another run (other measures) and a garbage
    // summary are data errors naming the files.
    let (json, pi) = (dir.path().join("s.json"), dir.path().join("pi.csv"));
    for (file, metrics) in [(&json, "all"), (&pi, "jaccard")] {
        let flag = if file == &json {
            "--json"
        } else {
            "--per-image"
        };
        affmetrics()
            .arg("score")
            .arg(umd().join("pred"))
            .arg(umd().join("gt"))
            .args(["--preset", "umd", "-q", "--metrics", metrics, flag])
            .arg(file)
            .assert()
            .success();
    }
    let from = |summary: &Path| {
        affmetrics()
            .args(["report", "-q", "--from"])
            .arg(summary)
            .arg("--per-image")
            .arg(&pi)
            .arg("-o")
            .arg(&out)
            .assert()
    };
    from(&json)
        .code(1)
        .stderr(predicate::str::contains("hold different measures"));
    let garbage = dir.path().join("g.json");
    std::fs::write(&garbage, "{\"images\": 3").unwrap();
    from(&garbage)
        .code(1)
        .stderr(predicate::str::contains("g.json").and(predicate::str::contains("not valid JSON")));
    assert!(!out.exists());
}

/// Chromium (Debian `chromium`, or `chromium-browser`, `google-chrome`), or
/// `None`; `AFFMETRICS_REQUIRE_BROWSER=1` (as in .ci/run) makes its absence
/// a failure instead of a skip.
fn browser() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|d| d.join(name))
                    .find(|p| p.is_file())
            })
        });
    if found.is_none() {
        assert!(
            std::env::var_os("AFFMETRICS_REQUIRE_BROWSER").is_none(),
            "AFFMETRICS_REQUIRE_BROWSER is set but no chromium is on PATH"
        );
        eprintln!("skipping the browser test: no chromium on PATH (apt-get install chromium)");
    }
    found
}

/// Runs headless Chromium on `url` with a fresh profile and `args`.
fn chromium(browser: &Path, profile: &Path, url: &str, args: &[&str]) -> std::process::Output {
    std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs")
}

/// The keys and mean-J `data-v` of the per-image rows, in DOM order.
fn rows(dom: &str) -> Vec<(String, Option<f64>)> {
    let body = &dom[dom.find("id=\"per-image\"").unwrap()..];
    let body = &body[body.find("<tbody>").unwrap()..body.find("</tbody>").unwrap()];
    body.split("<tr")
        .skip(1)
        .map(|row| {
            let key_start = row.find("<td>").unwrap() + 4;
            let key =
                row[key_start..key_start + row[key_start..].find("</td>").unwrap()].to_string();
            let v = attributes(row, "<td data-v", "data-v");
            // Columns: image, occupancy, mean J, …
            (key, v.get(1).and_then(|s| s.parse().ok()))
        })
        .collect()
}

#[test]
fn the_page_renders_and_sorts_in_headless_chromium() {
    let Some(browser) = browser() else { return };
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("report.html");
    report(&page, &["--bootstrap", "100"]).success();
    let url = format!("file://{}", page.display());

    // A screenshot that is not blank: many colours, much non-white.
    let shot = dir.path().join("shot.png");
    let out = chromium(
        &browser,
        &dir.path().join("profile1"),
        &url,
        &[
            "--window-size=1200,1800",
            "--virtual-time-budget=5000",
            &format!("--screenshot={}", shot.display()),
        ],
    );
    assert!(
        shot.is_file(),
        "no screenshot: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let non_white = pixels.iter().filter(|p| p[..3] != [255, 255, 255]).count();
    let colours: std::collections::HashSet<&[u8]> = pixels.iter().copied().collect();
    assert!(
        non_white * 50 > pixels.len() && colours.len() > 50,
        "blank screenshot: {non_white} of {} pixels not white, {} colours",
        pixels.len(),
        colours.len()
    );
    if let Some(keep) = std::env::var_os("AFFMETRICS_KEEP_SCREENSHOT") {
        std::fs::copy(&shot, keep).unwrap();
    }

    // The DOM after the page's script ran: rows, figures, thumbnails.
    let dom = |hash: &str, profile: &str| {
        let out = chromium(
            &browser,
            &dir.path().join(profile),
            &format!("{url}{hash}"),
            &["--virtual-time-budget=5000", "--dump-dom"],
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let unsorted = dom("", "profile2");
    assert_eq!(
        rows(&unsorted).len(),
        20,
        "{}",
        &unsorted[..unsorted.len().min(500)]
    );
    assert!(unsorted.matches("<img class=\"figure\"").count() >= 2);
    assert!(unsorted.matches("<img class=\"thumb\"").count() >= 5);
    let keys: Vec<String> = rows(&unsorted).into_iter().map(|r| r.0).collect();
    let mut by_key = keys.clone();
    by_key.sort();
    assert_eq!(keys, by_key, "rows start in key order");

    // #sort=-jaccard: the script sorts by mean J, descending, n/a last.
    let sorted_dom = dom("#sort=-jaccard", "profile3");
    assert!(sorted_dom.contains("data-sorted=\"-jaccard\""));
    let sorted = rows(&sorted_dom);
    let mut expected = rows(&unsorted);
    expected.sort_by(|a, b| match (a.1, b.1) {
        (Some(x), Some(y)) => y.total_cmp(&x).then(a.0.cmp(&b.0)),
        (x, y) => x.is_none().cmp(&y.is_none()),
    });
    assert_eq!(sorted, expected);
    assert_ne!(sorted, rows(&unsorted), "sorting reordered the rows");
}

/// The SVG text of the `<figure>` inside the element with id `id`.
fn figure_svg_in(html: &str, id: &str) -> Option<String> {
    use base64::Engine;
    let at = html.find(&format!("id=\"{id}\""))?;
    let rest = &html[at..];
    let start = rest.find("data:image/svg+xml;base64,")? + "data:image/svg+xml;base64,".len();
    let end = start + rest[start..].find('"')?;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(&rest[start..end])
        .ok()?;
    String::from_utf8(bytes).ok()
}

#[test]
fn the_confusion_matrix_is_drawn_from_the_runs_counts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report.html");
    report(&out, &[]).success();
    let html = std::fs::read_to_string(&out).unwrap();
    let svg = figure_svg_in(&html, "confusion-matrix").expect("a heat map in the counts section");
    // The cells' numbers are those of `score --confusion` (below 10 000 they
    // are printed in full; the SVG keeps its text for search).
    let csv = affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "--confusion", "-"])
        .output()
        .unwrap();
    let csv = String::from_utf8(csv.stdout).unwrap();
    let grasp: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(grasp[0], "grasp");
    for v in &grasp[1..] {
        if v.parse::<u64>().unwrap() < 10_000 {
            assert!(
                svg.contains(&format!(">{v}<")),
                "no cell {v} in the heat map"
            );
        }
    }
    for name in ["background", "wrap-grasp"] {
        assert!(svg.contains(name), "{name}");
    }
    // Read back from files, there is no matrix: the page says so.
    let summary = dir.path().join("s.json");
    let pi = dir.path().join("pi.csv");
    affmetrics()
        .arg("score")
        .arg(umd().join("pred"))
        .arg(umd().join("gt"))
        .args(["--preset", "umd", "-q", "--json"])
        .arg(&summary)
        .arg("--per-image")
        .arg(&pi)
        .assert()
        .success();
    let back = dir.path().join("back.html");
    affmetrics()
        .args(["report", "-q", "--preset", "umd", "--from"])
        .arg(&summary)
        .arg("--per-image")
        .arg(&pi)
        .arg("-o")
        .arg(&back)
        .assert()
        .success();
    let html = std::fs::read_to_string(&back).unwrap();
    assert!(html.contains("No confusion matrix"), "read-back page");
}

/// The per-class bar chart takes the path `plot classes` takes: an
/// undefined value is a hatched "n/a" stub (it was empty space, like a 0),
/// and after `--bootstrap` each defined value has its interval (it had none).
#[test]
fn the_bar_chart_marks_undefined_values_and_draws_the_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let (plain, boot) = (dir.path().join("a.html"), dir.path().join("b.html"));
    report(&plain, &[]).success();
    report(&boot, &["--bootstrap", "200"]).success();
    let svg = |p: &Path| figure_svg_in(&std::fs::read_to_string(p).unwrap(), "figures").unwrap();
    let (a, b) = (svg(&plain), svg(&boot));
    // Undefined J and F-beta values of the non-background classes and the
    // means, from the summary score --json gives.
    let summary: serde_json::Value = serde_json::from_slice(
        &affmetrics()
            .arg("score")
            .arg(umd().join("pred"))
            .arg(umd().join("gt"))
            .args(["--preset", "umd", "-q", "--bootstrap", "200", "--json", "-"])
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let (mut undefined, mut intervals) = (0, 0);
    let mut count = |v: &serde_json::Value| {
        for m in ["jaccard", "fwb"] {
            undefined += usize::from(v[m].is_null());
            intervals += usize::from(v[format!("{m}_ci")].is_array());
        }
    };
    for c in summary["classes"].as_array().unwrap() {
        if c["background"] != true {
            count(c);
        }
    }
    count(&summary["mean"]);
    assert_eq!(undefined, 3, "support J, support and scoop F-beta");
    assert_eq!(a.matches(">n/a<").count(), undefined, "{a}");
    assert_eq!(b.matches(">n/a<").count(), undefined);
    // An error bar is three strokes: the bar and its two caps.
    assert_eq!(
        b.matches("<polyline").count() - a.matches("<polyline").count(),
        3 * intervals,
        "{intervals} intervals"
    );
}

/// A class's worst list shows that class's TP, FP and FN only (each
/// thumbnail showed every class's errors): the full-size overlay of every
/// image of the grasp list has exactly grasp's counts of
/// `expected/per_image.csv` (the independent NumPy golden) in the error
/// colours.
#[test]
fn each_worst_list_shows_its_own_class() {
    use crate::overlay_cli::{FN, FP, TP, golden_counts, read_rgb};
    use base64::Engine;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r.html");
    report(&out, &[]).success();
    let html = std::fs::read_to_string(&out).unwrap();
    let golden = golden_counts();
    let worst = &html[html.find("id=\"worst\"").unwrap()..];
    let mut checked = 0;
    for (class_id, class) in [(1usize, "grasp"), (7, "wrap-grasp")] {
        let head = format!("<h3>{class} <span");
        let list = &worst[worst.find(&head).unwrap()..];
        let list = &list[..list.find("</ol>").unwrap()];
        for item in list.split("<li>").skip(1) {
            let id = &item[item.find("href=\"#ov-").unwrap() + 10..];
            let id = &id[..id.find('"').unwrap()];
            let key = &item[item.find("alt=\"Overlay of ").unwrap() + 16..];
            let key = &key[..key.find(" for ").unwrap()];
            let box_at = worst.find(&format!("id=\"ov-{id}\"")).unwrap();
            let src = &worst[box_at..];
            let start = src.find("base64,").unwrap() + 7;
            let png = base64::engine::general_purpose::STANDARD
                .decode(&src[start..start + src[start..].find('"').unwrap()])
                .unwrap();
            let path = dir.path().join(format!("ov-{id}.png"));
            std::fs::write(&path, png).unwrap();
            let (w, _, rgb) = read_rgb(&path);
            let gt = image::open(umd().join("gt").join(format!("{key}.png"))).unwrap();
            assert_eq!(w as u32, gt.width(), "not shrunk");
            let h = gt.height() as usize;
            let mut n = [0u64; 3];
            for px in rgb[..h * w * 3].chunks(3) {
                for (k, c) in [TP, FP, FN].iter().enumerate() {
                    n[k] += u64::from(px == c);
                }
            }
            assert_eq!(n, golden[&(key.to_string(), class_id)], "{class} {key}");
            checked += 1;
        }
    }
    assert!(checked >= 6, "{checked} overlays checked");
}
