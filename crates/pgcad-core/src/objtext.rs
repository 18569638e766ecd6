//! The body of a Wavefront OBJ file, streamed in chunks.
//!
//! [`ObjText`] writes the `v`, `vn`, `vt` and `f` lines (with the `g` and `usemtl` lines
//! between the faces) of an export mesh piece by piece into a buffer the caller reuses
//! ([`ObjText::fill`]): a file of hundreds of megabytes is written through a buffer of a
//! few hundred kilobytes that stays in the cache, and never holds the whole text (whose
//! fresh pages cost a fault each, twice: once to format, once to copy).
//!
//! Numbers are printed as C's `%.Nf` prints them ([`crate::decimal::push_fixed`]): the
//! exact binary value correctly rounded to `N` decimals (ties to even), `-` on negative
//! values, also when they round to zero (`-0.000000`); indices as decimal integers.

use crate::decimal::{fixed_d, with_decimals, Cursor, MAX_DECIMALS};
use crate::error::{CoreError, Result};
use crate::validate;

/// The arrays an OBJ body is written from (see [`ObjText::new`]).
#[derive(Debug, Clone, Copy)]
pub struct ObjMesh<'a> {
    /// Model vertex positions, 3 per vertex.
    pub pos: &'a [f64],
    /// The model vertex of each corner.
    pub corner_vertex: &'a [i64],
    /// Subtracted from every position (the centre of the export, or 0).
    pub shift: &'a [f64],
    /// Write `(x, z, -y)` instead of `(x, y, z)` (positions and normals).
    pub y_up: bool,
    /// Decimals of the positions (normals and texture coordinates get 6).
    pub decimals: usize,
    /// One normal per face, 3 values each.
    pub normals: &'a [f64],
    /// Texture coordinates, 2 per corner, or None (no `vt` lines).
    pub uv: Option<&'a [f64]>,
    /// The face of each corner, non-decreasing (the corners come face after face).
    pub corner_face: &'a [i64],
    /// The rings of each face: a face of one ring is written as one polygon record,
    /// the others as their triangles.
    pub rings: &'a [i64],
    /// Corner indices of the triangles, 3 per triangle.
    pub triangles: &'a [i64],
    /// The face of each triangle.
    pub triangle_face: &'a [i64],
    /// Group names (`g` lines).
    pub groups: &'a [&'a str],
    /// Material names (`usemtl` lines).
    pub materials: &'a [&'a str],
    /// Per primitive (a run of faces of one group and material): its group...
    pub prim_node: &'a [i64],
    /// ... its material ...
    pub prim_material: &'a [i64],
    /// ... and its first face (non-decreasing).
    pub prim_face: &'a [i64],
}

/// Where [`ObjText::fill`] goes on from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum At {
    Vertex(usize),
    Normal(usize),
    Uv(usize),
    Face(usize),
    Done,
}

/// An OBJ body being written: `v` lines (the model vertices the corners use, in
/// ascending order), one `vn` per face, one `vt` per corner (when there are texture
/// coordinates), then face after face its records (`f v/t/n ...`, 1-based: `v` the
/// vertex's line, `t` the corner's, `n` the face's; `v//n` without texture
/// coordinates), with `g <group>` (when the group changes) and `usemtl <material>`
/// before the first face of each primitive.
#[derive(Debug)]
pub struct ObjText<'a> {
    mesh: ObjMesh<'a>,
    used: Vec<usize>,
    vnum: Vec<u32>,
    corner_off: Vec<usize>,
    tri_off: Vec<usize>,
    tri_order: Vec<usize>,
    at: At,
    head: usize,
    last_node: i64,
}

/// The distinct model vertices of the corners in ascending order and each corner's
/// 1-based position among them.
fn vertex_numbers(cv: &[i64], bound: usize) -> (Vec<usize>, Vec<u32>) {
    if bound > 4 * cv.len() {
        let mut used: Vec<usize> = cv.iter().map(|&v| v as usize).collect();
        used.sort_unstable();
        used.dedup();
        let vnum = cv
            .iter()
            .map(|&v| used.binary_search(&(v as usize)).unwrap_or(0) as u32 + 1)
            .collect();
        return (used, vnum);
    }
    let mut rank = vec![0u32; bound];
    for &v in cv {
        rank[v as usize] = 1;
    }
    let mut used = Vec::new();
    for (v, r) in rank.iter_mut().enumerate() {
        if *r != 0 {
            used.push(v);
            *r = used.len() as u32;
        }
    }
    let vnum = cv.iter().map(|&v| rank[v as usize]).collect();
    (used, vnum)
}

