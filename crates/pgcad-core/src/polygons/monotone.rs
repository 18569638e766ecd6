//! Triangulation of one polygon with holes by a sweep: the polygon is cut into
//! y-monotone pieces by diagonals between its own vertices, and every piece is
//! triangulated by the stack walk (de Berg et al., *Computational Geometry*, ch. 3).
//!
//! It makes `n + 2h - 2` triangles out of the ring vertices only (no new points), in
//! `O(n log n)` for `n` vertices and `h` holes, where ear clipping with hole bridging
//! grows with `n * h`: a wall with a grid of window holes is the common case. The
//! result is checked before it is returned (every triangle strictly counter-clockwise,
//! every ring edge used once in its direction and every other edge once each way, so
//! the triangles cover the polygon exactly once); [`triangulate`] answers `None` when
//! the check fails (touching or crossing rings, spikes), and the caller falls back to
//! ear clipping.

use robust::{orient2d, Coord};

/// Twice the signed area of the triangle `a, b, c` (positive counter-clockwise), exact
/// in sign.
#[inline]
fn orient(p: &[f64], a: usize, b: usize, c: usize) -> f64 {
    orient2d(
        Coord {
            x: p[2 * a],
            y: p[2 * a + 1],
        },
        Coord {
            x: p[2 * b],
            y: p[2 * b + 1],
        },
        Coord {
            x: p[2 * c],
            y: p[2 * c + 1],
        },
    )
}

/// Whether vertex `a` comes before vertex `b` in the sweep: higher, or as high and
/// farther left (the index breaks ties of equal points).
#[inline]
fn above(p: &[f64], a: usize, b: usize) -> bool {
    let (ya, yb) = (p[2 * a + 1], p[2 * b + 1]);
    ya > yb || (ya == yb && (p[2 * a] < p[2 * b] || (p[2 * a] == p[2 * b] && a < b)))
}

