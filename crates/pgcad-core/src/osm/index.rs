//! Finding node and way ids among the decoded blocks of a PBF file, without a merged
//! copy of the file's nodes and ways ([`PartIndex`], [`Nodes`]).

use super::{degrees, Part};

/// Where an id is among blocks of sorted ids (a block's nodes or ways), by bisection:
/// the runs of a file sorted by id (as PBF files are: the `Sort.Type_then_ID` feature) are
/// used in place; other files get one sorted table (the last of a repeated id wins, as a
/// map insert would).
pub(super) enum PartIndex {
    /// `(first id, last id, block)` of each block's strictly increasing run, increasing.
    Runs(Vec<(i64, i64, u32)>),
    /// `(id, block, position)` sorted by id.
    Table(Vec<(i64, u32, u32)>),
}

impl PartIndex {
    /// `(first id, last id, block)` of each block when every block's ids strictly
    /// increase and so do the blocks' runs; None otherwise.
    pub(super) fn runs<T>(
        blocks: &[T],
        ids: impl Fn(&T) -> &[i64],
    ) -> Option<Vec<(i64, i64, u32)>> {
        let mut runs: Vec<(i64, i64, u32)> = Vec::new();
        for (p, block) in blocks.iter().enumerate() {
            let v = ids(block);
            let (Some(&a), Some(&b)) = (v.first(), v.last()) else {
                continue;
            };
            if !v.windows(2).all(|w| w[0] < w[1]) || runs.last().is_some_and(|r| r.1 >= a) {
                return None;
            }
            runs.push((a, b, u32::try_from(p).expect("blocks")));
        }
        Some(runs)
    }

    pub(super) fn new<T>(blocks: &[T], ids: impl Fn(&T) -> &[i64]) -> Self {
        if let Some(runs) = Self::runs(blocks, &ids) {
            return Self::Runs(runs);
        }
        let mut table: Vec<(i64, u32, u32)> = Vec::new();
        for (p, block) in blocks.iter().enumerate() {
            let p = u32::try_from(p).expect("blocks");
            table.extend(
                ids(block)
                    .iter()
                    .enumerate()
                    .map(|(i, &id)| (id, p, u32::try_from(i).expect("block size"))),
            );
        }
        table.sort_by_key(|e| e.0); // stable: the last of equal ids stays last
        Self::Table(table)
    }

    /// `(block, position)` of `id`.
    pub(super) fn find<T>(
        &self,
        blocks: &[T],
        ids: impl Fn(&T) -> &[i64],
        id: i64,
    ) -> Option<(usize, usize)> {
        match self {
            Self::Runs(runs) => {
                let r = runs.partition_point(|r| r.0 <= id).checked_sub(1)?;
                let (_, last, p) = runs[r];
                if id > last {
                    return None;
                }
                let p = p as usize;
                let v = ids(&blocks[p]);
                gallop(v, interpolated(v, id), id, &|&x| x).map(|i| (p, i))
            }
            Self::Table(table) => {
                let hi = table.partition_point(|e| e.0 <= id);
                let e = table.get(hi.checked_sub(1)?)?;
                (e.0 == id).then_some((e.1 as usize, e.2 as usize))
            }
        }
    }
}

/// Where the runs of sorted blocks are by id: the ids from the first run's first to
/// the last run's last cut into a few buckets per run (`2^shift` ids each), each with
/// the first run that ends at or after its start. An id's run is then among the one or
/// two from its bucket's to the next's, found without the dozen dependent, mispredicted
/// steps of a bisection of all runs (a tenth of the time of locating a way's nodes).
pub(super) struct RunBuckets {
    min: i64,
    shift: u32,
    first: Vec<u32>,
}

