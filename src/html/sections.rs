//! The sections of the report, each a piece of HTML.

use std::fmt::Write;
use std::path::Path;

use super::{ReportData, data_uri, escape};
use crate::measure::Metric;
use crate::occupancy::BoxStats;
use crate::plot::{
    BoxSeries, PlotError, PlotOptions, Series, Target, Value, class_bars_to, occupancy_boxes_to,
};
use crate::report::percent;
use crate::summary::BoundaryIntervals;

/// Draws a figure with one of the [`crate::plot`] functions in memory
/// (an `.svg` target) and returns the SVG text.
pub fn figure_svg(
    draw: impl FnOnce(&Target) -> Result<(), PlotError>,
) -> Result<String, PlotError> {
    let path = Path::new("figure.svg");
    let target = Target::file(path)?.in_memory();
    draw(&target)?;
    let bytes = target.into_bytes().unwrap_or_default();
    String::from_utf8(bytes).map_err(|e| PlotError::Write {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })
}

/// The measures of the summary, in table order, with their headers.
fn measures(data: &ReportData<'_>) -> Vec<(Metric, &'static str, &'static str)> {
    let m = data.summary.metrics;
    let mut out = Vec::new();
    if m.jaccard {
        out.extend([
            (Metric::Jaccard, "J", "jaccard"),
            (Metric::Precision, "P", "precision"),
            (Metric::Recall, "R", "recall"),
            (Metric::Dice, "Dice", "dice"),
        ]);
    }
    if m.fwb {
        out.push((Metric::Fwb, "F-beta", "fwb"));
    }
    out
}

fn cell(value: Option<f64>, interval: Option<[f64; 2]>) -> String {
    let ci = interval.map_or(String::new(), |[lo, hi]| {
        format!(
            " <span class=\"ci\">[{}, {}]</span>",
            percent(Some(lo)),
            percent(Some(hi))
        )
    });
    format!("<td>{}{ci}</td>", percent(value))
}

pub(super) fn provenance(data: &ReportData<'_>) -> String {
    let doc = data.document;
    let text = |k: &str| doc.get(k).map_or("n/a".to_string(), |v| v.to_string());
    let mut s = String::from("<section id=\"provenance\">\n<h2>Provenance</h2>\n<dl>\n");
    let bootstrap = doc.get("bootstrap").map_or("none".to_string(), |b| {
        format!(
            "{} resamples, level {}, seed {}",
            b["resamples"], b["level"], b["seed"]
        )
    });
    for (label, v) in [
        ("affmetrics version", text("affmetrics_version")),
        ("images", text("images")),
        ("input SHA-256", text("input_sha256")),
        ("bootstrap", bootstrap),
    ] {
        let _ = writeln!(
            s,
            "<dt>{label}</dt><dd>{}</dd>",
            escape(v.trim_matches('"'))
        );
    }
    let config = doc
        .get("config")
        .and_then(|c| serde_json::to_string_pretty(c).ok())
        .unwrap_or_default();
    let _ = write!(
        s,
        "</dl>\n<details><summary>Options of the run</summary>\n<pre>{}</pre></details>\n</section>\n",
        escape(&config)
    );
    s
}

/// The boundary measures' cells of a class or of the mean: BIoU and BF in
/// percent, HD95 and ASSD as distances, each with its bootstrap interval
/// when there is one.
fn boundary_cells(values: [Option<f64>; 4], intervals: BoundaryIntervals) -> String {
    let [biou, bf, hd95, assd] = values;
    let d = |v: Option<f64>, iv: Option<[f64; 2]>| {
        let ci = iv.map_or(String::new(), |[lo, hi]| {
            format!(" <span class=\"ci\">[{lo:.2}, {hi:.2}]</span>")
        });
        let v = v.map_or_else(|| "n/a".to_string(), |x| format!("{x:.2}"));
        format!("<td>{v}{ci}</td>")
    };
    [
        cell(biou, intervals.boundary_iou_ci),
        cell(bf, intervals.bf_ci),
        d(hd95, intervals.hd95_ci),
        d(assd, intervals.assd_ci),
    ]
    .concat()
}