/// CSR offsets over `k` groups of items given each item's group (`ids` in `0..k`),
/// and the items group after group (in their order within a group).
fn grouped(ids: &[i64], k: usize) -> (Vec<usize>, Vec<usize>) {
    let mut off = vec![0usize; k + 1];
    for &g in ids {
        off[g as usize + 1] += 1;
    }
    for i in 0..k {
        off[i + 1] += off[i];
    }
    let mut next = off.clone();
    let mut order = vec![0usize; ids.len()];
    for (i, &g) in ids.iter().enumerate() {
        order[next[g as usize]] = i;
        next[g as usize] += 1;
    }
    (off, order)
}

impl<'a> ObjText<'a> {
    /// Check the arrays and prepare the body of `mesh`.
    ///
    /// # Errors
    /// [`CoreError`] naming the argument: `pos` (not 3 per vertex, or a used position
    /// not finite), `corner_vertex` (out of range, more than `u32::MAX` corners),
    /// `shift` (not 3 finite values), `decimals` (above [`MAX_DECIMALS`]), `normals`
    /// (not 3 per face, or not finite), `uv` (not 2 per corner or empty, or not finite),
    /// `corner_face` (not one per corner, out of range, or decreasing), `triangles`
    /// (not 3 per triangle, or a corner out of range), `triangle_face` (not one per
    /// triangle, or out of range), `prim_node`, `prim_material` (not one per primitive,
    /// or out of range), `prim_face` (decreasing or past the faces).
    ///
    /// # Examples
    /// ```
    /// use pgcad_core::objtext::{ObjMesh, ObjText};
    /// // a triangle and a quad sharing an edge, y up
    /// let pos = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    /// let mesh = ObjMesh {
    ///     pos: &pos, corner_vertex: &[0, 1, 2, 1, 3, 2, 0], shift: &[0.0; 3],
    ///     y_up: true, decimals: 1, normals: &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0], uv: None,
    ///     corner_face: &[0, 0, 0, 1, 1, 1, 1], rings: &[1, 1], triangles: &[],
    ///     triangle_face: &[], groups: &["a"], materials: &["m"], prim_node: &[0],
    ///     prim_material: &[0], prim_face: &[0],
    /// };
    /// let mut text = ObjText::new(mesh).unwrap();
    /// let mut buf = Vec::new();
    /// let (n, done) = text.fill(&mut buf, usize::MAX);
    /// assert!(done);
    /// assert_eq!(String::from_utf8(buf[..n].to_vec()).unwrap(), "v 0.0 0.0 -0.0\nv 1.0 0.0 -0.0\n\
    /// v 0.0 0.0 -1.0\nv 1.0 0.0 -1.0\nvn 0.000000 1.000000 -0.000000\n\
    /// vn 0.000000 1.000000 -0.000000\ng a\nusemtl m\nf 1//1 2//1 3//1\n\
    /// f 2//2 4//2 3//2 1//2\n");
    /// ```
    pub fn new(mesh: ObjMesh<'a>) -> Result<Self> {
        let n_vert = validate::tuples("pos", mesh.pos.len(), 3)?;
        let n = mesh.corner_vertex.len();
        validate::fits_u32("corner_vertex", n)?;
        validate::indices("corner_vertex", mesh.corner_vertex, n_vert)?;
        validate::length("shift", mesh.shift.len(), 3, "x, y, z")?;
        validate::finite("shift", mesh.shift)?;
        validate::at_most("decimals", mesh.decimals, MAX_DECIMALS)?;
        let k = validate::tuples("normals", mesh.normals.len(), 3)?;
        validate::finite("normals", mesh.normals)?;
        validate::length("rings", mesh.rings.len(), k, "one per face")?;
        if let Some(uv) = mesh.uv {
            validate::length("uv", uv.len(), 2 * n, "2 per corner")?;
            validate::finite("uv", uv)?;
        }
        validate::length("corner_face", mesh.corner_face.len(), n, "one per corner")?;
        validate::indices("corner_face", mesh.corner_face, k)?;
        if let Some(i) = mesh.corner_face.windows(2).position(|w| w[1] < w[0]) {
            return Err(CoreError::invalid(
                "corner_face",
                format!("decreases at {} (corners come face after face)", i + 1),
            ));
        }
        let t = validate::tuples("triangles", mesh.triangles.len(), 3)?;
        validate::indices("triangles", mesh.triangles, n)?;
        validate::length(
            "triangle_face",
            mesh.triangle_face.len(),
            t,
            "one per triangle",
        )?;
        validate::indices("triangle_face", mesh.triangle_face, k)?;
        let h = mesh.prim_face.len();
        validate::length("prim_node", mesh.prim_node.len(), h, "one per primitive")?;
        validate::length(
            "prim_material",
            mesh.prim_material.len(),
            h,
            "one per primitive",
        )?;
        validate::indices("prim_node", mesh.prim_node, mesh.groups.len())?;
        validate::indices("prim_material", mesh.prim_material, mesh.materials.len())?;
        validate::indices("prim_face", mesh.prim_face, k + 1)?;
        if let Some(i) = mesh.prim_face.windows(2).position(|w| w[1] < w[0]) {
            return Err(CoreError::invalid(
                "prim_face",
                format!("decreases at {}", i + 1),
            ));
        }
        let (used, vnum) = vertex_numbers(mesh.corner_vertex, n_vert);
        for &v in &used {
            if let Some(j) = mesh.pos[3 * v..3 * v + 3]
                .iter()
                .position(|x| !x.is_finite())
            {
                return Err(CoreError::NotFinite {
                    arg: "pos",
                    at: 3 * v + j,
                });
            }
        }
        let mut corner_off = vec![0usize; k + 1];
        for &f in mesh.corner_face {
            corner_off[f as usize + 1] += 1;
        }
        for i in 0..k {
            corner_off[i + 1] += corner_off[i];
        }
        let (tri_off, tri_order) = grouped(mesh.triangle_face, k);
        Ok(ObjText {
            mesh,
            used,
            vnum,
            corner_off,
            tri_off,
            tri_order,
            at: At::Vertex(0),
            head: 0,
            last_node: -1,
        })
    }

