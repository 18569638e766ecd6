//! Kinetic wavefront simulation of the weighted straight skeleton.
//!
//! The wavefront is a set of loops of vertices (doubly linked lists). Every wavefront
//! vertex sits between two wavefront edges; a wavefront edge is a piece of the offset
//! line `n·p = c + w·t` of a (cleaned) input edge, so a vertex moves linearly in time.
//!
//! Each step finds the earliest event time over all edge-collapse and vertex-hits-edge
//! candidates, advances to that time and resolves *every* coincidence there at once:
//! vertices within a tolerance are clustered into one skeleton node (union-find),
//! vertices touching the interior of a wavefront edge split that edge, and each cluster
//! is re-topologised by sorting the "passes" of the wavefront through the node by
//! angle and re-pairing the swept sectors. Loops that collapsed to zero area are
//! dropped (their edges become ridges). This handles edge events, split events,
//! vertex events and arbitrarily many simultaneous events uniformly.

mod resolve;

use crate::vector::v2::{cross, dot, sub};
use std::f64::consts::PI;

const TAU: f64 = 2.0 * PI;
/// Exterior-angle threshold under which a vertex counts as reflex or (nearly) straight and
/// is tested for split / touch events. Exactly, only exterior angles <= pi can touch
/// another wavefront part; the margin (0.01 rad) covers nearly straight vertices of noisy
/// inputs, whose events are numerically delicate.
const REFLEX_EXT: f64 = PI + 1e-2;

/// An offset line `n·p = c + w·t`, with unit direction `d` and inward normal `n = rot90(d)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Line {
    pub d: [f64; 2],
    pub n: [f64; 2],
    pub c: f64,
    pub w: f64,
}

impl Line {
    pub fn through(p: [f64; 2], q: [f64; 2], w: f64) -> Option<Line> {
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let l = (dx * dx + dy * dy).sqrt();
        if !(l > 0.0) {
            return None;
        }
        let d = [dx / l, dy / l];
        let n = [-d[1], d[0]];
        Some(Line {
            d,
            n,
            c: n[0] * p[0] + n[1] * p[1],
            w,
        })
    }
}

/// A directed piece of a face boundary: from node `a` to node `b`, on the face of line `face`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Seg {
    pub face: u32,
    pub a: u32,
    pub b: u32,
}

#[derive(Clone, Debug)]
struct Vx {
    p0: [f64; 2],
    t0: f64,
    v: [f64; 2],
    ein: u32,
    eout: u32,
    prev: u32,
    next: u32,
    node: u32,
    alive: bool,
    ext: f64,
    degen: bool,
    /// between collinear edges of different weights (t > 0): resolved by relabelling
    coll: bool,
}

pub(crate) struct SimOut {
    pub nodes: Vec<[f64; 3]>,
    pub segs: Vec<Seg>,
    /// All lines: the cleaned edges first, then virtual (weight-0, perpendicular) lines.
    pub lines: Vec<Line>,
}

struct Sim {
    lines: Vec<Line>,
    vs: Vec<Vx>,
    nodes: Vec<[f64; 3]>,
    segs: Vec<Seg>,
    t: f64,
    // scratch
    pos: Vec<[f64; 2]>,
    uf: Vec<u32>,
    sc: Scratch,
}

/// Reused buffers of `resolve`.
#[derive(Default)]
struct Scratch {
    alive: Vec<u32>,
    touches: Vec<(u32, u32, f64)>,
    cl_of: Vec<u32>,
    members: Vec<Vec<u32>>,
    root_cl: Vec<u32>,
    count: Vec<u32>,
    cl_node: Vec<u32>,
    passes: Vec<Pass>,
    seen: Vec<bool>,
    lp: Vec<u32>,
    nodes_end: Vec<u32>,
}

fn angle(d: [f64; 2]) -> f64 {
    let a = d[1].atan2(d[0]);
    if a < 0.0 {
        a + TAU
    } else {
        a
    }
}

