//! The PBF file format read in place: the blob framing, zlib (`libdeflater` into the
//! blob's stated `raw_size`, else `flate2` streaming) or LZ4 (`lz4_flex`, as libosmium
//! writes with `pbf_compression=lz4`) decompression and
//! the protobuf messages of a `PrimitiveBlock` decoded field by field over the inflated
//! bytes, one reused scratch buffer per element kind, so that a block costs no
//! allocation per node, way or relation.
//!
//! This replaces the `osmpbf` crate's decoding (kept as a dev-dependency: the tests
//! compare both on real files), which parses every block into one allocated message per
//! element through `rust-protobuf`: at 10^6 buildings a third of the read was glibc's
//! malloc and free, and a tenth its varint reader. The semantics are those of a protobuf
//! parse followed by `osmpbf`'s iterators: repeated scalars packed or not (occurrences
//! concatenated), a message field given twice merged (its repeated fields concatenated,
//! so a group's dense nodes continue one delta sequence), the last of a repeated scalar
//! winning, a group's nodes, then its dense nodes, ways and relations, and the members of
//! a relation and the tags of an element zipped to the shortest of their lists.

use std::fs::File;
use std::io::{BufReader, ErrorKind, Read};

use flate2::read::ZlibDecoder;

pub(super) use super::wire::PbfError;
use super::wire::{
    bad, bytes_of, each_varint, push_deltas, push_sint, push_u32, varint_of, zigzag, Res, Value,
    Wire,
};

thread_local! {
    /// One libdeflate decompressor per reading thread (its tables are reused).
    static DEFLATE: std::cell::RefCell<libdeflater::Decompressor> =
        std::cell::RefCell::new(libdeflater::Decompressor::new());
}

/// Largest `BlobHeader` accepted (the PBF specification's limit, as `osmpbf`'s).
const MAX_BLOB_HEADER: usize = 64 * 1024;
/// Largest `Blob`, compressed or inflated (the PBF specification's limit).
const MAX_BLOB: usize = 32 * 1024 * 1024;

// ---- file framing ----------------------------------------------------------------------

/// The kind of a blob (its header's `type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum BlobKind {
    Header,
    Data,
    Other,
}

/// One blob of a file: its kind and its `Blob` message, still compressed.
pub(super) struct RawBlob {
    pub kind: BlobKind,
    message: Vec<u8>,
}

/// The blobs of a PBF file, in order.
pub(super) struct Blobs {
    file: BufReader<File>,
}

impl Blobs {
    pub fn open(path: &str) -> Res<Self> {
        let f = File::open(path).map_err(|e| PbfError(e.to_string()))?;
        Ok(Self {
            file: BufReader::with_capacity(1 << 20, f),
        })
    }

    fn read_exact(&mut self, buf: &mut [u8], what: &str) -> Res<()> {
        self.file.read_exact(buf).map_err(|e| {
            PbfError(if e.kind() == ErrorKind::UnexpectedEof {
                format!("file ends inside a {what}")
            } else {
                e.to_string()
            })
        })
    }

    /// The next blob, None at the end of the file.
    #[cfg(test)]
    pub fn next_blob(&mut self) -> Res<Option<RawBlob>> {
        self.next_blob_in(Vec::new())
    }

    /// The next blob, read into `buf` (a blob's message given back by
    /// [`RawBlob::into_buffer`]: its memory reused, not faulted in again), None at the
    /// end of the file.
    pub fn next_blob_in(&mut self, mut buf: Vec<u8>) -> Res<Option<RawBlob>> {
        let mut len = [0u8; 4];
        match self.file.read(&mut len[..1]) {
            Ok(0) => return Ok(None),
            Ok(_) => {}
            Err(e) => return Err(PbfError(e.to_string())),
        }
        self.read_exact(&mut len[1..], "blob header length")?;
        let hl = u32::from_be_bytes(len) as usize;
        if hl > MAX_BLOB_HEADER {
            return bad("blob header is too big");
        }
        let mut head = vec![0u8; hl];
        self.read_exact(&mut head, "blob header")?;
        let (mut kind, mut size) = (BlobKind::Other, None);
        let mut w = Wire::new(&head);
        while let Some((no, v)) = w.field()? {
            match no {
                1 => {
                    kind = match bytes_of(&v)? {
                        b"OSMHeader" => BlobKind::Header,
                        b"OSMData" => BlobKind::Data,
                        _ => BlobKind::Other,
                    }
                }
                3 => size = Some(varint_of(&v)? as i32),
                _ => {}
            }
        }
        let Some(size) = size.and_then(|s| usize::try_from(s).ok()) else {
            return bad("blob header without a valid datasize");
        };
        if size > MAX_BLOB {
            return bad("blob is too big");
        }
        buf.clear();
        buf.resize(size, 0);
        self.read_exact(&mut buf, "blob")?;
        Ok(Some(RawBlob { kind, message: buf }))
    }
}

