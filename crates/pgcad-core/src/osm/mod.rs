//! Bulk reading of OpenStreetMap PBF files (decoded in place: [`pbf`]).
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

use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::buffers;
use crate::error::{CoreError, Result};
use crate::validate;

use rayon::prelude::*;

mod index;
mod pbf;
mod rings;
mod texts;
mod tiles;
mod wire;
use index::{Hint, Nodes, PartIndex};
use pbf::{BlobKind, Blobs, Block, Element, PbfError, RawBlob};
pub use rings::join_rings;
use texts::{BlockTexts, FastMap, FastSet, Interner, TagRuns};
pub use tiles::{cut_tiles, read_pbf_tiles, TileCut};

type PbfResult<T> = std::result::Result<T, PbfError>;

/// What [`read_pbf`] found.
///
/// Tags are interned: each distinct key or value text is stored once in `strings`, and
/// every tag is a pair of codes into it, so the memory of a large file's tags follows its
/// distinct texts (a few kinds of keys and values repeat millions of times), not its
/// number of tags.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Extract {
    /// Per feature: 0 a way, 1 a relation (ways first, each group in file order).
    pub kind: Vec<u8>,
    /// Per feature: its OSM id.
    pub id: Vec<i64>,
    /// Per feature: its tags are `key_codes[tag_offsets[i]..tag_offsets[i + 1]]` (and
    /// `value_codes`), each an index into `strings`.
    pub tag_offsets: Vec<usize>,
    pub key_codes: Vec<u32>,
    pub value_codes: Vec<u32>,
    /// The distinct tag texts, keys and values together, in order of first use.
    pub strings: Vec<String>,
    /// Per feature: its points are `coords[2 * point_offsets[i]..2 * point_offsets[i + 1]]`
    /// (lon, lat in OSM's fixed point, 1e-7 degrees: [`degrees`] gives libosmium's
    /// coordinates; [`MISSING`] for a node that is not in the file; none for relations).
    pub point_offsets: Vec<usize>,
    pub coords: Vec<i32>,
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
    pub ring_coords: Vec<i32>,
}

/// The fixed-point coordinate of a node that is not in the file (no location is this
/// far below -180 degrees).
pub const MISSING: i32 = i32::MIN;

/// A fixed-point coordinate in degrees, exactly as libosmium computes it (`v / 1e7`);
/// NaN for [`MISSING`].
#[must_use]
pub fn degrees(v: i32) -> f64 {
    if v == MISSING {
        f64::NAN
    } else {
        f64::from(v) / 1e7
    }
}

impl Extract {
    /// The tags of feature `i` as texts.
    ///
    /// # Panics
    /// If `i` is not a feature index.
    #[must_use]
    pub fn tags(&self, i: usize) -> Vec<(&str, &str)> {
        let (a, b) = (self.tag_offsets[i], self.tag_offsets[i + 1]);
        self.key_codes[a..b]
            .iter()
            .zip(&self.value_codes[a..b])
            .map(|(&k, &v)| {
                (
                    self.strings[k as usize].as_str(),
                    self.strings[v as usize].as_str(),
                )
            })
            .collect()
    }
}

/// Whether a relation is an area relation (libosmium's multipolygon assembler takes
/// `type=multipolygon` and `type=boundary`).
fn is_area_relation<'a>(mut tags: impl Iterator<Item = (&'a str, &'a str)>) -> bool {
    tags.any(|(k, v)| k == "type" && (v == "multipolygon" || v == "boundary"))
}

/// What one decoded block holds: node locations, ways (refs flat; tags when wanted) and
/// the area relations with a wanted key (their member ways); tag texts interned within
/// the block. The blocks are kept as they are (no merged copy of the file's nodes and
/// ways): [`PartIndex`] finds an id across them.
#[derive(Default)]
struct Part {
    node_ids: Vec<i64>,
    /// `(lon, lat)` in 1e-7 degrees, per node of `node_ids`.
    node_locs: Vec<(i32, i32)>,
    way_ids: Vec<i64>,
    way_ref_offsets: Vec<usize>,
    way_refs: Vec<i64>,
    /// Per way: its run in `tags`, or `u32::MAX` for a way without a wanted key.
    way_tags: Vec<u32>,
    rels: Vec<(i64, u32, Vec<i64>)>,
    tags: TagRuns,
    /// The block's tag texts, in order of first use: the codes of `tags`.
    strings: Vec<String>,
    /// The block's text codes in the file's [`Interner`] (set when the block is merged).
    recode: Vec<u32>,
}