enum Vel {
    Ok([f64; 2]),
    /// parallel, same direction, different weights: needs a virtual perpendicular edge
    Virtual,
    /// antiparallel: only valid inside a collapsed (dropped) loop
    Degenerate([f64; 2]),
}

fn velocity(a: &Line, b: &Line) -> Vel {
    let s = cross(a.d, b.d);
    let c = dot(a.d, b.d);
    if a.w == b.w && c > -0.5 {
        let k = a.w / (1.0 + c);
        return Vel::Ok([(a.n[0] + b.n[0]) * k, (a.n[1] + b.n[1]) * k]);
    }
    if s.abs() > 1e-10 {
        let det = cross(a.n, b.n);
        let vx = (a.w * b.n[1] - a.n[1] * b.w) / det;
        let vy = (a.n[0] * b.w - a.w * b.n[0]) / det;
        return Vel::Ok([vx, vy]);
    }
    if c > 0.0 {
        Vel::Virtual
    } else {
        Vel::Degenerate([a.n[0] * a.w, a.n[1] * a.w])
    }
}

fn find(uf: &mut [u32], mut x: u32) -> u32 {
    while uf[x as usize] != x {
        let p = uf[x as usize];
        uf[x as usize] = uf[p as usize];
        x = p;
    }
    x
}
fn union(uf: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(uf, a), find(uf, b));
    if ra != rb {
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        uf[hi as usize] = lo;
    }
}

struct Pass {
    ein: u32,
    eout: u32,
    prev: u32,
    next: u32,
    ext: f64,
    start: f64,
}

pub(crate) type SimResult<T> = Result<T, &'static str>;