impl RunBuckets {
    pub(super) fn new(runs: &[(i64, i64, u32)]) -> Self {
        let (Some(a), Some(z)) = (runs.first(), runs.last()) else {
            return Self {
                min: 0,
                shift: 0,
                first: vec![0],
            };
        };
        let span = z.1.abs_diff(a.0); // (ids a.0 ..= z.1: span + 1 of them)
        let want = (4 * runs.len()) as u64;
        let mut shift = 0;
        while (span >> shift) >= want {
            shift += 1;
        }
        let n = usize::try_from(span >> shift).expect("a few buckets per run") + 1;
        let first = (0..=n)
            .map(|b| {
                let lo = a.0.saturating_add_unsigned((b as u64) << shift);
                let r = if b == n {
                    runs.len() // (past the last id)
                } else {
                    runs.partition_point(|r| r.1 < lo)
                };
                u32::try_from(r).expect("blocks")
            })
            .collect();
        Self {
            min: a.0,
            shift,
            first,
        }
    }

    /// The run of `runs` (those this was made of) whose range holds `id`.
    #[inline]
    pub(super) fn run_of(&self, runs: &[(i64, i64, u32)], id: i64) -> Option<usize> {
        if id < self.min {
            return None;
        }
        let b = usize::try_from(id.abs_diff(self.min) >> self.shift).ok()?;
        let hi = *self.first.get(b + 1)? as usize;
        let lo = self.first[b] as usize;
        // the first run ending at or after `id` is in lo..=hi (the bucket's start is at
        // or before `id`, the next one's after it)
        let near = runs.get(lo..=hi.min(runs.len().checked_sub(1)?))?;
        let r = lo + near.partition_point(|r| r.1 < id);
        let run = runs.get(r)?;
        (run.0 <= id).then_some(r)
    }
}

/// One block's node locations.
pub(super) struct NodeBlock {
    ids: Vec<i64>,
    locs: Vec<(i32, i32)>,
    /// Whether `ids` are `ids[0], ids[0] + 1, ...` (strictly increasing, no gap): the
    /// position of an id in range is then its offset from the first, no search (a file
    /// renumbered densely; found for the blocks of a sorted file).
    dense: bool,
}

impl NodeBlock {
    fn new(ids: Vec<i64>, locs: Vec<(i32, i32)>) -> Self {
        Self {
            ids,
            locs,
            dense: false,
        }
    }

    /// The position of `id`, which is within the block's range (its first to its last
    /// id), searched from the hint's position (the hint moves to it).
    #[inline]
    fn position_in_range(&self, id: i64, hint: &mut Hint) -> Option<usize> {
        if self.dense {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let i = id.wrapping_sub(self.ids[0]) as usize; // (in range: 0..len)
            hint.pos = i;
            return Some(i);
        }
        hint.next_or_search(&self.ids, id, |&x| x)
    }
}

fn node_ids(b: &NodeBlock) -> &[i64] {
    &b.ids
}

/// Where the last node found was (for [`Nodes::locate_near`]).
#[derive(Clone, Copy, Default)]
pub(super) struct Hint {
    block: usize,
    pos: usize,
}

impl Hint {
    /// The position of `id` in `items` (sorted by `key`): the one after the last found
    /// first, else by a search outward from it; the hint moves to it.
    fn next_or_search<T>(
        &mut self,
        items: &[T],
        id: i64,
        key: impl Fn(&T) -> i64,
    ) -> Option<usize> {
        let next = self.pos + 1;
        let i = if items.get(next).is_some_and(|x| key(x) == id) {
            next
        } else {
            gallop(items, self.pos, id, &key)?
        };
        self.pos = i;
        Some(i)
    }
}

/// Where `id` would be in the sorted ids `v` if they were spread evenly between the
/// first and the last: a block's ids are mostly dense, so the guess is mostly a few
/// places off, and [`gallop`] from there touches a few cache lines instead of the dozen
/// a bisection of a block reads, each likely a cache miss.
fn interpolated(v: &[i64], id: i64) -> usize {
    let (Some(&a), Some(&z)) = (v.first(), v.last()) else {
        return 0;
    };
    if id <= a || z <= a {
        return 0;
    }
    if id >= z {
        return v.len() - 1;
    }
    #[allow(
        clippy::cast_precision_loss,
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss
    )]
    let guess = ((id - a) as f64 / (z - a) as f64 * (v.len() - 1) as f64) as usize;
    guess.min(v.len() - 1)
}

