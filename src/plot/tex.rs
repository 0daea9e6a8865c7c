//! pgfplots/TikZ output: a standalone LaTeX document per figure, with the
//! data inline (one `\addplot table` per series, rows as given), the colours
//! of the PNG and SVG (`\definecolor`) and the same axis range and ticks.

use std::fmt::Write;

use plotters::style::RGBColor;

use super::axis::ValueAxis;
use super::frame::{AxesSpec, Orientation, value_axis};
use super::options::PlotOptions;
use super::output::{CSS_PX_PER_INCH, Target};
use super::theme::{GRID, Marker, Theme};

pub(crate) use crate::text::latex_escape as escape;

/// A number as pgfplots reads it: shortest round trip, `nan` for a
/// missing or non-finite value.
pub(crate) fn num(v: Option<f64>) -> String {
    match v.filter(|v| v.is_finite()) {
        // Adding 0 turns -0 into 0.
        Some(v) => format!("{}", v + 0.0),
        None => "nan".to_string(),
    }
}

/// `{RGB}{r,g,b}` for `\definecolor`.
pub(crate) fn rgb(c: RGBColor) -> String {
    format!("{{RGB}}{{{},{},{}}}", c.0, c.1, c.2)
}

/// The pgfplots mark of a marker shape.
pub(crate) fn mark(m: Marker) -> &'static str {
    match m {
        Marker::Circle => "mark=*",
        Marker::Square => "mark=square*",
        Marker::TriangleUp => "mark=triangle*",
        Marker::Diamond => "mark=diamond*",
        Marker::TriangleDown => "mark=triangle*, mark options={rotate=180}",
    }
}

/// A LaTeX document being assembled: colour definitions, axis options and
/// the plots inside the axis.
pub(crate) struct TexDoc {
    kind: &'static str,
    colours: Vec<(String, RGBColor)>,
    options: Vec<String>,
    body: String,
}

impl TexDoc {
    /// A document for a figure of `kind` (named in its first comment) at
    /// the size of `opts` (or the physical size of `target`).
    pub(crate) fn new(kind: &'static str, opts: &PlotOptions, target: &Target) -> Self {
        let (w, h) = target.inches().unwrap_or((
            f64::from(opts.width) / CSS_PX_PER_INCH,
            f64::from(opts.height) / CSS_PX_PER_INCH,
        ));
        let mut doc = Self {
            kind,
            colours: Vec::new(),
            options: vec![
                format!("width={w:.3}in"),
                format!("height={h:.3}in"),
                "scale only axis=false".into(),
                "tick align=outside".into(),
                "tick pos=left".into(),
                "axis line style={draw=axisgrey}".into(),
                "grid style={draw=gridgrey}".into(),
                "every tick label/.append style={font=\\small}".into(),
                "legend cell align=left".into(),
                "legend style={at={(0.5,1.02)}, anchor=south, legend columns=-1, draw=none, \
                 /tikz/every even column/.append style={column sep=0.8em}}"
                    .into(),
            ],
            body: String::new(),
        };
        doc.colour("axisgrey", super::theme::AXIS);
        doc.colour("gridgrey", GRID);
        if let Some(t) = opts.title.as_deref().filter(|t| !t.is_empty()) {
            doc.option(format!("title={{{}}}", escape(t)));
        }
        doc
    }

    /// Defines colour `name`.
    pub(crate) fn colour(&mut self, name: &str, c: RGBColor) {
        if !self.colours.iter().any(|(n, _)| n == name) {
            self.colours.push((name.to_string(), c));
        }
    }

    /// Adds an axis option.
    pub(crate) fn option(&mut self, o: impl Into<String>) {
        self.options.push(o.into());
    }

    /// Adds lines inside the axis.
    pub(crate) fn push(&mut self, text: &str) {
        self.body.push_str(text);
        if !text.ends_with('\n') {
            self.body.push('\n');
        }
    }

    /// Adds `\addplot[style] table {…}` with the given columns and rows,
    /// and a legend entry unless `legend` is `None` (then `forget plot`).
    pub(crate) fn table(
        &mut self,
        style: &str,
        columns: &[&str],
        rows: &[Vec<String>],
        legend: Option<&str>,
    ) {
        self.table_with(style, columns, "", rows, legend);
    }

