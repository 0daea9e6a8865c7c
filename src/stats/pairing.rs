//! Pairing the per-image records of two runs on the same test set by key.

use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::per_image::ImageScores;

/// Pairs the images of two runs by key, in ascending key order. Every key
/// must appear exactly once in each run; otherwise the error names the keys
/// found in only one of them (up to five of each).
pub fn pair_by_key<'a>(
    a: &'a [ImageScores],
    b: &'a [ImageScores],
) -> Result<Vec<(&'a ImageScores, &'a ImageScores)>> {
    let index = |run: &'a [ImageScores], name: &str| -> Result<HashMap<&'a str, &'a ImageScores>> {
        let mut m = HashMap::with_capacity(run.len());
        for im in run {
            if m.insert(im.key.as_str(), im).is_some() {
                return Err(Error::Pairing(format!(
                    "image {:?} appears twice in run {name}",
                    im.key
                )));
            }
        }
        Ok(m)
    };
    let (ia, ib) = (index(a, "A")?, index(b, "B")?);
    fn only<'k, V>(x: &HashMap<&'k str, V>, y: &HashMap<&'k str, V>) -> Vec<&'k str> {
        let mut k: Vec<&str> = x.keys().filter(|k| !y.contains_key(*k)).copied().collect();
        k.sort_unstable();
        k
    }
    let (only_a, only_b) = (only(&ia, &ib), only(&ib, &ia));
    if !only_a.is_empty() || !only_b.is_empty() {
        let list = |k: &[&str]| {
            let mut s: Vec<String> = k.iter().take(5).map(|k| format!("{k:?}")).collect();
            if k.len() > 5 {
                s.push(format!("and {} more", k.len() - 5));
            }
            if s.is_empty() {
                "none".into()
            } else {
                s.join(", ")
            }
        };
        let mut msg = format!(
            "the runs do not hold the same images ({} in A, {} in B): only in A: {}; only in B: {}",
            a.len(),
            b.len(),
            list(&only_a),
            list(&only_b)
        );
        if only_a.len() == a.len() && only_b.len() == b.len() {
            msg.push_str(" (no key in common: legacy files name images by file name with extension, affmetrics files by relative path without one)");
        }
        return Err(Error::Pairing(msg));
    }
    let mut pairs: Vec<_> = ia.into_iter().map(|(k, x)| (x, ib[k])).collect();
    pairs.sort_by(|x, y| x.0.key.cmp(&y.0.key));
    Ok(pairs)
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_pair_by_key() {
        use crate::per_image::ImageScores;
        let im = |k: &str| ImageScores {
            key: k.into(),
            counts: None,
            fwb: None,
            boundary: None,
        };
        let (a, b) = ([im("y"), im("x")], [im("x"), im("y")]);
        let pairs = super::pair_by_key(&a, &b).unwrap();
        assert_eq!(pairs[0].0.key, "x");
        let e = super::pair_by_key(&a, &[im("x"), im("z")]).unwrap_err();
        assert!(e.to_string().contains("only in A: \"y\"; only in B: \"z\""));
    }
}
