//! An extract cut into tiles: each feature given to every tile whose box meets the box of
//! its located points, and the extract reordered tile by tile ([`cut_tiles`]), on every
//! core, for the tile cache of a tiled run (`pgcad.scale.cache`).

use rayon::prelude::*;

use super::{degrees, read_pbf, Extract, MISSING};
use crate::buffers;
use crate::error::{CoreError, Result};

/// [`read_pbf`] (no bbox) cut into the tiles of `boxes` ([`cut_tiles`]): the extract
/// reordered tile by tile, and where its features went.
///
/// # Errors
/// Those of [`read_pbf`] and [`cut_tiles`].
pub fn read_pbf_tiles(path: &str, keys: &[&str], boxes: &[[f64; 4]]) -> Result<(Extract, TileCut)> {
    check_boxes(boxes)?;
    let mut x = read_pbf(path, keys, None)?;
    let cut = cut_tiles(&mut x, boxes)?;
    Ok((x, cut))
}

/// Features (or rows) handled by one task of the parallel loops.
const CHUNK: usize = 1 << 14;

/// Where the features of an extract went ([`cut_tiles`]).
#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct TileCut {
    /// The rows of every tile, tile after tile (each tile's in the file's order): their
    /// positions in the reordered extract.
    pub tile_rows: Vec<usize>,
    /// Tile `t`'s rows are `tile_rows[tile_starts[t]..tile_starts[t + 1]]`.
    pub tile_starts: Vec<usize>,
    /// Features with no location (no located node, no ring): in no tile.
    pub unlocated: usize,
}

/// The box `(min_lon, min_lat, max_lon, max_lat)` in degrees of the located points of
/// feature `i` (its way's nodes, its relation's rings `rings`), None when it has none. The degrees of the fixed-point
/// extremes: the box of the points in degrees, exactly.
fn feature_box(x: &Extract, i: usize, rings: impl Iterator<Item = usize>) -> Option<[f64; 4]> {
    let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
    let mut add = |pts: &[i32]| {
        for p in pts.chunks_exact(2) {
            if p[0] != MISSING {
                (x0, y0, x1, y1) = (x0.min(p[0]), y0.min(p[1]), x1.max(p[0]), y1.max(p[1]));
            }
        }
    };
    add(&x.coords[2 * x.point_offsets[i]..2 * x.point_offsets[i + 1]]);
    for r in rings {
        add(&x.ring_coords[2 * x.ring_offsets[r]..2 * x.ring_offsets[r + 1]]);
    }
    (x0 <= x1).then(|| [degrees(x0), degrees(y0), degrees(x1), degrees(y1)])
}

/// A uniform grid of the tile boxes, for finding the tiles a box meets.
struct TileGrid {
    x0: f64,
    y0: f64,
    cw: f64,
    ch: f64,
    nx: usize,
    ny: usize,
    /// Cell `c`'s tiles are `tiles[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
    tiles: Vec<u32>,
}

impl TileGrid {
    fn new(boxes: &[[f64; 4]]) -> Self {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        let (mut w, mut h) = (0.0, 0.0);
        for b in boxes {
            (x0, y0, x1, y1) = (x0.min(b[0]), y0.min(b[1]), x1.max(b[2]), y1.max(b[3]));
            (w, h) = (w + (b[2] - b[0]), h + (b[3] - b[1]));
        }
        #[allow(clippy::cast_precision_loss)]
        let n = boxes.len().max(1) as f64;
        // cells about the size of a tile, at most 2^10 a side
        let side = |span: f64, mean: f64| -> usize {
            if span > 0.0 && mean > 0.0 {
                #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
                let k = (span / mean).ceil() as usize;
                k.clamp(1, 1 << 10)
            } else {
                1
            }
        };
        let (nx, ny) = (side(x1 - x0, w / n), side(y1 - y0, h / n));
        #[allow(clippy::cast_precision_loss)]
        let (cw, ch) = ((x1 - x0) / nx as f64, (y1 - y0) / ny as f64);
        let mut g = Self {
            x0,
            y0,
            cw,
            ch,
            nx,
            ny,
            starts: vec![0; nx * ny + 1],
            tiles: Vec::new(),
        };
        let cells: Vec<Vec<usize>> = boxes.iter().map(|b| g.cells(b).collect()).collect();
        for cs in &cells {
            for &c in cs {
                g.starts[c + 1] += 1;
            }
        }
        for c in 0..nx * ny {
            g.starts[c + 1] += g.starts[c];
        }
        let mut at = g.starts.clone();
        g.tiles = vec![0; g.starts[nx * ny]];
        for (t, cs) in cells.iter().enumerate() {
            for &c in cs {
                g.tiles[at[c]] = u32::try_from(t).expect("tiles");
                at[c] += 1;
            }
        }
        g
    }

