//! The self-contained HTML report (feature `plot`): one file, no network,
//! no external script, style sheet or font; figures and overlays embedded
//! as `data:` URIs; a few KB of plain JavaScript sorts and filters the
//! per-image table (`#sort=jaccard`, `#sort=-jaccard`, `#filter=knife` in
//! the address do so on load).

mod sections;

use std::collections::BTreeMap;

use base64::Engine;

use crate::classes::ClassSet;
use crate::per_image::ImageScores;
use crate::stats::OccupancyBins;
use crate::summary::Summary;
use crate::worst::WorstImages;

pub use sections::figure_svg;

/// An image's overlay: a thumbnail and the picture shown when it is
/// clicked, both PNG.
#[derive(Debug, Clone)]
pub struct OverlayImages {
    /// The small PNG shown in the worst-image lists.
    pub thumbnail: Vec<u8>,
    /// The larger PNG shown when the thumbnail is clicked.
    pub full: Vec<u8>,
}

/// Everything the report shows.
#[derive(Debug, Clone)]
pub struct ReportData<'a> {
    /// The dataset-level values (with intervals when bootstrapped).
    pub summary: &'a Summary,
    /// The JSON summary document (`summary_json`): the provenance (version,
    /// config, `input_sha256`, bootstrap settings) comes from it.
    pub document: &'a serde_json::Value,
    /// The classes.
    pub classes: &'a ClassSet,
    /// Per-image values, in key order.
    pub images: &'a [ImageScores],
    /// Per-image annotation occupancy in percent, parallel to `images`.
    pub occupancies: Option<&'a [f64]>,
    /// The measures per occupancy bin.
    pub bins: Option<&'a OccupancyBins>,
    /// The worst-image lists.
    pub worst: &'a WorstImages,
    /// Overlays of the worst lists' images that were drawn, by (list's
    /// class, image key): a class's list shows that class's TP, FP and FN
    /// only; the overall list (class `None`) every class's.
    pub overlays: &'a BTreeMap<(Option<usize>, String), OverlayImages>,
    /// The run's confusion matrix, drawn as a heat map when given.
    pub confusion: Option<&'a crate::metrics::ConfusionMatrix>,
}

/// The page, as one HTML document.
///
/// # Errors
/// A figure that cannot be drawn (the message names it).
pub fn report_html(data: &ReportData<'_>) -> Result<String, crate::plot::PlotError> {
    let mut body = String::new();
    body.push_str(&sections::provenance(data));
    body.push_str(&sections::summary_table(data));
    body.push_str(&sections::figures(data)?);
    body.push_str(&sections::counts(data)?);
    body.push_str(&sections::occupancy(data)?);
    body.push_str(&sections::worst(data));
    body.push_str(&sections::per_image(data));
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n\
         <title>affmetrics report</title>\n<style>\n{}</style>\n</head>\n<body>\n\
         <header><h1>affmetrics report</h1>\n<p class=\"note\">{} images; made by affmetrics {}.</p></header>\n\
         <main>\n{body}</main>\n<script>\n{}</script>\n</body>\n</html>\n",
        include_str!("page.css"),
        data.summary.images,
        escape(
            data.document
                .get("affmetrics_version")
                .and_then(|v| v.as_str())
                .unwrap_or(env!("CARGO_PKG_VERSION"))
        ),
        include_str!("page.js"),
    ))
}

/// Text made safe inside HTML elements and quoted attributes.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A `data:` URI of `bytes`.
pub(crate) fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn markup_in_keys_is_escaped() {
        assert_eq!(
            super::escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }
}
