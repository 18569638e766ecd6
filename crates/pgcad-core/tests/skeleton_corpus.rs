//! Regression corpus of nasty inputs: every entry must succeed (status 0 or 1).

mod skeleton_common;
use skeleton_common::*;

/// A named polygon (its rings) and optional edge weights.
type Case = (&'static str, Vec<Ring>, Option<Vec<f64>>);

// one case per line, some built from loops: pushes read better than one literal
#[allow(clippy::vec_init_then_push)]
fn corpus() -> Vec<Case> {
    let mut v: Vec<Case> = vec![];
    v.push(("square", vec![rect(0.0, 0.0, 1.0, 1.0)], None));
    v.push(("rect", vec![rect(0.0, 0.0, 10.0, 4.0)], None));
    v.push(("sliver", vec![rect(0.0, 0.0, 100.0, 0.01)], None));
    v.push(("sliver_tall", vec![rect(0.0, 0.0, 0.01, 100.0)], None));
    v.push(("cw_square", vec![hole(rect(0.0, 0.0, 3.0, 3.0))], None));
    v.push((
        "collinear_run",
        vec![vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [2.0, 0.0],
            [3.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [2.0, 2.0],
            [0.0, 2.0],
            [0.0, 1.0],
        ]],
        None,
    ));
    v.push((
        "off_line_1e-6",
        vec![vec![
            [0.0, 0.0],
            [5.0, 1e-6],
            [10.0, 0.0],
            [10.0, 4.0],
            [0.0, 4.0],
        ]],
        None,
    ));
    v.push((
        "off_line_in_1e-6",
        vec![vec![
            [0.0, 0.0],
            [5.0, -1e-6],
            [10.0, 0.0],
            [10.0, 4.0],
            [0.0, 4.0],
        ]],
        None,
    ));
    v.push((
        "near_parallel",
        vec![vec![
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 4.0],
            [0.0, 4.0 + 1e-7],
        ]],
        None,
    ));
    v.push((
        "duplicates",
        vec![vec![
            [0.0, 0.0],
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [0.0, 3.0],
            [0.0, 3.0],
        ]],
        None,
    ));
    v.push((
        "near_duplicates",
        vec![vec![
            [0.0, 0.0],
            [1e-9, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [0.0, 3.0],
        ]],
        None,
    ));
    v.push((
        "closing_duplicate",
        vec![vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [0.0, 3.0],
            [0.0, 0.0],
        ]],
        None,
    ));
    v.push((
        "spike_out",
        vec![vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, -3.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [0.0, 3.0],
        ]],
        None,
    ));
    v.push((
        "spike_in",
        vec![vec![
            [0.0, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [2.0, 3.0],
            [2.0, 1.0],
            [2.0, 3.0],
            [0.0, 3.0],
        ]],
        None,
    ));
    v.push((
        "spike_collinear",
        vec![vec![
            [0.0, 0.0],
            [3.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 3.0],
            [0.0, 3.0],
        ]],
        None,
    ));
    let l = vec![
        [0.0, 0.0],
        [6.0, 0.0],
        [6.0, 2.0],
        [2.0, 2.0],
        [2.0, 6.0],
        [0.0, 6.0],
    ];
    v.push(("L", vec![l.clone()], None));
    v.push((
        "T",
        vec![vec![
            [0.0, 4.0],
            [3.0, 4.0],
            [3.0, 0.0],
            [5.0, 0.0],
            [5.0, 4.0],
            [8.0, 4.0],
            [8.0, 6.0],
            [0.0, 6.0],
        ]],
        None,
    ));
    v.push((
        "U",
        vec![vec![
            [0.0, 0.0],
            [6.0, 0.0],
            [6.0, 6.0],
            [4.0, 6.0],
            [4.0, 2.0],
            [2.0, 2.0],
            [2.0, 6.0],
            [0.0, 6.0],
        ]],
        None,
    ));
    v.push((
        "H",
        vec![vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [4.0, 2.0],
            [4.0, 0.0],
            [6.0, 0.0],
            [6.0, 6.0],
            [4.0, 6.0],
            [4.0, 4.0],
            [2.0, 4.0],
            [2.0, 6.0],
            [0.0, 6.0],
        ]],
        None,
    ));
    v.push((
        "plus",
        vec![vec![
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [6.0, 2.0],
            [6.0, 4.0],
            [4.0, 4.0],
            [4.0, 6.0],
            [2.0, 6.0],
            [2.0, 4.0],
            [0.0, 4.0],
            [0.0, 2.0],
            [2.0, 2.0],
        ]],
        None,
    ));
    v.push((
        "plus_uneven",
        vec![vec![
            [2.0, 0.0],
            [4.0, 0.0],
            [4.0, 2.0],
            [7.0, 2.0],
            [7.0, 3.0],
            [4.0, 3.0],
            [4.0, 6.0],
            [2.0, 6.0],
            [2.0, 3.0],
            [0.0, 3.0],
            [0.0, 2.0],
            [2.0, 2.0],
        ]],
        None,
    ));
    let mut stairs = vec![[0.0, 0.0], [8.0, 0.0]];
    for k in 0..8 {
        let k = k as f64;
        stairs.push([8.0 - k, 1.0 + k]);
        stairs.push([7.0 - k, 1.0 + k]);
    }
    v.push(("stairs", vec![stairs], None));
    v.push(("circle200", vec![regular(200, 10.0, 0.0, 0.0, 0.1)], None));
    v.push((
        "circle200_far",
        vec![regular(200, 10.0, 1e5, 2e5, 0.0)],
        None,
    ));
    v.push((
        "courtyard",
        vec![rect(0.0, 0.0, 10.0, 10.0), hole(rect(4.0, 4.0, 6.0, 6.0))],
        None,
    ));
    v.push((
        "courtyard_offcenter",
        vec![rect(0.0, 0.0, 10.0, 10.0), hole(rect(2.0, 3.0, 5.0, 7.0))],
        None,
    ));
    v.push((
        "courtyard_wrong_hole_orientation",
        vec![rect(0.0, 0.0, 10.0, 10.0), rect(4.0, 4.0, 6.0, 6.0)],
        None,
    ));
    v.push((
        "two_holes",
        vec![
            rect(0.0, 0.0, 12.0, 6.0),
            hole(rect(2.0, 2.0, 4.0, 4.0)),
            hole(rect(8.0, 2.0, 10.0, 4.0)),
        ],
        None,
    ));
    v.push((
        "two_holes_uneven",
        vec![
            rect(0.0, 0.0, 12.0, 6.0),
            hole(rect(1.5, 2.0, 4.0, 3.5)),
            hole(rect(7.0, 1.0, 10.0, 4.0)),
        ],
        None,
    ));
    v.push((
        "hole_circle",
        vec![
            regular(40, 10.0, 0.0, 0.0, 0.0),
            hole(regular(12, 3.0, 1.0, 0.0, 0.2)),
        ],
        None,
    ));
    for k in 3..13 {
        let name: &'static str = Box::leak(format!("regular{k}").into_boxed_str());
        v.push((name, vec![regular(k, 5.0, 1.0, 2.0, 0.3)], None));
    }
    v.push((
        "gable",
        vec![rect(0.0, 0.0, 10.0, 4.0)],
        Some(vec![1.0, 0.0, 1.0, 0.0]),
    ));
    v.push((
        "gable_square",
        vec![rect(0.0, 0.0, 4.0, 4.0)],
        Some(vec![1.0, 0.0, 1.0, 0.0]),
    ));
    v.push((
        "skillion_like",
        vec![rect(0.0, 0.0, 10.0, 4.0)],
        Some(vec![1.0, 0.0, 0.3, 0.0]),
    ));
    v.push((
        "mansard_like",
        vec![rect(0.0, 0.0, 10.0, 6.0)],
        Some(vec![2.0, 1.0, 2.0, 1.0]),
    ));
    v.push((
        "L_gable",
        vec![l.clone()],
        Some(vec![1.0, 0.0, 1.0, 1.0, 0.0, 1.0]),
    ));
    v.push((
        "L_weighted",
        vec![l.clone()],
        Some(vec![0.5, 2.0, 1.0, 3.0, 0.2, 1.0]),
    ));
    v.push((
        "collinear_diff_weights",
        vec![vec![
            [0.0, 0.0],
            [5.0, 0.0],
            [10.0, 0.0],
            [10.0, 4.0],
            [0.0, 4.0],
        ]],
        Some(vec![1.0, 2.0, 1.0, 1.0, 1.0]),
    ));
    v.push((
        "triangle",
        vec![vec![[0.0, 0.0], [5.0, 0.0], [1.0, 3.0]]],
        None,
    ));
    v.push((
        "thin_triangle",
        vec![vec![[0.0, 0.0], [100.0, 0.0], [50.0, 0.01]]],
        None,
    ));
    v.push((
        "comb",
        vec![vec![
            [0.0, 0.0],
            [9.0, 0.0],
            [9.0, 5.0],
            [8.0, 5.0],
            [8.0, 1.0],
            [7.0, 1.0],
            [7.0, 5.0],
            [6.0, 5.0],
            [6.0, 1.0],
            [5.0, 1.0],
            [5.0, 5.0],
            [4.0, 5.0],
            [4.0, 1.0],
            [3.0, 1.0],
            [3.0, 5.0],
            [2.0, 5.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 5.0],
            [0.0, 5.0],
        ]],
        None,
    ));
    let shift =
        |r: &Ring, dx: f64, dy: f64| -> Ring { r.iter().map(|p| [p[0] + dx, p[1] + dy]).collect() };
    v.push((
        "utm_rect",
        vec![shift(&rect(0.0, 0.0, 10.0, 4.0), 500_000.0, 5_400_000.0)],
        None,
    ));
    v.push(("utm_L", vec![shift(&l, 712_345.25, 5_412_345.75)], None));
    v.push((
        "utm_sliver",
        vec![shift(&rect(0.0, 0.0, 30.0, 0.05), 712_345.25, 5_412_345.75)],
        None,
    ));
    v.push((
        "utm_courtyard",
        vec![
            shift(&rect(0.0, 0.0, 10.0, 10.0), 6e6, 6e6),
            shift(&hole(rect(4.0, 4.0, 6.0, 6.0)), 6e6, 6e6),
        ],
        None,
    ));
    v.push((
        "utm_circle",
        vec![regular(64, 7.0, 3_500_000.0, 5_800_000.0, 0.2)],
        None,
    ));
    // regressions found by the property tests (noise of 1e-6..1e-3 on simultaneous events)
    v.push((
        "noisy_square",
        vec![noisy(
            vec![[0.0, -3.0], [4.0, -3.0], [4.0, 1.0], [0.0, 1.0]],
            0.0007446457653573509,
            14209430927523757326,
        )],
        None,
    ));
    v.push((
        "noisy_rect_ridge",
        vec![noisy(
            rect(0.0, -2.0, 2.0, 3.0),
            3.706112125609009e-5,
            11609217852337282862,
        )],
        None,
    ));
    v.push((
        "noisy_box_on_arm",
        vec![noisy(
            vec![
                [0.0, -5.0],
                [2.0, -5.0],
                [2.0, 0.0],
                [3.0, 0.0],
                [3.0, 2.0],
                [2.0, 2.0],
                [2.0, 6.0],
                [0.0, 6.0],
            ],
            1e-6,
            14778800665557698929,
        )],
        None,
    ));
    v.push((
        "noisy_skyline_dups",
        vec![noisy(
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [1.0, 0.0],
                [5.0, 0.0],
                [5.0, 0.0],
                [6.0, 0.0],
                [6.0, 0.0],
                [10.0, 0.0],
                [10.0, 0.0],
                [12.0, 0.0],
                [12.0, 1.0],
                [10.0, 1.0],
                [10.0, 1.0],
                [6.0, 1.0],
                [6.0, 2.0],
                [5.0, 2.0],
                [5.0, 2.0],
                [1.0, 2.0],
                [1.0, 1.0],
                [0.0, 1.0],
            ],
            1e-6,
            1928927708191940046,
        )],
        None,
    ));
    {
        let r = vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, -2.0],
            [5.0, -2.0],
            [5.0, -3.0],
            [9.0, -3.0],
            [9.0, 0.0],
            [10.0, 0.0],
            [10.0, 1.0],
            [9.0, 1.0],
            [9.0, 5.0],
            [5.0, 5.0],
            [5.0, 5.0],
            [1.0, 5.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        let w = weights(r.len(), 13319628590337176177, false, &r);
        v.push(("weighted_skyline_collinear", vec![r], Some(w)));
    }
    {
        let seed = 5556012204550539218u64;
        let rings = grid_polygon(
            8,
            7,
            ((8 * 7) as f64 * 0.8644177104448126) as usize,
            seed,
            true,
        )
        .unwrap();
        let n: usize = rings.iter().map(|r| r.len()).sum();
        let w = weights(n, seed, false, &rings[0]);
        v.push(("weighted_grid_with_hole", rings, Some(w)));
    }
    {
        // weighted courtyard with three holes: the fastest face encloses two of them
        let (a, b) = (32.07214348195744f64, 16.902624666129235f64);
        let mut rings = vec![rect(0.0, 0.0, a, b)];
        for (k, (fx, fy, fw, fh)) in [
            (
                0.44841999011205963,
                0.26922101586310737,
                0.37905015743348297,
                0.05,
            ),
            (0.1, 0.1, 0.05, 0.05),
            (0.1, 0.1, 0.05, 0.05),
        ]
        .iter()
        .enumerate()
        {
            let (cx, cy) = ((k % 2) as f64 * a / 2.0, (k / 2) as f64 * b / 2.0);
            let (x0, y0) = (cx + a / 2.0 * fx, cy + b / 2.0 * fy);
            rings.push(hole(rect(x0, y0, x0 + a / 2.0 * fw, y0 + b / 2.0 * fh)));
        }
        let w = weights(16, 4336511446787270774, false, &rings[0]);
        v.push(("weighted_three_holes_enclosed", rings, Some(w)));
    }
    // CI failure 2026-12: four wavefronts meet near (2.5, 2.5); a node came out above the distance to x = 0
    v.push((
        "noisy_skyline_square_meet",
        vec![noisy(
            vec![
                [0.0, -2.0],
                [2.0, -2.0],
                [2.0, 0.0],
                [3.0, 0.0],
                [3.0, -5.0],
                [5.0, -5.0],
                [5.0, 5.0],
                [3.0, 5.0],
                [3.0, 6.0],
                [2.0, 6.0],
                [2.0, 5.0],
                [0.0, 5.0],
            ],
            1.6364807544196612e-6,
            15950109190033124763,
        )],
        None,
    ));
    v.push((
        "half_gable",
        vec![vec![
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 2.0],
            [10.0, 4.0],
            [0.0, 4.0],
        ]],
        Some(vec![1.0, 0.0, 1.0, 1.0, 1.0]),
    ));
    v.push((
        "gable_next_to_reflex",
        vec![l.clone()],
        Some(vec![1.0, 1.0, 0.0, 1.0, 1.0, 1.0]),
    ));
    v.push((
        "skillion_square",
        vec![rect(0.0, 0.0, 6.0, 6.0)],
        Some(vec![1.0, 0.0, 0.0, 0.0]),
    ));
    v.push(("tiny_mm", vec![rect(0.0, 0.0, 0.004, 0.002)], None));
    v.push(("huge_km", vec![rect(0.0, 0.0, 4000.0, 2000.0)], None));
    v
}

#[test]
fn corpus_all_succeed() {
    let mut failed = vec![];
    let mut perturbed = 0;
    let c = corpus();
    for (name, rings, w) in &c {
        let st = check(name, rings, w.clone());
        if st == 2 {
            failed.push(*name);
        } else if st == 1 {
            perturbed += 1;
        }
    }
    eprintln!(
        "{} cases, {} perturbed, failed: {:?}",
        c.len(),
        perturbed,
        failed
    );
    assert!(failed.is_empty(), "failed: {failed:?}");
}
