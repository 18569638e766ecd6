//! Event resolution: everything that coincides at the current time, resolved at once.
//!
//! One call of [`Sim::resolve`] runs five phases over the live wavefront:
//!
//! 1. [`Sim::find_coincidences`]: consecutive vertices that met, and reflex vertices
//!    that reached another vertex, are united (union-find); a reflex vertex that reached
//!    the interior of an edge is recorded as a touch;
//! 2. [`Sim::form_clusters`]: each union of two or more vertices (or holding a touch)
//!    becomes a cluster with one new skeleton node at the mean of its positions;
//! 3. [`Sim::insert_touches`]: touched edges are split at the touch points, the new
//!    vertices joining their clusters;
//! 4. [`Sim::reconnect_clusters`]: around each node, the passes of the wavefront are
//!    sorted by angle and re-paired, making the vertices that leave the node;
//! 5. [`Sim::relabel_collinear`] and [`Sim::drop_collapsed_loops`]: collinear vertices
//!    between edges of different weights are relabelled, and loops that collapsed to
//!    two vertices or fewer end (their edges become ridges).

use super::{angle, find, union, Pass, Scratch, Seg, Sim, SimResult, Vx, PI, REFLEX_EXT, TAU};
use crate::vector::v2::{dist, dot, sub};

/// The speed of a wavefront vertex.
fn speed(v: &Vx) -> f64 {
    (v.v[0] * v.v[0] + v.v[1] * v.v[1]).sqrt()
}

impl Sim {
    /// Resolve every coincidence at the current time. Returns whether anything changed.
    pub(super) fn resolve(&mut self, eps: f64) -> SimResult<bool> {
        let t = self.t;
        let nv = self.vs.len();
        let mut pos = std::mem::take(&mut self.pos);
        let mut uf = std::mem::take(&mut self.uf);
        let mut sc = std::mem::take(&mut self.sc);
        pos.clear();
        uf.clear();
        sc.alive.clear();
        for i in 0..nv {
            pos.push(self.at(i, t));
            uf.push(i as u32);
            if self.vs[i].alive {
                sc.alive.push(i as u32);
            }
        }
        self.find_coincidences(eps, &pos, &mut uf, &mut sc);
        let ncl = self.form_clusters(&mut uf, &pos, &mut sc);
        self.insert_touches(&mut pos, &mut sc);
        self.reconnect_clusters(ncl, &mut pos, &mut sc)?;
        let mut changed = ncl > 0;
        changed |= self.relabel_collinear(nv)?;
        changed |= self.drop_collapsed_loops(&mut sc)?;
        self.pos = pos;
        self.uf = uf;
        self.sc = sc;
        Ok(changed)
    }

    /// Phase 1: unite the vertices that coincide at `pos` (consecutive ones that met,
    /// reflex ones that reached another vertex) and record in `sc.touches` each reflex
    /// vertex that reached the interior of an edge, as (vertex, edge's start vertex,
    /// distance along the edge).
    fn find_coincidences(&self, eps: f64, pos: &[[f64; 2]], uf: &mut [u32], sc: &mut Scratch) {
        let alive = &sc.alive;
        // positional uncertainty of fast vertices: events within `tau` (time) are simultaneous
        let tau = 1e-14 * self.t.abs();
        // consecutive vertices
        for &i in alive.iter() {
            let v = &self.vs[i as usize];
            let j = v.next as usize;
            if j == i as usize {
                continue;
            }
            if dist(pos[i as usize], pos[j]) <= eps + (speed(v) + speed(&self.vs[j])) * tau {
                let d = self.lines[v.eout as usize].d;
                let rate = dot(sub(self.vs[j].v, v.v), d);
                if rate <= 1e-13 {
                    union(uf, i, j as u32);
                }
            }
        }
        // reflex vertices against other vertices and edges
        let touches = &mut sc.touches;
        touches.clear();
        for &i in alive.iter() {
            let v = &self.vs[i as usize];
            if v.ext > REFLEX_EXT {
                continue;
            }
            let pi = pos[i as usize];
            for &k in alive.iter() {
                if k == i {
                    continue;
                }
                let s = &self.vs[k as usize];
                let kn = s.next;
                let same_k = v.node == s.node;
                let same_kn = v.node == self.vs[kn as usize].node;
                if kn != i
                    && v.next != k
                    && !same_k
                    && dist(pi, pos[k as usize]) <= eps + (speed(v) + speed(s)) * tau
                {
                    union(uf, i, k);
                }
                if kn == i {
                    continue;
                }
                let ln = &self.lines[s.eout as usize];
                let a = pos[k as usize];
                let b = pos[kn as usize];
                let dd = dot(ln.n, sub(pi, a));
                if dd.abs() > eps {
                    continue;
                }
                let sa = dot(sub(pi, a), ln.d);
                let sb = dot(sub(b, a), ln.d);
                if sa < -eps || sa > sb + eps {
                    continue;
                }
                if dist(pi, a) <= 2.0 * eps {
                    if v.next != k && !same_k {
                        union(uf, i, k);
                    }
                } else if dist(pi, b) <= 2.0 * eps {
                    if v.prev != kn && !same_kn {
                        union(uf, i, kn);
                    }
                } else if sa > 0.0 && sa < sb {
                    touches.push((i, k, sa));
                }
            }
        }
    }