/// The position of `id` in `items` (sorted by `key`), searched outward from `from` in
/// steps of 1, 2, 4, ... then by bisection between the last two: `O(log d)` for an item
/// `d` places away. A way's nodes are mostly numbered together, and the way that follows
/// mostly uses the nodes after them: the node that closes a ring is a few places back,
/// the next way's first node a few places on, so the search stays in a few cache lines
/// where a bisection of the whole block would not.
fn gallop<T>(items: &[T], from: usize, id: i64, key: &impl Fn(&T) -> i64) -> Option<usize> {
    let n = items.len();
    if n == 0 {
        return None;
    }
    let from = from.min(n - 1);
    let at = key(&items[from]);
    let (lo, hi) = if id == at {
        return Some(from);
    } else if id > at {
        let (mut lo, mut step) = (from + 1, 1);
        loop {
            let probe = from + step;
            if probe >= n {
                break (lo, n);
            }
            if key(&items[probe]) >= id {
                break (lo, probe + 1);
            }
            (lo, step) = (probe + 1, step * 2);
        }
    } else {
        let (mut hi, mut step) = (from, 1);
        loop {
            if step > from {
                break (0, hi);
            }
            let probe = from - step;
            if key(&items[probe]) <= id {
                break (probe, hi);
            }
            (hi, step) = (probe, step * 2);
        }
    };
    items[lo..hi]
        .binary_search_by_key(&id, key)
        .ok()
        .map(|i| lo + i)
}

/// The file's node locations: the blocks as they are when sorted by id, else one sorted
/// copy.
pub(super) enum Nodes {
    /// The blocks, their runs (`(first id, last id, block)`) and where those are.
    Blocks(Vec<NodeBlock>, Vec<(i64, i64, u32)>, RunBuckets),
    Sorted(Vec<(i64, i32, i32)>),
}

impl Nodes {
    /// The node locations taken out of `parts`.
    pub(super) fn new(parts: &mut [Part]) -> Self {
        let mut blocks: Vec<NodeBlock> = parts
            .iter_mut()
            .map(|p| {
                NodeBlock::new(
                    std::mem::take(&mut p.node_ids),
                    std::mem::take(&mut p.node_locs),
                )
            })
            .collect();
        match PartIndex::runs(&blocks, node_ids) {
            Some(runs) => {
                // (the runs strictly increase: a run without a gap spans its length)
                for b in &mut blocks {
                    if let (Some(&a), Some(&z)) = (b.ids.first(), b.ids.last()) {
                        b.dense = usize::try_from(z.wrapping_sub(a))
                            .is_ok_and(|d| d.checked_add(1) == Some(b.ids.len()));
                    }
                }
                let buckets = RunBuckets::new(&runs);
                Self::Blocks(blocks, runs, buckets)
            }
            None => {
                let mut nodes: Vec<(i64, i32, i32)> = blocks
                    .into_iter()
                    .flat_map(|b| b.ids.into_iter().zip(b.locs))
                    .map(|(id, (x, y))| (id, x, y))
                    .collect();
                nodes.sort_unstable_by_key(|n| n.0);
                nodes.dedup_by_key(|n| n.0);
                Self::Sorted(nodes)
            }
        }
    }

    /// The location of node `id`.
    #[cfg(test)]
    pub(super) fn locate(&self, id: i64) -> Option<(i32, i32)> {
        self.locate_near(id, &mut Hint::default())
    }

