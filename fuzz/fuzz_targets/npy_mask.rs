//! NPY mask reader: never panics, bounded memory, fresh equals reused.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    affmetrics::fuzzing::check_mask_reader("x.npy", data);
});