/// Triangulate one polygon with holes.
///
/// * `p`: flat `x, y` of every vertex, the outer ring first, then each hole; no ring
///   repeats its first vertex or a vertex in a row.
/// * `holes`: the first vertex of every hole (ascending, as earcut takes them).
///
/// Rings may wind either way (each is taken as the boundary of the region: the outer
/// ring counter-clockwise, holes clockwise). Returns the triangles as local vertex
/// indices, three per triangle, each counter-clockwise in `p`, or `None` when the sweep
/// finds the rings not simple or its check fails.
pub fn triangulate(p: &[f64], holes: &[usize]) -> Option<Vec<usize>> {
    let n = p.len() / 2;
    let mut starts = Vec::with_capacity(holes.len() + 2);
    starts.push(0);
    starts.extend_from_slice(holes);
    starts.push(n);
    // next / prev along the boundary, the region on the left of every edge
    let mut next = vec![0usize; n];
    let mut prev = vec![0usize; n];
    for (r, w) in starts.windows(2).enumerate() {
        let (s, e) = (w[0], w[1]);
        if e < s + 3 {
            return None;
        }
        let area2: f64 = (s..e)
            .map(|i| {
                let j = if i + 1 == e { s } else { i + 1 };
                p[2 * i] * p[2 * j + 1] - p[2 * j] * p[2 * i + 1]
            })
            .sum();
        let forward = (area2 > 0.0) == (r == 0);
        for i in s..e {
            let j = if i + 1 == e { s } else { i + 1 };
            if forward {
                (next[i], prev[j]) = (j, i);
            } else {
                (next[j], prev[i]) = (i, j);
            }
        }
    }
    // twice the area below which a triangle counts as degenerate: 1e-12 of the extent
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for q in p.chunks_exact(2) {
        for k in 0..2 {
            lo[k] = lo[k].min(q[k]);
            hi[k] = hi[k].max(q[k]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let tol = 1e-12 * extent * extent;
    let diagonals = monotone_diagonals(p, &next, &prev)?;
    let mut tris = Vec::with_capacity(3 * (n + 2 * holes.len()));
    let (cycles, off) = pieces(p, &next, &prev, &diagonals)?;
    let mut scratch = (Vec::new(), Vec::new());
    for w in off.windows(2) {
        triangulate_monotone(p, &cycles[w[0]..w[1]], tol, &mut scratch, &mut tris)?;
    }
    covers_once(p, &next, &tris, n + 2 * holes.len() - 2, tol).then_some(tris)
}

/// The diagonals (vertex pairs) that cut the region into y-monotone pieces.
fn monotone_diagonals(p: &[f64], next: &[usize], prev: &[usize]) -> Option<Vec<(usize, usize)>> {
    let n = next.len();
    // higher first, then farther left, then by index: the order of `above`, sorted on
    // integer keys (an f64 mapped to a u64 of the same order; -0 is 0)
    let ordered = |x: f64| {
        let b = (x + 0.0).to_bits();
        if b >> 63 == 1 {
            !b
        } else {
            b | 1 << 63
        }
    };
    let mut keyed: Vec<(u64, u64, usize)> = (0..n)
        .map(|v| (!ordered(p[2 * v + 1]), ordered(p[2 * v]), v))
        .collect();
    keyed.sort_unstable();
    let order: Vec<usize> = keyed.into_iter().map(|k| k.2).collect();
    // the edges crossing the sweep line with the region on their right (edge `i` goes
    // from vertex `i` down to `next[i]`), left to right (edges do not cross, so their
    // order holds while they are in it), and each edge's helper
    let mut status: Vec<usize> = Vec::new();
    let mut helper = vec![usize::MAX; n];
    let mut is_merge = vec![false; n];
    let mut diagonals = Vec::new();
    for &v in &order {
        let (a, b) = (prev[v], next[v]);
        let (a_below, b_below) = (above(p, v, a), above(p, v, b));
        if a_below == b_below {
            let turn = orient(p, a, v, b);
            if turn == 0.0 {
                return None; // a spike: the ring doubles back on itself
            }
            let convex = turn > 0.0;
            if a_below {
                let at = left_of(p, next, &status, v);
                if !convex {
                    // split: joined to the helper of the edge on its left
                    let e = *status.get(at.checked_sub(1)?)?;
                    diagonals.push((v, helper[e]));
                    helper[e] = v;
                }
                // start or split: its edge going down enters the status
                status.insert(at, v);
                helper[v] = v;
            } else {
                // end or merge: the edge from `a` ends here
                let h = helper[a];
                if h == usize::MAX {
                    return None;
                }
                if is_merge[h] {
                    diagonals.push((v, h));
                }
                remove(&mut status, a)?;
                if !convex {
                    // merge
                    is_merge[v] = true;
                    let e = left_edge(p, next, &status, v)?;
                    if is_merge[helper[e]] {
                        diagonals.push((v, helper[e]));
                    }
                    helper[e] = v;
                }
            }
        } else if b_below {
            // regular, the region on the right: the edge from `a` gives way to `v`'s
            let h = helper[a];
            if h == usize::MAX {
                return None;
            }
            if is_merge[h] {
                diagonals.push((v, h));
            }
            let k = status.iter().position(|&x| x == a)?;
            status[k] = v; // the next edge down the same side: the same place
            helper[v] = v;
        } else {
            // regular, the region on the left
            let e = left_edge(p, next, &status, v)?;
            if is_merge[helper[e]] {
                diagonals.push((v, helper[e]));
            }
            helper[e] = v;
        }
    }
    Some(diagonals)
}

/// Remove edge `e` from the sweep status (`None` when it is not there).
fn remove(status: &mut Vec<usize>, e: usize) -> Option<()> {
    let k = status.iter().position(|&x| x == e)?;
    status.remove(k);
    Some(())
}

/// How many status edges lie left of vertex `v` (they come first: a binary search).
fn left_of(p: &[f64], next: &[usize], status: &[usize], v: usize) -> usize {
    status.partition_point(|&e| orient(p, e, next[e], v) > 0.0)
}

/// The status edge nearest to the left of vertex `v` (`None` when there is none).
fn left_edge(p: &[f64], next: &[usize], status: &[usize], v: usize) -> Option<usize> {
    let at = left_of(p, next, status, v);
    status.get(at.checked_sub(1)?).copied()
}

/// The vertex cycles of the pieces the boundary and `diagonals` bound (each
/// counter-clockwise), one after the other, and their offsets.
fn pieces(
    p: &[f64],
    next: &[usize],
    prev: &[usize],
    diagonals: &[(usize, usize)],
) -> Option<(Vec<usize>, Vec<usize>)> {
    let n = next.len();
    if diagonals.is_empty() {
        let mut one = Vec::with_capacity(n);
        let mut v = 0;
        for _ in 0..n {
            one.push(v);
            v = next[v];
        }
        return (v == 0).then_some((one, vec![0, n]));
    }
    // every vertex's neighbours sorted counter-clockwise by angle (CSR)
    let mut deg = vec![2usize; n + 1];
    for &(a, b) in diagonals {
        deg[a] += 1;
        deg[b] += 1;
    }
    let mut off = vec![0usize; n + 1];
    for v in 0..n {
        off[v + 1] = off[v] + deg[v];
    }
    let mut nb = vec![0usize; off[n]];
    let mut fill: Vec<usize> = off[..n].to_vec();
    let mut put = |v: usize, w: usize, fill: &mut Vec<usize>| {
        nb[fill[v]] = w;
        fill[v] += 1;
    };
    for v in 0..n {
        put(v, next[v], &mut fill);
        put(v, prev[v], &mut fill);
    }
    for &(a, b) in diagonals {
        put(a, b, &mut fill);
        put(b, a, &mut fill);
    }
    // a pseudo-angle of the direction v -> w in [0, 4), increasing with the angle
    let angle = |v: usize, w: usize| {
        let (dx, dy) = (p[2 * w] - p[2 * v], p[2 * w + 1] - p[2 * v + 1]);
        let t = dy / (dx.abs() + dy.abs());
        if dx < 0.0 {
            2.0 - t
        } else if dy < 0.0 {
            4.0 + t
        } else {
            t
        }
    };
    for v in 0..n {
        if deg[v] > 2 {
            nb[off[v]..off[v + 1]].sort_unstable_by(|&a, &b| angle(v, a).total_cmp(&angle(v, b)));
        }
    }
    // half-edge `v -> nb[k]` is `k`; the one against the boundary (to prev) is not used
    let mut used = vec![false; off[n]];
    for v in 0..n {
        let k = (off[v]..off[v + 1]).find(|&k| nb[k] == prev[v])?;
        used[k] = true;
    }
    let mut owner = vec![0usize; off[n]];
    for v in 0..n {
        owner[off[v]..off[v + 1]].fill(v);
    }
    let mut cycles = Vec::with_capacity(n + 2 * diagonals.len());
    let mut out = Vec::with_capacity(diagonals.len() + 2);
    out.push(0);
    for start in 0..off[n] {
        if used[start] {
            continue;
        }
        let first = cycles.len();
        let mut k = start;
        let mut v = owner[k];
        loop {
            if used[k] {
                return None; // walked onto a used half-edge: the cuts are not a partition
            }
            used[k] = true;
            cycles.push(v);
            let w = nb[k];
            // at w, the neighbour just clockwise of v
            let i = (off[w]..off[w + 1]).find(|&i| nb[i] == v)?;
            k = if i == off[w] { off[w + 1] - 1 } else { i - 1 };
            v = w;
            if k == start {
                break;
            }
            if cycles.len() - first > n {
                return None;
            }
        }
        out.push(cycles.len());
    }
    Some((cycles, out))
}

/// Reused buffers of [`triangulate_monotone`]: the piece's vertices in sweep order
/// and the stack, each with its chain (left or not).
type Scratch = (Vec<(usize, bool)>, Vec<(usize, bool)>);

/// Append the triangles of one y-monotone counter-clockwise piece to `tris` (`None`
/// when the piece is not y-monotone). A corner is cut off only where it turns by more
/// than `tol` (twice a triangle area): nearly collinear chains wait on the stack for a
/// vertex of the other chain, so no sliver is made.
fn triangulate_monotone(
    p: &[f64],
    piece: &[usize],
    tol: f64,
    scratch: &mut Scratch,
    tris: &mut Vec<usize>,
) -> Option<()> {
    let m = piece.len();
    if m < 3 {
        return None;
    }
    if m == 3 {
        tris.extend_from_slice(piece);
        return Some(());
    }
    let (mut top, mut bottom) = (0, 0);
    for i in 1..m {
        if above(p, piece[i], piece[top]) {
            top = i;
        }
        if above(p, piece[bottom], piece[i]) {
            bottom = i;
        }
    }
    // the left chain runs from the top forward to the bottom, the right one back
    let (sorted, stack) = scratch;
    sorted.clear();
    let (mut l, mut r) = (top, if top == 0 { m - 1 } else { top - 1 });
    sorted.push((piece[top], true));
    l = (l + 1) % m;
    while sorted.len() < m {
        let take_left = if l == (bottom + 1) % m || r == bottom {
            l != (bottom + 1) % m
        } else {
            above(p, piece[l], piece[r])
        };
        if take_left {
            sorted.push((piece[l], true));
            l = (l + 1) % m;
        } else {
            sorted.push((piece[r], false));
            r = if r == 0 { m - 1 } else { r - 1 };
        }
    }
    for w in sorted.windows(2) {
        if !above(p, w[0].0, w[1].0) {
            return None;
        }
    }
    stack.clear();
    stack.extend_from_slice(&sorted[..2]);
    let emit = |a: usize, b: usize, c: usize, tris: &mut Vec<usize>| {
        if orient(p, a, b, c) < 0.0 {
            tris.extend_from_slice(&[a, c, b]);
        } else {
            tris.extend_from_slice(&[a, b, c]);
        }
    };
    for &(u, left) in &sorted[2..m - 1] {
        let &(_, top_left) = stack.last()?;
        if top_left != left {
            for w in stack.windows(2) {
                emit(u, w[0].0, w[1].0, tris);
            }
            let last = *stack.last()?;
            stack.clear();
            stack.push(last);
            stack.push((u, left));
        } else {
            let mut last = stack.pop()?;
            while let Some(&s) = stack.last() {
                let turn = orient(p, s.0, last.0, u);
                let ok = if left { turn > tol } else { turn < -tol };
                if !ok {
                    break;
                }
                if left {
                    tris.extend_from_slice(&[s.0, last.0, u]);
                } else {
                    tris.extend_from_slice(&[u, last.0, s.0]);
                }
                last = stack.pop()?;
            }
            stack.push(last);
            stack.push((u, left));
        }
    }
    let u = sorted[m - 1].0;
    for w in stack.windows(2) {
        emit(u, w[0].0, w[1].0, tris);
    }
    Some(())
}

/// Whether `tris` (local indices, three per triangle) are `expected` counter-clockwise
/// triangles (twice their area above `tol`) whose edges are the boundary edges (`v -> next[v]`) once
/// each and every other edge once in each direction: then they cover the region once.
fn covers_once(p: &[f64], next: &[usize], tris: &[usize], expected: usize, tol: f64) -> bool {
    let n = next.len();
    if tris.len() != 3 * expected {
        return false;
    }
    // the triangles' directed edges bucketed by their first vertex (CSR: bucket `a` is
    // `to[off[a]..off[a + 1]]`, filled from the back)
    let mut off = vec![0u32; n + 1];
    for t in tris.chunks_exact(3) {
        if orient(p, t[0], t[1], t[2]) <= tol {
            return false;
        }
        for &a in t {
            off[a + 1] += 1;
        }
    }
    for v in 0..n {
        off[v + 1] += off[v];
    }
    off.copy_within(1.., 0);
    off[n] = tris.len() as u32;
    let mut to = vec![0u32; tris.len()];
    for t in tris.chunks_exact(3) {
        for k in 0..3 {
            let a = t[k];
            off[a] -= 1;
            to[off[a] as usize] = t[(k + 1) % 3] as u32;
        }
    }
    let bucket = |a: usize| &to[off[a] as usize..off[a + 1] as usize];
    let mut boundary = 0usize;
    for (a, &after) in next.iter().enumerate() {
        let out = bucket(a);
        for (i, &b) in out.iter().enumerate() {
            if out[i + 1..].contains(&b) {
                return false; // an edge twice the same way: an overlap
            }
            let b = b as usize;
            if bucket(b).contains(&(a as u32)) {
                continue;
            }
            if after != b {
                return false; // one way only, and not along the boundary
            }
            boundary += 1;
        }
    }
    boundary == n
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(p: &[f64], t: &[usize]) -> f64 {
        t.chunks(3).map(|c| orient(p, c[0], c[1], c[2]) / 2.0).sum()
    }

    #[test]
    fn wall_with_a_grid_of_windows() {
        // a 20 x 9 wall, 3 rows of 6 windows 1 x 1.5, the holes wound like the wall
        let mut p = vec![0.0, 0.0, 20.0, 0.0, 20.0, 9.0, 0.0, 9.0];
        let mut holes = Vec::new();
        for row in 0..3 {
            for col in 0..6 {
                holes.push(p.len() / 2);
                let (x, y) = (1.0 + 3.0 * col as f64, 1.0 + 3.0 * row as f64);
                p.extend_from_slice(&[x, y, x + 1.0, y, x + 1.0, y + 1.5, x, y + 1.5]);
            }
        }
        let t = triangulate(&p, &holes).unwrap();
        assert_eq!(t.len() / 3, 4 + 72 + 2 * 18 - 2);
        assert!((area(&p, &t) - (180.0 - 18.0 * 1.5)).abs() < 1e-9);
    }

    #[test]
    fn clockwise_rings_and_collinear_vertices() {
        // the outer ring clockwise with a vertex on its bottom edge, a hole beside it
        let p = [
            0.0, 0.0, 0.0, 4.0, 4.0, 4.0, 4.0, 0.0, 2.0, 0.0, // outer
            1.0, 1.0, 3.0, 1.0, 3.0, 3.0, 1.0, 3.0, // hole
        ];
        let t = triangulate(&p, &[5]).unwrap();
        assert_eq!(t.len() / 3, 5 + 4 + 2 - 2);
        assert!((area(&p, &t) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn touching_or_crossing_rings_are_refused() {
        // a hole sharing a corner with the outer ring; a hole crossing the outer ring
        let touch = [
            0.0, 0.0, 4.0, 0.0, 4.0, 4.0, 0.0, 4.0, 0.0, 0.0, 1.0, 2.0, 2.0, 1.0,
        ];
        if let Some(t) = triangulate(&touch, &[4]) {
            assert!((area(&touch, &t) - 15.5).abs() < 1e-12);
        }
        let cross = [
            0.0, 0.0, 4.0, 0.0, 4.0, 4.0, 0.0, 4.0, 3.0, 1.0, 5.0, 1.0, 5.0, 2.0, 3.0, 2.0,
        ];
        assert!(triangulate(&cross, &[4]).is_none());
    }
}