impl Part {
    fn refs(&self, w: usize) -> &[i64] {
        &self.way_refs[self.way_ref_offsets[w]..self.way_ref_offsets[w + 1]]
    }

    /// Empty every list, keeping their room.
    fn clear(&mut self) {
        self.node_ids.clear();
        self.node_locs.clear();
        self.way_ids.clear();
        self.way_ref_offsets.clear();
        self.way_ref_offsets.push(0);
        self.way_refs.clear();
        self.way_tags.clear();
        self.rels.clear();
        self.tags.keys.clear();
        self.tags.values.clear();
        self.tags.offsets.clear();
        self.strings.clear();
        self.recode.clear();
    }

    /// A copy of the lists at their sizes (no slack), the relations and texts moved.
    fn copy_out(&mut self) -> Self {
        Self {
            node_ids: self.node_ids.clone(),
            node_locs: self.node_locs.clone(),
            way_ids: self.way_ids.clone(),
            way_ref_offsets: self.way_ref_offsets.clone(),
            way_refs: self.way_refs.clone(),
            way_tags: self.way_tags.clone(),
            rels: std::mem::take(&mut self.rels),
            tags: TagRuns {
                offsets: self.tags.offsets.clone(),
                keys: self.tags.keys.clone(),
                values: self.tags.values.clone(),
            },
            strings: std::mem::take(&mut self.strings),
            recode: Vec::new(),
        }
    }
}

thread_local! {
    /// The lists of one block per reading thread, decoded into and then copied out at
    /// their sizes: grown once, where a block's own lists grew by copies into fresh
    /// memory (a third of the read's page faults).
    static GROWN: std::cell::RefCell<Part> = std::cell::RefCell::new(Part::default());
}

fn read_block(blob: &RawBlob, wanted: &FastSet<&str>, scratch: &mut Vec<u8>) -> PbfResult<Part> {
    if blob.kind != BlobKind::Data {
        return Ok(Part {
            way_ref_offsets: vec![0],
            ..Part::default()
        });
    }
    GROWN.with(|g| {
        let mut part = std::mem::take(&mut *g.borrow_mut());
        part.clear();
        let out = decode_block(blob, wanted, scratch, &mut part).map(|()| part.copy_out());
        *g.borrow_mut() = part;
        out
    })
}

/// The elements of data blob `blob` into `part` (empty).
fn decode_block(
    blob: &RawBlob,
    wanted: &FastSet<&str>,
    scratch: &mut Vec<u8>,
    part: &mut Part,
) -> PbfResult<()> {
    let block = Block::parse(blob.content(scratch)?)?;
    // made at the first way or relation: a block of nodes has the largest string table
    // (its nodes' tags, not read), most of the time of making one
    let mut block_texts: Option<BlockTexts<'_>> = None;
    let run = |p: &Part| u32::try_from(p.tags.offsets.len().saturating_sub(1)).expect("runs");
    block.for_each_element(|el| match el {
        Element::Node { id, lon, lat } => {
            part.node_ids.push(id);
            part.node_locs.push((lon, lat));
        }
        Element::Way {
            id,
            keys,
            vals,
            refs,
        } => {
            let raw = || keys.iter().copied().zip(vals.iter().copied());
            let texts = block_texts.get_or_insert_with(|| BlockTexts::new(&block.strings, wanted));
            let code = if texts.has_wanted_key(raw()) {
                let r = run(part);
                texts.push_run(&mut part.tags, raw());
                r
            } else {
                u32::MAX
            };
            part.way_ids.push(id);
            part.way_refs.extend_from_slice(refs);
            part.way_ref_offsets.push(part.way_refs.len());
            part.way_tags.push(code);
        }
        Element::Relation {
            id,
            keys,
            vals,
            way_members,
        } => {
            let raw = || keys.iter().copied().zip(vals.iter().copied());
            let texts = block_texts.get_or_insert_with(|| BlockTexts::new(&block.strings, wanted));
            if texts.has_wanted_key(raw()) && is_area_relation(texts.tag_texts(raw())) {
                let code = run(part);
                texts.push_run(&mut part.tags, raw());
                part.rels.push((id, code, way_members.to_vec()));
            }
        }
    })?;
    part.strings = block_texts.map(|t| t.strings).unwrap_or_default();
    Ok(())
}

