//! Fitting category tick labels to the room they have: neighbours share the
//! space between them; then word wrap, a smaller font, text turned to read
//! bottom to top, and an ellipsis as the last resort.

use super::theme::Theme;

/// Category tick labels after fitting them.
#[derive(Debug, Clone)]
pub(crate) struct CategoryLabels {
    pub font: f64,
    /// One entry per category, one string per line.
    pub lines: Vec<Vec<String>>,
    /// Turned to read bottom to top (only when nothing else fits).
    pub vertical: bool,
    pub line_height: i32,
    /// Size across the axis: height below a horizontal axis, width beside a
    /// vertical one.
    pub extent: i32,
}

impl CategoryLabels {
    fn new(theme: &Theme, font: f64, lines: Vec<Vec<String>>, vertical: bool) -> Self {
        let line_height = theme.text_size("Ag", font).1;
        let extent = if vertical {
            widest_line(theme, &lines, font)
        } else {
            line_height * lines.iter().map(Vec::len).max().unwrap_or(1) as i32
        };
        Self {
            font,
            lines,
            vertical,
            line_height,
            extent,
        }
    }
}

fn widest_line(theme: &Theme, lines: &[Vec<String>], font: f64) -> i32 {
    lines
        .iter()
        .flatten()
        .map(|l| theme.text_size(l, font).0)
        .max()
        .unwrap_or(0)
}

/// Fits labels below a horizontal axis whose categories are `slot` pixels
/// apart and `room` pixels from the figure's left and right edges (for the
/// first and last label): single lines, then lines wrapped at spaces and
/// hyphens, each first at the tick font and then smaller, and only then text
/// turned to read bottom to top (at most `max_extent` long). Neighbouring
/// labels share the space between them, so a long label between short ones
/// stays on one line.
pub(crate) fn fit_below(
    labels: &[String],
    theme: &Theme,
    slot: f64,
    room: (f64, f64),
    max_extent: f64,
) -> CategoryLabels {
    // Labels, given by their widest line, fit when neighbours keep a gap.
    let fits = |widths: &[f64], font: f64| {
        let gap = 0.5 * font / 1.24;
        widths.windows(2).all(|p| (p[0] + p[1]) / 2.0 + gap <= slot)
            && widths.first().is_none_or(|w| w / 2.0 <= room.0)
            && widths.last().is_none_or(|w| w / 2.0 <= room.1)
            && widths.iter().all(|w| *w <= 2.0 * slot)
    };
    for factor in [1.0, 0.9, 0.8] {
        let font = theme.tick_font * factor;
        let width = |t: &str| f64::from(theme.text_size(t, font).0);
        let single: Vec<f64> = labels.iter().map(|l| width(l)).collect();
        if fits(&single, font) {
            let lines = labels.iter().map(|l| vec![l.clone()]).collect();
            return CategoryLabels::new(theme, font, lines, false);
        }
        let limit = slot * 0.94;
        let wrapped: Vec<Vec<String>> = labels
            .iter()
            .map(|l| wrap(l, &|t: &str| width(t) <= limit))
            .collect();
        let widest: Vec<f64> = wrapped
            .iter()
            .map(|ls| ls.iter().map(|l| width(l)).fold(0.0, f64::max))
            .collect();
        if wrapped.iter().all(|ls| ls.len() <= 3) && fits(&widest, font) {
            return CategoryLabels::new(theme, font, wrapped, false);
        }
    }
    // Turned text: its height must fit the slot.
    let font = (theme.tick_font * 0.9).min(slot * 0.9 * 1.24);
    let lines = labels
        .iter()
        .map(|l| vec![ellipsize(theme, l, font, max_extent)])
        .collect();
    CategoryLabels::new(theme, font, lines, true)
}

/// Fits labels beside a vertical axis into `max_width` pixels: the tick
/// font, a smaller one (down to three quarters), then an ellipsis.
pub(crate) fn fit_beside(labels: &[String], theme: &Theme, max_width: f64) -> CategoryLabels {
    let mut font = theme.tick_font;
    let single: Vec<Vec<String>> = labels.iter().map(|l| vec![l.clone()]).collect();
    let widest = f64::from(widest_line(theme, &single, font));
    if widest > max_width {
        font *= (max_width / widest).max(0.75);
    }
    let lines = labels
        .iter()
        .map(|l| vec![ellipsize(theme, l, font, max_width)])
        .collect::<Vec<_>>();
    let mut fitted = CategoryLabels::new(theme, font, lines, false);
    fitted.extent = widest_line(theme, &fitted.lines, font);
    fitted
}

