//! Renders every figure of `affmetrics::plot` to PNG and SVG from small
//! literal data and checks the files: PNGs decode at the requested size and
//! are not blank (several colours, data in the plot area, text at the
//! edges); SVGs are well-formed XML whose text holds the axis labels, tick
//! labels and legend entries.
//!
//! Set `AFFMETRICS_KEEP_PLOTS=/some/dir` to keep the figures for a look.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use affmetrics::plot::{
    BoxSeries, PALETTE, PlotError, PlotOptions, YRange, class_bars, occupancy_boxes, sweep_curves,
};

/// Output directory: a fresh temporary one, or `$AFFMETRICS_KEEP_PLOTS`.
struct OutDir {
    _tmp: Option<tempfile::TempDir>,
    path: PathBuf,
}

fn out_dir() -> OutDir {
    match std::env::var_os("AFFMETRICS_KEEP_PLOTS") {
        Some(dir) => {
            let path = PathBuf::from(dir);
            std::fs::create_dir_all(&path).unwrap();
            OutDir { _tmp: None, path }
        }
        None => {
            let tmp = tempfile::tempdir().unwrap();
            let path = tmp.path().to_path_buf();
            OutDir {
                _tmp: Some(tmp),
                path,
            }
        }
    }
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

fn umd_scales() -> Vec<BoxSeries> {
    vec![
        BoxSeries::new("2", 4.1, 13.9, 19.2, 24.6, 36.2),
        BoxSeries::new("1.5", 2.3, 7.8, 10.8, 13.9, 20.4),
        BoxSeries::new("1", 1.0, 3.5, 4.8, 6.2, 9.1),
        BoxSeries::new("0.667", 0.5, 1.6, 2.1, 2.8, 4.0),
        BoxSeries::new("0.5", 0.3, 0.9, 1.2, 1.6, 2.3),
    ]
}

fn models() -> Vec<String> {
    strings(&["CNN", "AffordanceNet", "DRNAtt", "M2F-AFF"])
}

/// `(model, one value per category)`, as the plot functions take them.
type Series = Vec<(String, Vec<Option<f64>>)>;

fn sweep_data() -> (Vec<String>, Series) {
    let factors = strings(&["0.5", "0.667", "1", "1.5", "2"]);
    let m = models();
    let series = vec![
        (
            m[0].clone(),
            vec![Some(30.2), Some(45.1), Some(62.0), Some(64.9), Some(58.3)],
        ),
        (
            m[1].clone(),
            vec![Some(33.0), Some(47.6), Some(64.4), Some(66.0), Some(61.2)],
        ),
        (
            m[2].clone(),
            vec![Some(21.5), None, Some(66.1), Some(69.8), Some(65.0)],
        ),
        (
            m[3].clone(),
            vec![Some(25.7), Some(44.0), Some(70.3), Some(76.4), Some(74.9)],
        ),
    ];
    (factors, series)
}

fn bar_data() -> (Vec<String>, Series) {
    let groups = strings(&[
        "grasp",
        "cut",
        "scoop",
        "contain",
        "pound",
        "support",
        "wrap-grasp",
        "average",
    ]);
    let m = models();
    let series = vec![
        (
            m[0].clone(),
            vec![
                Some(62.1),
                Some(55.3),
                Some(60.4),
                Some(72.8),
                Some(55.0),
                Some(41.9),
                Some(70.1),
                Some(59.7),
            ],
        ),
        (
            m[1].clone(),
            vec![
                Some(66.0),
                Some(58.8),
                Some(63.1),
                Some(75.5),
                Some(60.2),
                Some(45.5),
                Some(73.9),
                Some(63.3),
            ],
        ),
        (
            m[2].clone(),
            vec![
                Some(68.4),
                Some(60.1),
                Some(62.7),
                Some(78.0),
                Some(63.3),
                Some(70.4),
                Some(75.2),
                Some(68.3),
            ],
        ),
        (
            m[3].clone(),
            vec![
                Some(72.9),
                Some(73.5),
                Some(78.6),
                Some(80.4),
                Some(64.0),
                None,
                Some(81.1),
                Some(75.1),
            ],
        ),
    ];
    (groups, series)
}

fn opts(width: u32, height: u32) -> PlotOptions {
    PlotOptions {
        width,
        height,
        model_order: models(),
        ..PlotOptions::default()
    }
}

/// Decodes a PNG and checks size, colours and that the plot area and the
/// text margins are not empty; returns the set of colours.
fn check_png(path: &Path, width: u32, height: u32, min_colours: usize) -> HashSet<[u8; 3]> {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    assert_eq!(img.dimensions(), (width, height), "{}", path.display());
    let colours: HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() >= min_colours,
        "{}: only {} colours",
        path.display(),
        colours.len()
    );
    let non_white = |x0: u32, x1: u32, y0: u32, y1: u32| {
        (y0..y1)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 != [255, 255, 255])
            .count()
    };
    // The middle of the figure holds data.
    let (w, h) = (width, height);
    let centre = non_white(w / 4, 3 * w / 4, h / 4, 3 * h / 4);
    assert!(
        centre > (w * h / 200) as usize,
        "{}: plot area looks empty ({centre} px)",
        path.display()
    );
    // The left strip holds the rotated axis label and tick labels: text rendered.
    let left = non_white(0, w / 10, h / 4, 3 * h / 4);
    assert!(
        left > 50,
        "{}: no text at the left edge ({left} px)",
        path.display()
    );
    // Dark anti-aliased text pixels below the plot.
    let bottom = non_white(w / 4, 3 * w / 4, h - h / 8, h);
    assert!(
        bottom > 50,
        "{}: no text at the bottom ({bottom} px)",
        path.display()
    );
    colours
}

