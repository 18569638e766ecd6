//! Bulk reading of OpenStreetMap PBF files (the `osmpbf` crate).
//!
//! One call returns, as flat arrays, every way and multipolygon relation that carries one
//! of some tag keys: ids, tags, node coordinates (ways) and rings assembled from the
//! member ways (relations), with what was missing. It is the fast path of
//! `pgcad.io.osm.read` for `.osm.pbf` files: pyosmium hands Python one wrapped object
//! per way and one call per tag, which costs tens of microseconds per feature; here the
//! whole file costs about that per thousand features.
//!
//! Coordinates are in degrees, computed as OSM's fixed-point `decimicro / 1e7`, exactly
//! as libosmium does, so both readers give bit-identical coordinates. Runs of repeated
//! locations are collapsed, as libosmium's geometry factories do.

use std::collections::{HashMap, HashSet};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::error::{CoreError, Result};
use crate::validate;

use osmpbf::{Blob, BlobDecode, BlobReader, Element, RelMemberType};
use rayon::prelude::*;

/// What [`read_pbf`] found.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Extract {
    /// Per feature: 0 a way, 1 a relation (ways first, each group in file order).
    pub kind: Vec<u8>,
    /// Per feature: its OSM id.
    pub id: Vec<i64>,
    /// Per feature: its tags are `keys[tag_offsets[i]..tag_offsets[i + 1]]` (and values).
    pub tag_offsets: Vec<usize>,
    pub keys: Vec<String>,
    pub values: Vec<String>,
    /// Per feature: its points are `coords[2 * point_offsets[i]..2 * point_offsets[i + 1]]`
    /// (lon, lat; NaN for a node that is not in the file; none for relations).
    pub point_offsets: Vec<usize>,
    pub coords: Vec<f64>,
    /// Per feature: a way whose first and last node are the same node.
    pub closed: Vec<bool>,
    /// Per feature: the number of nodes of a way (before repeated locations are
    /// collapsed); the number of member ways of a relation.
    pub n_nodes: Vec<u32>,
    /// Per feature: number of nodes of a way missing from the file; for a relation, the
    /// number of member ways missing from the file.
    pub missing: Vec<u32>,
    /// Per feature: number of member ways of a relation with nodes missing (cut by the
    /// extract); 0 for ways.
    pub cut: Vec<u32>,
    /// Per feature: whether a relation's member ways joined into closed rings (false for
    /// ways, and for relations with missing or cut members).
    pub assembled: Vec<bool>,
    /// Rings of the assembled relations: ring `r` belongs to feature `ring_feature[r]` and
    /// has the points `ring_coords[2 * ring_offsets[r]..2 * ring_offsets[r + 1]]`
    /// (closed: the last point repeats the first).
    pub ring_feature: Vec<usize>,
    pub ring_offsets: Vec<usize>,
    pub ring_coords: Vec<f64>,
}

/// Whether a relation is an area relation (libosmium's multipolygon assembler takes
/// `type=multipolygon` and `type=boundary`).
fn is_area_relation<'a>(mut tags: impl Iterator<Item = (&'a str, &'a str)>) -> bool {
    tags.any(|(k, v)| k == "type" && (v == "multipolygon" || v == "boundary"))
}

type Tags = Vec<(String, String)>;

/// What one decoded block holds: node locations, ways (refs; tags when wanted) and the
/// area relations with a wanted key (their member ways).
#[derive(Default)]
struct Part {
    nodes: Vec<(i64, i32, i32)>,
    ways: Vec<(i64, Vec<i64>, Option<Tags>)>,
    rels: Vec<(i64, Tags, Vec<i64>)>,
}

fn owned<'a>(tags: impl Iterator<Item = (&'a str, &'a str)>) -> Tags {
    tags.map(|(k, v)| (k.to_owned(), v.to_owned())).collect()
}

fn read_block(blob: &Blob, wanted: &HashSet<&str>) -> osmpbf::Result<Part> {
    let mut part = Part::default();
    let BlobDecode::OsmData(block) = blob.decode()? else {
        return Ok(part);
    };
    let has_key = |k: &str| wanted.contains(k);
    block.for_each_element(|el| match el {
        Element::DenseNode(n) => part
            .nodes
            .push((n.id(), n.decimicro_lon(), n.decimicro_lat())),
        Element::Node(n) => part
            .nodes
            .push((n.id(), n.decimicro_lon(), n.decimicro_lat())),
        Element::Way(w) => {
            let tags = w.tags().any(|(k, _)| has_key(k)).then(|| owned(w.tags()));
            part.ways.push((w.id(), w.refs().collect(), tags));
        }
        Element::Relation(r) => {
            if r.tags().any(|(k, _)| has_key(k)) && is_area_relation(r.tags()) {
                let ms = r
                    .members()
                    .filter(|m| m.member_type == RelMemberType::Way)
                    .map(|m| m.member_id)
                    .collect();
                part.rels.push((r.id(), owned(r.tags()), ms));
            }
        }
    });
    Ok(part)
}

