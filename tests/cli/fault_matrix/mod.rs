//! The fault matrix (docs/reliability.md): every bad input and hostile setup
//! we know of, as one table of cases, plus the tests that need more than one
//! command (kill -9, nested merges, round trips), the PNG bit-depth matrix
//! and a fixed-seed mutation test of the readers.

mod cases;
mod helpers;
mod interrupts;
mod mutation;
mod option_inputs;
mod option_setups;
mod png_depths;
mod round_trips;
mod stdout_errors;