/// Simulate the wavefront of a cleaned polygon. `pts`/`rings` as in [`super::clean::Cleaned`],
/// `w` one weight per cleaned edge, `eps` the distance tolerance.
pub(crate) fn simulate(
    pts: &[[f64; 2]],
    rings: &[usize],
    w: &[f64],
    eps: f64,
    max_events: usize,
) -> SimResult<SimOut> {
    let n = pts.len();
    let mut sim = Sim {
        lines: Vec::with_capacity(n + 4),
        vs: Vec::with_capacity(4 * n),
        nodes: Vec::with_capacity(3 * n),
        segs: Vec::with_capacity(8 * n),
        t: 0.0,
        pos: vec![],
        uf: vec![],
        sc: Scratch::default(),
    };
    for r in 0..rings.len() - 1 {
        let (a, b) = (rings[r], rings[r + 1]);
        for i in a..b {
            let j = if i + 1 == b { a } else { i + 1 };
            sim.lines
                .push(Line::through(pts[i], pts[j], w[i]).ok_or("zero-length edge")?);
        }
    }
    for (i, p) in pts.iter().enumerate() {
        sim.nodes.push([p[0], p[1], 0.0]);
        let _ = i;
    }
    for r in 0..rings.len() - 1 {
        let (a, b) = (rings[r], rings[r + 1]);
        let m = b - a;
        // create ring vertices; virtual edges may add extra vertices, so link afterwards
        let mut ring_vs: Vec<u32> = Vec::with_capacity(m + 2);
        for i in a..b {
            let ip = if i == a { b - 1 } else { i - 1 };
            let (pp, p, pn) = (pts[ip], pts[i], pts[if i + 1 == b { a } else { i + 1 }]);
            let cr = robust::orient2d(
                robust::Coord { x: pp[0], y: pp[1] },
                robust::Coord { x: p[0], y: p[1] },
                robust::Coord { x: pn[0], y: pn[1] },
            );
            let (la, lb) = (sim.lines[ip], sim.lines[i]);
            let mut turn = cross(la.d, lb.d).atan2(dot(la.d, lb.d));
            // the exact orientation decides convex / reflex / straight
            if cr == 0.0 || (cr > 0.0) != (turn > 0.0) {
                turn = 0.0;
            }
            let (f, l) = sim.make_vertex(ip as u32, i as u32, p, 0.0, i as u32, PI + turn)?;
            ring_vs.push(f);
            if l != f {
                ring_vs.push(l);
            }
        }
        let k = ring_vs.len();
        for q in 0..k {
            let v = ring_vs[q] as usize;
            sim.vs[v].next = ring_vs[(q + 1) % k];
            sim.vs[v].prev = ring_vs[(q + k - 1) % k];
        }
    }
    let mut events = 0usize;
    let debug = crate::skeleton::debug_enabled();
    loop {
        if debug {
            eprintln!("--- t = {}", sim.t);
            for (i, v) in sim.vs.iter().enumerate() {
                if v.alive {
                    eprintln!(
                        "  vx {i} at {:?} v {:?} in {} out {} prev {} next {} ext {:.4} node {}",
                        sim.at(i, sim.t),
                        v.v,
                        v.ein,
                        v.eout,
                        v.prev,
                        v.next,
                        v.ext,
                        v.node
                    );
                }
            }
        }
        if !sim.vs.iter().any(|v| v.alive) {
            break;
        }
        events += 1;
        if events > max_events {
            return Err("event cap exceeded");
        }
        let t = sim.next_event(eps);
        if !t.is_finite() {
            if crate::skeleton::debug_enabled() {
                eprintln!("t = {}", sim.t);
                for (i, v) in sim.vs.iter().enumerate() {
                    if v.alive {
                        eprintln!(
                            "vx {i}: {:?} at {:?} line in {:?} out {:?}",
                            v,
                            sim.at(i, sim.t),
                            sim.lines[v.ein as usize],
                            sim.lines[v.eout as usize]
                        );
                    }
                }
            }
            let all_real_zero = sim.vs.iter().filter(|v| v.alive).all(|v| {
                (v.ein as usize) < n
                    && (v.eout as usize) < n
                    && sim.lines[v.ein as usize].w == 0.0
                    && sim.lines[v.eout as usize].w == 0.0
            });
            return Err(if all_real_zero {
                "a region enclosed by weight-0 edges is never swept"
            } else {
                "wavefront never collapses"
            });
        }
        if t > sim.t {
            sim.t = t;
        }
        let mut e = eps;
        let mut ok = false;
        for _ in 0..4 {
            if sim.resolve(e)? {
                ok = true;
                break;
            }
            e *= 10.0;
        }
        if !ok {
            return Err("stalled event");
        }
    }
    Ok(SimOut {
        nodes: sim.nodes,
        segs: sim.segs,
        lines: sim.lines,
    })
}

impl Sim {
    #[inline]
    fn at(&self, i: usize, t: f64) -> [f64; 2] {
        let v = &self.vs[i];
        let dt = t - v.t0;
        [v.p0[0] + v.v[0] * dt, v.p0[1] + v.v[1] * dt]
    }