    /// Phase 2: one cluster per union of two or more vertices, or of one vertex with a
    /// touch; fills `sc.cl_of` (cluster of each vertex, `u32::MAX` for none),
    /// `sc.members`, `sc.root_cl` and `sc.cl_node` (the new node of each cluster), and
    /// rewrites each touch's vertex as its union's root. Returns the number of clusters.
    fn form_clusters(&mut self, uf: &mut [u32], pos: &[[f64; 2]], sc: &mut Scratch) -> usize {
        let nv = uf.len();
        let alive = &sc.alive;
        let touches = &mut sc.touches;
        let cl_of = &mut sc.cl_of;
        cl_of.clear();
        cl_of.resize(nv, u32::MAX);
        let cl_members = &mut sc.members;
        let mut ncl = 0usize;
        let root_cl = &mut sc.root_cl;
        root_cl.clear();
        root_cl.resize(nv, u32::MAX);
        let count = &mut sc.count;
        count.clear();
        count.resize(nv, 0);
        for &i in alive.iter() {
            let r = find(uf, i);
            count[r as usize] += 1;
        }
        for tch in touches.iter_mut() {
            let r = find(uf, tch.0);
            tch.0 = r;
        }
        for &i in alive.iter() {
            let r = find(uf, i) as usize;
            if count[r] < 2 && !touches.iter().any(|t| t.0 as usize == r) {
                continue;
            }
            if root_cl[r] == u32::MAX {
                root_cl[r] = ncl as u32;
                if cl_members.len() <= ncl {
                    cl_members.push(Vec::new());
                }
                cl_members[ncl].clear();
                ncl += 1;
            }
            let c = root_cl[r];
            cl_of[i as usize] = c;
            cl_members[c as usize].push(i);
        }
        let cl_node = &mut sc.cl_node;
        cl_node.clear();
        for m in &cl_members[..ncl] {
            let mut p = [0.0, 0.0];
            for &i in m {
                p[0] += pos[i as usize][0];
                p[1] += pos[i as usize][1];
            }
            let k = m.len() as f64;
            cl_node.push(self.nodes.len() as u32);
            self.nodes.push([p[0] / k, p[1] / k, self.t]);
        }
        ncl
    }

