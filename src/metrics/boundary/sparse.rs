//! Nearest-pixel queries between the sparse pixel lists of [`super::scan`]:
//! the exact squared Euclidean distance from each pixel of one list to the
//! nearest pixel of another, found row by row outwards from the query's own
//! row and stopped once the row offset alone reaches the best distance (or,
//! for the boundary F, the tolerance). Each row's columns are sorted, so a
//! row costs one binary search.
//!
//! The work of a query grows with its distance, so a budget of row visits
//! bounds it: a caller that runs out falls back to the distance transform
//! over the class's bounding box, which gives the same integers.

use super::scan::PixelList;

/// A [`PixelList`] indexed by row.
#[derive(Debug, Clone, Default)]
pub(crate) struct RowIndex {
    first: usize,
    last: usize,
    /// `starts[y − first] .. starts[y − first + 1]`: row `y`'s columns.
    starts: Vec<usize>,
    cols: Vec<u32>,
    /// Per row: the query row it was last searched for and where in
    /// `cols` that search stopped. A query row's pixels come in ascending
    /// columns, so each row's search goes on from there.
    cursor: Vec<(usize, usize)>,
}

/// Row visits left; `None` from a query once they run out.
pub(crate) struct Budget(pub(crate) u64);

impl Budget {
    #[inline]
    fn spend(&mut self) -> Option<()> {
        self.0 = self.0.checked_sub(1)?;
        Some(())
    }
}

impl RowIndex {
    /// Indexes a non-empty `list` (an empty one indexes no row).
    pub(crate) fn build(&mut self, list: &PixelList) {
        self.cols.clear();
        self.starts.clear();
        let mut runs = list.row_runs().peekable();
        let Some(&(first, _)) = runs.peek() else {
            self.first = 1;
            self.last = 0;
            return;
        };
        self.first = first;
        for (r, cols) in runs {
            while self.first + self.starts.len() <= r {
                self.starts.push(self.cols.len());
            }
            self.cols.extend_from_slice(cols);
            self.last = r;
        }
        self.starts.push(self.cols.len());
        self.cursor.clear();
        self.cursor.resize(self.starts.len() - 1, (usize::MAX, 0));
    }

    /// The smallest `|c − x|` over row `y`'s pixels, `None` for a row
    /// without any; `from_row` is the query's row (its queries come with
    /// ascending `x`).
    #[inline]
    fn row_gap(&mut self, y: usize, x: usize, from_row: usize) -> Option<u64> {
        if y < self.first || y > self.last {
            return None;
        }
        let k = y - self.first;
        let (start, end) = (self.starts[k], self.starts[k + 1]);
        if start == end {
            return None;
        }
        let cur = &mut self.cursor[k];
        if cur.0 != from_row {
            *cur = (from_row, start);
        }
        let mut p = cur.1;
        // A few steps on, else a binary search of the rest.
        let mut steps = 0;
        while p < end && (self.cols[p] as usize) < x {
            p += 1;
            steps += 1;
            if steps == 8 {
                p += self.cols[p..end].partition_point(|&c| (c as usize) < x);
                break;
            }
        }
        cur.1 = p;
        let after = (p < end).then(|| self.cols[p] as u64 - x as u64);
        let before = (p > start).then(|| x as u64 - self.cols[p - 1] as u64);
        match (after, before) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The nearest squared distance from `(y, x)` to a pixel of the index
    /// within row offset `reach` (inclusive), stopping at the first found
    /// within `enough` and when the offset alone reaches the best found
    /// (`u64::MAX` when none is within reach).
    #[inline]
    fn nearest(
        &mut self,
        y: usize,
        x: usize,
        reach: u64,
        enough: u64,
        budget: &mut Budget,
    ) -> Option<u64> {
        let mut best = u64::MAX;
        let reach = usize::try_from(reach).unwrap_or(usize::MAX);
        let mut dy = 0usize;
        while dy <= reach {
            let d2 = (dy as u64).saturating_mul(dy as u64);
            if d2 >= best {
                break;
            }
            // Rows above `first` or below `last` stay out of reach as the
            // offset grows.
            let up = y.checked_sub(dy).filter(|&u| u >= self.first);
            let down = y.saturating_add(dy);
            if up.is_none() && down > self.last {
                break;
            }
            if let Some(u) = up {
                budget.spend()?;
                if let Some(g) = self.row_gap(u, x, y) {
                    best = best.min(g.saturating_mul(g).saturating_add(d2));
                }
            }
            if dy > 0 && down <= self.last {
                budget.spend()?;
                if let Some(g) = self.row_gap(down, x, y) {
                    best = best.min(g.saturating_mul(g).saturating_add(d2));
                }
            }
            if best <= enough {
                break;
            }
            dy += 1;
        }
        Some(best)
    }
}

/// Appends the squared distance of every pixel of `from` to the nearest
/// pixel of `to` (non-empty) to `out`; `None` when the budget runs out.
pub(crate) fn squared_distances(
    from: &PixelList,
    to: &mut RowIndex,
    budget: &mut Budget,
    out: &mut Vec<u64>,
) -> Option<()> {
    for (y, x) in from.pixels() {
        out.push(to.nearest(y, x, u64::MAX, 0, budget)?);
    }
    Some(())
}

/// The number of pixels of `from` within Euclidean distance `radius` of a
/// pixel of `to`; `None` when the budget runs out.
pub(crate) fn matched(
    from: &PixelList,
    to: &mut RowIndex,
    radius: u64,
    budget: &mut Budget,
) -> Option<u64> {
    let r2 = radius.saturating_mul(radius);
    let mut n = 0;
    for (y, x) in from.pixels() {
        n += u64::from(to.nearest(y, x, radius, r2, budget)? <= r2);
    }
    Some(n)
}