    /// Write lines into `buf` from its start until at least `target` bytes are written
    /// (whole lines: a little more) or the body is; `buf` grows (zero-filled) when a
    /// line needs more room than is left, and is best kept between calls. Returns the
    /// bytes written and whether the body is done. Every call writes at least one line
    /// while any is left.
    pub fn fill(&mut self, buf: &mut Vec<u8>, target: usize) -> (usize, bool) {
        let mut out = Cursor { buf, pos: 0 };
        let done = with_decimals!(self.mesh.decimals, fill_d(self, &mut out, target));
        (out.pos, done)
    }
}

/// Three coordinates of a `v` or `vn` line.
#[inline(always)]
fn xyz(p: &[f64], shift: Option<&[f64]>, y_up: bool) -> [f64; 3] {
    let q = match shift {
        Some(c) => [p[0] - c[0], p[1] - c[1], p[2] - c[2]],
        None => [p[0], p[1], p[2]],
    };
    if y_up {
        [q[0], q[2], -q[1]]
    } else {
        q
    }
}

/// A line of `prefix` and values with `D` decimals.
#[inline(always)]
fn row<const D: usize>(out: &mut Cursor<'_>, prefix: &[u8], values: &[f64]) {
    out.bytes(prefix);
    for (j, &x) in values.iter().enumerate() {
        out.room(42);
        if j > 0 {
            out.byte(b' ');
        }
        fixed_d::<D>(out, x);
    }
    out.bytes(b"\n");
}

/// One corner of a face record: ` v/t/n` (` v//n` without texture coordinates).
#[inline(always)]
fn corner(out: &mut Cursor<'_>, v: u32, t: Option<usize>, face_no: u64) {
    out.room(64);
    out.byte(b' ');
    out.int(u64::from(v));
    out.byte(b'/');
    if let Some(t) = t {
        out.int(t as u64 + 1);
    }
    out.byte(b'/');
    out.int(face_no);
}