    /// Create the vertex between lines `ein` and `eout` at `p`, time `t`, node `node`.
    /// Returns the first and last created vertex (two when a virtual edge is needed),
    /// linked to each other but not to the rest of the loop.
    fn make_vertex(
        &mut self,
        ein: u32,
        eout: u32,
        p: [f64; 2],
        t: f64,
        node: u32,
        ext: f64,
    ) -> SimResult<(u32, u32)> {
        let (la, lb) = (self.lines[ein as usize], self.lines[eout as usize]);
        match velocity(&la, &lb) {
            Vel::Ok(v) => {
                let id = self.push_vx(ein, eout, p, t, node, ext, v, false);
                Ok((id, id))
            }
            Vel::Degenerate(v) => {
                let id = self.push_vx(ein, eout, p, t, node, ext, v, true);
                Ok((id, id))
            }
            Vel::Virtual if t > 0.0 => {
                // the faster edge takes over the slower one's adjacent segment (see `relabel`)
                let (lf, _) = if la.w > lb.w { (la, lb) } else { (lb, la) };
                let id = self.push_vx(
                    ein,
                    eout,
                    p,
                    t,
                    node,
                    ext,
                    [lf.n[0] * lf.w, lf.n[1] * lf.w],
                    false,
                );
                self.vs[id as usize].coll = true;
                Ok((id, id))
            }
            Vel::Virtual => {
                let step = if la.w > lb.w {
                    [-la.n[0], -la.n[1]]
                } else {
                    la.n
                };
                let n = [-step[1], step[0]];
                let pid = self.lines.len() as u32;
                self.lines.push(Line {
                    d: step,
                    n,
                    c: dot(n, p),
                    w: 0.0,
                });
                let (ea, eb) = if la.w > lb.w {
                    (PI * 0.5, PI * 1.5)
                } else {
                    (PI * 1.5, PI * 0.5)
                };
                let lp = self.lines[pid as usize];
                let va = match velocity(&la, &lp) {
                    Vel::Ok(v) => v,
                    _ => return Err("virtual edge velocity"),
                };
                let vb = match velocity(&lp, &lb) {
                    Vel::Ok(v) => v,
                    _ => return Err("virtual edge velocity"),
                };
                let a = self.push_vx(ein, pid, p, t, node, ea + (ext - PI) * 0.5, va, false);
                let b = self.push_vx(pid, eout, p, t, node, eb + (ext - PI) * 0.5, vb, false);
                self.vs[a as usize].next = b;
                self.vs[b as usize].prev = a;
                Ok((a, b))
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn push_vx(
        &mut self,
        ein: u32,
        eout: u32,
        p: [f64; 2],
        t: f64,
        node: u32,
        ext: f64,
        v: [f64; 2],
        degen: bool,
    ) -> u32 {
        let id = self.vs.len() as u32;
        self.vs.push(Vx {
            p0: p,
            t0: t,
            v,
            ein,
            eout,
            prev: id,
            next: id,
            node,
            alive: true,
            ext,
            degen,
            coll: false,
        });
        id
    }

    /// Node of vertex `i` at time `t`: its own node if it was born now, else a new node.
    fn node_now(&mut self, i: usize, t: f64) -> u32 {
        let v = &self.vs[i];
        if v.t0 == t && self.nodes[v.node as usize][2] == t {
            v.node
        } else {
            let p = self.at(i, t);
            self.nodes.push([p[0], p[1], t]);
            (self.nodes.len() - 1) as u32
        }
    }

    /// Vertex `u` sits between collinear edges of different weights: the wavefront
    /// segment of the slower edge next to `u` is taken over by the faster edge (the
    /// slower face is capped by that segment at the current height).
    fn relabel(&mut self, u: usize, t: f64) -> SimResult<()> {
        let (a, c) = (self.vs[u].ein, self.vs[u].eout);
        if crate::skeleton::debug_enabled() {
            eprintln!(
                "relabel u={u} a={a} (w {}) c={c} (w {}) prev {} next {} t {t}",
                self.lines[a as usize].w,
                self.lines[c as usize].w,
                self.vs[u].prev,
                self.vs[u].next
            );
        }
        let nu = self.node_now(u, t);
        let (prev, next) = (self.vs[u].prev as usize, self.vs[u].next as usize);
        if prev == u || next == u || prev == next {
            // tiny loop: will be dropped
            self.vs[u].coll = false;
            self.vs[u].degen = true;
            return Ok(());
        }
        let ext_u = self.vs[u].ext;
        if self.lines[a as usize].w > self.lines[c as usize].w {
            // segment u -> next (edge c) becomes edge a
            let w = next;
            let nw = self.node_now(w, t);
            self.end_arc(u, nu);
            self.end_arc(w, nw);
            if nu != nw {
                self.segs.push(Seg {
                    face: a,
                    a: nu,
                    b: nw,
                });
                self.segs.push(Seg {
                    face: c,
                    a: nw,
                    b: nu,
                });
            }
            let p = [self.nodes[nw as usize][0], self.nodes[nw as usize][1]];
            let (wout, wnext, wext) = (self.vs[w].eout, self.vs[w].next, self.vs[w].ext);
            if wout == a {
                self.vs[prev].next = wnext;
                self.vs[wnext as usize].prev = prev as u32;
                return Ok(());
            }
            let (f, l) = self.make_vertex(a, wout, p, t, nw, wext + (ext_u - PI))?;
            self.link(prev as u32, f, l, wnext);
        } else {
            // segment prev -> u (edge a) becomes edge c
            let x = prev;
            let nx = self.node_now(x, t);
            self.end_arc(u, nu);
            self.end_arc(x, nx);
            if nu != nx {
                self.segs.push(Seg {
                    face: c,
                    a: nx,
                    b: nu,
                });
                self.segs.push(Seg {
                    face: a,
                    a: nu,
                    b: nx,
                });
            }
            let p = [self.nodes[nx as usize][0], self.nodes[nx as usize][1]];
            let (xin, xprev, xext) = (self.vs[x].ein, self.vs[x].prev, self.vs[x].ext);
            if xin == c {
                self.vs[xprev as usize].next = next as u32;
                self.vs[next].prev = xprev;
                return Ok(());
            }
            let (f, l) = self.make_vertex(xin, c, p, t, nx, xext + (ext_u - PI))?;
            self.link(xprev, f, l, next as u32);
        }
        Ok(())
    }

    fn link(&mut self, prev: u32, f: u32, l: u32, next: u32) {
        self.vs[f as usize].prev = prev;
        self.vs[prev as usize].next = f;
        self.vs[l as usize].next = next;
        self.vs[next as usize].prev = l;
    }

    fn end_arc(&mut self, i: usize, node: u32) {
        let v = &self.vs[i];
        if v.node != node {
            self.segs.push(Seg {
                face: v.ein,
                a: v.node,
                b: node,
            });
            self.segs.push(Seg {
                face: v.eout,
                a: node,
                b: v.node,
            });
        }
        self.vs[i].alive = false;
    }

    fn next_event(&self, eps: f64) -> f64 {
        let t = self.t;
        let mut best = f64::INFINITY;
        for (i, v) in self.vs.iter().enumerate() {
            if !v.alive {
                continue;
            }
            let j = v.next as usize;
            let d = self.lines[v.eout as usize].d;
            let rate = dot(sub(self.vs[j].v, v.v), d);
            if rate < -1e-13 {
                let l = dot(sub(self.at(j, t), self.at(i, t)), d);
                let te = t + l.max(0.0) / -rate;
                if te < best {
                    best = te;
                }
            }
        }
        for (i, v) in self.vs.iter().enumerate() {
            if !v.alive || v.ext > REFLEX_EXT {
                continue;
            }
            let pi = self.at(i, t);
            for (k, s) in self.vs.iter().enumerate() {
                if !s.alive || k == i || s.next as usize == i {
                    continue;
                }
                let ln = &self.lines[s.eout as usize];
                let pk = self.at(k, t);
                let rate = dot(ln.n, v.v) - ln.w;
                if rate >= -1e-13 {
                    continue;
                }
                let dd = dot(ln.n, sub(pi, pk));
                if dd < -eps {
                    continue;
                }
                if dd <= eps && (v.node == s.node || v.node == self.vs[s.next as usize].node) {
                    // born together at the endpoint of this segment: sectors are disjoint
                    continue;
                }
                let te = t + dd.max(0.0) / -rate;
                if te >= best {
                    continue;
                }
                let dt = te - t;
                let h = [pi[0] + v.v[0] * dt, pi[1] + v.v[1] * dt];
                let a = self.at(k, te);
                let b = self.at(s.next as usize, te);
                let sa = dot(sub(h, a), ln.d);
                let sb = dot(sub(b, a), ln.d);
                if sa >= -eps && sa <= sb + eps {
                    best = te;
                }
            }
        }
        best
    }
}