    /// The cell index of `v` along one axis (monotonic in `v`, clamped to the grid).
    fn cell(v: f64, origin: f64, size: f64, n: usize) -> usize {
        if size > 0.0 {
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let k = ((v - origin) / size).floor().max(0.0) as usize;
            k.min(n - 1)
        } else {
            0
        }
    }

    /// The cells a box overlaps: a tile registered in them and a box meeting it share
    /// the cell of the corner of their intersection (the cell index is monotonic).
    fn cells(&self, b: &[f64; 4]) -> impl Iterator<Item = usize> + '_ {
        let (cx0, cx1) = (
            Self::cell(b[0], self.x0, self.cw, self.nx),
            Self::cell(b[2], self.x0, self.cw, self.nx),
        );
        let (cy0, cy1) = (
            Self::cell(b[1], self.y0, self.ch, self.ny),
            Self::cell(b[3], self.y0, self.ch, self.ny),
        );
        (cy0..=cy1).flat_map(move |cy| (cx0..=cx1).map(move |cx| cy * self.nx + cx))
    }

    /// The tiles of `boxes` (this grid's) that `b` meets (touching counts), increasing,
    /// into `out` (cleared first).
    fn meeting(&self, boxes: &[[f64; 4]], b: &[f64; 4], out: &mut Vec<u32>) {
        out.clear();
        for c in self.cells(b) {
            for &t in &self.tiles[self.starts[c]..self.starts[c + 1]] {
                let q = &boxes[t as usize];
                if q[0] <= b[2] && b[0] <= q[2] && q[1] <= b[3] && b[1] <= q[3] {
                    out.push(t);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// `values` (`width` per row, rows `offsets`) gathered in the row order `order`: the new
/// offsets and values, filled on every core.
fn gather_csr<T: Copy + Default + Send + Sync>(
    offsets: &[usize],
    values: &[T],
    width: usize,
    order: &[usize],
) -> (Vec<usize>, Vec<T>) {
    let mut new_off = Vec::with_capacity(order.len() + 1);
    new_off.push(0);
    let mut at = 0;
    for &r in order {
        at += offsets[r + 1] - offsets[r];
        new_off.push(at);
    }
    // (huge pages advised: a fault per 2 MiB, not per 4 KiB, of a region's arrays)
    let mut out = buffers::filled(width * at, T::default());
    let mut pieces: Vec<(&mut [T], &[usize])> = Vec::new();
    let mut rest: &mut [T] = &mut out;
    for (k, rows) in order.chunks(CHUNK).enumerate() {
        let a = k * CHUNK;
        let len = width * (new_off[a + rows.len()] - new_off[a]);
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
        pieces.push((head, rows));
        rest = tail;
    }
    pieces.into_par_iter().for_each(|(dst, rows)| {
        let mut o = 0;
        for &r in rows {
            let src = &values[width * offsets[r]..width * offsets[r + 1]];
            dst[o..o + src.len()].copy_from_slice(src);
            o += src.len();
        }
    });
    (new_off, out)
}

/// `values` (one per row) in the row order `order`, on every core.
fn gather<T: Copy + Send + Sync>(values: &[T], order: &[usize]) -> Vec<T> {
    // (written where reserved, huge pages advised: first touched by the threads that
    // fill it, no zeroing pass)
    let mut out = buffers::with_capacity(order.len());
    out.par_extend(order.par_iter().map(|&r| values[r]));
    out
}

/// Reorder the features of `x` as `order` (a permutation of its rows) lists them, each
/// relation's rings after it as before.
/// (`position[r]`: where row `r` is in `order`).
fn reorder(x: &mut Extract, order: &[usize], position: &[usize]) {
    x.kind = gather(&x.kind, order);
    x.id = gather(&x.id, order);
    x.closed = gather(&x.closed, order);
    x.n_nodes = gather(&x.n_nodes, order);
    x.missing = gather(&x.missing, order);
    x.cut = gather(&x.cut, order);
    x.assembled = gather(&x.assembled, order);
    let (toff, kc) = gather_csr(&x.tag_offsets, &x.key_codes, 1, order);
    x.key_codes = kc;
    x.value_codes = gather_csr(&x.tag_offsets, &x.value_codes, 1, order).1;
    x.tag_offsets = toff;
    let (poff, pts) = gather_csr(&x.point_offsets, &x.coords, 2, order);
    x.coords = pts;
    x.point_offsets = poff;
    // the rings of each row, rows in the new order (a row's rings lie together: the
    // reader writes them relation by relation)
    let n = x.kind.len();
    let mut ring_start = vec![usize::MAX; n + 1];
    let mut ring_count = vec![0usize; n];
    for (r, &f) in x.ring_feature.iter().enumerate() {
        if ring_count[f] == 0 {
            ring_start[f] = r;
        }
        ring_count[f] += 1;
    }
    let mut ring_order = Vec::with_capacity(x.ring_feature.len());
    let mut ring_feature = Vec::with_capacity(x.ring_feature.len());
    let sorted = x.ring_feature.windows(2).all(|w| w[0] <= w[1]);
    if sorted {
        for (k, &f) in order.iter().enumerate() {
            for r in ring_start[f]..ring_start[f].wrapping_add(ring_count[f]) {
                ring_order.push(r);
                ring_feature.push(k);
            }
        }
    } else {
        // (not the reader's order: each row's rings in their order, found by a sort)
        let mut rings: Vec<usize> = (0..x.ring_feature.len()).collect();
        rings.sort_by_key(|&r| position[x.ring_feature[r]]);
        ring_feature = rings.iter().map(|&r| position[x.ring_feature[r]]).collect();
        ring_order = rings;
    }
    let (roff, rc) = gather_csr(&x.ring_offsets, &x.ring_coords, 2, &ring_order);
    x.ring_coords = rc;
    x.ring_offsets = roff;
    x.ring_feature = ring_feature;
}

/// One chunk's cut: its `(feature, tile)` pairs in feature order, each feature's first
/// tile (the number of tiles: none), and how many of its features have no location.
type ChunkCut = (Vec<(u32, u32)>, Vec<u32>, usize);

/// The features of the pairs of `chunks` by tile, then feature (a counting sort of the
/// pairs in feature order), and where each of the `t` tiles' run starts.
fn pairs_by_tile(chunks: &[ChunkCut], t: usize) -> (Vec<usize>, Vec<u32>) {
    let mut tile_starts = vec![0usize; t + 1];
    for (pairs, _, _) in chunks {
        for &(_, tile) in pairs {
            tile_starts[tile as usize + 1] += 1;
        }
    }
    for k in 0..t {
        tile_starts[k + 1] += tile_starts[k];
    }
    let mut at = tile_starts.clone();
    let mut tile_feature = vec![0u32; tile_starts[t]];
    for (pairs, _, _) in chunks {
        for &(f, tile) in pairs {
            tile_feature[at[tile as usize]] = f;
            at[tile as usize] += 1;
        }
    }
    (tile_starts, tile_feature)
}

/// The `n` rows of `chunks` by their first tile (a stable counting sort; those in none
/// of the `t` tiles last), and each row's place in that order.
fn rows_by_first_tile(chunks: &[ChunkCut], t: usize, n: usize) -> (Vec<usize>, Vec<usize>) {
    let mut first_starts = vec![0usize; t + 2];
    for (_, first, _) in chunks {
        for &f in first {
            first_starts[f as usize + 1] += 1;
        }
    }
    for k in 0..=t {
        first_starts[k + 1] += first_starts[k];
    }
    let mut order = vec![0usize; n];
    let mut position = vec![0usize; n];
    let mut i = 0;
    for (_, first, _) in chunks {
        for &f in first {
            let slot = &mut first_starts[f as usize];
            order[*slot] = i;
            position[i] = *slot;
            *slot += 1;
            i += 1;
        }
    }
    (order, position)
}

/// Refuse tile boxes that are not finite or have their minimum above their maximum.
pub(super) fn check_boxes(boxes: &[[f64; 4]]) -> Result<()> {
    match boxes
        .iter()
        .position(|b| !b.iter().all(|v| v.is_finite()) || b[0] > b[2] || b[1] > b[3])
    {
        Some(i) => Err(CoreError::invalid(
            "boxes",
            format!(
                "box {i} is {:?}: every tile box must be finite, its minimum at most its maximum",
                boxes[i]
            ),
        )),
        None => Ok(()),
    }
}

/// Cut the extract `x` into the tiles of `boxes` (`(min_lon, min_lat, max_lon, max_lat)`
/// each, in degrees): every feature goes to each tile whose box meets the box of its
/// located points (touching counts; a feature with no location goes to none), and the
/// extract is reordered tile by tile (each feature with the first tile it is in,
/// features in no tile last; file order within), so that a tile's rows, and its earlier
/// neighbours' (the halo), lie together.
///
/// The same pairs as `pgcad.spatial.box_pairs` of the features' boxes against the
/// tiles', and the same order as `pgcad.scale.cache` made of them, on every core.
///
/// # Errors
/// [`CoreError::Invalid`] naming `boxes` when a box is not finite or has its minimum
/// above its maximum, or there are more than `u32::MAX` tiles.
///
/// # Examples
/// ```
/// use pgcad_core::osm::{cut_tiles, Extract};
/// // two ways: one at (1, 1)-(2, 2) degrees, one with no located node
/// let mut x = Extract {
///     kind: vec![0, 0],
///     id: vec![7, 8],
///     tag_offsets: vec![0, 0, 0],
///     point_offsets: vec![0, 2, 3],
///     coords: vec![10_000_000, 10_000_000, 20_000_000, 20_000_000, i32::MIN, i32::MIN],
///     closed: vec![false; 2],
///     n_nodes: vec![2, 1],
///     missing: vec![0, 1],
///     cut: vec![0; 2],
///     assembled: vec![false; 2],
///     ring_offsets: vec![0],
///     ..Extract::default()
/// };
/// let cut = cut_tiles(&mut x, &[[3.0, 3.0, 4.0, 4.0], [2.0, 0.0, 3.0, 1.0]]).unwrap();
/// assert_eq!(cut.tile_starts, [0, 0, 1]);
/// assert_eq!((cut.tile_rows, cut.unlocated), (vec![0], 1));
/// ```
pub fn cut_tiles(x: &mut Extract, boxes: &[[f64; 4]]) -> Result<TileCut> {
    check_boxes(boxes)?;
    let n_tiles = u32::try_from(boxes.len())
        .map_err(|_| CoreError::invalid("boxes", "more than 2^32 - 1 tiles"))?;
    let n = x.kind.len();
    if u32::try_from(n).is_err() {
        return Err(CoreError::invalid("x", "more than 2^32 - 1 features"));
    }
    // the rings of each relation (the reader's order: rings relation by relation)
    let mut rings_of: Vec<(usize, usize)> = vec![(0, 0); n];
    for (r, &f) in x.ring_feature.iter().enumerate() {
        let e = &mut rings_of[f];
        if e.1 == 0 {
            e.0 = r;
        }
        e.1 = r + 1;
    }
    let contiguous = x
        .ring_feature
        .iter()
        .enumerate()
        .all(|(r, &f)| rings_of[f].0 <= r && r < rings_of[f].1)
        && x.ring_feature.windows(2).all(|w| w[0] <= w[1]);
    let mut ring_lists: Vec<Vec<usize>> = Vec::new();
    if !contiguous {
        ring_lists = vec![Vec::new(); n];
        for (r, &f) in x.ring_feature.iter().enumerate() {
            ring_lists[f].push(r);
        }
    }
    let grid = TileGrid::new(boxes);
    let xr: &Extract = x;
    // per chunk of features: (feature, tile) pairs in feature order, each feature's
    // first tile (`n_tiles`: none), and how many have no location
    let starts: Vec<usize> = (0..n).step_by(CHUNK).collect();
    let chunks: Vec<ChunkCut> = starts
        .par_iter()
        .map(|&a| {
            let (mut pairs, mut first, mut unlocated) = (Vec::new(), Vec::new(), 0);
            let mut hit = Vec::new();
            for i in a..(a + CHUNK).min(n) {
                let b = if contiguous {
                    let (r0, r1) = rings_of[i];
                    feature_box(xr, i, r0..r1)
                } else {
                    feature_box(xr, i, ring_lists[i].iter().copied())
                };
                let Some(b) = b else {
                    unlocated += 1;
                    first.push(n_tiles);
                    continue;
                };
                grid.meeting(boxes, &b, &mut hit);
                first.push(hit.first().copied().unwrap_or(n_tiles));
                let f = u32::try_from(i).expect("rows");
                pairs.extend(hit.iter().map(|&t| (f, t)));
            }
            (pairs, first, unlocated)
        })
        .collect();
    drop((rings_of, ring_lists));
    // the pairs by tile, then feature, and the rows by their first tile: two counting
    // sorts, one on each core
    let ((tile_starts, tile_feature), (order, position)) = rayon::join(
        || pairs_by_tile(&chunks, boxes.len()),
        || rows_by_first_tile(&chunks, boxes.len(), n),
    );
    let unlocated = chunks.iter().map(|c| c.2).sum();
    drop(chunks);
    let tile_rows: Vec<usize> = tile_feature
        .par_iter()
        .map(|&f| position[f as usize])
        .collect();
    drop(tile_feature);
    reorder(x, &order, &position);
    Ok(TileCut {
        tile_rows,
        tile_starts,
        unlocated,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// An extract of ways with the given points (`None`: a missing node) and one
    /// relation per entry of `rels` with those rings, in the given ring order.
    fn extract(ways: &[Vec<Option<(i32, i32)>>], rels: &[(usize, Vec<(i32, i32)>)]) -> Extract {
        let mut x = Extract {
            tag_offsets: vec![0],
            point_offsets: vec![0],
            ring_offsets: vec![0],
            ..Extract::default()
        };
        let n = ways.len() + rels.iter().map(|r| r.0 + 1).max().unwrap_or(0);
        x.strings = (0..=n).map(|i| i.to_string()).collect();
        for i in 0..n {
            x.kind.push(u8::from(i >= ways.len()));
            x.id.push(i64::try_from(i).unwrap() * 10);
            x.key_codes.push(u32::try_from(i).unwrap());
            x.value_codes.push(u32::try_from(i).unwrap() + 1);
            x.tag_offsets.push(x.key_codes.len());
            for p in ways.get(i).into_iter().flatten() {
                let (a, b) = p.unwrap_or((MISSING, MISSING));
                x.coords.extend([a, b]);
            }
            x.point_offsets.push(x.coords.len() / 2);
            x.closed.push(false);
            x.n_nodes.push(1);
            x.missing.push(0);
            x.cut.push(0);
            x.assembled.push(i >= ways.len());
        }
        for (r, pts) in rels {
            x.ring_feature.push(ways.len() + r);
            for &(a, b) in pts {
                x.ring_coords.extend([a, b]);
            }
            x.ring_offsets.push(x.ring_coords.len() / 2);
        }
        x
    }

    /// The box of the located points of row `i` (ways' and rings'), brute force.
    fn brute_box(x: &Extract, i: usize) -> Option<[f64; 4]> {
        let mut pts: Vec<(i32, i32)> = x.coords[2 * x.point_offsets[i]..2 * x.point_offsets[i + 1]]
            .chunks(2)
            .map(|c| (c[0], c[1]))
            .collect();
        for (r, &f) in x.ring_feature.iter().enumerate() {
            if f == i {
                let c = &x.ring_coords[2 * x.ring_offsets[r]..2 * x.ring_offsets[r + 1]];
                pts.extend(c.chunks(2).map(|c| (c[0], c[1])));
            }
        }
        pts.retain(|p| p.0 != MISSING);
        let xs = pts.iter().map(|p| p.0);
        let ys = pts.iter().map(|p| p.1);
        Some([
            degrees(xs.clone().min()?),
            degrees(ys.clone().min()?),
            degrees(xs.max()?),
            degrees(ys.max()?),
        ])
    }

    fn point() -> impl Strategy<Value = (i32, i32)> {
        (0i32..100, 0i32..100).prop_map(|(a, b)| (a * 1_000_000, b * 1_000_000))
    }

    proptest! {
        /// Every feature goes to exactly the tiles its box meets (touching counts), the
        /// rows are reordered by their first tile (file order within, those in no tile
        /// last), and the reordered extract holds the same rows (tags, points, rings).
        #[test]
        fn cut_tiles_is_the_brute_force_cut(
            ways in proptest::collection::vec(
                proptest::collection::vec(proptest::option::weighted(0.8, point()), 0..4), 0..25),
            rels in proptest::collection::vec(
                (0usize..4, proptest::collection::vec(point(), 1..4)), 0..6),
            tiles in proptest::collection::vec((point(), 0i32..40, 0i32..40), 0..12),
        ) {
            let boxes: Vec<[f64; 4]> = tiles
                .iter()
                .map(|&((a, b), w, h)| {
                    let (a, b) = (degrees(a), degrees(b));
                    [a, b, a + f64::from(w) / 10.0, b + f64::from(h) / 10.0]
                })
                .collect();
            let x = extract(&ways, &rels);
            let n = x.kind.len();
            let mut y = x.clone();
            let cut = cut_tiles(&mut y, &boxes).unwrap();
            // the brute force: pairs by tile then row, first tiles, the order
            let bx: Vec<Option<[f64; 4]>> = (0..n).map(|i| brute_box(&x, i)).collect();
            let meets = |i: usize, t: usize| bx[i].is_some_and(|b| {
                let q = boxes[t];
                q[0] <= b[2] && b[0] <= q[2] && q[1] <= b[3] && b[1] <= q[3]
            });
            let first: Vec<usize> = (0..n)
                .map(|i| (0..boxes.len()).find(|&t| meets(i, t)).unwrap_or(boxes.len()))
                .collect();
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by_key(|&i| first[i]);
            let mut position = vec![0; n];
            for (k, &i) in order.iter().enumerate() {
                position[i] = k;
            }
            let mut rows = Vec::new();
            let mut starts = vec![0];
            for t in 0..boxes.len() {
                rows.extend((0..n).filter(|&i| meets(i, t)).map(|i| position[i]));
                starts.push(rows.len());
            }
            prop_assert_eq!(&cut.tile_rows, &rows);
            prop_assert_eq!(&cut.tile_starts, &starts);
            prop_assert_eq!(cut.unlocated, bx.iter().filter(|b| b.is_none()).count());
            for (k, &i) in order.iter().enumerate() {
                prop_assert_eq!(y.id[k], x.id[i]);
                prop_assert_eq!(y.tags(k), x.tags(i));
                prop_assert_eq!(
                    &y.coords[2 * y.point_offsets[k]..2 * y.point_offsets[k + 1]],
                    &x.coords[2 * x.point_offsets[i]..2 * x.point_offsets[i + 1]]
                );
                prop_assert_eq!(brute_box(&y, k), bx[i]);
                // the rings of the row, in their order
                let rings = |e: &Extract, row: usize| -> Vec<Vec<i32>> {
                    (0..e.ring_feature.len())
                        .filter(|&r| e.ring_feature[r] == row)
                        .map(|r| e.ring_coords[2 * e.ring_offsets[r]..2 * e.ring_offsets[r + 1]].to_vec())
                        .collect()
                };
                prop_assert_eq!(rings(&y, k), rings(&x, i));
            }
            prop_assert!(y.ring_feature.windows(2).all(|w| w[0] <= w[1]));
        }
    }

    #[test]
    fn boxes_that_are_not_boxes_are_refused() {
        let mut x = extract(&[], &[]);
        for b in [[0.0, 0.0, f64::NAN, 1.0], [1.0, 0.0, 0.0, 1.0]] {
            let e = cut_tiles(&mut x, &[[0.0, 0.0, 1.0, 1.0], b]).unwrap_err();
            assert!(e.to_string().contains("boxes"), "{e}");
        }
        assert_eq!(
            cut_tiles(&mut x, &[]).unwrap(),
            TileCut {
                tile_starts: vec![0],
                ..TileCut::default()
            }
        );
    }
}
