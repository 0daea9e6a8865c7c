//! The keys of the pairs an evaluator counts: given by the caller, or
//! automatic (`000000`, `000001`, …) and then never equal to a given one.

use std::collections::HashSet;

/// The automatic key `{n:06}` of counter value `n`, and the counter
/// moved past it, skipping the numbers a given key already spells.
pub fn next_free_auto(next: &mut u64, given: &HashSet<String>) -> String {
    loop {
        let key = format!("{:06}", *next);
        *next = next.saturating_add(1);
        if !given.contains(&key) {
            return key;
        }
    }
}

/// The counter value `n` whose automatic key is `key`, if `key` is one.
pub fn auto_number(key: &str) -> Option<u64> {
    let n: u64 = key.parse().ok()?;
    (format!("{n:06}") == key).then_some(n)
}

/// A key as Python shows a string: `'a'`.
pub fn quoted(key: &str) -> String {
    if key.contains('\'') || key.contains('\\') || key.chars().any(char::is_control) {
        format!("{key:?}")
    } else {
        format!("'{key}'")
    }
}

/// Where in the loop a pair is, for messages: `key 'a'`, `batch index 3 (key 'a')`.
pub fn context_of(key: &str, index: Option<usize>) -> String {
    match index {
        Some(i) => format!("batch index {i} (key {})", quoted(key)),
        None => format!("key {}", quoted(key)),
    }
}