pub(super) fn summary_table(data: &ReportData<'_>) -> String {
    let cols = measures(data);
    let boundary = data.summary.mean.boundary.is_some();
    let distances = if boundary {
        " HD95 and ASSD: means over images of distances in pixels (or --spacing units)."
    } else {
        ""
    };
    let mut s = format!(
        "<section id=\"summary\">\n<h2>Summary</h2>\n<table class=\"summary\">\n\
         <caption>Dataset-level values in percent (counts summed over the images, then divided); \
         n/a where undefined; bracketed: bootstrap confidence interval.{distances}</caption>\n\
         <thead><tr><th scope=\"col\">class</th>",
    );
    for (_, head, _) in &cols {
        let _ = write!(s, "<th scope=\"col\">{head}</th>");
    }
    if boundary {
        for head in ["BIoU", "BF", "HD95", "ASSD"] {
            let _ = write!(s, "<th scope=\"col\">{head}</th>");
        }
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for c in data.summary.classes.iter().filter(|c| !c.background) {
        let _ = write!(s, "<tr><th scope=\"row\">{}</th>", escape(&c.name));
        for (m, _, _) in &cols {
            s.push_str(&cell(c.value(*m), c.interval(*m)));
        }
        if boundary {
            let b = c.boundary;
            s.push_str(&boundary_cells(
                [
                    b.and_then(|b| b.boundary_iou),
                    b.and_then(|b| b.bf),
                    b.and_then(|b| b.hd95),
                    b.and_then(|b| b.assd),
                ],
                b.map(|b| b.intervals).unwrap_or_default(),
            ));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("<tr class=\"mean\"><th scope=\"row\">mean</th>");
    for (m, _, _) in &cols {
        s.push_str(&cell(
            data.summary.mean.value(*m),
            data.summary.mean.interval(*m),
        ));
    }
    if let Some(b) = data.summary.mean.boundary {
        s.push_str(&boundary_cells(
            [b.boundary_iou, b.bf, b.hd95, b.assd],
            b.intervals,
        ));
    }
    s.push_str("</tr>\n</tbody>\n</table>\n</section>\n");
    s
}

/// An SVG figure as an `<img>` in a `<figure>`, or a note when there is
/// nothing to draw.
fn figure(svg: Result<String, PlotError>, alt: &str, caption: &str) -> Result<String, PlotError> {
    match svg {
        Ok(svg) => Ok(format!(
            "<figure><img class=\"figure\" src=\"{}\" alt=\"{}\">\n<figcaption>{}</figcaption></figure>\n",
            data_uri("image/svg+xml", svg.as_bytes()),
            escape(alt),
            escape(caption)
        )),
        Err(PlotError::Empty { what, .. }) => Ok(format!(
            "<p class=\"note\">{}: nothing to draw ({}).</p>\n",
            escape(caption),
            escape(&what)
        )),
        Err(e) => Err(e),
    }
}

pub(super) fn figures(data: &ReportData<'_>) -> Result<String, PlotError> {
    let classes: Vec<_> = data
        .summary
        .classes
        .iter()
        .filter(|c| !c.background)
        .collect();
    let mut groups: Vec<String> = classes.iter().map(|c| c.name.clone()).collect();
    groups.push("mean".into());
    // The path `plot classes` takes: an undefined value is a hatched n/a
    // stub (never empty space, which reads as a 0), and the bootstrap
    // intervals, when the run has them, are error bars.
    let percent = |v: Option<f64>| v.map_or(Value::Undefined, |v| Value::Number(100.0 * v));
    let percent_iv = |iv: Option<[f64; 2]>| iv.map(|[a, b]| [100.0 * a, 100.0 * b]);
    let mut series = Vec::new();
    for (m, label, _) in measures(data) {
        if matches!(m, Metric::Jaccard | Metric::Fwb) {
            let mut values: Vec<Value> = classes.iter().map(|c| percent(c.value(m))).collect();
            values.push(percent(data.summary.mean.value(m)));
            let mut ivs: Vec<Option<[f64; 2]>> =
                classes.iter().map(|c| percent_iv(c.interval(m))).collect();
            ivs.push(percent_iv(data.summary.mean.interval(m)));
            let s = Series::new(label, values);
            series.push(if ivs.iter().any(Option::is_some) {
                s.with_intervals(ivs)
            } else {
                s
            });
        }
    }
    let opts = PlotOptions {
        width: 900,
        height: 420,
        ..PlotOptions::default()
    };
    let svg = figure_svg(|t| class_bars_to(&groups, &series, "value (%)", &opts, t));
    let bars = figure(
        svg,
        "Bar chart of the Jaccard index and F-beta per class and their mean, in percent",
        "Per-class values (%)",
    )?;
    Ok(format!(
        "<section id=\"figures\">\n<h2>Per-class values</h2>\n{bars}</section>\n"
    ))
}

/// The most classes whose confusion matrix the page draws (beyond, the
/// cells are too small to read at any width that fits a page).
const MAX_HEATMAP_CLASSES: usize = 30;

pub(super) fn counts(data: &ReportData<'_>) -> Result<String, PlotError> {
    let mut s = String::from(
        "<section id=\"counts\">\n<h2>Per-class counts</h2>\n<table>\n\
         <caption>Pixels summed over the images (ignored pixels count nowhere).</caption>\n\
         <thead><tr><th scope=\"col\">class</th><th scope=\"col\">TP</th><th scope=\"col\">FP</th>\
         <th scope=\"col\">FN</th><th scope=\"col\">TN</th></tr></thead>\n<tbody>\n",
    );
    let n = |v: Option<u64>| v.map_or("n/a".to_string(), |v| v.to_string());
    for c in &data.summary.classes {
        let _ = writeln!(
            s,
            "<tr><th scope=\"row\">{}</th><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&c.name),
            n(c.tp),
            n(c.fp),
            n(c.fn_),
            n(c.tn)
        );
    }
    s.push_str("</tbody>\n</table>\n<div id=\"confusion-matrix\">\n");
    match data.confusion {
        Some(m) if m.classes() > MAX_HEATMAP_CLASSES => {
            let _ = writeln!(
                s,
                "<p class=\"note\">The confusion matrix of {} classes is too large for this page: \
                 write it with <code>affmetrics score … --confusion cm.csv</code> and draw it with \
                 <code>affmetrics plot confusion cm.csv -o cm.png --width 4000 --height 4000</code>.</p>",
                m.classes()
            );
        }
        Some(m) => {
            let table = crate::plot::ConfusionTable::from_matrix(m, data.classes);
            let n = table.columns.len();
            let opts = PlotOptions {
                width: (160 + 46 * n as u32).clamp(520, 1400),
                height: (140 + 40 * table.rows.len() as u32).clamp(420, 1400),
                ..PlotOptions::default()
            };
            let svg = figure_svg(|t| crate::plot::confusion_heatmap(&table, &opts, t));
            s.push_str(&figure(
                svg,
                "Heat map of the confusion matrix: rows are annotated classes, columns predicted classes, each cell's pixel count shaded by its share of the row",
                "Confusion matrix (pixels; rows: annotation, columns: prediction)",
            )?);
        }
        None => s.push_str(
            "<p class=\"note\">No confusion matrix: a report read back from files has only the per-class counts.</p>\n",
        ),
    }
    s.push_str("</div>\n</section>\n");
    Ok(s)
}

pub(super) fn occupancy(data: &ReportData<'_>) -> Result<String, PlotError> {
    let Some(occ) = data.occupancies else {
        return Ok(String::new());
    };
    let finite: Vec<f64> = occ.iter().copied().filter(|v| v.is_finite()).collect();
    let mut s = String::from("<section id=\"occupancy\">\n<h2>By annotation occupancy</h2>\n");
    if let Some(b) = BoxStats::from_values(&finite) {
        let series = [BoxSeries::new(
            "test set", b.min, b.q1, b.median, b.q3, b.max,
        )];
        let opts = PlotOptions {
            width: 800,
            height: 220,
            ..PlotOptions::default()
        };
        let svg = figure_svg(|t| occupancy_boxes_to(&series, "Object occupancy (%)", &opts, t));
        s.push_str(&figure(
            svg,
            &format!(
                "Box plot of the object occupancy of the annotations: median {:.2} %, quartiles {:.2} and {:.2} %",
                b.median, b.q1, b.q3
            ),
            "Object occupancy of the annotations (% of the image; whiskers at min and max)",
        )?);
    }
    if let Some(bins) = data.bins {
        let cols: Vec<_> = measures(data)
            .into_iter()
            .filter(|(m, _, _)| matches!(m, Metric::Jaccard | Metric::Fwb))
            .collect();
        s.push_str(
            "<table>\n<caption>Mean over the classes per bin of occupancy (%).</caption>\n\
             <thead><tr><th scope=\"col\">occupancy (%)</th><th scope=\"col\">images</th>",
        );
        for (_, head, _) in &cols {
            let _ = write!(s, "<th scope=\"col\">mean {head}</th>");
        }
        s.push_str("</tr></thead>\n<tbody>\n");
        for b in &bins.bins {
            let close = if b.upper_inclusive { "]" } else { ")" };
            let _ = write!(
                s,
                "<tr><th scope=\"row\">[{}, {}{close}</th><td>{}</td>",
                b.lo, b.hi, b.images
            );
            for (m, _, _) in &cols {
                s.push_str(&cell(b.summary.mean.value(*m), None));
            }
            s.push_str("</tr>\n");
        }
        s.push_str("</tbody>\n</table>\n");
    }
    s.push_str("</section>\n");
    Ok(s)
}

/// The measure the worst lists rank by: J, or F-beta when J was not computed.
pub(super) fn worst_metric(data: &ReportData<'_>) -> (Metric, &'static str) {
    if data.summary.metrics.jaccard {
        (Metric::Jaccard, "J")
    } else {
        (Metric::Fwb, "F-beta")
    }
}

pub(super) fn worst(data: &ReportData<'_>) -> String {
    let (metric, short) = worst_metric(data);
    let mut s = format!(
        "<section id=\"worst\">\n<h2>Worst images</h2>\n<p class=\"note\">Per class, the {} \
         images with the lowest {short} among those where the class is {} \
         (ties by key). Each overlay shows its list's class only (the overall list: every \
         class) over the dimmed image: blue TP, vermillion FP, yellow FN, purple annotated \
         as one class and predicted as another, light grey ignored. Select a thumbnail to \
         enlarge it.</p>\n",
        data.worst.k(),
        if metric == Metric::Jaccard {
            "annotated or predicted"
        } else {
            "annotated"
        }
    );
    let ids: std::collections::BTreeMap<&(Option<usize>, String), usize> = data
        .overlays
        .keys()
        .enumerate()
        .map(|(i, k)| (k, i))
        .collect();
    for list in data.worst.lists(metric) {
        let _ = writeln!(
            s,
            "<h3>{} <span class=\"note\">({} images)</span></h3>",
            escape(&list.name),
            list.candidates
        );
        if list.images.is_empty() {
            s.push_str("<p class=\"note\">No image holds this class.</p>\n");
            continue;
        }
        s.push_str("<ol class=\"thumbs\">\n");
        for im in &list.images {
            let counts = im
                .counts
                .map(|c| format!(" · TP {} FP {} FN {}", c.tp, c.fp, c.fn_))
                .unwrap_or_default();
            let label = format!("{}: {short} {}{counts}", im.key, percent(Some(im.value)));
            s.push_str("<li>");
            let at = (list.class, im.key.clone());
            if let (Some(ov), Some(id)) = (data.overlays.get(&at), ids.get(&at)) {
                let _ = write!(
                    s,
                    "<a href=\"#ov-{id}\"><img class=\"thumb\" src=\"{}\" alt=\"Overlay of {} for {}\"></a><br>",
                    data_uri("image/png", &ov.thumbnail),
                    escape(&im.key),
                    escape(&list.name)
                );
            }
            let _ = writeln!(s, "{}</li>", escape(&label));
        }
        s.push_str("</ol>\n");
    }
    for (at, ov) in data.overlays {
        let id = ids[at];
        let (class, key) = at;
        let of = class.map_or("every class".to_string(), |c| {
            data.classes.name(c).to_string()
        });
        let _ = writeln!(
            s,
            "<div class=\"lightbox\" id=\"ov-{id}\"><a href=\"#worst\">Close (back to the lists)</a>\
             <img src=\"{}\" alt=\"Overlay of {} ({}) at full size\"></div>",
            data_uri("image/png", &ov.full),
            escape(key),
            escape(&of)
        );
    }
    s.push_str("</section>\n");
    s
}

pub(super) fn per_image(data: &ReportData<'_>) -> String {
    let classes: Vec<(usize, &str)> = data
        .classes
        .foreground()
        .map(|c| (c, data.classes.name(c)))
        .collect();
    let m = data.summary.metrics;
    let mut s = format!(
        "<section id=\"images\">\n<h2>Per-image values</h2>\n\
         <p><label for=\"filter\">Filter by image key: </label><input id=\"filter\" type=\"search\"> \
         <span class=\"note\"><span id=\"shown\">{}</span> shown. Select a column header to sort \
         (again to reverse).</span></p>\n<div class=\"scroll\">\n<table id=\"per-image\">\n\
         <caption>Per-image values in percent; n/a where undefined.</caption>\n<thead><tr>",
        data.images.len()
    );
    let head = |s: &mut String, col: &str, label: &str| {
        let _ = write!(
            s,
            "<th scope=\"col\" data-col=\"{}\" aria-sort=\"none\"><button type=\"button\">{}</button></th>",
            escape(col),
            escape(label)
        );
    };
    head(&mut s, "key", "image");
    if data.occupancies.is_some() {
        head(&mut s, "occupancy", "occupancy");
    }
    if m.jaccard {
        head(&mut s, "jaccard", "mean J");
        for (_, name) in &classes {
            head(&mut s, &format!("jaccard-{name}"), &format!("J {name}"));
        }
    }
    if m.fwb {
        head(&mut s, "fwb", "mean F-beta");
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    let value = |v: Option<f64>, scale: f64| match v {
        Some(v) => format!("<td data-v=\"{v}\">{:.2}</td>", scale * v),
        None => "<td data-v=\"\">n/a</td>".to_string(),
    };
    let mean = |vals: Vec<Option<f64>>| {
        let d: Vec<f64> = vals.into_iter().flatten().collect();
        (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
    };
    for (i, im) in data.images.iter().enumerate() {
        let _ = write!(s, "<tr><td>{}</td>", escape(&im.key));
        if let Some(occ) = data.occupancies {
            s.push_str(&value(occ.get(i).copied().filter(|v| v.is_finite()), 1.0));
        }
        if m.jaccard {
            let ious: Vec<Option<f64>> = classes
                .iter()
                .map(|(c, _)| im.counts.as_ref().and_then(|v| v.get(*c)?.jaccard()))
                .collect();
            s.push_str(&value(mean(ious.clone()), 100.0));
            for v in ious {
                s.push_str(&value(v, 100.0));
            }
        }
        if m.fwb {
            let f = classes
                .iter()
                .map(|(c, _)| im.fwb.as_ref().and_then(|v| v.get(*c).copied().flatten()))
                .collect();
            s.push_str(&value(mean(f), 100.0));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody>\n</table>\n</div>\n</section>\n");
    s
}
