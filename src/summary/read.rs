//! Reading a JSON summary document back, with the checks that make it a
//! summary affmetrics could have written.

use super::Summary;

/// A JSON summary document read back: what `score`, `aggregate` and
/// `merge --json` write.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryDocument {
    /// The dataset-level results.
    pub summary: Summary,
    /// The test set's fingerprint (`input_sha256`), when the document has one.
    pub input_sha256: Option<String>,
}

/// Parses and checks a JSON summary document (`path` names it in errors):
/// the classes must be numbered `0..n` in order (at most
/// [`MAX_CLASSES`](crate::classes::MAX_CLASSES)), at most one of them the
/// background, every ratio a number in `[0, 1]` or `null`, and the boundary
/// measures, when present, in their domains (distances finite, at least 0).
///
/// ```
/// use affmetrics::parse_summary_json;
/// let e = parse_summary_json("x.json".as_ref(), "{\"hello\": 1}").unwrap_err();
/// assert!(e.to_string().contains("not an affmetrics summary"));
/// ```
pub fn parse_summary_json(
    path: &std::path::Path,
    text: &str,
) -> crate::error::Result<SummaryDocument> {
    use crate::error::Error;
    let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        Error::format(
            path,
            format!("not valid JSON (line {}, column {})", e.line(), e.column()),
        )
    })?;
    let input_sha256 = doc
        .get("input_sha256")
        .and_then(|v| v.as_str())
        .map(String::from);
    let summary: Summary = serde_json::from_value(doc).map_err(|e| {
        Error::format(
            path,
            format!("not an affmetrics summary (write one with `score --json`): {e}"),
        )
    })?;
    let bad = |why: String| Error::format(path, format!("not a consistent summary: {why}"));
    if summary.classes.len() > crate::classes::MAX_CLASSES {
        return Err(bad(format!("{} classes", summary.classes.len())));
    }
    if summary.classes.iter().filter(|c| c.background).count() > 1 {
        return Err(bad("more than one background class".into()));
    }
    let ratio_ok = |v: Option<f64>| v.is_none_or(|x| (0.0..=1.0).contains(&x));
    for (i, c) in summary.classes.iter().enumerate() {
        if c.id != i {
            return Err(bad(format!(
                "class number {i} has the id {} (ids run 0, 1, … in order)",
                c.id
            )));
        }
        if ![
            c.values.jaccard,
            c.values.precision,
            c.values.recall,
            c.values.dice,
            c.values.fwb,
        ]
        .into_iter()
        .all(ratio_ok)
        {
            return Err(bad(format!(
                "class {i} ({}) has a value outside [0, 1]",
                c.name
            )));
        }
        if let Some(b) = c.boundary {
            let counts_ok = b.boundary_intersection <= b.boundary_union;
            if !(counts_ok && boundary_ok([b.boundary_iou, b.bf], [b.hd95, b.assd])) {
                return Err(bad(format!(
                    "class {i} ({}) has a boundary value outside its domain (Boundary IoU and BF in [0, 1], \
                     HD95 and ASSD finite and at least 0, the band intersection at most the union)",
                    c.name
                )));
            }
        }
    }
    let m = &summary.mean;
    if ![
        m.values.jaccard,
        m.values.precision,
        m.values.recall,
        m.values.dice,
        m.values.fwb,
    ]
    .into_iter()
    .all(ratio_ok)
    {
        return Err(bad("a mean outside [0, 1]".into()));
    }
    if let Some(b) = m.boundary {
        if !boundary_ok([b.boundary_iou, b.bf], [b.hd95, b.assd]) {
            return Err(bad("a mean boundary value outside its domain".into()));
        }
    }
    Ok(SummaryDocument {
        summary,
        input_sha256,
    })
}

/// Whether boundary fractions lie in `[0, 1]` and distances are finite and
/// at least 0 (`None`: undefined, always fine).
fn boundary_ok(fractions: [Option<f64>; 2], distances: [Option<f64>; 2]) -> bool {
    fractions
        .into_iter()
        .all(|v| v.is_none_or(|x| (0.0..=1.0).contains(&x)))
        && distances
            .into_iter()
            .all(|v| v.is_none_or(|x| x.is_finite() && x >= 0.0))
}