/// How many blobs are decoded at a time: enough to keep every thread busy, few enough
/// that the compressed file is never held whole.
const BLOBS_PER_BATCH: usize = 256;

/// Read a PBF file: every way and every area relation with at least one tag key in `keys`.
///
/// With `bbox` (`[min_lon, min_lat, max_lon, max_lat]`), features whose located nodes'
/// bounding box misses it are left out (a cheap, conservative cut before the exact test
/// of the caller; features without any located node are kept, to be reported).
/// The blocks are decoded in parallel (rayon), a batch at a time, in file order; what is
/// held of the file is each block's node locations (16 bytes a node), its ways' node
/// lists and its wanted tags as codes, and the output is reserved at its final size.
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

/// Decode every block of the file (in file order), their texts coded in `texts`.
fn read_blocks(path: &str, wanted: &FastSet<&str>, texts: &mut Interner) -> Result<Vec<Part>> {
    let err = |e: PbfError| CoreError::Io {
        detail: format!("{path}: {}", e.0),
    };
    let mut blobs = Blobs::open(path).map_err(err)?;
    let mut parts: Vec<Part> = Vec::new();
    // the buffers of the last batch's blobs, reused by the one after the next (fresh
    // memory for every blob was a tenth of the read's page faults)
    let mut spare: Vec<Vec<u8>> = Vec::new();
    let read_batch = |blobs: &mut Blobs, spare: &mut Vec<Vec<u8>>| -> Result<Vec<RawBlob>> {
        let mut batch: Vec<RawBlob> = Vec::with_capacity(BLOBS_PER_BATCH);
        while batch.len() < BLOBS_PER_BATCH {
            match blobs
                .next_blob_in(spare.pop().unwrap_or_default())
                .map_err(err)?
            {
                Some(b) => batch.push(b),
                None => break,
            }
        }
        Ok(batch)
    };
    let mut batch = read_batch(&mut blobs, &mut spare)?;
    // decoded, their texts not yet coded in `texts`
    let mut decoded: Vec<Part> = Vec::new();
    while !batch.is_empty() {
        // a batch decoded on every core while the previous one's texts are coded and
        // the next one is read (the file read one blob after the other): both cores
        // busy throughout; a decoding error comes first, as when read one after the other
        let (now, next) = rayon::join(
            || {
                batch
                    .par_iter()
                    .map_init(Vec::new, |scratch, b| read_block(b, wanted, scratch))
                    .collect::<PbfResult<Vec<Part>>>()
            },
            || {
                for mut p in decoded.drain(..) {
                    p.recode = p.strings.iter().map(|s| texts.code(s)).collect();
                    p.strings = Vec::new();
                    parts.push(p);
                }
                read_batch(&mut blobs, &mut spare)
            },
        );
        decoded = now.map_err(err)?;
        let next = next?;
        spare.extend(batch.into_iter().map(RawBlob::into_buffer));
        batch = next;
        let _ = buffers::release_free_memory(); // the batch's blobs and decoding scratch
    }
    for mut p in decoded {
        p.recode = p.strings.iter().map(|s| texts.code(s)).collect();
        p.strings = Vec::new();
        parts.push(p);
    }
    Ok(parts)
}

fn way_ids(p: &Part) -> &[i64] {
    &p.way_ids
}

impl Extract {
    fn start() -> Self {
        Self {
            tag_offsets: vec![0],
            point_offsets: vec![0],
            ring_offsets: vec![0],
            ..Default::default()
        }
    }

    fn push_tags(&mut self, p: &Part, run: u32) {
        let r = p.tags.range(run as usize);
        let code = |c: &u32| p.recode[*c as usize];
        self.key_codes
            .extend(p.tags.keys[r.clone()].iter().map(code));
        self.value_codes.extend(p.tags.values[r].iter().map(code));
        self.tag_offsets.push(self.key_codes.len());
    }