    /// Phase 3: split each touched edge at its touch points (in order along the edge);
    /// each new vertex sits at its touch point and joins its cluster.
    fn insert_touches(&mut self, pos: &mut Vec<[f64; 2]>, sc: &mut Scratch) {
        let t = self.t;
        let touches = &mut sc.touches;
        touches.sort_by(|a, b| {
            a.1.cmp(&b.1)
                .then(a.2.partial_cmp(&b.2).unwrap_or(std::cmp::Ordering::Equal))
        });
        touches.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1);
        let mut q = 0;
        while q < touches.len() {
            let k = touches[q].1;
            let kn = self.vs[k as usize].next;
            let e = self.vs[k as usize].eout;
            let ln = self.lines[e as usize];
            let mut prev = k;
            while q < touches.len() && touches[q].1 == k {
                let (root, _, sa) = touches[q];
                let c = sc.root_cl[root as usize];
                let a = pos[k as usize];
                let p = [a[0] + ln.d[0] * sa, a[1] + ln.d[1] * sa];
                let x = self.push_vx(
                    e,
                    e,
                    p,
                    t,
                    sc.cl_node[c as usize],
                    PI,
                    [ln.n[0] * ln.w, ln.n[1] * ln.w],
                    false,
                );
                pos.push(p);
                sc.cl_of.push(c);
                sc.members[c as usize].push(x);
                self.vs[x as usize].prev = prev;
                self.vs[prev as usize].next = x;
                prev = x;
                q += 1;
            }
            self.vs[prev as usize].next = kn;
            self.vs[kn as usize].prev = prev;
        }
    }

    /// Phase 4: end the arcs of every cluster's vertices at its node and reconnect the
    /// wavefront there: the passes through the node (runs of consecutive members) sorted
    /// by angle, each swept sector between two passes making the vertex that leaves it.
    fn reconnect_clusters(
        &mut self,
        ncl: usize,
        pos: &mut Vec<[f64; 2]>,
        sc: &mut Scratch,
    ) -> SimResult<()> {
        let t = self.t;
        let cl_of = &mut sc.cl_of;
        let cl_members = &mut sc.members;
        let cl_node = &sc.cl_node;
        let passes = &mut sc.passes;
        for c in 0..ncl {
            let members = std::mem::take(&mut cl_members[c]);
            let node = cl_node[c];
            let cu = c as u32;
            passes.clear();
            for &m in &members {
                let pv = self.vs[m as usize].prev;
                if cl_of[pv as usize] == cu {
                    continue;
                }
                // m starts a run
                let mut last = m;
                let mut ext = self.vs[m as usize].ext;
                let mut guard = 0;
                while cl_of[self.vs[last as usize].next as usize] == cu {
                    last = self.vs[last as usize].next;
                    ext += self.vs[last as usize].ext - PI;
                    guard += 1;
                    if guard > members.len() {
                        return Err("broken loop");
                    }
                }
                let ein = self.vs[m as usize].ein;
                let din = self.lines[ein as usize].d;
                passes.push(Pass {
                    ein,
                    eout: self.vs[last as usize].eout,
                    prev: pv,
                    next: self.vs[last as usize].next,
                    ext: ext.clamp(0.0, TAU),
                    start: angle([-din[0], -din[1]]),
                });
            }
            for &m in &members {
                self.end_arc(m as usize, node);
            }
            cl_members[c] = members;
            let np = self.nodes[node as usize];
            let p = [np[0], np[1]];
            let k = passes.len();
            if k == 0 {
                continue;
            }
            passes.sort_by(|a, b| {
                a.start
                    .partial_cmp(&b.start)
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(
                        a.ext
                            .partial_cmp(&b.ext)
                            .unwrap_or(std::cmp::Ordering::Equal),
                    )
            });
            for j in 0..k {
                let jn = (j + 1) % k;
                let (ein, eout, prev, next, ext) = if k == 1 {
                    let ps = &passes[0];
                    (ps.ein, ps.eout, ps.prev, ps.next, ps.ext)
                } else {
                    let mut gap = passes[jn].start - passes[j].start;
                    if jn == 0 {
                        gap += TAU;
                    }
                    gap -= passes[j].ext;
                    let gap = gap.clamp(0.0, TAU);
                    (
                        passes[jn].ein,
                        passes[j].eout,
                        passes[jn].prev,
                        passes[j].next,
                        TAU - gap,
                    )
                };
                if ein == eout {
                    // the same edge continues through the node: no vertex
                    self.vs[prev as usize].next = next;
                    self.vs[next as usize].prev = prev;
                    continue;
                }
                let (f, l) = self.make_vertex(ein, eout, p, t, node, ext)?;
                self.vs[f as usize].prev = prev;
                self.vs[prev as usize].next = f;
                self.vs[l as usize].next = next;
                self.vs[next as usize].prev = l;
                while pos.len() < self.vs.len() {
                    pos.push(p);
                    cl_of.push(u32::MAX);
                }
            }
        }
        Ok(())
    }

    /// Phase 5a: collinear vertices between edges of different weights: the faster edge
    /// takes over. `nv` (the vertex count when the step began) bounds the cascade.
    /// Returns whether any vertex was relabelled.
    fn relabel_collinear(&mut self, nv: usize) -> SimResult<bool> {
        let t = self.t;
        let mut changed = false;
        let mut guard = 0;
        while let Some(u) = (0..self.vs.len()).find(|&i| self.vs[i].alive && self.vs[i].coll) {
            guard += 1;
            if guard > 4 * nv + 16 {
                return Err("relabel cascade");
            }
            changed = true;
            self.relabel(u, t)?;
        }
        Ok(changed)
    }

    /// Phase 5b: end the loops that collapsed to two vertices or fewer (their edges
    /// become ridges between the end nodes) and check the links of every live loop.
    /// Returns whether any loop ended.
    fn drop_collapsed_loops(&mut self, sc: &mut Scratch) -> SimResult<bool> {
        let t = self.t;
        let mut changed = false;
        let nv = self.vs.len();
        let seen = &mut sc.seen;
        seen.clear();
        seen.resize(nv, false);
        let lp = &mut sc.lp;
        for s in 0..nv {
            if !self.vs[s].alive || seen[s] {
                continue;
            }
            lp.clear();
            let mut i = s;
            loop {
                if seen[i] || !self.vs[i].alive {
                    return Err("broken loop");
                }
                seen[i] = true;
                lp.push(i as u32);
                let nx = self.vs[i].next as usize;
                if self.vs[nx].prev as usize != i {
                    return Err("inconsistent links");
                }
                i = nx;
                if i == s {
                    break;
                }
            }
            let degen = lp.iter().any(|&q| self.vs[q as usize].degen);
            if lp.len() <= 2 {
                changed = true;
                let nodes_end = &mut sc.nodes_end;
                nodes_end.clear();
                for &i in lp.iter() {
                    let nd = self.node_now(i as usize, t);
                    nodes_end.push(nd);
                }
                for q in 0..lp.len() {
                    self.end_arc(lp[q] as usize, nodes_end[q]);
                }
                for q in 0..lp.len() {
                    let (a, b) = (nodes_end[q], nodes_end[(q + 1) % lp.len()]);
                    if a != b {
                        let face = self.vs[lp[q] as usize].eout;
                        self.segs.push(Seg { face, a: b, b: a });
                    }
                }
            } else if degen {
                return Err("degenerate vertex in a live loop");
            }
        }
        Ok(changed)
    }
}
