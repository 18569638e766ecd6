//! Weighted straight skeleton of simple polygons with holes.
//!
//! # Algorithm
//!
//! 1. **Cleaning** (module `clean`): duplicate / near-duplicate points (relative tolerance
//!    [`CLEAN_TOL`] of the polygon size) and zero-width spikes are removed, rings that
//!    become degenerate are dropped and ring orientation is fixed (outer CCW, holes CW).
//!    Collinear vertices are kept (see "faces" below). Every cleaned edge keeps the
//!    index of the original input edge it comes from.
//! 2. **Kinetic wavefront simulation**: the earliest event time over all edge-collapse
//!    and vertex-hits-edge candidates is found, every wavefront vertex is advanced to
//!    it and *all* coincidences at that time are resolved together (clustering into one
//!    node, splitting, re-pairing by angular order of the swept sectors, dropping
//!    collapsed loops). Simultaneous events (squares, rectangles, rectilinear shapes)
//!    therefore produce single nodes of any degree. The number of event steps is capped
//!    (`8 n + 40`, far above what valid inputs need: about `n`), so it never hangs.
//! 3. **Validation**: the result is accepted only if (a) the face boundaries cancel
//!    exactly as chains (every interior arc is used once in each direction, the cleaned
//!    polygon boundary once), (b) every face of a positive-weight edge is a (weakly)
//!    simple CCW polygon, checked with adaptive-exact `orient2d` (crossings shallower
//!    than 1e-8 of the polygon size, i.e. numerical grazing of near-coincident nodes,
//!    are tolerated), (c) the face areas add
//!    up to the polygon area (relative 1e-9), and (d) every node of the face of edge `e`
//!    satisfies `dist(node, line(e)) == w_e · t` (absolute tolerance [`HEIGHT_TOL`] ×
//!    polygon size). (a)+(b) imply that the faces partition the polygon.
//! 4. On failure (or a panic, caught per polygon) the cleaned input is perturbed by a
//!    tiny deterministic amount (1e-7, then 1e-6 of the polygon size) and solved again
//!    (status [`STATUS_PERTURBED`]); if that fails too the status is [`STATUS_FAILED`]
//!    and no faces are returned.
//!
//! # Output conventions
//!
//! * Nodes are `(x, y, t)`; `t` is the wavefront time at which the node is reached: a
//!   point at distance `d` from an edge of weight `w` is reached at `t = d / w`, so the
//!   roof height is `t · tan(pitch)` for a unit-weight edge.
//! * The first nodes of a polygon are its **original** input vertices in input order
//!   (`t = 0`, unmodified coordinates), followed by the skeleton nodes (`t > 0`).
//! * One face per original input edge, in input order: a CCW polygon of node indices
//!   (local to the polygon) starting with the edge's two endpoints `[start, end, ...]`
//!   followed by the skeleton nodes.
//!   - Input edges that cleaning removed (zero-length edges of duplicate points, the
//!     short half of a spike) get an **empty** face.
//!   - If a ring had the wrong orientation it is reversed, so the face of input edge
//!     `j` (from vertex `j` to `j+1`) starts `[j+1, j, ...]` (still CCW).
//!   - If a spike was removed, the remaining edge's face starts with the original
//!     vertex where the cleaned edge ends (not the removed spike tip).
//!   - Collinear input vertices are kept: the roof plane of two collinear edges of equal
//!     weight is split by the perpendicular through the shared vertex, each edge keeps
//!     its own face. If the weights differ, a vertical step is inserted (a virtual
//!     weight-0 perpendicular edge, whose degenerate face is not returned), so the two
//!     faces do not share that boundary: the roof has a vertical wall there.
//!   - When, during the simulation, two collinear wavefront edges of *different* weights
//!     become adjacent (e.g. a step between them collapsed), the faster edge takes over
//!     the slower one's wavefront segment: the slower face is capped by a horizontal
//!     segment at the current height and the faster face continues above it.
//!   - Faces of weight-0 edges (gables) are degenerate in 2D: all their nodes lie on
//!     the edge's line (they are vertical in 3D).
//!   - With unequal weights a fast edge can flow around other faces (e.g. around a small
//!     courtyard) and enclose them. Such a face is returned as ONE weakly simple polygon:
//!     its inner boundary is joined to the outer one by a zero-width bridge (the two
//!     bridge nodes appear twice). Faces are otherwise simple.
//!
//! The weights are edge speeds: weight 0 means the edge does not move (gable), other
//! positive values give faces of different pitch. Negative or non-finite weights or
//! coordinates give status [`STATUS_FAILED`].