    /// Reserve room for every tagged way and relation of `parts` (a read without a box
    /// keeps them all: no growth slack).
    fn reserve_for(&mut self, parts: &[Part]) {
        let (mut n, mut pts, mut tags) = (0, 0, 0);
        for p in parts {
            for (w, &run) in p.way_tags.iter().enumerate() {
                if run != u32::MAX {
                    n += 1;
                    pts += p.way_ref_offsets[w + 1] - p.way_ref_offsets[w];
                    tags += p.tags.range(run as usize).len();
                }
            }
            n += p.rels.len();
            tags += p
                .rels
                .iter()
                .map(|r| p.tags.range(r.1 as usize).len())
                .sum::<usize>();
        }
        // (huge pages advised for the large ones: a tenth of a read was page faults)
        self.coords = room(&self.coords, 2 * pts);
        self.key_codes = room(&self.key_codes, tags);
        self.value_codes = room(&self.value_codes, tags);
        self.tag_offsets = room(&self.tag_offsets, n);
        self.point_offsets = room(&self.point_offsets, n);
        self.id = room(&self.id, n);
        self.kind = room(&self.kind, n);
        self.closed = room(&self.closed, n);
        self.n_nodes = room(&self.n_nodes, n);
        self.missing = room(&self.missing, n);
        self.cut = room(&self.cut, n);
        self.assembled = room(&self.assembled, n);
    }

    /// Room for the tagged ways of block `p` (the points: one per node, at most), so
    /// that the extract grows by no copies.
    fn room_for_ways(&mut self, p: &Part) {
        let (mut n, mut pts, mut tags) = (0, 0, 0);
        for (w, &run) in p.way_tags.iter().enumerate() {
            if run != u32::MAX {
                n += 1;
                pts += p.way_ref_offsets[w + 1] - p.way_ref_offsets[w];
                tags += p.tags.range(run as usize).len();
            }
        }
        self.reserve_exact(n, pts, tags);
    }

    /// Empty, as [`Self::start`], keeping the room of its lists.
    fn clear(&mut self) {
        for v in [
            &mut self.tag_offsets,
            &mut self.point_offsets,
            &mut self.ring_offsets,
        ] {
            v.clear();
            v.push(0);
        }
        self.kind.clear();
        self.id.clear();
        self.key_codes.clear();
        self.value_codes.clear();
        self.strings.clear();
        self.coords.clear();
        self.closed.clear();
        self.n_nodes.clear();
        self.missing.clear();
        self.cut.clear();
        self.assembled.clear();
        self.ring_feature.clear();
        self.ring_coords.clear();
    }

    fn reserve_exact(&mut self, n: usize, pts: usize, tags: usize) {
        self.coords.reserve_exact(2 * pts);
        self.key_codes.reserve_exact(tags);
        self.value_codes.reserve_exact(tags);
        self.tag_offsets.reserve_exact(n);
        self.point_offsets.reserve_exact(n);
        self.id.reserve_exact(n);
        self.kind.reserve_exact(n);
        self.closed.reserve_exact(n);
        self.n_nodes.reserve_exact(n);
        self.missing.reserve_exact(n);
        self.cut.reserve_exact(n);
        self.assembled.reserve_exact(n);
    }

    /// Way `w` of block `p`: its tags, located points and counts (its nodes searched
    /// from where the previous way's last node was, `hint`).
    fn push_way(&mut self, p: &Part, w: usize, nodes: &Nodes, hint: &mut Hint) {
        let refs = p.refs(w);
        self.kind.push(0);
        self.id.push(p.way_ids[w]);
        self.push_tags(p, p.way_tags[w]);
        let mut missing = 0u32;
        let mut last: Option<(i32, i32)> = None;
        let mut n_points = self.coords.len() / 2;
        for &r in refs {
            match nodes.locate_near(r, hint) {
                Some(q) => {
                    if last != Some(q) {
                        self.coords.extend([q.0, q.1]);
                        n_points += 1;
                    }
                    last = Some(q);
                }
                None => {
                    missing += 1;
                    self.coords.extend([MISSING, MISSING]);
                    n_points += 1;
                    last = None;
                }
            }
        }
        self.point_offsets.push(n_points);
        self.closed
            .push(refs.len() > 1 && refs.first() == refs.last());
        self.n_nodes
            .push(u32::try_from(refs.len()).unwrap_or(u32::MAX));
        self.missing.push(missing);
        self.cut.push(0);
        self.assembled.push(false);
    }

