//! Shard state reader: never panics; an accepted state merges with itself
//! (refused as double counting or checked) and finishes without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    affmetrics::fuzzing::check_state(data);
});
