//! The worst images: per class (and overall), the K images with the lowest
//! per-image Jaccard index (and weighted F-beta), streamed in one pass with
//! memory bounded by K per list.
//!
//! An image is a candidate for a class's IoU list when the class is
//! annotated or predicted in it (its IoU is defined), and for its F-beta
//! list when the class is annotated in it (F-beta is undefined otherwise).
//! The overall lists rank images by the mean of their defined per-class
//! values over the non-background classes. Ties are broken by key, so the
//! lists never depend on the order images arrive in.
//!
//! ```
//! use affmetrics::{ClassCounts, ClassSet, MetricSet, WorstImages};
//!
//! let classes = ClassSet::numbered(2).unwrap();
//! let metrics = MetricSet { jaccard: true, fwb: false };
//! let mut worst = WorstImages::new(&classes, metrics, 1);
//! let c = |tp, fp| vec![ClassCounts::default(), ClassCounts { tp, fp, fn_: 0, tn: 0 }];
//! worst.add("b", Some(&c(1, 1)), None);
//! worst.add("a", Some(&c(1, 1)), None); // the same IoU: "a" sorts first
//! worst.add("c", Some(&c(3, 0)), None);
//! let list = &worst.lists(affmetrics::Metric::Jaccard)[0];
//! assert_eq!((list.candidates, list.images[0].key.as_str()), (3, "a"));
//! ```

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use serde_json::{Value, json};

use crate::classes::ClassSet;
use crate::measure::Metric;
use crate::metrics::ClassCounts;
use crate::summary::MetricSet;

/// One image of a worst list.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstImage {
    /// The image key.
    pub key: String,
    /// Its per-image value (a fraction in `[0, 1]`).
    pub value: f64,
    /// Its confusion counts for the class (summed over the non-background
    /// classes for the overall list), when the Jaccard family was computed.
    pub counts: Option<ClassCounts>,
}

impl Eq for WorstImage {}

impl Ord for WorstImage {
    /// Lower value first, then key.
    fn cmp(&self, other: &Self) -> Ordering {
        self.value
            .total_cmp(&other.value)
            .then_with(|| self.key.cmp(&other.key))
    }
}

impl PartialOrd for WorstImage {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The worst images of one class (or overall) by one measure.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstList {
    /// The class id; `None` for the overall list.
    pub class: Option<usize>,
    /// The class name (`overall` for the overall list).
    pub name: String,
    /// The measure ranked ([`Metric::Jaccard`] or [`Metric::Fwb`]).
    pub metric: Metric,
    /// How many images had a defined value (the candidates).
    pub candidates: u64,
    /// At most K images, worst first (ties by key).
    pub images: Vec<WorstImage>,
}

/// A bounded selection of the K smallest entries (a max-heap of K).
#[derive(Debug, Clone, Default)]
struct Lowest {
    heap: BinaryHeap<WorstImage>,
    seen: u64,
}

impl Lowest {
    fn offer(&mut self, k: usize, candidate: impl FnOnce() -> WorstImage, value: f64) {
        self.seen += 1;
        if self.heap.len() == k {
            let Some(top) = self.heap.peek() else { return };
            // Cheap reject before the key is cloned.
            if value.total_cmp(&top.value) == Ordering::Greater {
                return;
            }
        }
        self.heap.push(candidate());
        if self.heap.len() > k {
            self.heap.pop();
        }
    }
}

/// Collects the worst-image lists over a stream of per-image values.
#[derive(Debug, Clone)]
pub struct WorstImages {
    k: usize,
    metrics: MetricSet,
    /// `(id, name)` of the ranked classes (every class but the background).
    classes: Vec<(usize, String)>,
    /// Per measure (J, F-beta): one selection per class, then the overall one.
    lists: [Vec<Lowest>; 2],
}

impl WorstImages {
    /// Lists of at most `k` images for every non-background class of
    /// `classes` and overall, for the measures of `metrics` (J and F-beta).
    pub fn new(classes: &ClassSet, metrics: MetricSet, k: usize) -> Self {
        let ranked: Vec<(usize, String)> = classes
            .foreground()
            .map(|c| (c, classes.name(c).to_string()))
            .collect();
        let n = ranked.len() + 1;
        Self {
            k,
            metrics,
            classes: ranked,
            lists: [vec![Lowest::default(); n], vec![Lowest::default(); n]],
        }
    }

