//! Checks shared by the fuzz targets in `fuzz/` (cargo-fuzz) and the
//! fixed-seed mutation test that CI runs on the stable toolchain
//! (`tests/cli/fault_matrix/mutation.rs`). Each takes arbitrary bytes and
//! panics only when a reader misbehaves: a panic inside the reader, a
//! reused buffer giving another answer than a fresh one, or an accepted
//! input whose later stages panic.
//!
//! Not part of the supported API.

use std::path::Path;

/// The host part of our temporary names (the interrupt tests look for it).
pub use crate::io::host_tag;

use crate::classes::ClassSet;
use crate::io::{Mask, MaskReader};

/// The pixel limit of the fuzzed readers: big enough for any interesting
/// header, small enough that a lying one costs nothing.
const FUZZ_MAX_PIXELS: u64 = 1 << 20;

/// Rewrites the CRC of every PNG chunk whose length fits the data, so that
/// mutated chunk contents reach the decoder instead of failing the checksum.
pub fn fix_png_crcs(data: &mut [u8]) {
    let mut at = 8;
    while at + 12 <= data.len() {
        let len = u32::from_be_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]]) as usize;
        let Some(end) = (at + 8).checked_add(len).filter(|&e| e + 4 <= data.len()) else {
            return;
        };
        let crc = crc32(&data[at + 4..end]);
        data[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        at = end + 4;
    }
}

/// CRC-32 with the PNG polynomial (bit by bit: for fuzzing only).
fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Mask reader (`name` decides PNG or NPY by its extension): a decode into a
/// reader and a mask that both hold garbage must equal a fresh decode. PNG
/// inputs get their chunk CRCs fixed first (see [`fix_png_crcs`]).
pub fn check_mask_reader(name: &str, data: &[u8]) {
    let path = Path::new(name);
    let mut fixed;
    let data = if name.ends_with(".png") {
        fixed = data.to_vec();
        fix_png_crcs(&mut fixed);
        &fixed[..]
    } else {
        data
    };
    let fresh = MaskReader::with_max_pixels(FUZZ_MAX_PIXELS).decode_with_format(path, data);
    let mut reader = MaskReader::with_max_pixels(FUZZ_MAX_PIXELS);
    reader.poison_scratch(1 << 16);
    let mut out = Mask::from_elem((7, 9), 0xBEEF);
    let reused = reader.decode_into(path, data, &mut out);
    match (&fresh, &reused) {
        (Ok((mask, _)), Ok(())) => assert_eq!(mask, &out, "reused buffer decodes differently"),
        (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
        _ => panic!(
            "fresh and reused decodes disagree: {:?} vs {:?}",
            fresh.as_ref().map(|_| ()),
            reused
        ),
    }
    if let Ok((mask, _)) = fresh {
        assert!(
            mask.nrows() > 0 && mask.ncols() > 0,
            "an empty mask was accepted"
        );
        assert!(mask.len() as u64 <= FUZZ_MAX_PIXELS);
    }
}

/// Per-image CSV reader: an accepted table accumulates and finishes.
pub fn check_per_image_csv(data: &[u8]) {
    let path = Path::new("fuzz.csv");
    let Ok(table) = crate::per_image::parse_per_image_csv(path, data) else {
        return;
    };
    let classes = match &table.class_names {
        Some(names) => ClassSet::named(names.clone()),
        None => ClassSet::numbered(table.classes),
    };
    let Ok(classes) = classes else { return };
    // A parsed table is valid, so it accumulates.
    let acc = table.accumulate().expect("a parsed table accumulates");
    let _ = acc.finish(&classes);
}

/// State reader: an accepted state finishes, merges alone when its settings
/// are a score run's (else the merge refuses it naming its config), and is
/// refused when merged with itself (its images would count twice).
pub fn check_state(data: &[u8]) {
    let path = Path::new("fuzz.json");
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(state) = crate::state::SavedState::parse(path, text) else {
        return;
    };
    let _ = state.accumulator.finish(&state.classes);
    let one = vec![(path.to_path_buf(), state.clone())];
    let merged = crate::state::merge_states(&one, true);
    // A state merges alone exactly when its settings are a score run's
    // (a state of another kind, or with settings this version does not
    // know, is refused by name).
    match crate::state::typed_config(path, &state.config) {
        Ok(_) => assert!(merged.is_ok(), "a valid state does not merge alone"),
        Err(_) => {
            let e = merged.expect_err("a state with unreadable settings merged");
            assert!(e.to_string().contains("config"), "{e}");
            return;
        }
    }
    let twice = vec![
        (path.to_path_buf(), state.clone()),
        (Path::new("other.json").to_path_buf(), state),
    ];
    assert!(
        crate::state::merge_states(&twice, true).is_err(),
        "a state merged with itself was accepted"
    );
}

/// JSON readers (summaries, compare tables): an accepted summary renders in
/// every format; an accepted compare table has every cell its shape says.
pub fn check_summary_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(table) = crate::compare::parse_compare_json(Path::new("fuzz.json"), text) {
        let m = table.metrics.len();
        for row in table.groups.iter().flat_map(|g| &g.rows) {
            for c in 0..table.classes.len() {
                for k in 0..m {
                    let _ = row.cells[c * m + k].value;
                }
            }
            assert!(row.cells.last().is_some());
        }
    }
    let Ok(doc) = crate::summary::parse_summary_json(Path::new("fuzz.json"), text) else {
        return;
    };
    let info = crate::report::RunInfo {
        config: serde_json::Value::Null,
        extra: Default::default(),
    };
    for format in [
        crate::report::Format::Table,
        crate::report::Format::Markdown,
        crate::report::Format::Csv,
        crate::report::Format::Json,
    ] {
        let _ = crate::report::render(&doc.summary, format, Default::default(), &info);
    }
}