    /// [`Self::locate`], looking first where the last node found through `hint` was: the
    /// nodes of a way are mostly numbered together (often one after the other), so the
    /// search of the blocks, and often the one within the block, is skipped.
    pub(super) fn locate_near(&self, id: i64, hint: &mut Hint) -> Option<(i32, i32)> {
        match self {
            Self::Blocks(blocks, runs, buckets) => {
                if let Some(b) = blocks.get(hint.block) {
                    // the blocks' runs do not overlap: within this block's range it is here
                    if b.ids.first().is_some_and(|&a| a <= id)
                        && b.ids.last().is_some_and(|&z| id <= z)
                    {
                        let i = b.position_in_range(id, hint)?;
                        return Some(b.locs[i]);
                    }
                }
                let p = runs[buckets.run_of(runs, id)?].2 as usize;
                let b = &blocks[p];
                hint.block = p;
                if !b.dense {
                    hint.pos = interpolated(&b.ids, id);
                }
                let i = b.position_in_range(id, hint)?;
                Some(b.locs[i])
            }
            Self::Sorted(nodes) => {
                let i = hint.next_or_search(nodes, id, |n| n.0)?;
                Some((nodes[i].1, nodes[i].2))
            }
        }
    }

    /// Whether the located nodes among `refs` have a bounding box that misses `bbox`.
    pub(super) fn outside(&self, bbox: Option<[f64; 4]>, refs: impl Iterator<Item = i64>) -> bool {
        let Some(q) = bbox else { return false };
        let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
        let mut hint = Hint::default();
        for r in refs {
            if let Some((x, y)) = self.locate_near(r, &mut hint) {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
        x0 <= x1
            && (degrees(x1) < q[0]
                || degrees(x0) > q[2]
                || degrees(y1) < q[1]
                || degrees(y0) > q[3])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Searched outward from any position, every id is found where a bisection finds
        /// it, and a missing one is not found.
        #[test]
        fn galloping_finds_what_bisection_finds(
            mut ids in proptest::collection::vec(-50i64..50, 0..40),
            from in 0usize..45,
            queries in proptest::collection::vec(-55i64..55, 1..20),
        ) {
            ids.sort_unstable();
            ids.dedup();
            for q in queries {
                let expected = ids.binary_search(&q).ok();
                prop_assert_eq!(gallop(&ids, from, q, &|&x| x), expected);
                prop_assert_eq!(gallop(&ids, interpolated(&ids, q), q, &|&x| x), expected);
            }
        }
    }

    proptest! {
        /// The bucketed runs give the run a bisection of all runs gives, for ids in,
        /// between, before and after the runs, at any spread (huge gaps included).
        #[test]
        fn run_buckets_find_what_bisection_finds(
            cuts in proptest::collection::vec((0i64..1000, 0i64..5, 0u32..3), 0..30),
            far in proptest::bool::ANY,
            queries in proptest::collection::vec(-20i64..40_000, 1..40),
        ) {
            // strictly increasing, disjoint runs; with `far`, a gap of ~2^62 after the first
            let (mut runs, mut at) = (Vec::new(), -10i64);
            for (i, (gap, len, _)) in cuts.iter().enumerate() {
                at += gap + 1;
                if far && i == 1 {
                    at += 1 << 62;
                }
                runs.push((at, at + len, u32::try_from(i).unwrap()));
                at += len;
            }
            let b = RunBuckets::new(&runs);
            let expect = |id: i64| {
                let r = runs.partition_point(|r| r.0 <= id).checked_sub(1)?;
                (id <= runs[r].1).then_some(r)
            };
            let mut ids = queries.clone();
            ids.extend(runs.iter().flat_map(|r| [r.0, r.1, r.1 + 1, r.0 - 1]));
            ids.extend([i64::MIN, i64::MAX, at, (1 << 62) + 5]);
            for id in ids {
                prop_assert_eq!(b.run_of(&runs, id), expect(id), "{}", id);
            }
        }
    }

    fn block(ids: &[i64]) -> NodeBlock {
        NodeBlock::new(
            ids.to_vec(),
            ids.iter()
                .map(|&i| (i32::try_from(i).unwrap(), 0))
                .collect(),
        )
    }

    #[test]
    fn sorted_blocks_are_searched_in_place() {
        let blocks = [block(&[1, 3, 5]), block(&[]), block(&[8, 9])];
        let index = PartIndex::new(&blocks, node_ids);
        assert!(matches!(index, PartIndex::Runs(_)));
        let find = |id| index.find(&blocks, node_ids, id);
        assert_eq!(find(3), Some((0, 1)));
        assert_eq!(find(9), Some((2, 1)));
        for missing in [0, 2, 6, 7, 10] {
            assert_eq!(find(missing), None, "{missing}");
        }
    }

    #[test]
    fn unsorted_blocks_get_a_table_where_the_last_repeat_wins() {
        // blocks out of order, one unsorted within, and id 5 twice
        let blocks = [block(&[7, 5]), block(&[1, 5])];
        let index = PartIndex::new(&blocks, node_ids);
        assert!(matches!(index, PartIndex::Table(_)));
        let find = |id| index.find(&blocks, node_ids, id);
        assert_eq!(find(7), Some((0, 0)));
        assert_eq!(find(5), Some((1, 1)));
        assert_eq!(find(1), Some((1, 0)));
        assert_eq!(find(6), None);
        // overlapping runs of sorted blocks are not searched in place either
        let blocks = [block(&[1, 5]), block(&[4, 6])];
        assert!(matches!(
            PartIndex::new(&blocks, node_ids),
            PartIndex::Table(_)
        ));
    }

    #[test]
    fn a_hint_finds_what_a_search_finds() {
        let mut parts: Vec<Part> = [vec![1, 2, 3, 7], vec![], vec![8, 10, 11]]
            .into_iter()
            .map(|ids: Vec<i64>| Part {
                node_locs: ids
                    .iter()
                    .map(|&i| (i32::try_from(i).unwrap(), 2))
                    .collect(),
                node_ids: ids,
                ..Part::default()
            })
            .collect();
        let nodes = Nodes::new(&mut parts);
        assert!(matches!(nodes, Nodes::Blocks(..)));
        let mut hint = Hint::default();
        for id in [2, 3, 7, 8, 10, 9, 11, 1, 12, 0, 3, 10] {
            assert_eq!(nodes.locate_near(id, &mut hint), nodes.locate(id), "{id}");
            let expected = [1, 2, 3, 7, 8, 10, 11]
                .contains(&id)
                .then(|| (i32::try_from(id).unwrap(), 2));
            assert_eq!(nodes.locate(id), expected, "{id}");
        }
    }

    #[test]
    fn unsorted_nodes_are_located_from_one_sorted_copy() {
        let mut parts: Vec<Part> = [vec![9, 2], vec![4]]
            .into_iter()
            .map(|ids: Vec<i64>| Part {
                node_locs: ids
                    .iter()
                    .map(|&i| (i32::try_from(i).unwrap(), 1))
                    .collect(),
                node_ids: ids,
                ..Part::default()
            })
            .collect();
        let nodes = Nodes::new(&mut parts);
        assert!(matches!(nodes, Nodes::Sorted(_)));
        assert!(parts.iter().all(|p| p.node_ids.is_empty()));
        assert_eq!(nodes.locate(2), Some((2, 1)));
        assert_eq!(nodes.locate(9), Some((9, 1)));
        assert_eq!(nodes.locate(3), None);
        let mut hint = Hint::default();
        for id in [2, 4, 9, 3, 2, 10] {
            assert_eq!(nodes.locate_near(id, &mut hint), nodes.locate(id), "{id}");
        }
        assert!(!nodes.outside(Some([0.0, 0.0, 1.0, 1.0]), [2, 4].into_iter()));
        assert!(nodes.outside(Some([1.0, 1.0, 2.0, 2.0]), [2, 4].into_iter()));
    }
}
