//! Quick timing of the straight skeleton: `cargo run --release --example skeleton_bench`.
//! Prints the median time per polygon (skeleton + validation) for 4, 10, 40 and 200 vertices.

use pgcad_core::skeleton::skeleton_polygon;
use std::time::Instant;

fn regular(n: usize, r: f64) -> Vec<f64> {
    (0..n)
        .flat_map(|i| {
            let a = 0.1 + std::f64::consts::TAU * i as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

fn main() {
    let rect = vec![0.0, 0.0, 12.0, 0.0, 12.0, 7.0, 0.0, 7.0];
    // 10-vertex rectilinear footprint (T-like with a notch)
    let ten = vec![
        0.0, 0.0, 10.0, 0.0, 10.0, 6.0, 7.0, 6.0, 7.0, 9.0, 4.0, 9.0, 4.0, 6.0, 2.0, 6.0, 2.0, 4.0,
        0.0, 4.0,
    ];
    // 40 vertices: comb-like rectilinear footprint
    let mut forty = vec![0.0, 0.0, 20.0, 0.0, 20.0, 5.0];
    let mut x = 20.0;
    while forty.len() < 80 - 2 {
        forty.extend_from_slice(&[x - 1.0, 5.0, x - 1.0, 8.0, x - 2.0, 8.0, x - 2.0, 5.0]);
        x -= 2.0;
        if x < 4.0 {
            break;
        }
    }
    forty.extend_from_slice(&[0.0, 5.0]);
    let circle = regular(200, 10.0);
    for (name, c) in [("4", rect), ("10", ten), ("40", forty), ("200", circle)] {
        let n = c.len() / 2;
        let w = vec![1.0; n];
        let rings = [0, n];
        let sk = skeleton_polygon(&c, &rings, &w);
        assert!(sk.status <= 1, "{name}: status {}", sk.status);
        let reps = if n >= 200 { 5 } else { 200 };
        let mut times = vec![];
        for _ in 0..51 {
            let t0 = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(skeleton_polygon(std::hint::black_box(&c), &rings, &w));
            }
            times.push(t0.elapsed().as_secs_f64() / reps as f64);
        }
        times.sort_by(|a, b| a.partial_cmp(b).unwrap());
        println!(
            "{name:>4} vertices (actual {n:>3}): median {:8.2} us / polygon, status {}",
            times[25] * 1e6,
            sk.status
        );
    }
}
