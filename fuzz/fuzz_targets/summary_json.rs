//! JSON summary reader (the runs of `compare`): never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    affmetrics::fuzzing::check_summary_json(data);
});
