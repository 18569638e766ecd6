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
    let l = vec![[0.0, 0.0], [6.0, 0.0], [6.0, 2.0], [2.0, 2.0], [2.0, 6.0], [0.0, 6.0]];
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
