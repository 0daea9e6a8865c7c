//! The keys of the pairs a [`Session`](super::Session) counts: given by the
//! caller, or automatic (`000000`, `000001`, …) and then never equal to a
//! given one; and where a pair sits in the loop, for messages.

use std::collections::HashSet;
use std::fmt;

/// The automatic key `{n:06}` of counter value `n`, and the counter moved
/// past it, skipping the numbers a given key already spells.
pub(crate) fn next_free_auto(next: &mut u64, given: &HashSet<String>) -> String {
    loop {
        let key = format!("{:06}", *next);
        *next = next.saturating_add(1);
        if !given.contains(&key) {
            return key;
        }
    }
}

/// The counter value `n` whose automatic key is `key`, if `key` is one
/// (`"000007"` is 7; `"7"` and `"0000007"` are no automatic key).
pub(crate) fn auto_number(key: &str) -> Option<u64> {
    let n: u64 = key.parse().ok()?;
    (format!("{n:06}") == key).then_some(n)
}

/// Text as Python's `repr` shows a string: `'a'`; `"a'b"` when it holds a
/// single quote and no double quote; backslashes, the quote and control
/// characters escaped (`'a\nb'`).
pub(crate) struct Quoted<'a>(pub &'a str);

impl fmt::Display for Quoted<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = self.0;
        let quote = if text.contains('\'') && !text.contains('"') {
            '"'
        } else {
            '\''
        };
        write!(f, "{quote}")?;
        for ch in text.chars() {
            match ch {
                '\\' => f.write_str("\\\\")?,
                '\n' => f.write_str("\\n")?,
                '\r' => f.write_str("\\r")?,
                '\t' => f.write_str("\\t")?,
                c if c == quote => write!(f, "\\{c}")?,
                c if c.is_control() => write!(f, "\\x{:02x}", u32::from(c))?,
                c => write!(f, "{c}")?,
            }
        }
        write!(f, "{quote}")
    }
}

/// Text as Python's `repr` shows a string (see the messages of the
/// session): `'gt'`, `"it's"`.
///
/// ```
/// assert_eq!(affmetrics::session::python_repr("a b"), "'a b'");
/// assert_eq!(affmetrics::session::python_repr("a'b"), "\"a'b\"");
/// assert_eq!(affmetrics::session::python_repr("a\nb"), "'a\\nb'");
/// ```
pub fn python_repr(text: &str) -> String {
    Quoted(text).to_string()
}

/// A shape as Python shows a tuple: `(2, 3)`, `(5,)`.
///
/// ```
/// assert_eq!(affmetrics::session::python_shape(&[2, 3]), "(2, 3)");
/// assert_eq!(affmetrics::session::python_shape(&[5]), "(5,)");
/// ```
pub fn python_shape(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => {
            let sides: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", sides.join(", "))
        }
    }
}

/// Where a pair sits in the loop, as messages name it.
///
/// ```
/// use affmetrics::session::PairAt;
/// assert_eq!(PairAt::Key("a".into()).to_string(), "key 'a'");
/// assert_eq!(PairAt::Counted(3).to_string(), "pair 3");
/// let at = PairAt::Batch { index: 2, key: Some("c".into()) };
/// assert_eq!(at.to_string(), "batch item 2 (key 'c')");
/// assert_eq!(PairAt::Batch { index: 2, key: None }.to_string(), "batch item 2");
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PairAt {
    /// A pair given with this key.
    Key(String),
    /// A pair (or a batch) given without a key, after this many pairs.
    Counted(u64),
    /// Pair `index` of a batch, with the key the caller gave it (`None`:
    /// an automatic key).
    Batch {
        /// The pair's index in the batch.
        index: usize,
        /// The key given to it.
        key: Option<String>,
    },
}

impl fmt::Display for PairAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PairAt::Key(k) => write!(f, "key {}", Quoted(k)),
            PairAt::Counted(n) => write!(f, "pair {n}"),
            PairAt::Batch { index, key: None } => write!(f, "batch item {index}"),
            PairAt::Batch {
                index,
                key: Some(k),
            } => write!(f, "batch item {index} (key {})", Quoted(k)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_keys_skip_the_numbers_given_keys_spell() {
        let given: HashSet<String> = ["000001".to_string()].into();
        let mut next = 0;
        assert_eq!(next_free_auto(&mut next, &given), "000000");
        assert_eq!(next_free_auto(&mut next, &given), "000002");
        assert_eq!(next, 3);
    }

    #[test]
    fn only_six_digit_forms_are_automatic_keys() {
        assert_eq!(auto_number("000007"), Some(7));
        assert_eq!(auto_number("1234567"), Some(1_234_567));
        assert_eq!(auto_number("7"), None);
        assert_eq!(auto_number("0000007"), None);
        assert_eq!(auto_number("+00007"), None);
        assert_eq!(auto_number("x"), None);
    }

    #[test]
    fn keys_with_quotes_or_control_characters_are_escaped() {
        assert_eq!(Quoted("a b").to_string(), "'a b'");
        assert_eq!(Quoted("a'b").to_string(), "\"a'b\"");
        assert_eq!(Quoted("a\nb").to_string(), "'a\\nb'");
        assert_eq!(Quoted("a'b\"").to_string(), "'a\\'b\"'");
        assert_eq!(Quoted("a\\b").to_string(), "'a\\\\b'");
        assert_eq!(Quoted("\u{1b}").to_string(), "'\\x1b'");
    }
}