    /// [`TexDoc::table`] with more `table[…]` keys (`y error plus=…`).
    pub(crate) fn table_with(
        &mut self,
        style: &str,
        columns: &[&str],
        keys: &str,
        rows: &[Vec<String>],
        legend: Option<&str>,
    ) {
        let forget = if legend.is_none() {
            ", forget plot"
        } else {
            ""
        };
        let keys = if keys.is_empty() {
            String::new()
        } else {
            format!(", {keys}")
        };
        let mut t = format!(
            "\\addplot[{style}{forget}] table[x={}, y={}{keys}] {{\n{}\n",
            columns[0],
            columns[1],
            columns.join(" ")
        );
        for r in rows {
            let _ = writeln!(t, "{}", r.join(" "));
        }
        t.push_str("};\n");
        if let Some(l) = legend {
            let _ = writeln!(t, "\\addlegendentry{{{}}}", escape(l));
        }
        self.push(&t);
    }

    /// The finished document.
    pub(crate) fn finish(self, libraries: &[&str]) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "% {}, written by affmetrics {}. Compile with pdflatex, or copy the\n\
             % tikzpicture into a document that loads pgfplots (and the same libraries).",
            self.kind,
            env!("CARGO_PKG_VERSION")
        );
        s.push_str("\\documentclass{standalone}\n\\usepackage{pgfplots}\n");
        s.push_str("\\pgfplotsset{compat=1.16}\n\\usetikzlibrary{patterns}\n");
        for l in libraries {
            let _ = writeln!(s, "\\usepgfplotslibrary{{{l}}}");
        }
        for (n, c) in &self.colours {
            let _ = writeln!(s, "\\definecolor{{{n}}}{}", rgb(*c));
        }
        s.push_str("\\begin{document}\n\\begin{tikzpicture}\n\\begin{axis}[\n");
        for (i, o) in self.options.iter().enumerate() {
            let sep = if i + 1 < self.options.len() { "," } else { "" };
            let _ = writeln!(s, "  {o}{sep}");
        }
        s.push_str("]\n");
        s.push_str(&self.body);
        s.push_str("\\end{axis}\n\\end{tikzpicture}\n\\end{document}\n");
        s
    }
}

/// `{{a},{b},…}` for `xticklabels`.
pub(crate) fn tick_labels(labels: &[String]) -> String {
    let inner: Vec<String> = labels
        .iter()
        .map(|l| format!("{{{}}}", escape(l)))
        .collect();
    format!("{{{}}}", inner.join(","))
}

/// `{0,1,…}` from numbers.
pub(crate) fn list(values: impl IntoIterator<Item = f64>) -> String {
    let v: Vec<String> = values.into_iter().map(|v| num(Some(v))).collect();
    format!("{{{}}}", v.join(","))
}

/// A document with the axes of `spec`: categories at 0, 1, … along x
/// (or y, top to bottom, for horizontal figures), the value axis with the
/// range and ticks the PNG has, and the axis labels.
pub(crate) fn axes_doc(
    kind: &'static str,
    spec: &AxesSpec<'_>,
    opts: &PlotOptions,
    target: &Target,
) -> (TexDoc, ValueAxis) {
    let mut doc = TexDoc::new(kind, opts, target);
    let theme = Theme::new(opts.width, opts.height, false, 1.0);
    let axis = value_axis(spec, &theme, opts.width, opts.height).unwrap_or(ValueAxis {
        lo: spec.data.0,
        hi: spec.data.1,
        ticks: Vec::new(),
        decimals: 1,
    });
    let n = spec.categories.len();
    let (c, v) = match spec.orientation {
        Orientation::Vertical => ("x", "y"),
        Orientation::Horizontal => ("y", "x"),
    };
    let (first, last) = (-spec.category_inset, n as f64 - 1.0 + spec.category_inset);
    doc.option(format!(
        "{c}min={}, {c}max={}",
        num(Some(first)),
        num(Some(last))
    ));
    doc.option(format!("{c}tick={}", list((0..n).map(|i| i as f64))));
    doc.option(format!("{c}ticklabels={}", tick_labels(spec.categories)));
    if spec.orientation == Orientation::Horizontal {
        doc.option("y dir=reverse");
    }
    if let Some(l) = spec.category_label.filter(|l| !l.is_empty()) {
        doc.option(format!("{c}label={{{}}}", escape(l)));
    }
    doc.option(format!("{v}label={{{}}}", escape(spec.value_label)));
    doc.option(format!(
        "{v}min={}, {v}max={}",
        num(Some(axis.lo)),
        num(Some(axis.hi))
    ));
    if !axis.ticks.is_empty() {
        doc.option(format!("{v}tick={}", list(axis.ticks.iter().copied())));
    }
    doc.option(format!(
        "{v}ticklabel style={{/pgf/number format/.cd, fixed, fixed zerofill, precision={}}}",
        axis.decimals
    ));
    doc.option(format!("scaled {v} ticks=false"));
    doc.option(format!("{v}majorgrids"));
    if spec.category_grid {
        doc.option(format!("{c}majorgrids"));
    }
    (doc, axis)
}
