//! A [`Session`] as bytes and back: the library's saved state of the
//! accumulator (classes, settings, exact sums, the boundary sums included;
//! what `score --save-state` writes) plus what that state does not hold: the F-beta settings, the
//! per-image records, the given keys and the automatic counter. The Python
//! `Evaluator` pickles these bytes, so the layout stays as it is: states
//! written by earlier versions load.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use super::keys::auto_number;
use super::{
    Session, SessionError, SessionOptions, SessionRecord, fbeta_values, python_repr, quoted,
};
use crate::classes::ClassSet;
use crate::labels::{LabelConfig, LabelMap, LabelMapping, LabelOptions};
use crate::metrics::FbetaParams;
use crate::state::SavedState;
use crate::summary::Accumulator;

/// The serialised form (JSON, fields in this order).
#[derive(Serialize, Deserialize)]
struct Saved {
    format: String,
    version: u32,
    state: serde_json::Value,
    fbeta: FbetaParams,
    records: Option<Vec<SessionRecord>>,
    next_auto: u64,
    /// The keys given by the caller (sorted), kept also without records so
    /// that a repeat is refused either way.
    #[serde(default)]
    keys: Vec<String>,
    /// The label conventions, when the session applies any (absent
    /// otherwise, so that such states keep their bytes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    labels: Option<LabelConfig>,
}

const FORMAT: &str = "affmetrics-python-evaluator";
const VERSION: u32 = 1;

fn bad(reason: impl Into<String>) -> SessionError {
    SessionError::State(reason.into())
}

impl Session {
    /// The whole session as bytes (JSON): the library's saved state of the
    /// accumulator plus the per-image records, the given keys and the
    /// automatic counter. [`from_state_bytes`](Self::from_state_bytes)
    /// reads it back.
    pub fn to_state_bytes(&self) -> Result<Vec<u8>, SessionError> {
        let state = SavedState::new(
            self.classes.clone(),
            self.config(),
            Default::default(),
            None,
            usize::try_from(self.acc.images()).unwrap_or(usize::MAX),
            self.acc.clone(),
        );
        let write = |e: serde_json::Error| {
            SessionError::Library(crate::error::Error::Config(e.to_string()))
        };
        let mut keys: Vec<String> = self.keys.iter().cloned().collect();
        keys.sort();
        let saved = Saved {
            format: FORMAT.into(),
            version: VERSION,
            state: serde_json::to_value(&state).map_err(write)?,
            fbeta: self.fbeta,
            records: self.records.clone(),
            next_auto: self.next_auto,
            keys,
            labels: self.labels_config.clone(),
        };
        serde_json::to_vec(&saved).map_err(write)
    }

    /// A session from [`to_state_bytes`](Self::to_state_bytes) bytes,
    /// checked like a state file (classes, consistent counts) and more: the
    /// F-beta settings in their domain, no key twice, an automatic counter
    /// the pairs counted allow, and records (when kept) of the measures
    /// computed that add up to the counts exactly. Anything else is a
    /// [`SessionError::State`].
    pub fn from_state_bytes(data: &[u8]) -> Result<Session, SessionError> {
        let saved: Saved = serde_json::from_slice(data).map_err(|e| bad(e.to_string()))?;
        if saved.format != FORMAT || saved.version != VERSION {
            return Err(bad(format!(
                "format {} version {}",
                python_repr(&saved.format),
                saved.version
            )));
        }
        let text = serde_json::to_string(&saved.state).map_err(|e| bad(e.to_string()))?;
        let state = SavedState::parse("<evaluator state>".as_ref(), &text)
            .map_err(|e| bad(e.to_string()))?;
        saved.fbeta.check().map_err(|e| bad(e.to_string()))?;
        if state.shards.is_some() {
            return Err(bad("it is a shard of a folder run, not a session"));
        }
        let images = state.accumulator.images();
        let given: HashSet<String> = saved.keys.iter().cloned().collect();
        if given.len() != saved.keys.len() {
            return Err(bad("a key appears twice"));
        }
        // The automatic counter skips the numbers given keys spell, so it
        // may run ahead of the pairs counted without a key (never behind),
        // by at most one number per given key.
        let auto_images = images.checked_sub(saved.keys.len() as u64);
        if auto_images.is_none_or(|a| a > saved.next_auto) || saved.next_auto > images {
            return Err(bad(format!(
                "{} given keys and an automatic counter of {} for {images} images",
                saved.keys.len(),
                saved.next_auto
            )));
        }
        if let Some(records) = &saved.records {
            check_records(records, saved.next_auto, &given, &state)?;
        }
        let labels = match &saved.labels {
            Some(config) => mapping(config, &state.classes)?,
            None => LabelMapping::default(),
        };
        let mut session = Session::empty(SessionOptions {
            classes: state.classes,
            metrics: state.accumulator.metrics(),
            fbeta: saved.fbeta,
            keep_per_image: saved.records.is_some(),
            labels,
            labels_config: saved.labels,
            boundary: state.accumulator.boundary().map(|b| b.params),
        });
        session.keys = given;
        session.acc = state.accumulator;
        session.records = saved.records;
        session.next_auto = saved.next_auto;
        Ok(session)
    }
}