/// Parses an SVG and returns its texts.
fn check_svg(path: &Path, width: u32, height: u32) -> Vec<String> {
    let xml = std::fs::read_to_string(path).unwrap();
    let doc =
        roxmltree::Document::parse(&xml).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some(width.to_string().as_str()));
    assert_eq!(root.attribute("height"), Some(height.to_string().as_str()));
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect();
    for t in &texts {
        assert!(!t.starts_with('"'), "{}: quoted label {t}", path.display());
    }
    texts
}

fn assert_has(texts: &[String], wanted: &[&str], path: &Path) {
    for w in wanted {
        assert!(
            texts.iter().any(|t| t == w),
            "{}: no text {w:?} in {texts:?}",
            path.display()
        );
    }
}

#[test]
fn occupancy_boxes_png_and_svg() {
    let dir = out_dir();
    let mut o = opts(800, 500);
    o.category_label = Some("Scaling factor".into());
    o.title = Some("UMD".into());
    let x_label = "Object occupancy (%)";
    let png = dir.path.join("occupancy.png");
    occupancy_boxes(&umd_scales(), x_label, &o, &png).unwrap();
    check_png(&png, 800, 500, 8);
    let svg = dir.path.join("occupancy.svg");
    occupancy_boxes(&umd_scales(), x_label, &o, &svg).unwrap();
    let texts = check_svg(&svg, 800, 500);
    assert_has(
        &texts,
        &[x_label, "Scaling factor", "UMD", "0.667", "2", "0", "30"],
        &svg,
    );
}

#[test]
fn tukey_boxes_draw_outliers() {
    let dir = out_dir();
    let mut sets = umd_scales();
    sets[2].outliers = vec![11.5, 13.0, f64::NAN];
    sets[2].max = 8.7;
    let png = dir.path.join("occupancy_tukey.png");
    let o = opts(640, 360);
    occupancy_boxes(&sets, "Object occupancy (%)", &o, &png).unwrap();
    check_png(&png, 640, 360, 6);
}

