//! Shared helpers of the skeleton tests (included with `#[path]`/`mod`).
#![allow(dead_code)]

use pgcad_core::skeleton::*;

pub type Ring = Vec<[f64; 2]>;

pub fn rings_to_csr(rings: &[Ring]) -> (Vec<f64>, Vec<usize>) {
    let mut c = vec![];
    let mut o = vec![0];
    for r in rings {
        for p in r {
            c.push(p[0]);
            c.push(p[1]);
        }
        o.push(o.last().unwrap() + r.len());
    }
    (c, o)
}

pub fn ring_area(r: &[[f64; 2]]) -> f64 {
    let n = r.len();
    let o = r[0];
    let q = |i: usize| [r[i % n][0] - o[0], r[i % n][1] - o[1]];
    (0..n)
        .map(|i| q(i)[0] * q(i + 1)[1] - q(i)[1] * q(i + 1)[0])
        .sum::<f64>()
        * 0.5
}

pub fn face_area(sk: &Skeleton, f: &[u32]) -> f64 {
    let m = f.len();
    let o = sk.nodes[f[0] as usize];
    (0..m)
        .map(|i| {
            let (p, q) = (sk.nodes[f[i] as usize], sk.nodes[f[(i + 1) % m] as usize]);
            (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
        })
        .sum::<f64>()
        * 0.5
}

pub fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Ring {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

pub fn hole(mut r: Ring) -> Ring {
    r.reverse();
    r
}

pub fn regular(n: usize, r: f64, cx: f64, cy: f64, phase: f64) -> Ring {
    (0..n)
        .map(|i| {
            let a = phase + std::f64::consts::TAU * i as f64 / n as f64;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect()
}

/// Run and check the independent invariants; returns the status.
pub fn check(name: &str, rings: &[Ring], w: Option<Vec<f64>>) -> u8 {
    let (c, o) = rings_to_csr(rings);
    let n = c.len() / 2;
    let w = w.unwrap_or(vec![1.0; n]);
    let sk = skeleton_polygon(&c, &o, &w);
    if sk.status == STATUS_FAILED {
        eprintln!("{name}: FAILED: {:?}", debug_failure(&c, &o, &w));
        return sk.status;
    }
    if sk.status == STATUS_PERTURBED && std::env::var_os("SKELETON_STRICT").is_some() {
        return STATUS_FAILED;
    }
    if sk.status == STATUS_PERTURBED {
        eprintln!("{name}: perturbed ({:?})", debug_failure(&c, &o, &w));
    }
    assert_eq!(sk.faces.len(), n);
    assert!(sk.nodes.len() >= n);
    for i in 0..n {
        assert_eq!(
            sk.nodes[i],
            [c[2 * i], c[2 * i + 1], 0.0],
            "{name}: input vertex {i}"
        );
    }
    // areas: sum of faces == area of the polygon (abs, orientation fixed by the kernel)
    let scale = {
        let r = &rings[0];
        let ext = r.iter().fold(0.0f64, |m, p| {
            m.max((p[0] - r[0][0]).abs()).max((p[1] - r[0][1]).abs())
        });
        ext.max(1e-300)
    };
    let mut area = 0.0;
    for (k, r) in rings.iter().enumerate() {
        let a = ring_area(r).abs();
        area += if k == 0 { a } else { -a };
    }
    let tot: f64 = sk
        .faces
        .iter()
        .filter(|f| !f.is_empty())
        .map(|f| face_area(&sk, f))
        .sum();
    // cleaning may move vertices by up to CLEAN_TOL * size (near-duplicates merged)
    let perim: f64 = rings
        .iter()
        .map(|r| {
            (0..r.len())
                .map(|i| {
                    (r[i][0] - r[(i + 1) % r.len()][0]).hypot(r[i][1] - r[(i + 1) % r.len()][1])
                })
                .sum::<f64>()
        })
        .sum();
    let ext = rings[0].iter().fold(0.0f64, |m, p| {
        m.max((p[0] - rings[0][0][0]).abs())
            .max((p[1] - rings[0][0][1]).abs())
    });
    let clean_tol = 2.0 * CLEAN_TOL * ext * perim;
    let tol = if sk.status == STATUS_OK {
        1e-9 * area.abs() + 1e-12 * scale * scale + clean_tol
    } else {
        1e-4 * area.abs()
    };
    assert!((tot - area).abs() <= tol, "{name}: area {tot} vs {area}");
    for (e, f) in sk.faces.iter().enumerate() {
        if f.is_empty() {
            continue;
        }
        assert!(f.len() >= 3, "{name}: face {e} too short");
        for &k in f {
            assert!((k as usize) < sk.nodes.len());
        }
        if w[e] > 0.0 {
            // after a perturbation the skeleton nodes are off by ~1e-7 of the size
            let tol = if sk.status == STATUS_OK {
                0.0
            } else {
                1e-5 * scale * scale
            };
            assert!(face_area(&sk, f) > -tol, "{name}: face {e} not CCW");
        }
        // height check against the ORIGINAL edge line
        let (s, t) = (f[0] as usize, f[1] as usize);
        let (ps, pt) = (sk.nodes[s], sk.nodes[t]);
        let (dx, dy) = (pt[0] - ps[0], pt[1] - ps[1]);
        let l = (dx * dx + dy * dy).sqrt();
        if sk.status == STATUS_OK && l > 1e-6 * scale {
            for &k in &f[2..] {
                let p = sk.nodes[k as usize];
                let d = (dx * (p[1] - ps[1]) - dy * (p[0] - ps[0])) / l;
                let we = w[e];
                assert!(
                    (d - we * p[2]).abs() <= 1e-5 * scale,
                    "{name}: face {e} node {k} d={d} t={}",
                    p[2]
                );
            }
        }
    }
    // independent global checks on the skeleton nodes
    if sk.status == STATUS_OK {
        let segs: Vec<([f64; 2], [f64; 2], f64)> = {
            let mut v = vec![];
            let mut g = 0;
            for r in rings {
                for i in 0..r.len() {
                    if !sk.faces[g].is_empty() {
                        v.push((r[i], r[(i + 1) % r.len()], w[g]));
                    }
                    g += 1;
                }
            }
            v
        };
        let seg_dist = |p: [f64; 3], a: [f64; 2], b: [f64; 2]| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let l2 = dx * dx + dy * dy;
            let u = if l2 > 0.0 {
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p[0] - a[0] - u * dx).hypot(p[1] - a[1] - u * dy)
        };
        let unit = w.iter().all(|&x| x == 1.0);
        let convex = rings.len() == 1 && {
            let r = &rings[0];
            let m = r.len();
            let sgn = ring_area(r).signum();
            (0..m).all(|i| {
                let (a, b, c) = (r[(i + m - 1) % m], r[i], r[(i + 1) % m]);
                let cr = sgn * ((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]));
                cr > 0.0 || (cr == 0.0 && w[(i + m - 1) % m] == w[i])
            })
        };
        for p in &sk.nodes[n..] {
            if unit {
                // the straight-skeleton wavefront lies inside the erosion: t <= dist to boundary
                let d = segs
                    .iter()
                    .map(|s| seg_dist(*p, s.0, s.1))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    p[2] <= d + 1e-6 * scale,
                    "{name}: node {p:?} above the distance to the boundary {d}"
                );
            }
            if convex && w.iter().all(|&x| x > 0.0) {
                // convex polygon: the roof is the lower envelope of the edge planes
                let sgn = ring_area(&rings[0]).signum();
                let t = segs
                    .iter()
                    .filter(|s| (s.1[0] - s.0[0]).hypot(s.1[1] - s.0[1]) > 1e-6 * scale)
                    .map(|s| {
                        let (dx, dy) = (s.1[0] - s.0[0], s.1[1] - s.0[1]);
                        let d = sgn * (dx * (p[1] - s.0[1]) - dy * (p[0] - s.0[0])) / dx.hypot(dy);
                        d / s.2
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (t - p[2]).abs() <= 1e-6 * scale,
                    "{name}: convex node {p:?} vs envelope {t}"
                );
            }
        }
    }
    sk.status
}

pub fn noisy(r: Ring, amp: f64, seed: u64) -> Ring {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    r.into_iter()
        .map(|p| {
            let mut q = p;
            for c in q.iter_mut() {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
                *c += u * amp;
            }
            q
        })
        .collect()
}

pub fn weights(n: usize, seed: u64, zeros: bool, ring: &Ring) -> Vec<f64> {
    let mut s = seed ^ 0x1234_5678;
    let mut w = vec![];
    for i in 0..n {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        let mut x = 0.2 + 2.8 * u;
        if zeros && (s >> 7).is_multiple_of(5) {
            // gable only on edges between two convex corners
            let m = ring.len();
            let conv = |k: usize| {
                let (a, b, c) = (ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]);
                (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) > 0.0
            };
            if conv(i) && conv((i + 1) % m) {
                x = 0.0;
            }
        }
        w.push(x);
    }
    if w.iter().all(|&x| x == 0.0) {
        w[0] = 1.0;
    }
    w
}

/// Random 4-connected set of grid cells (no diagonal-only contacts), as rings:
/// outer ring CCW first, then holes CW. `keep_collinear` keeps every grid vertex.
pub fn grid_polygon(
    w: usize,
    h: usize,
    n_cells: usize,
    seed: u64,
    keep_collinear: bool,
) -> Option<Vec<Ring>> {
    let mut s = seed | 1;
    let mut rnd = |m: usize| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % m as u64) as usize
    };
    let mut g = vec![false; w * h];
    let (mut x, mut y) = (w / 2, h / 2);
    g[y * w + x] = true;
    let mut count = 1;
    let mut guard = 0;
    while count < n_cells && guard < 100 * n_cells {
        guard += 1;
        match rnd(4) {
            0 if x + 1 < w => x += 1,
            1 if x > 0 => x -= 1,
            2 if y + 1 < h => y += 1,
            3 if y > 0 => y -= 1,
            _ => {}
        }
        if !g[y * w + x] {
            g[y * w + x] = true;
            count += 1;
        }
    }
    let cell = |x: i64, y: i64| {
        x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h && g[y as usize * w + x as usize]
    };
    // reject diagonal-only contacts (pinched boundaries)
    for yy in -1..h as i64 {
        for xx in -1..w as i64 {
            let (a, b, c, d) = (
                cell(xx, yy),
                cell(xx + 1, yy),
                cell(xx, yy + 1),
                cell(xx + 1, yy + 1),
            );
            if (a && d && !b && !c) || (b && c && !a && !d) {
                return None;
            }
        }
    }
    // directed boundary edges (interior on the left)
    let mut next: std::collections::HashMap<(i64, i64), (i64, i64)> = Default::default();
    for yy in 0..h as i64 {
        for xx in 0..w as i64 {
            if !cell(xx, yy) {
                continue;
            }
            if !cell(xx, yy - 1) {
                next.insert((xx, yy), (xx + 1, yy));
            }
            if !cell(xx + 1, yy) {
                next.insert((xx + 1, yy), (xx + 1, yy + 1));
            }
            if !cell(xx, yy + 1) {
                next.insert((xx + 1, yy + 1), (xx, yy + 1));
            }
            if !cell(xx - 1, yy) {
                next.insert((xx, yy + 1), (xx, yy));
            }
        }
    }
    let mut rings: Vec<Ring> = vec![];
    let mut keys: Vec<(i64, i64)> = next.keys().copied().collect();
    keys.sort();
    let mut used = std::collections::HashSet::new();
    for k in keys {
        if used.contains(&k) {
            continue;
        }
        let mut r: Vec<(i64, i64)> = vec![];
        let mut p = k;
        while used.insert(p) {
            r.push(p);
            p = next[&p];
        }
        let m = r.len();
        let ring: Ring = (0..m)
            .filter(|&i| {
                if keep_collinear {
                    return true;
                }
                let (a, b, c) = (r[(i + m - 1) % m], r[i], r[(i + 1) % m]);
                (b.0 - a.0) * (c.1 - b.1) - (b.1 - a.1) * (c.0 - b.0) != 0
            })
            .map(|i| [r[i].0 as f64, r[i].1 as f64])
            .collect();
        rings.push(ring);
    }
    rings.sort_by(|a, b| ring_area(b).partial_cmp(&ring_area(a)).unwrap());
    if rings.is_empty()
        || ring_area(&rings[0]) <= 0.0
        || rings[1..].iter().any(|r| ring_area(r) >= 0.0)
    {
        return None;
    }
    Some(rings)
}
