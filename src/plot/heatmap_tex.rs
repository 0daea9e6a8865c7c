//! The confusion heat map as a pgfplots document: one filled rectangle per
//! cell in the PNG's shade (with its value in a comment and, up to 20
//! classes, a node), undefined cells hatched and marked n/a, and a colour
//! bar from the same ramp.

use super::heatmap::{Heatmap, cell_text, shade};
use super::options::PlotOptions;
use super::output::Target;
use super::tex::{TexDoc, escape, list, num, tick_labels};
use super::theme::PALETTE;

// An inherent method, so that the figure (heatmap.rs) reaches it without
// importing this file: the arrows run one way.
impl Heatmap<'_> {
    /// The pgfplots document of this heat map.
    pub(super) fn tex_document(&self, opts: &PlotOptions, target: &Target) -> String {
        let h = self;
        let t = h.table;
        let (nr, nc) = (t.rows.len(), t.columns.len());
        let mut doc = TexDoc::new("Confusion matrix", opts, target);
        let [r, g, b] = PALETTE[0];
        doc.option(format!(
            "xmin=-0.5, xmax={}, ymin=-0.5, ymax={}",
            num(Some(nc as f64 - 0.5)),
            num(Some(nr as f64 - 0.5))
        ));
        doc.option("y dir=reverse, axis equal image, enlargelimits=false");
        doc.option(format!("xtick={}", list((0..nc).map(|j| j as f64))));
        doc.option(format!("xticklabels={}", tick_labels(&t.columns)));
        doc.option(format!("ytick={}", list((0..nr).map(|i| i as f64))));
        doc.option(format!("yticklabels={}", tick_labels(&t.rows)));
        if nc > 6 {
            doc.option("x tick label style={rotate=60, anchor=east}");
        }
        doc.option("xlabel={Prediction}, ylabel={Annotation}");
        doc.option(format!(
            "colorbar, colormap={{affmetrics}}{{rgb255=(255,255,255) rgb255=({r},{g},{b})}}"
        ));
        doc.option("point meta min=0, point meta max=1");
        doc.option(format!("colorbar style={{ylabel={{{}}}}}", h.bar_title()));
        doc.push("% One cell per annotation class (row) and prediction class (column):");
        doc.push("% its value, then its shade; undefined cells are hatched and say n/a.");
        let show = h.labelled();
        for (i, row) in t.cells.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let corners = format!(
                    "(axis cs:{},{}) rectangle (axis cs:{},{})",
                    num(Some(j as f64 - 0.5)),
                    num(Some(i as f64 - 0.5)),
                    num(Some(j as f64 + 0.5)),
                    num(Some(i as f64 + 0.5))
                );
                let (fill, text, colour) = match v {
                Some(v) => {
                    let f = h.share(i, *v);
                    let c = shade(f);
                    let fill = format!("fill={{rgb,255:red,{};green,{};blue,{}}}", c.0, c.1, c.2);
                    let ink = if f > 0.55 { "white" } else { "black" };
                    (fill, cell_text(*v, t.normalization), ink)
                }
                None => (
                    "fill=black!6, postaction={pattern=north east lines, pattern color=black!40}"
                        .to_string(),
                    "n/a".to_string(),
                    "black",
                ),
            };
                doc.push(&format!(
                    "% cell {} {}: {}\n\\fill[{fill}] {corners};",
                    escape(&t.rows[i]),
                    escape(&t.columns[j]),
                    num(*v)
                ));
                if show {
                    doc.push(&format!(
                        "\\node[font=\\scriptsize, text={colour}] at (axis cs:{j},{i}) {{{text}}};"
                    ));
                }
            }
        }
        doc.push("\\addplot[draw=none, forget plot] coordinates {(0,0)};");
        doc.finish(&[])
    }
}
