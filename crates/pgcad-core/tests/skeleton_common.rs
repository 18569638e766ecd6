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
    (0..n).map(|i| r[i][0] * r[(i + 1) % n][1] - r[i][1] * r[(i + 1) % n][0]).sum::<f64>() * 0.5
}

pub fn face_area(sk: &Skeleton, f: &[u32]) -> f64 {
    let m = f.len();
    (0..m)
        .map(|i| {
            let (p, q) = (sk.nodes[f[i] as usize], sk.nodes[f[(i + 1) % m] as usize]);
            p[0] * q[1] - p[1] * q[0]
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
    if sk.status == STATUS_PERTURBED {
        eprintln!("{name}: perturbed ({:?})", debug_failure(&c, &o, &w));
    }
    assert_eq!(sk.faces.len(), n);
    assert!(sk.nodes.len() >= n);
    for i in 0..n {
        assert_eq!(sk.nodes[i], [c[2 * i], c[2 * i + 1], 0.0], "{name}: input vertex {i}");
    }
    // areas: sum of faces == area of the polygon (abs, orientation fixed by the kernel)
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1.0);
    let mut area = 0.0;
    for (k, r) in rings.iter().enumerate() {
        let a = ring_area(r).abs();
        area += if k == 0 { a } else { -a };
    }
    let tot: f64 = sk.faces.iter().filter(|f| !f.is_empty()).map(|f| face_area(&sk, f)).sum();
    // cleaning may move vertices by up to CLEAN_TOL * size (near-duplicates merged)
    let perim: f64 = rings
        .iter()
        .map(|r| (0..r.len()).map(|i| (r[i][0] - r[(i + 1) % r.len()][0]).hypot(r[i][1] - r[(i + 1) % r.len()][1])).sum::<f64>())
        .sum();
    let ext = rings[0].iter().fold(0.0f64, |m, p| m.max((p[0] - rings[0][0][0]).abs()).max((p[1] - rings[0][0][1]).abs()));
    let clean_tol = 2.0 * CLEAN_TOL * ext * perim;
    let tol = if sk.status == STATUS_OK { 1e-9 * area.abs() + 1e-9 * scale + clean_tol } else { 1e-4 * area.abs() };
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
            assert!(face_area(&sk, f) > 0.0, "{name}: face {e} not CCW");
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
                assert!((d - we * p[2]).abs() <= 1e-5 * scale, "{name}: face {e} node {k} d={d} t={}", p[2]);
            }
        }
    }
    sk.status
}

pub fn noisy(r: Ring, amp: f64, seed: u64) -> Ring {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    r.into_iter()
        .map(|p| {
            let mut q = p;
            for c in q.iter_mut() {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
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
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let u = (s >> 11) as f64 / (1u64 << 53) as f64;
        let mut x = 0.2 + 2.8 * u;
        if zeros && (s >> 7) % 5 == 0 {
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
    w
}