impl RawBlob {
    /// The blob's message buffer, for [`Blobs::next_blob_in`].
    pub fn into_buffer(self) -> Vec<u8> {
        self.message
    }

    /// The blob's content: its raw bytes, or its zlib data inflated into `scratch`.
    pub fn content<'s>(&'s self, scratch: &'s mut Vec<u8>) -> Res<&'s [u8]> {
        let mut w = Wire::new(&self.message);
        let (mut raw, mut zlib, mut lz4, mut raw_size) = (None, None, None, 0usize);
        while let Some((no, v)) = w.field()? {
            match no {
                1 => raw = Some(bytes_of(&v)?),
                2 => raw_size = usize::try_from(varint_of(&v)? as i32).unwrap_or(0),
                3 => zlib = Some(bytes_of(&v)?),
                4 => return bad("lzma-compressed blobs are not supported"),
                5 => return bad("bzip2-compressed blobs are not supported"),
                6 => lz4 = Some(bytes_of(&v)?),
                7 => return bad("zstd-compressed blobs are not supported"),
                _ => {}
            }
        }
        if let Some(r) = raw {
            return Ok(r);
        }
        if let Some(l) = lz4 {
            // (libosmium writes an LZ4 block of `raw_size` bytes)
            if raw_size > MAX_BLOB {
                return bad("inflated blob is too big");
            }
            scratch.clear();
            scratch.resize(raw_size, 0);
            let n = lz4_flex::block::decompress_into(l, scratch)
                .map_err(|e| PbfError(format!("blob lz4 data: {e}")))?;
            if n != raw_size {
                return bad("blob lz4 data: not its raw_size");
            }
            return Ok(scratch);
        }
        let Some(z) = zlib else {
            return bad("blob without data");
        };
        if raw_size > 0 && raw_size <= MAX_BLOB {
            // the usual case (every writer states the size): one call of libdeflate into
            // a buffer of that size, about half miniz_oxide's time per byte; a size that
            // does not hold the data falls through to the stream, which says what is wrong
            scratch.clear();
            scratch.resize(raw_size, 0);
            let got = DEFLATE.with(|d| d.borrow_mut().zlib_decompress(z, scratch));
            if got == Ok(raw_size) {
                return Ok(scratch);
            }
        }
        scratch.clear();
        scratch.reserve(raw_size.min(MAX_BLOB));
        ZlibDecoder::new(z)
            .take(MAX_BLOB as u64 + 1)
            .read_to_end(scratch)
            .map_err(|e| PbfError(format!("blob zlib data: {e}")))?;
        if scratch.len() > MAX_BLOB {
            return bad("inflated blob is too big");
        }
        Ok(scratch)
    }
}

// ---- PrimitiveBlock -------------------------------------------------------------------

/// One element of a block, its lists in the block's scratch buffers.
pub(super) enum Element<'s> {
    /// A node (plain or dense): id and location in 1e-7 degrees.
    Node { id: i64, lon: i32, lat: i32 },
    /// A way: id, tags as string-table index pairs (`keys[i]`, `vals[i]`), node ids.
    Way {
        id: i64,
        keys: &'s [u32],
        vals: &'s [u32],
        refs: &'s [i64],
    },
    /// A relation: id, tags, and the ids of its members that are ways.
    Relation {
        id: i64,
        keys: &'s [u32],
        vals: &'s [u32],
        way_members: &'s [i64],
    },
}

