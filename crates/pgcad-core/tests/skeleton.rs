//! Known results of the weighted straight skeleton.

use pgcad_core::skeleton::*;

pub fn rings_to_csr(rings: &[Vec<[f64; 2]>]) -> (Vec<f64>, Vec<usize>) {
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

fn run(rings: &[Vec<[f64; 2]>], w: Option<Vec<f64>>) -> Skeleton {
    let (c, o) = rings_to_csr(rings);
    let n = c.len() / 2;
    let w = w.unwrap_or(vec![1.0; n]);
    let sk = skeleton_polygon(&c, &o, &w);
    if sk.status != STATUS_OK {
        eprintln!("failure: {:?}", debug_failure(&c, &o, &w));
    }
    sk
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn face_area(sk: &Skeleton, f: &[u32]) -> f64 {
    let m = f.len();
    (0..m)
        .map(|i| {
            let (p, q) = (sk.nodes[f[i] as usize], sk.nodes[f[(i + 1) % m] as usize]);
            p[0] * q[1] - p[1] * q[0]
        })
        .sum::<f64>()
        * 0.5
}

fn close(a: [f64; 3], b: [f64; 3]) -> bool {
    (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9 && (a[2] - b[2]).abs() < 1e-9
}

#[test]
fn square() {
    let sk = run(&[rect(0.0, 0.0, 4.0, 4.0)], None);
    assert_eq!(sk.status, STATUS_OK);
    assert_eq!(sk.nodes.len(), 5);
    assert!(close(sk.nodes[4], [2.0, 2.0, 2.0]), "{:?}", sk.nodes);
    for (e, f) in sk.faces.iter().enumerate() {
        assert_eq!(f.len(), 3);
        assert_eq!(f[0] as usize, e);
        assert_eq!(f[1] as usize, (e + 1) % 4);
        assert!((face_area(&sk, f) - 4.0).abs() < 1e-9);
    }
}

#[test]
fn rectangle_ridge() {
    let sk = run(&[rect(0.0, 0.0, 10.0, 4.0)], None);
    assert_eq!(sk.status, STATUS_OK);
    assert_eq!(sk.nodes.len(), 6);
    assert!(sk.nodes[4..].iter().any(|&n| close(n, [2.0, 2.0, 2.0])));
    assert!(sk.nodes[4..].iter().any(|&n| close(n, [8.0, 2.0, 2.0])));
    let lens: Vec<usize> = sk.faces.iter().map(|f| f.len()).collect();
    assert_eq!(lens, vec![4, 3, 4, 3]);
    assert!((face_area(&sk, &sk.faces[0]) - 16.0).abs() < 1e-9);
    assert!((face_area(&sk, &sk.faces[1]) - 4.0).abs() < 1e-9);
}

#[test]
fn gable() {
    let sk = run(&[rect(0.0, 0.0, 10.0, 4.0)], Some(vec![1.0, 0.0, 1.0, 0.0]));
    assert_eq!(sk.status, STATUS_OK);
    assert_eq!(sk.nodes.len(), 6);
    assert!(sk.nodes[4..].iter().any(|&n| close(n, [0.0, 2.0, 2.0])));
    assert!(sk.nodes[4..].iter().any(|&n| close(n, [10.0, 2.0, 2.0])));
    assert_eq!(sk.faces[0].len(), 4);
    assert_eq!(sk.faces[2].len(), 4);
    assert!((face_area(&sk, &sk.faces[0]) - 20.0).abs() < 1e-9);
    assert_eq!(sk.faces[1].len(), 3);
    assert!(face_area(&sk, &sk.faces[1]).abs() < 1e-9);
}

#[test]
fn l_shape() {
    let l = vec![
        [0.0, 0.0],
        [6.0, 0.0],
        [6.0, 2.0],
        [2.0, 2.0],
        [2.0, 6.0],
        [0.0, 6.0],
    ];
    let sk = run(&[l], None);
    assert_eq!(sk.status, STATUS_OK);
    let tot: f64 = sk.faces.iter().map(|f| face_area(&sk, f)).sum();
    assert!((tot - 20.0).abs() < 1e-9);
}

#[test]
fn courtyard() {
    let mut hole = rect(4.0, 4.0, 6.0, 6.0);
    hole.reverse();
    let sk = run(&[rect(0.0, 0.0, 10.0, 10.0), hole], None);
    assert_eq!(sk.status, STATUS_OK);
    let tot: f64 = sk.faces.iter().map(|f| face_area(&sk, f)).sum();
    assert!((tot - 96.0).abs() < 1e-9);
    for n in &sk.nodes[8..] {
        assert!((n[2] - 2.0).abs() < 1e-9);
    }
}

#[test]
fn batch_layout() {
    // polygon 0: rectangle; polygon 1: courtyard (outer + hole); polygon 2: degenerate
    let rings = vec![
        rect(0.0, 0.0, 10.0, 4.0),
        rect(0.0, 0.0, 10.0, 10.0),
        {
            let mut h = rect(4.0, 4.0, 6.0, 6.0);
            h.reverse();
            h
        },
        vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],
    ];
    let (c, o) = rings_to_csr(&rings);
    let n = c.len() / 2;
    let w = vec![1.0; n];
    let b = skeleton_batch(&c, &o, &[0, 1, 3, 4], &w).unwrap();
    assert_eq!(b.status, vec![STATUS_OK, STATUS_OK, STATUS_FAILED]);
    assert_eq!(b.node_offsets.len(), 4);
    assert_eq!(b.face_offsets.len(), n + 1);
    assert_eq!(b.nodes.len(), 3 * b.node_offsets[3]);
    // input vertices first, per polygon
    for (p, v0) in [(0usize, 0usize), (1, 4), (2, 12)] {
        let nb = b.node_offsets[p];
        let nv = [4, 8, 3][p];
        for i in 0..nv {
            assert_eq!(b.nodes[3 * (nb + i)], c[2 * (v0 + i)]);
            assert_eq!(b.nodes[3 * (nb + i) + 1], c[2 * (v0 + i) + 1]);
            assert_eq!(b.nodes[3 * (nb + i) + 2], 0.0);
        }
    }
    // faces: one per input edge, local indices, starting with the edge endpoints
    for g in 0..12 {
        let f = &b.face_nodes[b.face_offsets[g]..b.face_offsets[g + 1]];
        let (p, v0, r0, r1) = if g < 4 {
            (0, 0, 0, 4)
        } else if g < 8 {
            (1, 4, 4, 8)
        } else {
            (1, 4, 8, 12)
        };
        let local = g - v0;
        let next = if g + 1 == r1 { r0 - v0 } else { local + 1 };
        assert_eq!(f[0] as usize, local);
        assert_eq!(f[1] as usize, next);
        let nn = b.node_offsets[p + 1] - b.node_offsets[p];
        assert!(f.iter().all(|&k| (k as usize) < nn));
    }
    for g in 12..15 {
        assert_eq!(b.face_offsets[g], b.face_offsets[g + 1]);
    }
    assert!(skeleton_batch(&c, &o, &[0, 1, 3], &w).is_err());
    assert!(skeleton_batch(&c, &o, &[0, 1, 3, 4], &w[1..]).is_err());
}

#[test]
fn regular_polygons_meet_at_center() {
    for k in 3..20 {
        let r: Vec<[f64; 2]> = (0..k)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / k as f64;
                [3.0 + 2.0 * a.cos(), -1.0 + 2.0 * a.sin()]
            })
            .collect();
        let sk = run(&[r], None);
        assert_eq!(sk.status, STATUS_OK, "{k}");
        assert_eq!(sk.nodes.len(), k + 1, "{k}: one center node");
        let inr = 2.0 * (std::f64::consts::PI / k as f64).cos();
        assert!(
            close(sk.nodes[k], [3.0, -1.0, inr]),
            "{k}: {:?}",
            sk.nodes[k]
        );
    }
}

#[test]
fn two_holes_and_circle() {
    let mut h1 = rect(2.0, 2.0, 4.0, 4.0);
    h1.reverse();
    let mut h2 = rect(8.0, 2.0, 10.0, 4.0);
    h2.reverse();
    let sk = run(&[rect(0.0, 0.0, 12.0, 6.0), h1, h2], None);
    assert_eq!(sk.status, STATUS_OK);
    let tot: f64 = sk.faces.iter().map(|f| face_area(&sk, f)).sum();
    assert!((tot - 64.0).abs() < 1e-9);
    let circ: Vec<[f64; 2]> = (0..200)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / 200.0;
            [10.0 * a.cos(), 10.0 * a.sin()]
        })
        .collect();
    let sk = run(&[circ], None);
    assert_eq!(sk.status, STATUS_OK);
    let top = sk.nodes.iter().map(|n| n[2]).fold(0.0, f64::max);
    assert!((top - 10.0 * (std::f64::consts::PI / 200.0).cos()).abs() < 1e-9);
}
