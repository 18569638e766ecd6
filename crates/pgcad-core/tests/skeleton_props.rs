//! Property tests: validation always passes (status 0 or 1) and the faces partition the polygon.

mod skeleton_common;
use proptest::prelude::*;
use skeleton_common::*;

/// "Double skyline" rectilinear polygon: bottom and top step profiles over random widths.
fn skyline() -> impl Strategy<Value = Ring> {
    (1usize..8).prop_flat_map(|k| {
        (
            prop::collection::vec(1u32..5, k),
            prop::collection::vec(1u32..7, k),
            prop::collection::vec(0u32..6, k),
        )
            .prop_map(|(ws, top, bot)| {
                let mut xs = vec![0.0];
                for w in &ws {
                    xs.push(xs.last().unwrap() + *w as f64);
                }
                let mut r: Ring = vec![];
                for i in 0..ws.len() {
                    let y = -(bot[i] as f64);
                    r.push([xs[i], y]);
                    r.push([xs[i + 1], y]);
                }
                for i in (0..ws.len()).rev() {
                    let y = top[i] as f64;
                    r.push([xs[i + 1], y]);
                    r.push([xs[i], y]);
                }
                r
            })
    })
}

fn ltu() -> impl Strategy<Value = Ring> {
    (
        0usize..3,
        0.5f64..10.0,
        0.5f64..10.0,
        0.1f64..0.9,
        0.1f64..0.9,
        0.1f64..0.9,
    )
        .prop_map(|(kind, a, b, f1, f2, f3)| {
            match kind {
                0 => vec![
                    [0.0, 0.0],
                    [a, 0.0],
                    [a, b * f1],
                    [a * f2, b * f1],
                    [a * f2, b],
                    [0.0, b],
                ],
                1 => {
                    // T: stem from x0..x1 below, bar on top
                    let x0 = a * f1 * 0.5;
                    let x1 = x0 + (a - x0) * f2;
                    let y = b * f3;
                    vec![
                        [x0, 0.0],
                        [x1, 0.0],
                        [x1, y],
                        [a, y],
                        [a, b],
                        [0.0, b],
                        [0.0, y],
                        [x0, y],
                    ]
                }
                _ => {
                    let x0 = a * f1 * 0.5;
                    let x1 = x0 + (a - x0) * f2;
                    let y = b * f3;
                    vec![
                        [0.0, 0.0],
                        [a, 0.0],
                        [a, b],
                        [x1, b],
                        [x1, y],
                        [x0, y],
                        [x0, b],
                        [0.0, b],
                    ]
                }
            }
        })
}