/// Greedy word wrap; breaks after spaces (dropped), hyphens, underscores and
/// slashes (kept).
pub(crate) fn wrap(label: &str, fits: &dyn Fn(&str) -> bool) -> Vec<String> {
    let mut tokens: Vec<String> = Vec::new();
    let mut cur = String::new();
    for c in label.chars() {
        if c == ' ' {
            if !cur.is_empty() {
                tokens.push(std::mem::take(&mut cur));
            }
            continue;
        }
        cur.push(c);
        if matches!(c, '-' | '_' | '/') {
            tokens.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        tokens.push(cur);
    }
    let mut lines: Vec<String> = Vec::new();
    for t in tokens {
        if let Some(last) = lines.last_mut() {
            let joined = if last.ends_with(['-', '_', '/']) {
                format!("{last}{t}")
            } else {
                format!("{last} {t}")
            };
            if fits(&joined) {
                *last = joined;
                continue;
            }
        }
        lines.push(t);
    }
    if lines.is_empty() {
        lines.push(String::new());
    }
    lines
}

/// `text`, shortened with "…" to at most `max_width` pixels.
pub(crate) fn ellipsize(theme: &Theme, text: &str, font: f64, max_width: f64) -> String {
    if f64::from(theme.text_size(text, font).0) <= max_width {
        return text.to_string();
    }
    let chars: Vec<char> = text.chars().collect();
    (1..chars.len())
        .rev()
        .map(|n| chars[..n].iter().collect::<String>() + "…")
        .find(|s| f64::from(theme.text_size(s, font).0) <= max_width)
        .unwrap_or_else(|| "…".to_string())
}

/// The x that centres a text of width `tw` on `mid` while keeping it inside
/// the figure's margins (centred on the figure when it is wider than that).
pub(crate) fn centre_within(mid: i32, tw: i32, width: i32, margin: i32) -> i32 {
    let lo = margin + tw / 2;
    let hi = width - margin - tw / 2;
    if lo > hi {
        width / 2
    } else {
        mid.clamp(lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_at_spaces_and_hyphens() {
        let fits = |t: &str| t.chars().count() <= 6;
        assert_eq!(wrap("wrap-grasp", &fits), vec!["wrap-", "grasp"]);
        assert_eq!(wrap("a b c", &fits), vec!["a b c"]);
        assert_eq!(wrap("mixed reality", &fits), vec!["mixed", "reality"]);
    }

    #[test]
    fn long_labels_between_short_ones_stay_on_one_line() {
        let theme = Theme::new(800, 500, false, 1.0);
        let w = |t: &str| f64::from(theme.text_size(t, theme.tick_font).0);
        let labels: Vec<String> = ["cut", "wrap-grasp", "cut"].map(String::from).into();
        // Slots narrower than "wrap-grasp" but wide enough with short neighbours.
        let slot = w("wrap-grasp") * 0.8;
        let fitted = fit_below(&labels, &theme, slot, (slot, slot), 200.0);
        assert!(!fitted.vertical);
        assert_eq!(fitted.lines[1], vec!["wrap-grasp"]);
        // Between long neighbours it wraps.
        let long: Vec<String> = ["wrap-grasp"; 3].map(String::from).into();
        let fitted = fit_below(&long, &theme, slot, (slot, slot), 200.0);
        assert_eq!(fitted.lines[1], vec!["wrap-", "grasp"]);
        assert_eq!(fitted.extent, 2 * fitted.line_height);
    }

    #[test]
    fn ellipsis_keeps_within_width() {
        let theme = Theme::new(800, 500, false, 1.0);
        let s = ellipsize(&theme, "a_very_long_name", theme.tick_font, 60.0);
        assert!(s.ends_with('…') && f64::from(theme.text_size(&s, theme.tick_font).0) <= 60.0);
        assert_eq!(ellipsize(&theme, "ok", theme.tick_font, 60.0), "ok");
    }
}
