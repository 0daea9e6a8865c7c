//! Per-image CSV reader (both layouts): never panics; what it accepts
//! accumulates and finishes without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    affmetrics::fuzzing::check_per_image_csv(data);
});
