//! Face construction from the simulated arcs, and validation of the result.

use super::clean::Cleaned;
use super::wavefront::{Seg, SimOut};
use robust::{orient2d, Coord};
use std::f64::consts::PI;

type R<T> = Result<T, &'static str>;

fn cc(p: [f64; 3]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

fn ang(d: [f64; 2]) -> f64 {
    d[1].atan2(d[0])
}

/// Follow the unused segments of one face from `start` until `stop` is reached.
/// `segs` are the face's segments `(a, b, used)`.
fn chain(
    segs: &mut [(u32, u32, bool)],
    nodes: &[[f64; 3]],
    prev0: u32,
    start: u32,
    stop: u32,
    out: &mut Vec<u32>,
) -> R<()> {
    let mut prev = prev0;
    let mut cur = start;
    let mut guard = 0;
    while cur != stop {
        guard += 1;
        if guard > segs.len() + 1 {
            return Err("face chain does not close");
        }
        let mut best: Option<usize> = None;
        let mut best_cw = f64::INFINITY;
        let mut n_cand = 0;
        for (k, s) in segs.iter().enumerate() {
            if !s.2 && s.0 == cur {
                n_cand += 1;
                best = Some(k);
            }
        }
        if n_cand == 1 {
            let k = best.unwrap_or(0);
            segs[k].2 = true;
            out.push(cur);
            prev = cur;
            cur = segs[k].1;
            continue;
        }
        best = None;
        let pc = nodes[cur as usize];
        let pp = nodes[prev as usize];
        let back = ang([pp[0] - pc[0], pp[1] - pc[1]]);
        for (k, s) in segs.iter().enumerate() {
            if s.2 || s.0 != cur {
                continue;
            }
            let pn = nodes[s.1 as usize];
            let dir = [pn[0] - pc[0], pn[1] - pc[1]];
            let cw = if dir == [0.0, 0.0] || prev == cur {
                0.0
            } else {
                let mut a = back - ang(dir);
                while a <= 0.0 {
                    a += 2.0 * PI;
                }
                while a > 2.0 * PI {
                    a -= 2.0 * PI;
                }
                a
            };
            if best.is_none() || cw < best_cw {
                best = Some(k);
                best_cw = cw;
            }
        }
        let k = best.ok_or("face chain broken")?;
        segs[k].2 = true;
        out.push(cur);
        prev = cur;
        cur = segs[k].1;
    }
    Ok(())
}

fn seg_hit(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> bool {
    let o1 = orient2d(cc(a), cc(b), cc(c));
    let o2 = orient2d(cc(a), cc(b), cc(d));
    let o3 = orient2d(cc(c), cc(d), cc(a));
    let o4 = orient2d(cc(c), cc(d), cc(b));
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0))
        && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0))
    {
        return true;
    }
    let on = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