    /// The K of the lists.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Adds one image's per-class counts and F-beta values (as in
    /// [`ImageScores`](crate::per_image::ImageScores)); ids beyond the class set are
    /// ignored.
    pub fn add(&mut self, key: &str, counts: Option<&[ClassCounts]>, fwb: Option<&[Option<f64>]>) {
        if self.k == 0 {
            return;
        }
        let k = self.k;
        let class_counts = |c: usize| counts.and_then(|v| v.get(c).copied());
        let overall_counts = counts.map(|v| {
            let mut sum = ClassCounts::default();
            for &(c, _) in &self.classes {
                if let Some(x) = v.get(c) {
                    sum.tp = sum.tp.saturating_add(x.tp);
                    sum.fp = sum.fp.saturating_add(x.fp);
                    sum.fn_ = sum.fn_.saturating_add(x.fn_);
                    sum.tn = sum.tn.saturating_add(x.tn);
                }
            }
            sum
        });
        let entry = |value: f64, counts: Option<ClassCounts>| {
            move || WorstImage {
                key: key.to_string(),
                value,
                counts,
            }
        };
        for (m, on) in [self.metrics.jaccard, self.metrics.fwb]
            .into_iter()
            .enumerate()
        {
            if !on {
                continue;
            }
            let value_of = |c: usize| -> Option<f64> {
                if m == 0 {
                    class_counts(c).and_then(|x| x.jaccard())
                } else {
                    fwb.and_then(|v| v.get(c).copied().flatten())
                }
            };
            let (mut sum, mut defined) = (0.0, 0usize);
            for (slot, &(c, _)) in self.classes.iter().enumerate() {
                if let Some(v) = value_of(c) {
                    self.lists[m][slot].offer(k, entry(v, class_counts(c)), v);
                    sum += v;
                    defined += 1;
                }
            }
            if defined > 0 {
                let mean = sum / defined as f64;
                let last = self.classes.len();
                self.lists[m][last].offer(k, entry(mean, overall_counts), mean);
            }
        }
    }

    /// The lists for `metric` ([`Metric::Jaccard`] or [`Metric::Fwb`]; empty
    /// for another measure or one not computed): one per non-background
    /// class in id order, then the overall list.
    pub fn lists(&self, metric: Metric) -> Vec<WorstList> {
        let m = match metric {
            Metric::Jaccard if self.metrics.jaccard => 0,
            Metric::Fwb if self.metrics.fwb => 1,
            _ => return Vec::new(),
        };
        let names = self
            .classes
            .iter()
            .map(|(c, name)| (Some(*c), name.clone()))
            .chain([(None, "overall".to_string())]);
        names
            .zip(&self.lists[m])
            .map(|((class, name), lowest)| WorstList {
                class,
                name,
                metric,
                candidates: lowest.seen,
                images: lowest.heap.clone().into_sorted_vec(),
            })
            .collect()
    }

    /// The measures ranked, among J and F-beta.
    pub fn metrics(&self) -> Vec<Metric> {
        [
            (self.metrics.jaccard, Metric::Jaccard),
            (self.metrics.fwb, Metric::Fwb),
        ]
        .into_iter()
        .filter_map(|(on, m)| on.then_some(m))
        .collect()
    }

    /// The `worst` field of the JSON summary: `{"k", "jaccard": [list…],
    /// "fwb": [list…]}` with each list `{"class", "id", "candidates",
    /// "images": [{"key", "value", "tp", "fp", "fn"}]}` (`id` null for the
    /// overall list; counts only when the Jaccard family was computed).
    pub fn to_json(&self) -> Value {
        let mut doc = serde_json::Map::new();
        doc.insert("k".into(), json!(self.k));
        for metric in self.metrics() {
            let lists: Vec<Value> = self
                .lists(metric)
                .iter()
                .map(|l| {
                    let images: Vec<Value> = l
                        .images
                        .iter()
                        .map(|im| {
                            let mut v = json!({"key": im.key, "value": im.value});
                            if let (Some(c), Value::Object(map)) = (im.counts, &mut v) {
                                map.insert("tp".into(), json!(c.tp));
                                map.insert("fp".into(), json!(c.fp));
                                map.insert("fn".into(), json!(c.fn_));
                            }
                            v
                        })
                        .collect();
                    json!({"class": l.name, "id": l.class, "candidates": l.candidates,
                           "images": images})
                })
                .collect();
            let name = if metric == Metric::Jaccard {
                "jaccard"
            } else {
                "fwb"
            };
            doc.insert(name.into(), Value::Array(lists));
        }
        Value::Object(doc)
    }

    /// The lists as text for the terminal, one block per measure: per class,
    /// the candidates, then one line per image (value in percent, counts).
    pub fn render_text(&self) -> String {
        let mut out = String::new();
        for metric in self.metrics() {
            let (label, among) = if metric == Metric::Jaccard {
                ("J (%)", "annotated or predicted")
            } else {
                ("F-beta (%)", "annotated")
            };
            out.push_str(&format!(
                "\nworst {} image(s) by per-image {label}, among the images where the class is {among}:\n",
                self.k
            ));
            for list in self.lists(metric) {
                out.push_str(&format!("  {} ({} images)\n", list.name, list.candidates));
                if list.images.is_empty() {
                    out.push_str("    none\n");
                }
                let keys: Vec<String> = list.images.iter().map(|i| shown_key(&i.key)).collect();
                let width = keys.iter().map(String::len).max().unwrap_or(0);
                for (im, key) in list.images.iter().zip(&keys) {
                    let counts = im
                        .counts
                        .map(|c| format!("  tp {} fp {} fn {}", c.tp, c.fp, c.fn_))
                        .unwrap_or_default();
                    out.push_str(&format!(
                        "    {:<width$}  {:>6.2}{counts}\n",
                        key,
                        100.0 * im.value
                    ));
                }
            }
        }
        out
    }
}

/// An image key as the text lists show it: control characters (a line
/// break or a tab in a file name) escaped, so each image stays on its line.
fn shown_key(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}