#[test]
fn sweep_curves_png_and_svg() {
    let dir = out_dir();
    let (factors, series) = sweep_data();
    let mut o = opts(800, 500);
    o.y_range = YRange::Percent0To100;
    o.category_label = Some("Scaling factor".into());
    let png = dir.path.join("sweep.png");
    sweep_curves(&factors, &series, "Average J (%)", &o, &png).unwrap();
    let colours = check_png(&png, 800, 500, 10);
    for c in &PALETTE[..4] {
        assert!(
            colours.contains(c),
            "{}: model colour {c:?} missing",
            png.display()
        );
    }
    let svg = dir.path.join("sweep.svg");
    sweep_curves(&factors, &series, "Average J (%)", &o, &svg).unwrap();
    let texts = check_svg(&svg, 800, 500);
    let mut wanted = vec!["Average J (%)", "Scaling factor", "0.667", "100"];
    let names = models();
    wanted.extend(names.iter().map(String::as_str));
    assert_has(&texts, &wanted, &svg);
}

#[test]
fn class_bars_png_and_svg() {
    let dir = out_dir();
    let (groups, series) = bar_data();
    let o = opts(800, 500);
    let png = dir.path.join("classes.png");
    class_bars(&groups, &series, "J (%)", &o, &png).unwrap();
    let colours = check_png(&png, 800, 500, 10);
    for c in &PALETTE[..4] {
        assert!(
            colours.contains(c),
            "{}: model colour {c:?} missing",
            png.display()
        );
    }
    let svg = dir.path.join("classes.svg");
    class_bars(&groups, &series, "J (%)", &o, &svg).unwrap();
    let texts = check_svg(&svg, 800, 500);
    let mut wanted = vec!["J (%)", "grasp", "average"];
    let names = models();
    wanted.extend(names.iter().map(String::as_str));
    assert_has(&texts, &wanted, &svg);
}

#[test]
fn colours_follow_the_model_order_not_the_position() {
    let dir = out_dir();
    let groups = strings(&["grasp", "average"]);
    // Only the third model of the order: it must get the third colour.
    let series = vec![("DRNAtt".to_string(), vec![Some(60.0), Some(70.0)])];
    let png = dir.path.join("one_model.png");
    class_bars(&groups, &series, "J (%)", &opts(480, 320), &png).unwrap();
    let colours = check_png(&png, 480, 320, 4);
    assert!(colours.contains(&PALETTE[2]));
    assert!(!colours.contains(&PALETTE[0]));
}

#[test]
fn narrow_figures_wrap_or_turn_long_labels() {
    let dir = out_dir();
    let groups = strings(&[
        "wrap-grasp",
        "hand-occluded container",
        "average",
        "a_very_long_class_name_indeed",
    ]);
    let series = vec![
        (
            "RN50F".to_string(),
            vec![Some(40.0), Some(55.5), Some(47.0), Some(12.0)],
        ),
        (
            "ACANet50 <&> \"quoted\"".to_string(),
            vec![Some(45.0), Some(60.0), Some(52.0), None],
        ),
    ];
    for name in ["narrow.png", "narrow.svg"] {
        let path = dir.path.join(name);
        class_bars(&groups, &series, "J (%)", &opts(360, 300), &path).unwrap();
    }
    check_png(&dir.path.join("narrow.png"), 360, 300, 4);
    // Too many classes for their names: the names are turned.
    let crowded: Vec<String> = (1..=14).map(|i| format!("affordance{i}")).collect();
    let values = vec![(
        "RN50F".to_string(),
        (1..=14).map(|i| Some(5.0 * i as f64)).collect(),
    )];
    let png = dir.path.join("crowded.png");
    class_bars(&crowded, &values, "J (%)", &opts(480, 400), &png).unwrap();
    check_png(&png, 480, 400, 4);
    let svg = dir.path.join("narrow.svg");
    let texts = check_svg(&svg, 360, 300);
    assert_has(&texts, &["ACANet50 <&> \"quoted\""], &svg);
}

#[test]
fn gaps_and_non_finite_values_are_skipped() {
    let dir = out_dir();
    let factors = strings(&["0.5", "1", "2"]);
    let series = vec![
        (
            "A".to_string(),
            vec![Some(f64::NAN), Some(50.0), Some(f64::INFINITY)],
        ),
        ("B".to_string(), vec![None, Some(55.0), Some(61.0)]),
    ];
    let png = dir.path.join("gaps.png");
    sweep_curves(&factors, &series, "J (%)", &opts(480, 320), &png).unwrap();
    check_png(&png, 480, 320, 4);
}