/// The top level of a `PrimitiveBlock`: its string table and groups, where they lie.
pub(super) struct Block<'a> {
    pub strings: Vec<&'a [u8]>,
    groups: Vec<&'a [u8]>,
    granularity: i64,
    lat_offset: i64,
    lon_offset: i64,
}

thread_local! {
    /// The element lists of each reading thread, reused block after block (grown once,
    /// not faulted in again per block).
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Reused per block: the lists of the element being read.
#[derive(Default)]
struct Scratch {
    keys: Vec<u32>,
    vals: Vec<u32>,
    refs: Vec<i64>,
    ids: Vec<i64>,
    lats: Vec<i64>,
    lons: Vec<i64>,
    types: Vec<i64>,
    members: Vec<i64>,
    roles: usize,
}

impl<'a> Block<'a> {
    pub fn parse(data: &'a [u8]) -> Res<Self> {
        let mut b = Block {
            strings: Vec::new(),
            groups: Vec::new(),
            granularity: 100,
            lat_offset: 0,
            lon_offset: 0,
        };
        let mut has_table = false;
        let mut w = Wire::new(data);
        while let Some((no, v)) = w.field()? {
            match no {
                1 => {
                    has_table = true;
                    let mut t = Wire::new(bytes_of(&v)?);
                    while let Some((no, s)) = t.field()? {
                        if no == 1 {
                            b.strings.push(bytes_of(&s)?);
                        }
                    }
                }
                2 => b.groups.push(bytes_of(&v)?),
                17 => b.granularity = i64::from(varint_of(&v)? as i32),
                19 => b.lat_offset = varint_of(&v)? as i64,
                20 => b.lon_offset = varint_of(&v)? as i64,
                _ => {}
            }
        }
        if !has_table {
            return bad("PrimitiveBlock without a string table");
        }
        Ok(b)
    }

    /// A coordinate in 1e-7 degrees, as `osmpbf` computes it.
    fn decimicro(&self, offset: i64, v: i64) -> i32 {
        (offset.wrapping_add(self.granularity.wrapping_mul(v)) / 100) as i32
    }

    /// Call `f` with every element, group by group: a group's nodes, then its dense
    /// nodes, ways and relations.
    ///
    /// The group is scanned once, its messages listed by kind (a message field of
    /// another wire type listed as None), then read kind by kind: the errors are those
    /// of a scan per kind, in the same order (one that breaks the group's framing comes
    /// after the nodes before it, and stops the read there).
    pub fn for_each_element(&self, f: impl FnMut(Element<'_>)) -> Res<()> {
        SCRATCH.with(|c| {
            let mut s = std::mem::take(&mut *c.borrow_mut());
            let out = self.elements(&mut s, f);
            *c.borrow_mut() = s;
            out
        })
    }

    fn elements(&self, s: &mut Scratch, mut f: impl FnMut(Element<'_>)) -> Res<()> {
        let mut lists: [Vec<Option<&[u8]>>; 4] = Default::default();
        for group in &self.groups {
            for l in &mut lists {
                l.clear();
            }
            let mut w = Wire::new(group);
            let framing = loop {
                match w.field() {
                    Ok(None) => break None,
                    Ok(Some((no @ 1..=4, v))) => {
                        lists[no as usize - 1].push(bytes_of(&v).ok());
                    }
                    Ok(Some(_)) => {}
                    Err(e) => break Some(e),
                }
            };
            for kind in 1..=4u64 {
                s.ids.clear();
                s.lats.clear();
                s.lons.clear();
                for m in &lists[kind as usize - 1] {
                    let Some(m) = *m else {
                        return bad("a message field of another wire type");
                    };
                    match kind {
                        1 => self.node(m, &mut f)?,
                        2 => dense(m, s)?, // merged: one delta sequence
                        3 => way(m, s, &mut f)?,
                        _ => relation(m, s, &mut f)?,
                    }
                }
                if let Some(e) = framing {
                    return Err(e); // (the first kind's scan stopped there)
                }
                if kind == 2 {
                    let (mut id, mut lat, mut lon) = (0i64, 0i64, 0i64);
                    for ((&di, &dla), &dlo) in s.ids.iter().zip(&s.lats).zip(&s.lons) {
                        id = id.wrapping_add(di);
                        lat = lat.wrapping_add(dla);
                        lon = lon.wrapping_add(dlo);
                        f(Element::Node {
                            id,
                            lon: self.decimicro(self.lon_offset, lon),
                            lat: self.decimicro(self.lat_offset, lat),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    fn node(&self, m: &[u8], f: &mut impl FnMut(Element<'_>)) -> Res<()> {
        let (mut id, mut lat, mut lon) = (None, None, None);
        let mut w = Wire::new(m);
        while let Some((no, v)) = w.field()? {
            match no {
                1 => id = Some(zigzag(varint_of(&v)?)),
                8 => lat = Some(zigzag(varint_of(&v)?)),
                9 => lon = Some(zigzag(varint_of(&v)?)),
                _ => {}
            }
        }
        let (Some(id), Some(lat), Some(lon)) = (id, lat, lon) else {
            return bad("Node without its id, lat or lon");
        };
        f(Element::Node {
            id,
            lon: self.decimicro(self.lon_offset, lon),
            lat: self.decimicro(self.lat_offset, lat),
        });
        Ok(())
    }
}

/// The packed id, lat and lon deltas of one `DenseNodes` occurrence, appended.
fn dense(m: &[u8], s: &mut Scratch) -> Res<()> {
    let mut w = Wire::new(m);
    while let Some((no, v)) = w.field()? {
        match no {
            1 => push_sint(&v, &mut s.ids)?,
            8 => push_sint(&v, &mut s.lats)?,
            9 => push_sint(&v, &mut s.lons)?,
            _ => {}
        }
    }
    Ok(())
}

/// Tags zipped to the shorter of their key and value lists.
fn tag_lists(s: &Scratch) -> (&[u32], &[u32]) {
    let n = s.keys.len().min(s.vals.len());
    (&s.keys[..n], &s.vals[..n])
}

/// The fields a way and a relation share, read into `s` (its lists of the element
/// cleared first): the id (required; the error names `what`), the tag keys and values;
/// every other field goes to `other`.
fn tagged(
    m: &[u8],
    s: &mut Scratch,
    what: &str,
    mut other: impl FnMut(u64, &Value<'_>, &mut Scratch) -> Res<()>,
) -> Res<i64> {
    s.keys.clear();
    s.vals.clear();
    s.refs.clear();
    let mut id = None;
    let mut w = Wire::new(m);
    while let Some((no, v)) = w.field()? {
        match no {
            1 => id = Some(varint_of(&v)? as i64),
            2 => push_u32(&v, &mut s.keys)?,
            3 => push_u32(&v, &mut s.vals)?,
            _ => other(no, &v, s)?,
        }
    }
    id.map_or_else(|| bad(&format!("{what} without an id")), Ok)
}

fn way(m: &[u8], s: &mut Scratch, f: &mut impl FnMut(Element<'_>)) -> Res<()> {
    let id = tagged(m, s, "Way", |no, v, s| {
        if no == 8 {
            push_deltas(v, &mut s.refs)?;
        }
        Ok(())
    })?;
    let (keys, vals) = tag_lists(s);
    f(Element::Way {
        id,
        keys,
        vals,
        refs: &s.refs,
    });
    Ok(())
}

fn relation(m: &[u8], s: &mut Scratch, f: &mut impl FnMut(Element<'_>)) -> Res<()> {
    s.types.clear();
    s.members.clear();
    s.roles = 0;
    let id = tagged(m, s, "Relation", |no, v, s| match no {
        8 => each_varint(v, |_| s.roles += 1),
        9 => push_deltas(v, &mut s.refs),
        10 => each_varint(v, |t| s.types.push(t as i64)),
        _ => Ok(()),
    })?;
    let n = s.roles.min(s.refs.len()).min(s.types.len());
    for i in 0..n {
        if s.types[i] == 1 {
            s.members.push(s.refs[i]);
        }
    }
    let (keys, vals) = tag_lists(s);
    f(Element::Relation {
        id,
        keys,
        vals,
        way_members: &s.members,
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A protobuf field: key then payload.
    fn field(no: u64, wire: u64, payload: &[u8]) -> Vec<u8> {
        let mut out = varint(no << 3 | wire);
        if wire == 2 {
            out.extend(varint(payload.len() as u64));
        }
        out.extend_from_slice(payload);
        out
    }

    fn varint(mut v: u64) -> Vec<u8> {
        let mut out = Vec::new();
        loop {
            let b = (v & 0x7f) as u8;
            v >>= 7;
            if v == 0 {
                out.push(b);
                return out;
            }
            out.push(b | 0x80);
        }
    }

    fn zz(v: i64) -> u64 {
        ((v << 1) ^ (v >> 63)) as u64
    }

    fn packed(vals: &[u64]) -> Vec<u8> {
        vals.iter().flat_map(|&v| varint(v)).collect()
    }

    fn block(groups: &[Vec<u8>]) -> Vec<u8> {
        let table = [
            field(1, 2, b""),
            field(1, 2, b"type"),
            field(1, 2, b"multipolygon"),
        ]
        .concat();
        let mut out = field(1, 2, &table);
        for g in groups {
            out.extend(field(2, 2, g));
        }
        out
    }

    fn elements(data: &[u8]) -> Vec<String> {
        let b = Block::parse(data).unwrap();
        let mut out = Vec::new();
        b.for_each_element(|e| {
            out.push(match e {
                Element::Node { id, lon, lat } => format!("n{id}:{lon},{lat}"),
                Element::Way {
                    id,
                    keys,
                    vals,
                    refs,
                } => format!("w{id}:{keys:?}{vals:?}{refs:?}"),
                Element::Relation {
                    id,
                    keys,
                    vals,
                    way_members,
                } => {
                    format!("r{id}:{keys:?}{vals:?}{way_members:?}")
                }
            })
        })
        .unwrap();
        out
    }

    #[test]
    fn repeated_fields_packed_or_not_and_merged_dense_nodes() {
        // a way: refs packed in two pieces plus one unpacked (one delta sequence), more
        // keys than values (zipped to the shorter)
        let way = [
            field(1, 0, &varint(7)),
            field(2, 2, &packed(&[1, 1])),
            field(3, 0, &varint(2)),
            field(8, 2, &packed(&[zz(10), zz(1)])),
            field(8, 0, &varint(zz(-3))),
        ]
        .concat();
        // dense nodes given twice in one group: merged, the deltas continue
        let d1 = [
            field(1, 2, &packed(&[zz(5)])),
            field(8, 2, &packed(&[zz(100)])),
            field(9, 2, &packed(&[zz(200)])),
        ]
        .concat();
        let d2 = [
            field(1, 2, &packed(&[zz(1)])),
            field(8, 2, &packed(&[zz(-1)])),
            field(9, 2, &packed(&[zz(1)])),
        ]
        .concat();
        // a relation: members zipped to the shortest of roles, ids and types
        let rel = [
            field(1, 0, &varint(3)),
            field(2, 2, &packed(&[1])),
            field(3, 2, &packed(&[2])),
            field(8, 2, &packed(&[0, 0, 0])),
            field(9, 2, &packed(&[zz(4), zz(1), zz(1)])),
            field(10, 2, &packed(&[1, 0])),
        ]
        .concat();
        // a group holds ways before its dense nodes on the wire: nodes are visited first
        let g = [
            field(3, 2, &way),
            field(2, 2, &d1),
            field(2, 2, &d2),
            field(4, 2, &rel),
        ]
        .concat();
        let got = elements(&block(&[g]));
        assert_eq!(
            got,
            [
                "n5:200,100".to_owned(),
                "n6:201,99".to_owned(),
                "w7:[1][2][10, 11, 8]".to_owned(),
                "r3:[1][2][4]".to_owned(),
            ]
        );
    }

    #[test]
    fn granularity_and_offsets_place_the_nodes() {
        let node = [
            field(1, 0, &varint(zz(-2))),
            field(8, 0, &varint(zz(3))),
            field(9, 0, &varint(zz(-4))),
        ]
        .concat();
        let mut data = block(&[field(1, 2, &node)]);
        data.extend(field(17, 0, &varint(1000)));
        data.extend(field(19, 0, &varint(500)));
        data.extend(field(20, 0, &varint(u64::MAX))); // lon_offset -1
                                                      // (500 + 1000 * 3) / 100 = 35, (-1 + 1000 * -4) / 100 = -40
        assert_eq!(elements(&data), ["n-2:-40,35"]);
    }

    #[test]
    fn damaged_messages_are_errors() {
        let way = [field(1, 0, &varint(7)), field(8, 2, &packed(&[zz(1)]))].concat();
        let mut data = block(&[field(3, 2, &way)]);
        data.truncate(data.len() - 1);
        assert!(Block::parse(&data).is_err());
        let no_id = field(8, 2, &packed(&[zz(1)]));
        let b = block(&[field(3, 2, &no_id)]);
        assert!(Block::parse(&b).unwrap().for_each_element(|_| {}).is_err());
        assert!(Block::parse(&field(2, 2, b"")).is_err()); // no string table
        let mut w = Wire::new(&[0x80; 11]);
        assert!(w.varint().is_err());
    }

    /// Every element of a real file as this module and `osmpbf` read it.
    #[test]
    fn the_demo_file_reads_as_osmpbf_reads_it() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../python/pgcad/data/helsinki_center.osm.pbf"
        );
        if !std::path::Path::new(path).exists() {
            return;
        }
        let mut ours = Vec::new();
        let mut blobs = Blobs::open(path).unwrap();
        let mut scratch = Vec::new();
        while let Some(b) = blobs.next_blob().unwrap() {
            if b.kind == BlobKind::Data {
                let block = Block::parse(b.content(&mut scratch).unwrap()).unwrap();
                let table: Vec<Vec<u8>> = block.strings.iter().map(|s| s.to_vec()).collect();
                block
                    .for_each_element(|e| ours.push(describe(&table, e)))
                    .unwrap();
            }
        }
        let mut theirs = Vec::new();
        for b in osmpbf::BlobReader::from_path(path).unwrap() {
            if let osmpbf::BlobDecode::OsmData(block) = b.unwrap().decode().unwrap() {
                let table = block.raw_stringtable().to_vec();
                block.for_each_element(|e| {
                    theirs.push(match e {
                        osmpbf::Element::Node(n) => {
                            format!("n{}:{},{}", n.id(), n.decimicro_lon(), n.decimicro_lat())
                        }
                        osmpbf::Element::DenseNode(n) => {
                            format!("n{}:{},{}", n.id(), n.decimicro_lon(), n.decimicro_lat())
                        }
                        osmpbf::Element::Way(w) => {
                            let tags: Vec<_> = w.raw_tags().collect();
                            let refs: Vec<_> = w.refs().collect();
                            format!("w{}:{tags:?}{refs:?}", w.id())
                        }
                        osmpbf::Element::Relation(r) => {
                            let tags: Vec<_> = r.raw_tags().collect();
                            let ways: Vec<_> = r
                                .members()
                                .filter(|m| m.member_type == osmpbf::RelMemberType::Way)
                                .map(|m| m.member_id)
                                .collect();
                            format!("r{}:{tags:?}{ways:?}{}", r.id(), table.len())
                        }
                    })
                });
            }
        }
        assert!(ours.len() > 10_000);
        assert_eq!(ours, theirs);
    }

    fn describe(table: &[Vec<u8>], e: Element<'_>) -> String {
        match e {
            Element::Node { id, lon, lat } => format!("n{id}:{lon},{lat}"),
            Element::Way {
                id,
                keys,
                vals,
                refs,
            } => {
                let tags: Vec<_> = keys.iter().copied().zip(vals.iter().copied()).collect();
                format!("w{id}:{tags:?}{refs:?}")
            }
            Element::Relation {
                id,
                keys,
                vals,
                way_members,
            } => {
                let tags: Vec<_> = keys.iter().copied().zip(vals.iter().copied()).collect();
                format!("r{id}:{tags:?}{way_members:?}{}", table.len())
            }
        }
    }
}
