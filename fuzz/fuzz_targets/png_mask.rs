//! PNG mask reader: never panics, bounded memory, and decoding into a dirty
//! reused buffer equals a fresh decode.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    affmetrics::fuzzing::check_mask_reader("x.png", data);
});