fn convex() -> impl Strategy<Value = Ring> {
    (
        prop::collection::vec(0.0f64..1.0, 3..40),
        0.3f64..3.0,
        0.5f64..20.0,
    )
        .prop_map(|(mut us, ecc, r)| {
            us.sort_by(|a, b| a.partial_cmp(b).unwrap());
            us.dedup_by(|a, b| (*a - *b).abs() < 1e-3);
            let mut ring: Ring = us
                .iter()
                .map(|u| {
                    let a = u * std::f64::consts::TAU;
                    [r * a.cos(), r * ecc * a.sin()]
                })
                .collect();
            if ring.len() < 3 {
                ring = regular(3, r, 0.0, 0.0, 0.0);
            }
            ring
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400), ..ProptestConfig::default() })]

    #[test]
    fn rectilinear(r in skyline()) {
        prop_assert!(check("skyline", &[r], None) != 2);
    }

    #[test]
    fn rectilinear_noisy(r in skyline(), amp in 1e-6f64..1e-3, seed in any::<u64>()) {
        prop_assert!(check("skyline_noisy", &[noisy(r, amp, seed)], None) != 2);
    }

    #[test]
    fn rectilinear_weighted(r in skyline(), seed in any::<u64>(), zeros in any::<bool>()) {
        let w = weights(r.len(), seed, zeros, &r);
        prop_assert!(check("skyline_weighted", &[r], Some(w)) != 2);
    }

    #[test]
    fn ltu_shapes(r in ltu(), amp in prop_oneof![Just(0.0), 1e-6f64..1e-3], seed in any::<u64>()) {
        let r = if amp > 0.0 { noisy(r, amp, seed) } else { r };
        prop_assert!(check("ltu", &[r], None) != 2);
    }

    #[test]
    fn ltu_weighted(r in ltu(), seed in any::<u64>(), zeros in any::<bool>()) {
        let w = weights(r.len(), seed, zeros, &r);
        prop_assert!(check("ltu_weighted", &[r], Some(w)) != 2);
    }

    #[test]
    fn convex_polygons(r in convex(), seed in any::<u64>(), weighted in any::<bool>(), zeros in any::<bool>()) {
        let w = if weighted { Some(weights(r.len(), seed, zeros, &r)) } else { None };
        prop_assert!(check("convex", &[r], w) != 2);
    }

    #[test]
    fn courtyards(a in 4.0f64..20.0, b in 4.0f64..20.0, f in prop::collection::vec(0.1f64..0.9, 4), amp in prop_oneof![Just(0.0), 1e-6f64..1e-3], seed in any::<u64>()) {
        let (x0, x1) = (a * 0.05 + a * 0.4 * f[0], a * 0.55 + a * 0.4 * f[1]);
        let (y0, y1) = (b * 0.05 + b * 0.4 * f[2], b * 0.55 + b * 0.4 * f[3]);
        let outer = rect(0.0, 0.0, a, b);
        let h = hole(rect(x0, y0, x1, y1));
        let (outer, h) = if amp > 0.0 { (noisy(outer, amp, seed), noisy(h, amp, seed + 1)) } else { (outer, h) };
        prop_assert!(check("courtyard", &[outer, h], None) != 2);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400), ..ProptestConfig::default() })]

    #[test]
    fn grid_polygons(w in 2usize..9, h in 2usize..9, frac in 0.2f64..0.9, seed in any::<u64>(), keep in any::<bool>(),
                     amp in prop_oneof![Just(0.0), Just(0.0), 1e-6f64..1e-3], weighted in any::<bool>()) {
        let n_cells = ((w * h) as f64 * frac).max(1.0) as usize;
        if let Some(rings) = grid_polygon(w, h, n_cells, seed, keep) {
            let rings: Vec<Ring> = if amp > 0.0 {
                rings.into_iter().enumerate().map(|(k, r)| noisy(r, amp, seed.wrapping_add(k as u64))).collect()
            } else {
                rings
            };
            let n: usize = rings.iter().map(|r| r.len()).sum();
            let w = if weighted { Some(weights(n, seed, false, &rings[0])) } else { None };
            prop_assert!(check("grid", &rings, w) != 2);
        }
    }

    #[test]
    fn near_circles(n in 20usize..240, r in 0.5f64..50.0, amp in prop_oneof![Just(0.0), 1e-6f64..1e-3], seed in any::<u64>()) {
        let ring = regular(n, r, 3.0, -2.0, 0.37);
        let ring = if amp > 0.0 { noisy(ring, amp * r, seed) } else { ring };
        prop_assert!(check("circle", &[ring], None) != 2);
    }
}

