//! How numbers, labels, CSV cells and reading errors are written as text: the small
//! conventions every renderer and reader shares, below all of them (it
//! depends on nothing but the error type).

use std::path::Path;

use crate::error::Error;

/// A fraction as a percentage with two decimals, or `n/a` when undefined.
pub fn percent(v: Option<f64>) -> String {
    match v {
        Some(x) => format!("{:.2}", 100.0 * x),
        None => "n/a".to_string(),
    }
}

/// Formats `x` exactly as Python's `repr(float)` / `str(float)` does
/// (shortest round-trip digits; `225894.0`, `0.5`, `1e-05`, `1e+16`), so
/// the legacy CSV matches the paper's evaluator cell for cell.
pub fn python_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if x == 0.0 {
        return if x.is_sign_negative() {
            "-0.0".into()
        } else {
            "0.0".into()
        };
    }
    // Shortest round-trip digits in scientific form, e.g. "-1.2345e-5".
    let sci = format!("{x:e}");
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    let negative = mantissa.starts_with('-');
    let digits: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
    let sign = if negative { "-" } else { "" };
    if !(-5 < exp && exp < 16) {
        let (first, rest) = digits.split_at(1);
        let mant = if rest.is_empty() {
            first.to_string()
        } else {
            format!("{first}.{rest}")
        };
        let esign = if exp < 0 { '-' } else { '+' };
        return format!("{sign}{mant}e{esign}{:02}", exp.abs());
    }
    let point = exp + 1; // digits before the decimal point
    let body = if point <= 0 {
        format!("0.{}{}", "0".repeat((-point) as usize), digits)
    } else if (point as usize) >= digits.len() {
        format!("{}{}.0", digits, "0".repeat(point as usize - digits.len()))
    } else {
        let (int, frac) = digits.split_at(point as usize);
        format!("{int}.{frac}")
    };
    format!("{sign}{body}")
}

/// Escapes LaTeX's special characters in a label.
pub fn latex_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(ch);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            _ => out.push(ch),
        }
    }
    out
}

/// A CSV reading error in plain words: the file, the line, what was wrong
/// (for every reader of the CSV files affmetrics writes).
pub fn csv_error(path: &Path, e: csv::Error) -> Error {
    let line =
        |pos: Option<&csv::Position>| pos.map_or(String::new(), |p| format!("line {}: ", p.line()));
    match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => Error::format(
            path,
            format!(
                "{}{len} cells, but the rows before have {expected_len} (a cell with a comma must be quoted)",
                line(pos.as_ref())
            ),
        ),
        csv::ErrorKind::Utf8 { pos, .. } => Error::format(
            path,
            format!(
                "{}not UTF-8 text: expected a CSV file written by affmetrics or the paper's evaluator",
                line(pos.as_ref())
            ),
        ),
        other => Error::format(path, format!("not a readable CSV file ({other:?})")),
    }
}

/// Whether a spreadsheet would read a cell starting with `c` as a formula
/// (OWASP's list: `=`, `+`, `-`, `@`, tab, carriage return).
fn formula_start(c: char) -> bool {
    matches!(c, '=' | '+' | '-' | '@' | '\t' | '\r')
}

/// Whether `s` needs the guard: its first character after any leading
/// `'` starts a formula, and it is not a plain number (`-0.5` stays as it
/// is: a spreadsheet reads it as the number it is).
fn needs_guard(s: &str) -> bool {
    s.trim_start_matches('\'').starts_with(formula_start) && s.parse::<f64>().is_err()
}

/// A text cell (an image key, a class or model name) as written into a CSV:
/// a cell that a spreadsheet would run as a formula (`=cmd|' calc'!A1`,
/// `+1+1`, `@SUM(A1)`, a leading tab) gets a leading `'`, as OWASP
/// advises, so Excel and LibreOffice show it as text. A cell that already
/// starts with `'` before such a character gets one more, so that
/// [`cell_text`] gives back exactly what was written, whatever it was.
pub fn safe_cell(s: &str) -> std::borrow::Cow<'_, str> {
    if needs_guard(s) {
        std::borrow::Cow::Owned(format!("'{s}"))
    } else {
        std::borrow::Cow::Borrowed(s)
    }
}

/// The text of a cell written by [`safe_cell`]: one leading `'` removed
/// where the guard added it.
pub fn cell_text(s: &str) -> &str {
    match s.strip_prefix('\'') {
        Some(rest) if needs_guard(rest) => rest,
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::python_float;

    #[test]
    fn matches_python_repr() {
        // Values checked against CPython 3.11 repr().
        for (x, s) in [
            (0.1, "0.1"),
            (1.0 / 3.0, "0.3333333333333333"),
            (123456789012345.6, "123456789012345.6"),
            (1234567890123456.0, "1234567890123456.0"),
            (12345678901234567.0, "1.2345678901234568e+16"),
            (0.00012, "0.00012"),
            (0.000012, "1.2e-05"),
            (2.5e-300, "2.5e-300"),
            (-0.5, "-0.5"),
            (100.0, "100.0"),
        ] {
            assert_eq!(python_float(x), s, "{x:e}");
        }
    }
}

#[cfg(test)]
mod examples {
    //! The examples of this module's items (internal, so not doctests).

    #[test]
    fn example_percent() {
        assert_eq!(crate::report::percent(Some(0.95476)), "95.48");
        assert_eq!(crate::report::percent(None), "n/a");
    }

    #[test]
    fn example_python_float() {
        use crate::report::python_float;
        assert_eq!(python_float(225894.0), "225894.0");
        assert_eq!(python_float(-1.0), "-1.0");
        assert_eq!(python_float(0.0001), "0.0001");
        assert_eq!(python_float(1.5e-5), "1.5e-05");
        assert_eq!(python_float(1e16), "1e+16");
    }
}