/// The transforms of saved label conventions, resolved against the classes
/// as when the session was made; a config they do not give back exactly
/// (a tampered state) is refused.
fn mapping(config: &LabelConfig, classes: &ClassSet) -> Result<LabelMapping, SessionError> {
    let map = match &config.label_map {
        Some(m) => {
            let pairs = m.pairs.iter().map(|&[from, to]| (from, to));
            let map = LabelMap::from_pairs(pairs, m.strict).map_err(|e| bad(e.to_string()))?;
            Some((m.file.clone(), map))
        }
        None => None,
    };
    let opts = LabelOptions {
        reduce_zero_label: config.reduce_zero_label,
        map_on: config.label_map.as_ref().map(|m| m.on).unwrap_or_default(),
        map,
    };
    match opts.resolve(classes) {
        Ok((mapping, Some(resolved))) if &resolved == config => Ok(mapping),
        Ok(_) => Err(bad("its label conventions are not ones a session records")),
        Err(e) => Err(bad(e.to_string())),
    }
}

/// The records must hold one value per class of the measures computed
/// (boundary F at most 1), keys that appear once (automatic ones handed out by the counter, given
/// ones those listed) and add up to the saved counts exactly.
fn check_records(
    records: &[SessionRecord],
    next_auto: u64,
    given: &HashSet<String>,
    state: &SavedState,
) -> Result<(), SessionError> {
    let total = &state.accumulator;
    let (metrics, n) = (total.metrics(), state.classes.len());
    let mut acc = Accumulator::new(n, metrics);
    if total.image_means().is_some() {
        acc = acc.with_image_means();
    }
    if let Some(b) = total.boundary() {
        acc = acc.with_boundary(b.params);
    }
    let mut keys = HashSet::new();
    let mut all_keys = HashSet::new();
    for r in records {
        let counts_ok = match &r.counts {
            Some(c) => metrics.jaccard && c.len() == n,
            None => !metrics.jaccard,
        };
        let fwb_ok = match &r.fwb {
            Some(f) => metrics.fwb && f.len() == n,
            None => !metrics.fwb,
        };
        let boundary_ok = match &r.boundary {
            Some(b) => total.boundary().is_some() && b.bf.iter().flatten().all(|f| *f <= 1.0),
            None => total.boundary().is_none(),
        };
        if !counts_ok || !fwb_ok || !boundary_ok {
            return Err(bad(format!(
                "the record of key {} does not hold one value per class of the measures computed",
                quoted(&r.key)
            )));
        }
        if !all_keys.insert(r.key.as_str()) {
            return Err(bad(format!("key {} appears twice", quoted(&r.key))));
        }
        if r.automatic && auto_number(&r.key).is_none_or(|i| i >= next_auto) {
            return Err(bad(format!(
                "key {} is marked automatic but is not one the counter handed out",
                quoted(&r.key)
            )));
        }
        if !r.automatic {
            keys.insert(r.key.clone());
        }
        let refused = |e| bad(format!("the record of key {}: {e}", quoted(&r.key)));
        acc.add_image(r.counts.as_deref(), fbeta_values(&r.fwb).as_deref())
            .map_err(refused)?;
        if let Some(b) = &r.boundary {
            acc.add_boundary(b).map_err(refused)?;
        }
    }
    if &keys != given {
        return Err(bad("the records' keys differ from the keys counted"));
    }
    // Exact sums may be held in other partials after merges, but their
    // values are exact: compare counts and values.
    let (a, s) = (acc.fbeta_means(), total.fbeta_means());
    let same_fwb = (0..n).all(|c| {
        a.images(c) == s.images(c) && a.mean(c).map(f64::to_bits) == s.mean(c).map(f64::to_bits)
    });
    let same_image_means = match (acc.image_means(), total.image_means()) {
        (Some(a), Some(s)) => (0..n).all(|c| {
            let bits = |v: Option<f64>| v.map(f64::to_bits);
            bits(a.jaccard(c)) == bits(s.jaccard(c))
                && bits(a.precision(c)) == bits(s.precision(c))
                && bits(a.recall(c)) == bits(s.recall(c))
                && bits(a.dice(c)) == bits(s.dice(c))
        }),
        _ => true,
    };
    if acc.images() != total.images()
        || acc.confusion() != total.confusion()
        || !same_fwb
        || !same_image_means
        || acc.boundary() != total.boundary()
    {
        return Err(bad(
            "the per-image records do not add up to the counts (a tampered state)",
        ));
    }
    Ok(())
}