// `!(a > b)` is used on purpose: it is also true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub(crate) mod clean;
mod validate;
mod wavefront;

use crate::error::Result as CoreResult;
use crate::validate as check;
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Status: the skeleton was computed and validated.
pub const STATUS_OK: u8 = 0;
/// Status: the skeleton was computed and validated after a tiny deterministic perturbation.
pub const STATUS_PERTURBED: u8 = 1;
/// Status: no valid skeleton could be computed; the polygon has no faces.
pub const STATUS_FAILED: u8 = 2;

/// Relative tolerance (of the polygon size) for duplicate points and spikes.
pub const CLEAN_TOL: f64 = 1e-7;
/// Relative tolerance (of the polygon size) for clustering simultaneous events.
pub const EVENT_TOL: f64 = 1e-9;
/// Relative tolerance (of the polygon size) for node heights in validation.
pub const HEIGHT_TOL: f64 = 1e-6;

/// Straight skeleton of one polygon.
#[derive(Clone, Debug, Default)]
pub struct Skeleton {
    /// Nodes `(x, y, t)`: the original input vertices first (t = 0), then skeleton nodes.
    pub nodes: Vec<[f64; 3]>,
    /// One face per original input edge (node indices into `nodes`, CCW, starting with the
    /// edge's endpoints); empty for edges removed by cleaning or when `status == 2`.
    pub faces: Vec<Vec<u32>>,
    /// [`STATUS_OK`], [`STATUS_PERTURBED`] or [`STATUS_FAILED`].
    pub status: u8,
}

/// Compute the weighted straight skeleton of one polygon with holes.
///
/// * `coords`: interleaved `x, y` of every ring vertex.
/// * `ring_offsets`: CSR offsets of the rings into the vertices, starting at 0
///   (length `n_rings + 1`); the first ring is the outer ring.
/// * `weights`: one per vertex = per edge (edge `j` of a ring goes from its vertex `j` to
///   vertex `j + 1` modulo the ring length).
///
/// Never panics; the result's `status` tells whether it is valid (see module docs).
pub fn skeleton_polygon(coords: &[f64], ring_offsets: &[usize], weights: &[f64]) -> Skeleton {
    let n = ring_offsets.last().copied().unwrap_or(0);
    let mut sk = Skeleton {
        nodes: Vec::with_capacity(3 * n),
        faces: vec![Vec::new(); n],
        status: STATUS_FAILED,
    };
    if coords.len() < 2 * n || weights.len() < n || ring_offsets.first() != Some(&0) {
        return sk;
    }
    for i in 0..n {
        sk.nodes.push([coords[2 * i], coords[2 * i + 1], 0.0]);
    }
    let cleaned = match catch_unwind(AssertUnwindSafe(|| {
        clean::clean(coords, ring_offsets, weights, CLEAN_TOL)
    })) {
        Ok(Some(c)) => c,
        _ => return sk,
    };
    let mut perturbed;
    for attempt in 0..3 {
        let cl = if attempt == 0 {
            &cleaned
        } else {
            perturbed = cleaned.clone();
            perturb(&mut perturbed, if attempt == 1 { 1e-7 } else { 1e-6 });
            &perturbed
        };
        let res = catch_unwind(AssertUnwindSafe(|| solve_cleaned(cl)));
        if let Ok(Ok((nodes, faces))) = res {
            let nc = cl.pts.len();
            let map = |k: u32| -> u32 {
                let k = k as usize;
                if k < nc {
                    cl.vert_orig[k] as u32
                } else {
                    (n + k - nc) as u32
                }
            };
            let o = cl.origin;
            sk.nodes
                .extend(nodes[nc..].iter().map(|p| [p[0] + o[0], p[1] + o[1], p[2]]));
            for (e, f) in faces.iter().enumerate() {
                let mut out = Vec::with_capacity(f.len());
                out.push(cl.orig_start[e] as u32);
                out.push(cl.orig_end[e] as u32);
                out.extend(f[2..].iter().map(|&k| map(k)));
                sk.faces[cl.orig_edge[e]] = out;
            }
            sk.status = if attempt == 0 {
                STATUS_OK
            } else {
                STATUS_PERTURBED
            };
            return sk;
        }
    }
    sk
}