fn point_in(f: &[u32], nodes: &[[f64; 3]], p: [f64; 2]) -> bool {
    let m = f.len();
    let mut inside = false;
    for i in 0..m {
        let (a, b) = (nodes[f[i] as usize], nodes[f[(i + 1) % m] as usize]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

/// Connect hole cycle `h` (CW) to the face polygon `f` by the shortest zero-width bridge
/// that stays inside the face; the result starts like `f` (edge endpoints first).
fn bridge(f: &[u32], h: &[u32], others: &[Vec<u32>], nodes: &[[f64; 3]]) -> R<Vec<u32>> {
    let mut best: Option<(f64, usize, usize)> = None;
    let segs_of = |p: &[u32]| -> Vec<(u32, u32)> {
        (0..p.len()).map(|i| (p[i], p[(i + 1) % p.len()])).collect()
    };
    let mut all: Vec<(u32, u32)> = segs_of(f).into_iter().chain(segs_of(h)).collect();
    for o in others {
        all.extend(segs_of(o));
    }
    for (i, &hi) in h.iter().enumerate() {
        for (j, &fj) in f.iter().enumerate().skip(1) {
            let (p, q) = (nodes[hi as usize], nodes[fj as usize]);
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            if best.is_some_and(|b| b.0 <= d) || hi == fj {
                continue;
            }
            let ok = all.iter().all(|&(a, b)| {
                a == hi
                    || a == fj
                    || b == hi
                    || b == fj
                    || !seg_hit(p, q, nodes[a as usize], nodes[b as usize])
            });
            let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
            if ok
                && point_in(f, nodes, mid)
                && !point_in(h, nodes, mid)
                && !others.iter().any(|o| point_in(o, nodes, mid))
            {
                best = Some((d, i, j));
            }
        }
    }
    let (_, i, j) = best.ok_or("no bridge to a face hole")?;
    let mut nf = Vec::with_capacity(f.len() + h.len() + 2);
    nf.extend_from_slice(&f[..=j]);
    for q in 0..h.len() {
        nf.push(h[(i + q) % h.len()]);
    }
    nf.push(h[i]);
    nf.extend_from_slice(&f[j..]);
    Ok(nf)
}

fn point_seg_dist(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let u = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
}

/// How far two intersecting segments reach across each other: the smallest distance of
/// an endpoint to the other segment (tiny for numerical grazing at a node).
fn crossing_depth(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    point_seg_dist(a, c, d)
        .min(point_seg_dist(b, c, d))
        .min(point_seg_dist(c, a, b))
        .min(point_seg_dist(d, a, b))
}

fn polygon_area(f: &[u32], nodes: &[[f64; 3]]) -> f64 {
    let m = f.len();
    let mut a = 0.0;
    for i in 0..m {
        let (p, q) = (nodes[f[i] as usize], nodes[f[(i + 1) % m] as usize]);
        a += p[0] * q[1] - p[1] * q[0];
    }
    0.5 * a
}

/// Build one face per cleaned edge (cleaned node indices) and validate everything.
pub(crate) fn build_and_validate(cl: &Cleaned, sim: &SimOut, tol_h: f64) -> R<Vec<Vec<u32>>> {
    let n = cl.pts.len();
    let nl = sim.lines.len();
    let nodes = &sim.nodes;
    for nd in nodes {
        if !(nd[0].is_finite() && nd[1].is_finite() && nd[2].is_finite()) || nd[2] < -tol_h {
            return Err("non-finite node");
        }
    }
    // segments grouped by face
    // counting sort by face
    let mut start = vec![0usize; nl + 1];
    for s in &sim.segs {
        if s.face as usize >= nl {
            return Err("bad face id");
        }
        if s.a != s.b {
            start[s.face as usize + 1] += 1;
        }
    }
    for i in 0..nl {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut segs: Vec<Seg> = vec![
        Seg {
            face: 0,
            a: 0,
            b: 0
        };
        start[nl]
    ];
    for s in &sim.segs {
        if s.a != s.b {
            segs[fill[s.face as usize]] = *s;
            fill[s.face as usize] += 1;
        }
    }
    let mut buf: Vec<(u32, u32, bool)> = Vec::new();
    let mut faces: Vec<Vec<u32>> = Vec::with_capacity(n);
    let mut vfaces: Vec<(usize, Vec<u32>)> = Vec::new();
    for e in 0..nl {
        buf.clear();
        buf.extend(
            segs[start[e]..start[e + 1]]
                .iter()
                .map(|s| (s.a, s.b, false)),
        );
        if e < n {
            let (s, t) = (e as u32, cl.next(e) as u32);
            let mut f = vec![s];
            chain(&mut buf, nodes, s, t, s, &mut f)?;
            // extra cycles are holes of the face (a faster edge flowed around other faces,
            // possible with unequal weights): bridge them into one weakly simple polygon
            let mut holes: Vec<Vec<u32>> = Vec::new();
            while let Some(k) = buf.iter().position(|x| !x.2) {
                if holes.len() >= 16 {
                    break;
                }
                let (a, b) = (buf[k].0, buf[k].1);
                buf[k].2 = true;
                let mut h = vec![a];
                chain(&mut buf, nodes, a, b, a, &mut h)?;
                if !(polygon_area(&h, nodes) < 0.0) {
                    return Err("face with a second outer cycle");
                }
                holes.push(h);
            }
            for q in 0..holes.len() {
                f = bridge(&f, &holes[q], &holes[q + 1..], nodes)?;
            }
            if buf.iter().any(|x| !x.2) {
                if crate::skeleton::debug_enabled() {
                    eprintln!("face {e}: chain {f:?}, segs {buf:?}");
                    for x in buf.iter() {
                        eprintln!(
                            "   {} {:?} -> {} {:?}",
                            x.0, nodes[x.0 as usize], x.1, nodes[x.1 as usize]
                        );
                    }
                }
                return Err("unused face segments");
            }
            faces.push(f);
        } else {
            // virtual faces: any number of closed cycles
            while let Some(k) = buf.iter().position(|x| !x.2) {
                let (a, b) = (buf[k].0, buf[k].1);
                buf[k].2 = true;
                let mut f = vec![a];
                chain(&mut buf, nodes, a, b, a, &mut f)?;
                vfaces.push((e, f));
            }
        }
    }
    // (a) chain cancellation: all face boundaries minus the polygon boundary must cancel
    let mut keys: Vec<(u32, u32, i32)> = Vec::with_capacity(segs.len() + 2 * n);
    let add = |a: u32, b: u32, keys: &mut Vec<(u32, u32, i32)>| {
        if a < b {
            keys.push((a, b, 1));
        } else if b < a {
            keys.push((b, a, -1));
        }
    };
    for (e, f) in faces.iter().enumerate() {
        for i in 0..f.len() {
            add(f[i], f[(i + 1) % f.len()], &mut keys);
        }
        add(cl.next(e) as u32, e as u32, &mut keys);
    }
    for (_, f) in &vfaces {
        for i in 0..f.len() {
            add(f[i], f[(i + 1) % f.len()], &mut keys);
        }
    }
    keys.sort_unstable_by_key(|k| (k.0, k.1));
    let mut i = 0;
    while i < keys.len() {
        let mut s = 0;
        let mut j = i;
        while j < keys.len() && keys[j].0 == keys[i].0 && keys[j].1 == keys[i].1 {
            s += keys[j].2;
            j += 1;
        }
        if s != 0 {
            return Err("face boundaries do not cancel");
        }
        i = j;
    }
    // (d) heights, (b) simple CCW faces, (c) areas
    let mut total = 0.0;
    // crossings shallower than this are numerical grazing of near-coincident nodes
    let tol_cross = 1e-8 * cl.scale;
    let check_heights = |f: &[u32], e: usize, c: f64| -> R<()> {
        let ln = &sim.lines[e];
        for &k in f {
            let p = nodes[k as usize];
            let d = ln.n[0] * p[0] + ln.n[1] * p[1] - c;
            if (d - ln.w * p[2]).abs() > tol_h * (1.0 + ln.w) {
                return Err("node height disagrees with its face");
            }
        }
        Ok(())
    };
    for (e, f) in faces.iter().enumerate() {
        let ln = &sim.lines[e];
        let p0 = cl.pts[e];
        check_heights(f, e, ln.n[0] * p0[0] + ln.n[1] * p0[1])?;
        let a = polygon_area(f, nodes);
        total += a;
        if cl.w[e] > 0.0 {
            if !(a > 0.0) {
                return Err("face not CCW");
            }
            let m = f.len();
            for i in 0..m {
                let (a0, a1) = (f[i], f[(i + 1) % m]);
                for j in i + 2..m {
                    if i == 0 && j == m - 1 {
                        continue;
                    }
                    let (b0, b1) = (f[j], f[(j + 1) % m]);
                    if a0 == b0 || a0 == b1 || a1 == b0 || a1 == b1 {
                        continue;
                    }
                    let (p0, p1, q0, q1) = (
                        nodes[a0 as usize],
                        nodes[a1 as usize],
                        nodes[b0 as usize],
                        nodes[b1 as usize],
                    );
                    if seg_hit(p0, p1, q0, q1) && crossing_depth(p0, p1, q0, q1) > tol_cross {
                        if crate::skeleton::debug_enabled() {
                            eprintln!("face {e} not simple: {f:?} segs {a0}-{a1} x {b0}-{b1}");
                            for &k in f.iter() {
                                eprintln!("   {k}: {:?}", nodes[k as usize]);
                            }
                        }
                        return Err("face not simple");
                    }
                }
            }
        }
    }
    for (e, f) in &vfaces {
        check_heights(f, *e, sim.lines[*e].c)?;
        total += polygon_area(f, nodes);
    }
    let area = cl.area();
    if !((total - area).abs() <= 1e-9 * area.abs() + 1e-12 * cl.scale * cl.scale) {
        return Err("face areas do not add up");
    }
    check_erosion(cl, nodes, tol_h)?;
    Ok(faces)
}

/// (e) With equal weights `w`, the wavefront at time `t` lies inside the erosion of the
/// polygon by `w t`: no skeleton node may be closer to an edge than `w t`. This catches
/// a consistent but wrong roof, e.g. a near-antiparallel vertex that shot past an event.
/// `O(nodes × edges)`, like one step of the simulation.
fn check_erosion(cl: &Cleaned, nodes: &[[f64; 3]], tol_h: f64) -> R<()> {
    let n = cl.pts.len();
    let w = cl.w[0];
    if !(w > 0.0) || cl.w.iter().any(|&x| x != w) {
        return Ok(());
    }
    let segs: Vec<([f64; 3], [f64; 3])> = (0..n)
        .map(|i| {
            let (a, b) = (cl.pts[i], cl.pts[cl.next(i)]);
            ([a[0], a[1], 0.0], [b[0], b[1], 0.0])
        })
        .collect();
    for p in &nodes[n..] {
        let reach = w * p[2] - tol_h;
        if reach <= 0.0 {
            continue;
        }
        if segs.iter().any(|&(a, b)| point_seg_dist(*p, a, b) < reach) {
            return Err("node inside the erosion of the polygon");
        }
    }
    Ok(())
}