/// Read a PBF file: every way and every area relation with at least one tag key in `keys`.
///
/// With `bbox` (`[min_lon, min_lat, max_lon, max_lat]`), features whose located nodes'
/// bounding box misses it are left out (a cheap, conservative cut before the exact test
/// of the caller; features without any located node are kept, to be reported).
/// The blocks are decoded in parallel (rayon) and merged in file order.
///
/// # Errors
/// [`CoreError::Io`] when the file cannot be opened or is not a valid PBF file (a
/// decoder that panics on damaged data included), [`CoreError::Invalid`] naming `bbox`
/// when it is not finite or its minimum exceeds its maximum.
pub fn read_pbf(path: &str, keys: &[&str], bbox: Option<[f64; 4]>) -> Result<Extract> {
    if let Some(b) = bbox {
        validate::finite("bbox", &b)?;
        if b[0] > b[2] || b[1] > b[3] {
            return Err(CoreError::invalid(
                "bbox",
                format!("{b:?}: the minimum exceeds the maximum"),
            ));
        }
    }
    catch_unwind(AssertUnwindSafe(|| read_checked(path, keys, bbox))).unwrap_or_else(|_| {
        Err(CoreError::Io {
            detail: format!("{path}: damaged PBF data (the decoder failed)"),
        })
    })
}

/// [`read_pbf`] on a checked `bbox`.
fn read_checked(path: &str, keys: &[&str], bbox: Option<[f64; 4]>) -> Result<Extract> {
    let wanted: HashSet<&str> = keys.iter().copied().collect();
    let err = |e: osmpbf::Error| CoreError::Io {
        detail: format!("{path}: {e}"),
    };
    let blobs: Vec<Blob> = BlobReader::from_path(path)
        .map_err(err)?
        .collect::<osmpbf::Result<_>>()
        .map_err(err)?;
    let parts: Vec<Part> = blobs
        .par_iter()
        .map(|b| read_block(b, &wanted))
        .collect::<osmpbf::Result<_>>()
        .map_err(err)?;
    let mut nodes: Vec<(i64, i32, i32)> = Vec::new();
    let mut all_refs: HashMap<i64, usize> = HashMap::new();
    let mut ways: Vec<(i64, Vec<i64>, Option<Tags>)> = Vec::new();
    let mut rels: Vec<(i64, Tags, Vec<i64>)> = Vec::new();
    for p in parts {
        nodes.extend(p.nodes);
        for w in p.ways {
            all_refs.insert(w.0, ways.len());
            ways.push(w);
        }
        rels.extend(p.rels);
    }
    if !nodes.windows(2).all(|p| p[0].0 < p[1].0) {
        nodes.sort_unstable_by_key(|n| n.0);
        nodes.dedup_by_key(|n| n.0);
    }
    let locate = |id: i64| -> Option<(i32, i32)> {
        nodes
            .binary_search_by_key(&id, |n| n.0)
            .ok()
            .map(|i| (nodes[i].1, nodes[i].2))
    };

    // whether the located nodes of some ways have a bounding box that misses `bbox`
    let outside = |refs: &mut dyn Iterator<Item = i64>| -> bool {
        let Some(q) = bbox else { return false };
        let (mut x0, mut y0, mut x1, mut y1) = (i32::MAX, i32::MAX, i32::MIN, i32::MIN);
        for r in refs {
            if let Some((x, y)) = locate(r) {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
            }
        }
        let deg = |v: i32| f64::from(v) / 1e7;
        x0 <= x1 && (deg(x1) < q[0] || deg(x0) > q[2] || deg(y1) < q[1] || deg(y0) > q[3])
    };
    let mut out = Extract {
        tag_offsets: vec![0],
        point_offsets: vec![0],
        ..Default::default()
    };
    let push_tags = |out: &mut Extract, tags: Vec<(String, String)>| {
        for (k, v) in tags {
            out.keys.push(k);
            out.values.push(v);
        }
        out.tag_offsets.push(out.keys.len());
    };
    for (id, refs, tags) in ways.iter_mut() {
        let Some(tags) = tags.take() else { continue };
        if outside(&mut refs.iter().copied()) {
            continue;
        }
        let id = *id;
        out.kind.push(0);
        out.id.push(id);
        push_tags(&mut out, tags);
        let mut missing = 0u32;
        let mut last: Option<(i32, i32)> = None;
        let mut n_points = out.coords.len() / 2;
        for &r in refs.iter() {
            match locate(r) {
                Some(p) => {
                    if last != Some(p) {
                        out.coords
                            .extend([f64::from(p.0) / 1e7, f64::from(p.1) / 1e7]);
                        n_points += 1;
                    }
                    last = Some(p);
                }
                None => {
                    missing += 1;
                    out.coords.extend([f64::NAN, f64::NAN]);
                    n_points += 1;
                    last = None;
                }
            }
        }
        out.point_offsets.push(n_points);
        out.closed
            .push(refs.len() > 1 && refs.first() == refs.last());
        out.n_nodes
            .push(u32::try_from(refs.len()).unwrap_or(u32::MAX));
        out.missing.push(missing);
        out.cut.push(0);
        out.assembled.push(false);
    }
    for (id, tags, ms) in rels {
        let mut member_nodes = ms
            .iter()
            .filter_map(|w| all_refs.get(w))
            .flat_map(|&i| ways[i].1.iter().copied());
        if outside(&mut member_nodes) {
            continue;
        }
        let f = out.kind.len();
        out.kind.push(1);
        out.id.push(id);
        push_tags(&mut out, tags);
        out.point_offsets.push(out.coords.len() / 2);
        out.closed.push(false);
        out.n_nodes
            .push(u32::try_from(ms.len()).unwrap_or(u32::MAX));
        let mut chains: Vec<Vec<i64>> = Vec::new();
        let (mut missing, mut cut) = (0u32, 0u32);
        let mut seen: HashSet<i64> = HashSet::new();
        for w in ms {
            if !seen.insert(w) {
                continue; // a way listed twice is one ring piece
            }
            match all_refs.get(&w).map(|&i| &ways[i].1) {
                None => missing += 1,
                Some(refs) => {
                    if refs.iter().any(|&r| locate(r).is_none()) {
                        cut += 1;
                    } else if refs.len() >= 2 {
                        chains.push(refs.clone());
                    }
                }
            }
        }
        out.missing.push(missing);
        out.cut.push(cut);
        let rings = if missing == 0 && cut == 0 {
            join_rings(chains)
        } else {
            None
        };
        out.assembled.push(rings.is_some());
        for ring in rings.unwrap_or_default() {
            out.ring_feature.push(f);
            if out.ring_offsets.is_empty() {
                out.ring_offsets.push(0);
            }
            let mut last: Option<(i32, i32)> = None;
            let start = out.ring_coords.len();
            for r in ring {
                let p = locate(r).expect("checked above");
                if last != Some(p) {
                    out.ring_coords
                        .extend([f64::from(p.0) / 1e7, f64::from(p.1) / 1e7]);
                }
                last = Some(p);
            }
            // a ring of fewer than 4 points (3 distinct) is no ring
            if out.ring_coords.len() - start < 8 {
                out.ring_coords.truncate(start);
                out.ring_feature.pop();
                continue;
            }
            out.ring_offsets.push(out.ring_coords.len() / 2);
        }
    }
    if out.ring_offsets.is_empty() {
        out.ring_offsets.push(0);
    }
    Ok(out)
}

