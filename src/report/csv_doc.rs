//! CSV documents built in memory through the `csv` crate, so every CSV the
//! tool writes quotes its cells the same way (RFC 4180: a cell holding a
//! comma, a quote or a line break is quoted, quotes doubled), ends its
//! lines with `\n`, and neutralises cells a spreadsheet would run as a
//! formula (see [`safe_cell`]).

use crate::text::safe_cell;

/// A CSV document under construction: a header, then rows.
pub struct CsvDoc {
    out: csv::Writer<Vec<u8>>,
}

impl CsvDoc {
    /// Starts a document with its header row.
    pub fn new<S: AsRef<[u8]>>(header: impl IntoIterator<Item = S>) -> Self {
        // Flexible: the legacy layouts and the `mean` rows are rectangular
        // anyway; the writer must never refuse a row it was given.
        let mut out = csv::WriterBuilder::new()
            .flexible(true)
            .from_writer(Vec::new());
        write(&mut out, header);
        Self { out }
    }

    /// Appends one row.
    pub fn row<S: AsRef<[u8]>>(&mut self, cells: impl IntoIterator<Item = S>) {
        write(&mut self.out, cells);
    }

    /// The finished document.
    pub fn finish(self) -> String {
        let bytes = self
            .out
            .into_inner()
            .unwrap_or_else(|_| unreachable!("flushing into memory cannot fail"));
        // Every cell came in as UTF-8 text.
        String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into())
    }
}

fn write<S: AsRef<[u8]>>(out: &mut csv::Writer<Vec<u8>>, cells: impl IntoIterator<Item = S>) {
    // Every cell through the formula guard: numbers pass unchanged.
    let cells: Vec<Vec<u8>> = cells
        .into_iter()
        .map(|c| match std::str::from_utf8(c.as_ref()) {
            Ok(s) => safe_cell(s).into_owned().into_bytes(),
            Err(_) => c.as_ref().to_vec(),
        })
        .collect();
    // A flexible writer into memory has no failure mode (no I/O, no record
    // length check).
    if out.write_record(cells).is_err() {
        unreachable!("writing a CSV row into memory cannot fail");
    }
}

/// The text of an optional fraction at full precision (shortest text that
/// reads back to the same `f64`); empty where undefined.
pub fn cell(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::text::cell_text;

    #[test]
    fn formula_cells_are_neutralised_and_read_back_exactly() {
        for (text, written) in [
            ("=cmd|' calc'!A1", "'=cmd|' calc'!A1"),
            ("+1+1", "'+1+1"),
            ("-2+3", "'-2+3"),
            ("@SUM(A1)", "'@SUM(A1)"),
            ("\tx", "'\tx"),
            ("\rx", "'\rx"),
            ("'=x", "''=x"),
            ("''@x", "'''@x"),
            ("-0.5", "-0.5"),
            ("+1", "+1"),
            ("-1.0", "-1.0"),
            ("'quoted'", "'quoted'"),
            ("a=b", "a=b"),
            ("", ""),
        ] {
            assert_eq!(safe_cell(text), written, "{text:?}");
            assert_eq!(cell_text(written), text, "{written:?}");
        }
        let mut d = CsvDoc::new(["image", "v"]);
        d.row(["=1+1", "-0.25"]);
        assert_eq!(d.finish(), "image,v\n'=1+1,-0.25\n");
    }

    #[test]
    fn quotes_only_what_needs_quoting() {
        let mut d = CsvDoc::new(["a", "b"]);
        d.row(["plain", "with,comma"]);
        d.row(["say \"hi\"", "two\nlines"]);
        d.row(["", "x"]);
        assert_eq!(
            d.finish(),
            "a,b\nplain,\"with,comma\"\n\"say \"\"hi\"\"\",\"two\nlines\"\n,x\n"
        );
    }
}