fn fill_d<const D: usize>(s: &mut ObjText<'_>, out: &mut Cursor<'_>, target: usize) -> bool {
    // every call writes at least one line (when any is left): the caller gets on
    let m = s.mesh;
    let uv = m.uv.unwrap_or_default();
    let has_uv = m.uv.is_some();
    let (k, n) = (m.rings.len(), m.corner_face.len());
    loop {
        match s.at {
            At::Vertex(mut i) => {
                while i < s.used.len() {
                    let v = s.used[i];
                    let p = xyz(&m.pos[3 * v..3 * v + 3], Some(m.shift), m.y_up);
                    row::<D>(out, b"v ", &p);
                    i += 1;
                    if out.pos >= target {
                        break;
                    }
                }
                s.at = if i < s.used.len() {
                    At::Vertex(i)
                } else {
                    At::Normal(0)
                };
            }
            At::Normal(mut i) => {
                while i < k {
                    let p = xyz(&m.normals[3 * i..3 * i + 3], None, m.y_up);
                    row::<6>(out, b"vn ", &p);
                    i += 1;
                    if out.pos >= target {
                        break;
                    }
                }
                s.at = match (i < k, has_uv) {
                    (true, _) => At::Normal(i),
                    (false, true) => At::Uv(0),
                    (false, false) => At::Face(0),
                };
            }
            At::Uv(mut i) => {
                while i < n {
                    row::<6>(out, b"vt ", &uv[2 * i..2 * i + 2]);
                    i += 1;
                    if out.pos >= target {
                        break;
                    }
                }
                s.at = if i < n { At::Uv(i) } else { At::Face(0) };
            }
            At::Face(mut f) => loop {
                s.push_heads(out, f);
                if f == k {
                    s.at = At::Done;
                    break;
                }
                let face_no = f as u64 + 1;
                if m.rings[f] == 1 {
                    out.bytes(b"f");
                    let (a, b) = (s.corner_off[f], s.corner_off[f + 1]);
                    for c in a..b {
                        corner(out, s.vnum[c], has_uv.then_some(c), face_no);
                    }
                    out.bytes(if a == b { b" \n" } else { b"\n" });
                } else {
                    for &t in &s.tri_order[s.tri_off[f]..s.tri_off[f + 1]] {
                        out.bytes(b"f");
                        for &c in &m.triangles[3 * t..3 * t + 3] {
                            let c = c as usize;
                            corner(out, s.vnum[c], has_uv.then_some(c), face_no);
                        }
                        out.bytes(b"\n");
                    }
                }
                f += 1;
                if out.pos >= target {
                    s.at = At::Face(f);
                    break;
                }
            },
            At::Done => return true,
        }
        if out.pos >= target {
            return s.at == At::Done;
        }
    }
}