/// Whether the `PGCAD_SKDEBUG` environment variable asks for debug traces (read once).
pub(crate) fn debug_enabled() -> bool {
    static DEBUG: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *DEBUG.get_or_init(|| std::env::var_os("PGCAD_SKDEBUG").is_some())
}

/// Debug helper: solve and return the failure reason of the unperturbed attempt.
#[doc(hidden)]
pub fn debug_failure(coords: &[f64], ring_offsets: &[usize], weights: &[f64]) -> Option<String> {
    let cl = match clean::clean(coords, ring_offsets, weights, CLEAN_TOL) {
        Some(c) => c,
        None => return Some("cleaning: degenerate polygon".into()),
    };
    if crate::skeleton::debug_enabled() {
        let n = cl.pts.len();
        match wavefront::simulate(&cl.pts, &cl.rings, &cl.w, EVENT_TOL * cl.scale, 8 * n + 40) {
            Ok(sim) => {
                for (i, nd) in sim.nodes.iter().enumerate() {
                    eprintln!("node {i}: {nd:?}");
                }
                for s in &sim.segs {
                    eprintln!("seg face {} : {} -> {}", s.face, s.a, s.b);
                }
            }
            Err(e) => eprintln!("sim error {e}"),
        }
    }
    match solve_cleaned(&cl) {
        Ok(_) => None,
        Err(e) => Some(e.to_string()),
    }
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn perturb(cl: &mut clean::Cleaned, rel: f64) {
    let m = cl.scale * rel;
    for (i, p) in cl.pts.iter_mut().enumerate() {
        for (k, c) in p.iter_mut().enumerate() {
            let h = splitmix((i as u64) * 2 + k as u64 + 12345);
            let u = (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            *c += u * m;
        }
    }
}

/// Simulate, build faces (local to the cleaned polygon) and validate.
/// The nodes and the faces of a solved skeleton (local to the cleaned polygon).
type Solved = (Vec<[f64; 3]>, Vec<Vec<u32>>);

fn solve_cleaned(cl: &clean::Cleaned) -> Result<Solved, &'static str> {
    let n = cl.pts.len();
    let eps = EVENT_TOL * cl.scale;
    let sim = wavefront::simulate(&cl.pts, &cl.rings, &cl.w, eps, 8 * n + 40)?;
    let faces = validate::build_and_validate(cl, &sim, HEIGHT_TOL * cl.scale)?;
    Ok((sim.nodes, faces))
}

/// Straight skeletons of many polygons (flat CSR output), see [`skeleton_batch`].
#[derive(Clone, Debug, Default)]
pub struct SkeletonBatch {
    /// Interleaved `x, y, t` of every node of every polygon (3 floats per node).
    pub nodes: Vec<f64>,
    /// CSR offsets into the nodes per polygon (length `n_polys + 1`, in nodes, not floats).
    /// The first nodes of polygon `p` are its input vertices in input order.
    pub node_offsets: Vec<usize>,
    /// CSR offsets into `face_nodes`, one face per input edge = per input vertex, in
    /// input order (length `n_vertices + 1`).
    pub face_offsets: Vec<usize>,
    /// Node indices of the faces, **local** to the polygon (add `node_offsets[p]` for a
    /// global index).
    pub face_nodes: Vec<u32>,
    /// Per polygon: [`STATUS_OK`], [`STATUS_PERTURBED`] or [`STATUS_FAILED`].
    pub status: Vec<u8>,
}

/// Weighted straight skeletons of many polygons with holes in one call.
///
/// * `coords`: flat `x0, y0, x1, y1, ...` of every ring vertex.
/// * `ring_offsets`: CSR offsets into vertices (length `n_rings + 1`, starting at 0).
/// * `poly_offsets`: CSR offsets into rings (length `n_polys + 1`, from 0 to `n_rings`);
///   the first ring of a polygon is its outer ring.
/// * `weights`: one per vertex (= per edge: edge `j` of a ring goes from vertex `j` to
///   vertex `j + 1` modulo the ring length); `0` = gable (the edge does not move).
///
/// # Errors
/// [`CoreError`](crate::error::CoreError) naming the argument on malformed offsets or
/// lengths and non-finite coordinates. Per-polygon failures (negative or non-finite
/// weights included) are reported in [`SkeletonBatch::status`]; a failed polygon still has its input vertices as nodes
/// but only empty faces. See the [module docs](self) for the face conventions.
pub fn skeleton_batch(
    coords: &[f64],
    ring_offsets: &[usize],
    poly_offsets: &[usize],
    weights: &[f64],
) -> CoreResult<SkeletonBatch> {
    let n_vertices = check::tuples("coords", coords.len(), 2)?;
    check::fits_u32("coords", n_vertices)?;
    let n_rings = check::csr("ring_offsets", ring_offsets, n_vertices)?;
    check::csr("poly_offsets", poly_offsets, n_rings)?;
    check::length("weights", weights.len(), n_vertices, "one per vertex")?;
    check::finite("coords", coords)?;
    let n_polys = poly_offsets.len().saturating_sub(1);
    let mut out = SkeletonBatch {
        nodes: Vec::with_capacity(n_vertices * 6),
        node_offsets: Vec::with_capacity(n_polys + 1),
        face_offsets: Vec::with_capacity(n_vertices + 1),
        face_nodes: Vec::with_capacity(n_vertices * 5),
        status: Vec::with_capacity(n_polys),
    };
    out.node_offsets.push(0);
    out.face_offsets.push(0);
    let one = |p: usize| -> (Skeleton, bool) {
        let (r0, r1) = (poly_offsets[p], poly_offsets[p + 1]);
        let (v0, v1) = (ring_offsets[r0], ring_offsets[r1]);
        let local: Vec<usize> = ring_offsets[r0..=r1].iter().map(|&o| o - v0).collect();
        if r1 > r0 {
            (
                skeleton_polygon(&coords[2 * v0..2 * v1], &local, &weights[v0..v1]),
                true,
            )
        } else {
            (Skeleton::default(), false)
        }
    };
    // Polygons are independent: big batches are solved on every core (rayon), the
    // results gathered in input order, so the output does not depend on the threads.
    let solved: Vec<(Skeleton, bool)> = if n_polys >= PARALLEL_MIN {
        (0..n_polys)
            .into_par_iter()
            .with_min_len(64)
            .map(one)
            .collect()
    } else {
        (0..n_polys).map(one).collect()
    };
    for (sk, has_rings) in solved {
        for nd in &sk.nodes {
            out.nodes.extend_from_slice(nd);
        }
        out.node_offsets.push(out.nodes.len() / 3);
        for f in &sk.faces {
            out.face_nodes.extend_from_slice(f);
            out.face_offsets.push(out.face_nodes.len());
        }
        out.status
            .push(if has_rings { sk.status } else { STATUS_FAILED });
    }
    Ok(out)
}

/// Batches of at least this many polygons are solved in parallel.
const PARALLEL_MIN: usize = 256;