#[test]
fn wrong_extension_is_an_error_naming_the_file() {
    let dir = out_dir();
    let (groups, series) = bar_data();
    for name in ["figure.pdf", "figure", "figure.png.txt"] {
        let path = dir.path.join(name);
        let err = class_bars(&groups, &series, "J (%)", &opts(800, 500), &path).unwrap_err();
        assert!(matches!(err, PlotError::UnsupportedFormat { .. }), "{err}");
        let msg = err.to_string();
        assert!(msg.contains(name), "{msg}");
        assert!(msg.contains(".png") && msg.contains(".svg"), "{msg}");
        assert!(!path.exists());
    }
    // Upper-case extensions are fine.
    let path = dir.path.join("FIGURE.PNG");
    class_bars(&groups, &series, "J (%)", &opts(800, 500), &path).unwrap();
    assert!(path.exists());
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = out_dir();
    let path = dir.path.join("bad.png");
    let o = opts(800, 500);
    let named = |e: PlotError| {
        assert!(e.to_string().contains("bad.png"), "{e}");
        assert_eq!(e.path(), path);
        e
    };
    assert!(matches!(
        named(occupancy_boxes(&[], "x", &o, &path).unwrap_err()),
        PlotError::Empty { .. }
    ));
    let unordered = [BoxSeries::new("1", 5.0, 1.0, 2.0, 3.0, 4.0)];
    let e = named(occupancy_boxes(&unordered, "x", &o, &path).unwrap_err());
    assert!(e.to_string().contains("q1"), "{e}");
    let nan = [BoxSeries::new("1", f64::NAN, 1.0, 2.0, 3.0, 4.0)];
    assert!(matches!(
        named(occupancy_boxes(&nan, "x", &o, &path).unwrap_err()),
        PlotError::InvalidInput { .. }
    ));

    let factors = strings(&["0.5", "1"]);
    assert!(matches!(
        named(sweep_curves(&factors, &[], "J", &o, &path).unwrap_err()),
        PlotError::Empty { .. }
    ));
    assert!(matches!(
        named(sweep_curves(&[], &[], "J", &o, &path).unwrap_err()),
        PlotError::Empty { .. }
    ));
    let short = vec![("A".to_string(), vec![Some(1.0)])];
    let e = named(sweep_curves(&factors, &short, "J", &o, &path).unwrap_err());
    assert!(e.to_string().contains("\"A\" has 1 values for 2"), "{e}");
    let undefined = vec![("A".to_string(), vec![None, Some(f64::NAN)])];
    assert!(matches!(
        named(class_bars(&factors, &undefined, "J", &o, &path).unwrap_err()),
        PlotError::Empty { .. }
    ));

    let fixed = PlotOptions {
        y_range: YRange::Fixed {
            min: 50.0,
            max: 10.0,
        },
        ..o.clone()
    };
    let ok = vec![("A".to_string(), vec![Some(1.0), Some(2.0)])];
    assert!(matches!(
        named(class_bars(&factors, &ok, "J", &fixed, &path).unwrap_err()),
        PlotError::InvalidInput { .. }
    ));
    let tiny = PlotOptions {
        width: 20,
        height: 20,
        ..o.clone()
    };
    assert!(matches!(
        named(class_bars(&factors, &ok, "J", &tiny, &path).unwrap_err()),
        PlotError::InvalidInput { .. }
    ));
    assert!(!path.exists());
}