impl ObjText<'_> {
    /// The `g` (when the group changes) and `usemtl` lines of the primitives starting
    /// at face `f` (or before: none is left out).
    fn push_heads(&mut self, out: &mut Cursor<'_>, f: usize) {
        let m = self.mesh;
        while self.head < m.prim_face.len() && m.prim_face[self.head] as usize <= f {
            let node = m.prim_node[self.head];
            if node != self.last_node {
                out.bytes(b"g ");
                out.bytes(m.groups[node as usize].as_bytes());
                out.bytes(b"\n");
                self.last_node = node;
            }
            out.bytes(b"usemtl ");
            let mat = m.prim_material[self.head] as usize;
            out.bytes(m.materials[mat].as_bytes());
            out.bytes(b"\n");
            self.head += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh<'a>(pos: &'a [f64], uv: Option<&'a [f64]>) -> ObjMesh<'a> {
        // a quad (face 0), a face with a hole as 2 triangles (face 1), an empty holed
        // face (2); two primitives of group 0 then one of group 1
        ObjMesh {
            pos,
            corner_vertex: &[3, 1, 2, 0, 1, 2, 3],
            shift: &[1.0, 0.0, 0.0],
            y_up: false,
            decimals: 2,
            normals: &[0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0],
            uv,
            corner_face: &[0, 0, 0, 0, 1, 1, 1],
            rings: &[1, 2, 3],
            triangles: &[6, 5, 4, 4, 5, 6],
            triangle_face: &[1, 1],
            groups: &["a", "b"],
            materials: &["m", "n"],
            prim_node: &[0, 0, 1],
            prim_material: &[0, 1, 1],
            prim_face: &[0, 1, 2],
        }
    }

    fn body(m: ObjMesh<'_>, target: usize) -> String {
        let mut text = ObjText::new(m).unwrap();
        let mut all = Vec::new();
        let mut buf = Vec::new();
        let mut calls = 0;
        loop {
            let (n, done) = text.fill(&mut buf, target);
            all.extend_from_slice(&buf[..n]);
            calls += 1;
            assert!(calls < 1000);
            if done {
                break;
            }
            assert!(n >= target);
        }
        String::from_utf8(all).unwrap()
    }

    #[test]
    fn body_lines() {
        let pos = [
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5, 9.0, 9.0, 9.0,
        ];
        let want = "v -1.00 0.00 0.00\nv 0.00 0.00 0.00\nv 0.00 1.00 0.00\nv -1.00 1.00 0.50\n\
vn 0.000000 0.000000 1.000000\nvn 0.000000 0.000000 -1.000000\nvn 1.000000 0.000000 0.000000\n\
g a\nusemtl m\nf 4//1 2//1 3//1 1//1\nusemtl n\nf 4//2 3//2 2//2\nf 2//2 3//2 4//2\n\
g b\nusemtl n\n";
        for target in [0, 1, 7, 40, usize::MAX] {
            assert_eq!(body(mesh(&pos, None), target), want, "{target}");
        }
        let uv: Vec<f64> = (0..14).map(|i| f64::from(i) / 4.0).collect();
        let b = body(mesh(&pos, Some(&uv)), 10);
        assert!(b.contains("vt 0.000000 0.250000\n") && b.contains("vt 3.000000 3.250000\n"));
        assert!(b.contains("f 4/1/1 2/2/1 3/3/1 1/4/1\n") && b.contains("f 4/7/2 3/6/2 2/5/2\n"));
        // sparse vertex ids (the sorting path) number the same
        let mut far = pos.to_vec();
        far.resize(3 * 100, f64::NAN); // unused positions are not read
        assert_eq!(body(mesh(&far, None), 5), want);
        // y up: (x, z, -y)
        let mut m = mesh(&pos, None);
        m.y_up = true;
        assert!(
            body(m, 5).starts_with("v -1.00 0.00 -0.00\nv 0.00 0.00 -0.00\nv 0.00 0.00 -1.00\n")
        );
    }

    #[test]
    fn body_checks() {
        let pos = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5];
        let err = |f: &dyn Fn(&mut ObjMesh<'_>)| {
            let mut m = mesh(&pos, None);
            f(&mut m);
            ObjText::new(m).unwrap_err().arg()
        };
        assert_eq!(err(&|m| m.pos = &[0.0; 4]), "pos");
        const BAD: &[f64] = &[
            0.0,
            0.0,
            0.0,
            f64::NAN,
            0.0,
            0.0,
            1.0,
            1.0,
            0.0,
            0.0,
            1.0,
            0.5,
        ];
        assert_eq!(err(&|m| m.pos = BAD), "pos");
        assert_eq!(
            err(&|m| m.corner_vertex = &[3, 1, 2, 0, 1, 2, 4]),
            "corner_vertex"
        );
        assert_eq!(err(&|m| m.shift = &[0.0]), "shift");
        assert_eq!(err(&|m| m.shift = &[0.0, f64::INFINITY, 0.0]), "shift");
        assert_eq!(err(&|m| m.decimals = 18), "decimals");
        assert_eq!(err(&|m| m.normals = &[0.0; 8]), "normals");
        assert_eq!(err(&|m| m.normals = &[f64::NAN; 9]), "normals");
        assert_eq!(err(&|m| m.rings = &[1, 1]), "rings");
        assert_eq!(err(&|m| m.uv = Some(&[0.0; 3])), "uv");
        assert_eq!(err(&|m| m.uv = Some(&[])), "uv");
        assert_eq!(err(&|m| m.uv = Some(&[f64::NAN; 14])), "uv");
        assert_eq!(err(&|m| m.corner_face = &[0, 0, 0, 0, 1, 1]), "corner_face");
        assert_eq!(
            err(&|m| m.corner_face = &[0, 0, 0, 1, 0, 1, 1]),
            "corner_face"
        );
        assert_eq!(
            err(&|m| m.corner_face = &[0, 0, 0, 0, 1, 1, 3]),
            "corner_face"
        );
        assert_eq!(err(&|m| m.triangles = &[6, 5, 4, 4, 5]), "triangles");
        assert_eq!(err(&|m| m.triangles = &[6, 5, 4, 4, 5, 7]), "triangles");
        assert_eq!(err(&|m| m.triangle_face = &[1]), "triangle_face");
        assert_eq!(err(&|m| m.triangle_face = &[1, -1]), "triangle_face");
        assert_eq!(err(&|m| m.prim_node = &[0, 2, 1]), "prim_node");
        assert_eq!(err(&|m| m.prim_node = &[0, 1]), "prim_node");
        assert_eq!(err(&|m| m.prim_material = &[0, 1, 2]), "prim_material");
        assert_eq!(err(&|m| m.prim_face = &[0, 2, 1]), "prim_face");
        assert_eq!(err(&|m| m.prim_face = &[0, 1, 4]), "prim_face");
        // heads past the last face come at the end; nothing at all is an empty body
        let mut m = mesh(&pos, None);
        m.prim_face = &[0, 3, 3];
        assert!(body(m, 1).ends_with("f 2//2 3//2 4//2\nusemtl n\ng b\nusemtl n\n"));
        let empty = ObjMesh {
            pos: &[],
            corner_vertex: &[],
            normals: &[],
            corner_face: &[],
            rings: &[],
            triangles: &[],
            triangle_face: &[],
            prim_node: &[],
            prim_material: &[],
            prim_face: &[],
            ..mesh(&pos, None)
        };
        assert_eq!(body(empty, 1), "");
    }
}