fn star() -> impl Strategy<Value = Ring> {
    // one vertex per angular slot (>= 5 slots): consecutive angles < 180 degrees apart, so simple
    (
        prop::collection::vec((0.0f64..0.8, 0.2f64..1.0), 5..60),
        0.5f64..30.0,
    )
        .prop_map(|(v, r)| {
            let m = v.len() as f64;
            v.iter()
                .enumerate()
                .map(|(i, (j, rad))| {
                    let a = (i as f64 + j) / m * std::f64::consts::TAU;
                    [r * rad * a.cos(), r * rad * a.sin()]
                })
                .collect()
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400), ..ProptestConfig::default() })]

    #[test]
    fn star_polygons(r in star(), seed in any::<u64>(), weighted in any::<bool>()) {
        let w = if weighted { Some(weights(r.len(), seed, false, &r)) } else { None };
        prop_assert!(check("star", &[r], w) != 2);
    }

    #[test]
    fn star_polygons_far(r in star(), dx in -1e6f64..1e6, dy in 4e6f64..6e6) {
        let r: Ring = r.into_iter().map(|p| [p[0] + dx, p[1] + dy]).collect();
        prop_assert!(check("star_far", &[r], None) != 2);
    }

    #[test]
    fn gables_anywhere(r in ltu(), seed in any::<u64>()) {
        // weight 0 on random edges (also next to reflex corners); must not fail
        let mut w = weights(r.len(), seed, false, &r);
        let mut s = seed;
        for x in w.iter_mut() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            if (s >> 33) % 3 == 0 { *x = 0.0; }
        }
        if w.iter().all(|&x| x == 0.0) { w[0] = 1.0; }
        // status 2 is legitimate here (e.g. an arm enclosed by weight-0 edges is never swept)
        let st = check("gables_anywhere", &[r], Some(w));
        prop_assert!(st <= 2);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400), ..ProptestConfig::default() })]

    /// Arbitrary (self-intersecting, overlapping holes, degenerate) input: never panics,
    /// never hangs, and a non-failed result still has the documented layout.
    #[test]
    fn garbage_never_panics(pts in prop::collection::vec((-10i32..10, -10i32..10), 0..40), split in 0usize..40,
                            ws in prop::collection::vec(prop_oneof![Just(0.0), 0.0f64..3.0, Just(f64::NAN), Just(-1.0)], 40)) {
        let n = pts.len();
        let mut c = vec![];
        for p in &pts { c.push(p.0 as f64); c.push(p.1 as f64); }
        let rings = if split > 0 && split < n { vec![0, split, n] } else { vec![0, n] };
        let t0 = std::time::Instant::now();
        let sk = pgcad_core::skeleton::skeleton_polygon(&c, &rings, &ws[..n]);
        prop_assert!(t0.elapsed().as_secs_f64() < 1.0);
        prop_assert_eq!(sk.faces.len(), n);
        prop_assert!(sk.nodes.len() >= n);
        if sk.status == 2 {
            prop_assert!(sk.faces.iter().all(|f| f.is_empty()));
        }
        let b = pgcad_core::skeleton::skeleton_batch(&c, &rings, &[0, rings.len() - 1], &ws[..n]).unwrap();
        prop_assert_eq!(b.status.len(), 1);
        prop_assert_eq!(b.face_offsets.len(), n + 1);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(400), ..ProptestConfig::default() })]

    /// Rectangular outer ring with up to 4 rectangular holes in separate grid cells,
    /// random weights (gables on outer edges), optional noise.
    #[test]
    fn multi_hole(a in 6.0f64..40.0, b in 6.0f64..40.0, holes in prop::collection::vec((0.1f64..0.45, 0.1f64..0.45, 0.05f64..0.4, 0.05f64..0.4), 1..5),
                  seed in any::<u64>(), weighted in any::<bool>(), amp in prop_oneof![Just(0.0), 1e-6f64..1e-3]) {
        let mut rings = vec![rect(0.0, 0.0, a, b)];
        for (k, (fx, fy, fw, fh)) in holes.iter().enumerate() {
            // cell k of a 2x2 grid
            let (cx, cy) = ((k % 2) as f64 * a / 2.0, (k / 2) as f64 * b / 2.0);
            let x0 = cx + a / 2.0 * fx;
            let y0 = cy + b / 2.0 * fy;
            let x1 = x0 + a / 2.0 * fw;
            let y1 = y0 + b / 2.0 * fh;
            rings.push(hole(rect(x0, y0, x1, y1)));
        }
        let rings: Vec<Ring> = if amp > 0.0 {
            rings.into_iter().enumerate().map(|(k, r)| noisy(r, amp, seed.wrapping_add(k as u64))).collect()
        } else {
            rings
        };
        let n: usize = rings.iter().map(|r| r.len()).sum();
        let w = if weighted {
            let mut w = weights(n, seed, false, &rings[0]);
            if seed % 3 == 0 { w[1] = 0.0; w[3] = 0.0; }
            Some(w)
        } else {
            None
        };
        prop_assert!(check("multi_hole", &rings, w) != 2);
    }
}