#[test]
fn writes_atomically_and_reports_a_missing_directory() {
    let dir = out_dir();
    let (factors, series) = sweep_data();
    let missing = dir.path.join("no/such/dir/sweep.png");
    let err = sweep_curves(&factors, &series, "J (%)", &opts(800, 500), &missing).unwrap_err();
    assert!(matches!(err, PlotError::Write { .. }), "{err}");
    assert!(err.to_string().contains("sweep.png"), "{err}");

    let sub = tempfile::tempdir_in(&dir.path).unwrap();
    let path = sub.path().join("sweep.svg");
    std::fs::write(&path, "old").unwrap();
    sweep_curves(&factors, &series, "J (%)", &opts(800, 500), &path).unwrap();
    let names: Vec<_> = std::fs::read_dir(sub.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        names,
        vec![std::ffi::OsString::from("sweep.svg")],
        "temporary files left behind"
    );
    assert!(std::fs::read_to_string(&path).unwrap().starts_with("<svg"));
}

#[test]
fn other_sizes_scale_text_and_lines() {
    let dir = out_dir();
    let (factors, series) = sweep_data();
    for (w, h) in [(1600, 1000), (400, 250), (1200, 400)] {
        let path = dir.path.join(format!("sweep_{w}x{h}.png"));
        let o = PlotOptions {
            title: Some("HO-3D-AFF".into()),
            ..opts(w, h)
        };
        sweep_curves(&factors, &series, "Average J (%)", &o, &path).unwrap();
        check_png(&path, w, h, 8);
    }
}

#[test]
fn many_models_wrap_the_legend_into_rows() {
    let dir = out_dir();
    let groups = strings(&["graspable", "contain", "arm", "average"]);
    let names = [
        "RN50F",
        "DRNAtt",
        "RN18-U",
        "ACANet",
        "ACANet50",
        "M2F-AFF",
        "CNN",
        "AffordanceNet",
        "a ninth model",
    ];
    let series: Series = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let v = 40.0 + 4.0 * i as f64;
            (
                n.to_string(),
                vec![Some(v), Some(v + 10.0), Some(v - 15.0), Some(v - 2.0)],
            )
        })
        .collect();
    for name in ["many.png", "many.svg"] {
        let o = PlotOptions {
            title: Some("CCM-AFF".into()),
            category_label: Some("Class".into()),
            ..PlotOptions::default()
        };
        class_bars(&groups, &series, "J (%)", &o, &dir.path.join(name)).unwrap();
    }
    let colours = check_png(&dir.path.join("many.png"), 800, 500, 10);
    for c in &PALETTE {
        assert!(colours.contains(c), "palette colour {c:?} missing");
    }
    let svg = dir.path.join("many.svg");
    let texts = check_svg(&svg, 800, 500);
    assert_has(&texts, &names, &svg);
}

#[test]
fn fixed_ranges_clip_what_lies_outside() {
    let dir = out_dir();
    let (groups, mut series) = bar_data();
    series[0].1[1] = Some(10.0);
    let o = PlotOptions {
        y_range: YRange::Fixed {
            min: 20.0,
            max: 100.0,
        },
        ..opts(800, 300)
    };
    let png = dir.path.join("bars_fixed.png");
    class_bars(&groups, &series, "J (%)", &o, &png).unwrap();
    check_png(&png, 800, 300, 8);

    let (factors, series) = sweep_data();
    let o = PlotOptions {
        y_range: YRange::Fixed {
            min: 40.0,
            max: 70.0,
        },
        ..opts(600, 400)
    };
    let png = dir.path.join("sweep_fixed.png");
    sweep_curves(&factors, &series, "Average J (%)", &o, &png).unwrap();
    check_png(&png, 600, 400, 8);
}

