//! Multipolygon rings joined from their member ways' node lists ([`join_rings`]).

use super::texts::FastMap;

/// Join way node lists into closed rings by their end nodes (reversing pieces where
/// needed). None when some piece cannot be closed.
pub fn join_rings(chains: Vec<Vec<i64>>) -> Option<Vec<Vec<i64>>> {
    let mut rings = Vec::new();
    let mut open: Vec<Option<Vec<i64>>> = Vec::new();
    let mut ends: FastMap<i64, Vec<usize>> = FastMap::default();
    for c in chains {
        if c.first() == c.last() {
            rings.push(c);
        } else {
            let i = open.len();
            ends.entry(c[0]).or_default().push(i);
            ends.entry(*c.last().expect("non-empty"))
                .or_default()
                .push(i);
            open.push(Some(c));
        }
    }
    for start in 0..open.len() {
        let Some(mut ring) = open[start].take() else {
            continue;
        };
        loop {
            let tail = *ring.last().expect("non-empty");
            if tail == ring[0] {
                break;
            }
            // the lowest unused piece touching the ring's end
            let next = ends
                .get(&tail)?
                .iter()
                .copied()
                .find(|&j| open[j].is_some())?;
            let piece = open[next].take().expect("unused");
            if piece[0] == tail {
                ring.extend_from_slice(&piece[1..]);
            } else {
                ring.extend(piece.iter().rev().skip(1));
            }
        }
        rings.push(ring);
    }
    Some(rings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_join_reversed_pieces() {
        // a square from three pieces, one reversed; and a closed triangle
        let rings = join_rings(vec![
            vec![1, 2],
            vec![4, 3, 2],
            vec![4, 1],
            vec![7, 8, 9, 7],
        ])
        .unwrap();
        assert_eq!(rings.len(), 2);
        assert_eq!(rings[0], vec![7, 8, 9, 7]);
        assert_eq!(rings[1], vec![1, 2, 3, 4, 1]);
    }

    #[test]
    fn open_pieces_are_none() {
        assert!(join_rings(vec![vec![1, 2, 3], vec![3, 4]]).is_none());
        assert_eq!(join_rings(vec![]).unwrap(), Vec::<Vec<i64>>::new());
    }
}
