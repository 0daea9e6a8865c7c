//! The label types a decoded mask holds (8-bit masks stay 8-bit, never
//! widened), and the slot table of the one pass over a pair: every id is a
//! class `0..classes`, the ignore id (slot `classes`) or invalid (slot
//! `classes + 1`).

/// A label sample: `u8` (8-bit PNGs, read as they are stored) or `u16`.
pub(crate) trait Label: Copy + Eq + Send + Sync + 'static {
    /// The id as an index.
    fn id(self) -> usize;
    /// The label of id `id`; `None` when this type cannot hold it.
    fn of_id(id: usize) -> Option<Self>;
}

impl Label for u8 {
    #[inline(always)]
    fn id(self) -> usize {
        usize::from(self)
    }
    #[inline(always)]
    fn of_id(id: usize) -> Option<Self> {
        u8::try_from(id).ok()
    }
}

impl Label for u16 {
    #[inline(always)]
    fn id(self) -> usize {
        usize::from(self)
    }
    #[inline(always)]
    fn of_id(id: usize) -> Option<Self> {
        u16::try_from(id).ok()
    }
}

/// The slot of every id: `< classes` a class (classes first, as the
/// confusion counts have always ranked them), then the ignore id, then
/// invalid. For `u8` labels the pass reads a 256-entry table instead of
/// branching per pixel.
#[derive(Debug, Clone)]
pub(crate) struct Slots {
    classes: usize,
    ignore: usize,
    /// `table[id]` for the 256 ids of an 8-bit mask.
    table: [u32; 256],
}

impl Slots {
    /// The slots of `classes` classes with ignore id `ignore`.
    pub(crate) fn new(classes: usize, ignore: Option<u16>) -> Self {
        let ignore = ignore.map_or(usize::MAX, usize::from);
        let mut s = Self {
            classes,
            ignore,
            table: [0; 256],
        };
        for id in 0..256 {
            s.table[id] = s.slot_of(id) as u32;
        }
        s
    }

    /// The number of classes.
    pub(crate) fn classes(&self) -> usize {
        self.classes
    }

    /// The slot of id `v` (computed).
    #[inline(always)]
    fn slot_of(&self, v: usize) -> usize {
        if v < self.classes {
            v
        } else if v == self.ignore {
            self.classes
        } else {
            self.classes + 1
        }
    }

    /// Whether `l` is the ignore id (even where a class shares it: the
    /// confusion counts rank it a class, F-beta never judges its pixels).
    #[inline(always)]
    pub(crate) fn is_ignore<L: Label>(&self, l: L) -> bool {
        l.id() == self.ignore
    }

    /// The slot of a label: by table for `u8`, computed for `u16`.
    #[inline(always)]
    pub(crate) fn slot<L: Label>(&self, l: L) -> usize {
        let v = l.id();
        if std::mem::size_of::<L>() == 1 {
            self.table[v & 0xff] as usize
        } else {
            self.slot_of(v)
        }
    }
}