#[test]
fn svg_text_is_drawn_as_glyph_outlines_next_to_transparent_text() {
    let dir = out_dir();
    let path = dir.path.join("glyphs.svg");
    let (groups, series) = bar_data();
    class_bars(&groups, &series, "J (%)", &opts(800, 500), &path).unwrap();
    let xml = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let texts: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .collect();
    assert!(texts.len() > 10);
    for t in &texts {
        // The text is invisible; the outline right after it is what is seen.
        assert_eq!(t.attribute("fill-opacity"), Some("0"), "{t:?}");
        let glyphs = t
            .next_sibling_element()
            .filter(|n| n.has_tag_name("path"))
            .unwrap_or_else(|| panic!("no outline after {:?}", t.text()));
        let d = glyphs.attribute("d").unwrap();
        assert!(d.starts_with('M') && d.ends_with('Z'), "{d}");
        // The outline starts within a few em of the text's anchor.
        let first: Vec<f64> = d[1..]
            .split(['L', 'Q', 'C', 'Z'])
            .next()
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        let x: f64 = t.attribute("x").unwrap().parse().unwrap();
        let y: f64 = t.attribute("y").unwrap().parse().unwrap();
        let em: f64 = t.attribute("font-size").unwrap().parse().unwrap();
        let reach = em * (t.text().unwrap_or("").chars().count() as f64 + 2.0);
        assert!(
            (first[0] - x).abs() < reach && (first[1] - y).abs() < reach,
            "{:?} at ({x}, {y}) but outline starts at {first:?}",
            t.text()
        );
    }
    // No font is needed to see the text: no web font, and every visible
    // mark is a shape.
    assert!(!xml.contains("@font-face"));
}

/// The filled rectangles of `fill` in an SVG: (x, y, width, height).
fn rects(xml: &str, fill: &str) -> Vec<[f64; 4]> {
    let doc = roxmltree::Document::parse(xml).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("fill") == Some(fill))
        .map(|n| ["x", "y", "width", "height"].map(|a| n.attribute(a).unwrap().parse().unwrap()))
        .collect()
}

#[test]
fn undefined_bars_are_marked_and_zero_bars_are_flat() {
    use affmetrics::plot::{Series, Target, Value, class_bars_to};
    let dir = out_dir();
    let groups = strings(&["zero", "undefined", "half"]);
    let blue = "#0072B2";
    let draw = |name: &str, middle: Value| {
        let path = dir.path.join(name);
        let series = [Series::new(
            "CNN",
            vec![Value::Number(0.0), middle, Value::Number(50.0)],
        )];
        let target = Target::file(&path).unwrap();
        class_bars_to(&groups, &series, "J (%)", &opts(800, 500), &target).unwrap();
        std::fs::read_to_string(&path).unwrap()
    };
    let undefined = draw("undefined.svg", Value::Undefined);
    let absent = draw("absent.svg", Value::Absent);
    // The 0 is a flat bar (a few pixels), the 50 a tall one; the legend
    // swatch is the third rectangle.
    let mut heights: Vec<f64> = rects(&absent, blue).iter().map(|r| r[3]).collect();
    heights.sort_by(f64::total_cmp);
    assert_eq!(heights.len(), 3, "{heights:?}");
    assert!(heights[0] > 0.0 && heights[0] <= 4.0, "{heights:?}");
    assert!(heights[2] > 100.0, "{heights:?}");
    // Undefined: hatching in the model's colour and an n/a label; absent:
    // neither.
    let hatch = format!("stroke=\"{blue}\"");
    assert!(undefined.contains(&hatch) && undefined.contains(">n/a</text>"));
    assert!(!absent.contains(&hatch) && !absent.contains(">n/a</text>"));
    // A curve marks its undefined point with n/a in the model's colour.
    let curve = dir.path.join("curve.svg");
    let series = [Series::new(
        "CNN",
        vec![Value::Number(0.0), Value::Undefined, Value::Number(50.0)],
    )];
    affmetrics::plot::sweep_curves_to(
        &groups,
        &series,
        "J (%)",
        &opts(800, 500),
        &Target::file(&curve).unwrap(),
    )
    .unwrap();
    let xml = std::fs::read_to_string(&curve).unwrap();
    assert_eq!(xml.matches(">n/a</text>").count(), 1);
    assert!(xml.contains(&format!("<path aria-hidden=\"true\" fill=\"{blue}\"")));
    // The old API draws None as absent, as it always did.
    let old = dir.path.join("old.svg");
    let series = vec![("CNN".to_string(), vec![Some(0.0), None, Some(50.0)])];
    class_bars(&groups, &series, "J (%)", &opts(800, 500), &old).unwrap();
    assert!(
        !std::fs::read_to_string(&old)
            .unwrap()
            .contains(">n/a</text>")
    );
}