    /// A relation of block `p` (`run` its tags, `ms` its member ways), its rings joined
    /// from the member ways found through `find_way`.
    fn push_relation<'w>(
        &mut self,
        (p, id, run, ms): (&Part, i64, u32, &[i64]),
        find_way: impl Fn(i64) -> Option<&'w [i64]>,
        nodes: &Nodes,
    ) {
        let f = self.kind.len();
        self.kind.push(1);
        self.id.push(id);
        self.push_tags(p, run);
        self.point_offsets.push(self.coords.len() / 2);
        self.closed.push(false);
        self.n_nodes
            .push(u32::try_from(ms.len()).unwrap_or(u32::MAX));
        let mut chains: Vec<Vec<i64>> = Vec::new();
        let (mut missing, mut cut) = (0u32, 0u32);
        let mut seen: FastSet<i64> = FastSet::default();
        for &w in ms {
            if !seen.insert(w) {
                continue; // a way listed twice is one ring piece
            }
            match find_way(w) {
                None => missing += 1,
                Some(refs) => {
                    let mut hint = Hint::default();
                    if refs
                        .iter()
                        .any(|&r| nodes.locate_near(r, &mut hint).is_none())
                    {
                        cut += 1;
                    } else if refs.len() >= 2 {
                        chains.push(refs.to_vec());
                    }
                }
            }
        }
        self.missing.push(missing);
        self.cut.push(cut);
        let rings = if missing == 0 && cut == 0 {
            join_rings(chains)
        } else {
            None
        };
        self.assembled.push(rings.is_some());
        for ring in rings.unwrap_or_default() {
            let mut last: Option<(i32, i32)> = None;
            let start = self.ring_coords.len();
            let mut hint = Hint::default();
            for r in ring {
                let q = nodes.locate_near(r, &mut hint).expect("checked above");
                if last != Some(q) {
                    self.ring_coords.extend([q.0, q.1]);
                }
                last = Some(q);
            }
            // a ring of fewer than 4 points (3 distinct) is no ring
            if self.ring_coords.len() - start < 8 {
                self.ring_coords.truncate(start);
                continue;
            }
            self.ring_feature.push(f);
            self.ring_offsets.push(self.ring_coords.len() / 2);
        }
    }

    /// The tagged ways of block `p` whose located nodes may meet `bbox`, as an extract
    /// of their own (to be appended in block order).
    fn ways_of(p: &Part, bbox: Option<[f64; 4]>, nodes: &Nodes, spare: Option<Self>) -> Self {
        let mut e = spare.unwrap_or_else(Self::start);
        if bbox.is_none() {
            e.room_for_ways(p);
        }
        let mut hint = Hint::default();
        for w in 0..p.way_ids.len() {
            if p.way_tags[w] != u32::MAX && !nodes.outside(bbox, p.refs(w).iter().copied()) {
                e.push_way(p, w, nodes, &mut hint);
            }
        }
        e
    }

    /// Append the features of `other` (ways of later blocks, or the relations read into
    /// their own extract), shifting its offsets; its texts are the same codes.
    fn append(&mut self, other: &Self) {
        let (n, tags, points) = (self.kind.len(), self.key_codes.len(), self.coords.len() / 2);
        let ring_points = self.ring_coords.len() / 2;
        self.kind.extend_from_slice(&other.kind);
        self.id.extend_from_slice(&other.id);
        self.tag_offsets
            .extend(other.tag_offsets[1..].iter().map(|&o| o + tags));
        self.key_codes.extend_from_slice(&other.key_codes);
        self.value_codes.extend_from_slice(&other.value_codes);
        self.point_offsets
            .extend(other.point_offsets[1..].iter().map(|&o| o + points));
        self.coords.extend_from_slice(&other.coords);
        self.closed.extend_from_slice(&other.closed);
        self.n_nodes.extend_from_slice(&other.n_nodes);
        self.missing.extend_from_slice(&other.missing);
        self.cut.extend_from_slice(&other.cut);
        self.assembled.extend_from_slice(&other.assembled);
        self.ring_feature
            .extend(other.ring_feature.iter().map(|&f| f + n));
        self.ring_offsets
            .extend(other.ring_offsets[1..].iter().map(|&o| o + ring_points));
        self.ring_coords.extend_from_slice(&other.ring_coords);
    }
}

/// `v` (a few items at most) in a vector with room for `extra` more, huge pages advised
/// when it is large ([`buffers::with_capacity`]).
fn room<T: Copy>(v: &[T], extra: usize) -> Vec<T> {
    let mut out = buffers::with_capacity(v.len() + extra);
    out.extend_from_slice(v);
    out
}

/// How many batches of blocks are located between two trims of the heap.
const BATCHES_PER_TRIM: usize = 8;

