//! Rendering object-occupancy box statistics (`affmetrics occupancy`,
//! `rescale`): an aligned table in percent and a JSON document.

use serde_json::json;

use crate::occupancy::{BoxStats, Whiskers};

/// Named box statistics as an aligned table: `set n min q1 median q3 max
/// mean`, percent with two decimals.
pub fn occupancy_table(rows: &[(String, BoxStats)]) -> String {
    let width = rows.iter().map(|(s, _)| s.len()).max().unwrap_or(3).max(3);
    let mut s = format!(
        "{:<width$}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}\n",
        "set", "n", "min", "q1", "median", "q3", "max", "mean"
    );
    for (name, b) in rows {
        s.push_str(&format!(
            "{name:<width$}  {:>6}  {:>6.2}  {:>6.2}  {:>6.2}  {:>6.2}  {:>6.2}  {:>6.2}\n",
            b.n, b.min, b.q1, b.median, b.q3, b.max, b.mean
        ));
    }
    s
}

/// Named box statistics as a JSON document: `info` (an object) with `unit`
/// and `sets` added; each set has its whiskers by the `whiskers` rule.
pub fn occupancy_json(
    rows: &[(String, BoxStats)],
    whiskers: Whiskers,
    info: serde_json::Value,
) -> String {
    let sets: Vec<serde_json::Value> = rows
        .iter()
        .map(|(name, b)| {
            let (lw, uw) = b.whiskers(whiskers);
            json!({
                "set": name, "n": b.n, "min": b.min, "q1": b.q1,
                "median": b.median, "q3": b.q3, "max": b.max, "mean": b.mean,
                "whiskers": {"rule": whiskers, "low": lw, "high": uw},
            })
        })
        .collect();
    let mut doc = info;
    doc["unit"] = json!("percent of pixels");
    doc["sets"] = json!(sets);
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_occupancy_table() {
        use crate::occupancy::BoxStats;
        let b = BoxStats::from_values(&[1.0, 2.0, 3.0]).unwrap();
        let t = crate::report::occupancy_table(&[("x0.5".to_string(), b)]);
        assert!(t.starts_with("set") && t.contains("x0.5"));
    }
}