/// Join way node lists into closed rings by their end nodes (reversing pieces where
/// needed). None when some piece cannot be closed.
pub fn join_rings(chains: Vec<Vec<i64>>) -> Option<Vec<Vec<i64>>> {
    let mut rings = Vec::new();
    let mut open: Vec<Option<Vec<i64>>> = Vec::new();
    let mut ends: HashMap<i64, Vec<usize>> = HashMap::new();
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

    #[test]
    fn missing_file_is_an_error() {
        let e = read_pbf("/nonexistent/x.osm.pbf", &["building"], None).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.osm.pbf"));
    }

    #[test]
    fn demo_extract_when_present() {
        // the Helsinki extract shipped with the Python package
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../python/pgcad/data/helsinki_center.osm.pbf"
        );
        if !std::path::Path::new(path).exists() {
            return;
        }
        let keys = ["building", "building:part", "highway", "place"];
        let x = read_pbf(path, &keys, None).unwrap();
        let n = x.kind.len();
        assert!(n > 3000, "{n} features");
        assert_eq!(x.tag_offsets.len(), n + 1);
        assert_eq!(x.point_offsets.len(), n + 1);
        assert_eq!(x.coords.len(), 2 * x.point_offsets[n]);
        assert!(x.kind.iter().filter(|&&k| k == 1).count() > 50);
        assert!(x.assembled.iter().filter(|&&a| a).count() > 50);
        assert_eq!(x.ring_offsets.len(), x.ring_feature.len() + 1);
        // every ring is closed
        for r in 0..x.ring_feature.len() {
            let (a, b) = (2 * x.ring_offsets[r], 2 * x.ring_offsets[r + 1]);
            assert_eq!(x.ring_coords[a..a + 2], x.ring_coords[b - 2..b]);
        }
        // a box around the centre keeps fewer features, a box elsewhere none
        let centre = read_pbf(path, &keys, Some([24.94, 60.17, 24.945, 60.172])).unwrap();
        assert!(centre.kind.len() < n && !centre.kind.is_empty());
        let none = read_pbf(path, &keys, Some([0.0, 0.0, 1.0, 1.0])).unwrap();
        // (what is left has no node in the file at all, to be reported)
        assert!(none.missing.iter().zip(&none.n_nodes).all(|(m, n)| m == n));
    }
}