/// How many relations one task of the parallel assembly joins.
const RELATIONS_PER_TASK: usize = 256;

/// How many blocks' ways are located in parallel at a time (the blocks are dropped after
/// each batch, so the blocks and the output are not both held whole).
const BLOCKS_PER_WAY_BATCH: usize = 16;

/// [`read_pbf`] on a checked `bbox`. The relations are read first (they need the member
/// ways' node lists; the blocks' relations in parallel, joined in block order); then the tagged ways are located, a batch of blocks at a time in
/// parallel, written out in block order and the batch dropped, so the blocks' node lists
/// and the output are not both held whole.
fn read_checked(path: &str, keys: &[&str], bbox: Option<[f64; 4]>) -> Result<Extract> {
    let wanted: FastSet<&str> = keys.iter().copied().collect();
    let mut texts = Interner::default();
    let mut parts = read_blocks(path, &wanted, &mut texts)?;
    texts.codes = FastMap::default();
    let nodes = Nodes::new(&mut parts);
    let mut rels = Extract::start();
    {
        let ways = PartIndex::new(&parts, way_ids);
        let find_way = |id: i64| {
            ways.find(&parts, way_ids, id)
                .map(|(q, i)| parts[q].refs(i))
        };
        // the relations of a file lie in a few blocks at its end: a task per run of
        // relations, not per block, so that both cores assemble them
        let tasks: Vec<(&Part, std::ops::Range<usize>)> = parts
            .iter()
            .flat_map(|p| {
                (0..p.rels.len())
                    .step_by(RELATIONS_PER_TASK)
                    .map(move |a| (p, a..(a + RELATIONS_PER_TASK).min(p.rels.len())))
            })
            .collect();
        let per_block: Vec<Extract> = tasks
            .par_iter()
            .map(|(p, range)| {
                let mut e = Extract::start();
                for (id, run, ms) in &p.rels[range.clone()] {
                    let members = ms.iter().filter_map(|&w| find_way(w)).flatten().copied();
                    if !nodes.outside(bbox, members) {
                        e.push_relation((p, *id, *run, ms), find_way, &nodes);
                    }
                }
                e
            })
            .collect();
        for e in &per_block {
            rels.append(e);
        }
    }
    let mut out = Extract::start();
    if bbox.is_none() {
        out.reserve_for(&parts);
    }
    let mut blocks = parts.into_iter();
    // the blocks' extracts, cleared once appended, for the next batch (their memory
    // reused, not faulted in again: a fifth of the read's page faults)
    let pool: std::sync::Mutex<Vec<Extract>> = std::sync::Mutex::new(Vec::new());
    let append = |out: &mut Extract, done: &mut Vec<Extract>| {
        for mut w in done.drain(..) {
            out.append(&w);
            w.clear();
            if let Ok(mut v) = pool.lock() {
                v.push(w);
            }
        }
    };
    // the blocks' extracts located, not yet appended
    let mut done: Vec<Extract> = Vec::new();
    let mut trim_countdown = BATCHES_PER_TRIM;
    loop {
        let batch: Vec<Part> = blocks.by_ref().take(BLOCKS_PER_WAY_BATCH).collect();
        if batch.is_empty() {
            break;
        }
        // a batch located on every core while the previous one is appended (a copy, one
        // block after the other)
        let (ways, ()) = rayon::join(
            || {
                batch
                    .par_iter()
                    .map(|p| {
                        let spare = pool.lock().map(|mut v| v.pop()).ok().flatten();
                        Extract::ways_of(p, bbox, &nodes, spare)
                    })
                    .collect::<Vec<Extract>>()
            },
            || append(&mut out, &mut done),
        );
        drop(batch);
        done = ways;
        trim_countdown -= 1;
        if trim_countdown == 0 {
            // (the blocks' memory back every few batches: a trim walks the whole heap,
            // every batch it was a tenth of the phase)
            let _ = buffers::release_free_memory();
            trim_countdown = BATCHES_PER_TRIM;
        }
    }
    let _ = buffers::release_free_memory();
    append(&mut out, &mut done);
    out.append(&rels);
    out.strings = texts.strings;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(x.key_codes.len(), x.tag_offsets[n]);
        assert_eq!(x.value_codes.len(), x.tag_offsets[n]);
        // every way and relation carries one of the keys asked for
        assert!((0..n).all(|i| x.tags(i).iter().any(|(k, _)| keys.contains(k))));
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
