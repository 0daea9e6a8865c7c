//! The per-pair measuring step allocates nothing of its own once its
//! scratch has grown: a counting global allocator watches `measure_pair`
//! over a set of pairs measured a second time. What remains are the
//! returned vectors (per-class counts, per-class F-beta), one each.

use std::alloc::{GlobalAlloc, Layout, System};

use affmetrics::{ClassSet, FbetaParams, MetricSet, evaluate::measure_pair, metrics::FbetaScratch};
use ndarray::Array2;

/// The system allocator, counting the allocations (and reallocations) made
/// on this thread while `WATCHING` is set; other test threads may allocate
/// meanwhile, so the counter is per thread.
struct Counting;

thread_local! {
    static WATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    static COUNT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = WATCHING.try_with(|w| {
            if w.get() {
                COUNT.with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = WATCHING.try_with(|w| {
            if w.get() {
                COUNT.with(|c| c.set(c.get() + 1));
            }
        });
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize) {
    COUNT.with(|c| c.set(0));
    WATCHING.with(|w| w.set(true));
    let out = f();
    WATCHING.with(|w| w.set(false));
    (out, COUNT.with(|c| c.get()))
}

/// UMD-like pairs: rectangles and discs of classes 1..8 on background,
/// predictions shifted with a false blob, some ignore pixels (255).
fn pairs() -> Vec<(Array2<u16>, Array2<u16>)> {
    (0..12)
        .map(|i| {
            let (h, w) = (96, 128);
            let gt = Array2::from_shape_fn((h, w), |(r, c)| {
                let (dr, dc) = (r as i64 - 40 - i, c as i64 - 60);
                if dr * dr + dc * dc < 300 {
                    1 + (i % 7) as u16
                } else if (10..30).contains(&r) && (5..40).contains(&c) {
                    2
                } else if r == 90 && c < 10 {
                    255
                } else {
                    0
                }
            });
            let pred = Array2::from_shape_fn((h, w), |(r, c)| {
                let v = gt[[r.saturating_sub(2), c.saturating_sub(1 + i as usize % 3)]];
                if (70..80).contains(&r) && (100..110).contains(&c) {
                    3
                } else if v == 255 {
                    0
                } else {
                    v
                }
            });
            (gt, pred)
        })
        .collect()
}

#[test]
fn measuring_a_pair_allocates_only_its_results() {
    let classes = ClassSet::numbered(8)
        .and_then(|c| c.with_ignore(Some(255)))
        .unwrap();
    let params = FbetaParams::default();
    let mut scratch = FbetaScratch::new();
    let pairs = pairs();
    let measure = |scratch: &mut FbetaScratch, metrics, matrix| {
        for (gt, pred) in &pairs {
            measure_pair(
                pred.view(),
                gt.view(),
                &classes,
                metrics,
                &params,
                scratch,
                matrix,
            )
            .unwrap();
        }
    };
    // Warm up: the scratch grows to the largest crop met.
    measure(&mut scratch, MetricSet::default(), false);
    let ((), all) = allocations(|| measure(&mut scratch, MetricSet::default(), false));
    // Two result vectors per pair: counts and F-beta.
    assert_eq!(all, 2 * pairs.len(), "all metrics");
    let jaccard = MetricSet {
        jaccard: true,
        fwb: false,
    };
    let ((), j) = allocations(|| measure(&mut scratch, jaccard, false));
    assert_eq!(j, pairs.len(), "J only");
    let none = MetricSet {
        jaccard: false,
        fwb: false,
    };
    let ((), n) = allocations(|| measure(&mut scratch, none, false));
    assert_eq!(n, 0, "decode-only mode: validation alone");
    // The counter works: a fresh scratch has to grow its buffers.
    let ((), fresh) =
        allocations(|| measure(&mut FbetaScratch::new(), MetricSet::default(), false));
    assert!(fresh > all, "{fresh} allocations with a fresh scratch");
}
