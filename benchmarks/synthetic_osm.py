"""Write a large, realistic OSM PBF by tiling the embedded Helsinki extract on a grid.

Usage: ``python benchmarks/synthetic_osm.py N OUT.osm.pbf``: about ``N`` buildings (the
extract holds about 500 building polygons with their roads, blocks and tags; it is
copied ``ceil(N / buildings per copy)`` times). Every copy is shifted on a square grid by
the extract's own extent (plus a 2 % street gap) and gets fresh, dense ids (nodes, ways
and relations renumbered copy by copy, so the file stays sorted by type and id as PBF
readers expect). Tags, roads and multipolygon relations are kept, so scale runs use
real footprints, tags and roads. The header holds the file's box, as real extracts do.
Prints the time taken and the peak RSS.
"""

from __future__ import annotations

import argparse
import math
import resource
import time
from pathlib import Path

import osmium

from pgcad.data import demo_path


def _load(path: Path) -> tuple[list, list, list, float, float, float, float]:
    nodes: list[tuple[int, float, float, dict[str, str]]] = []
    ways: list[tuple[int, list[int], dict[str, str]]] = []
    rels: list[tuple[int, list[tuple[str, int, str]], dict[str, str]]] = []

    class Load(osmium.SimpleHandler):  # type: ignore[misc]
        def node(self, n: osmium.osm.Node) -> None:
            if n.location.valid():
                nodes.append((n.id, n.location.lon, n.location.lat, dict(n.tags)))

        def way(self, w: osmium.osm.Way) -> None:
            ways.append((w.id, [r.ref for r in w.nodes], dict(w.tags)))

        def relation(self, r: osmium.osm.Relation) -> None:
            members = [(m.type, m.ref, m.role) for m in r.members]
            rels.append((r.id, members, dict(r.tags)))

    Load().apply_file(str(path))
    lons = [n[1] for n in nodes]
    lats = [n[2] for n in nodes]
    return nodes, ways, rels, min(lons), min(lats), max(lons), max(lats)


def _buildings(ways: list, rels: list) -> int:
    n = sum(1 for _, _, t in ways if "building" in t)
    return n + sum(1 for _, _, t in rels if "building" in t and t.get("type") == "multipolygon")


def write(n_buildings: int, out: Path, source: Path | None = None) -> dict[str, int]:
    """Write the synthetic file; returns the counts written.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> with tempfile.TemporaryDirectory() as d:
    ...     counts = write(1000, pathlib.Path(d) / "x.osm.pbf")
    >>> counts["copies"], counts["buildings"] >= 1000
    (2, True)
    """
    nodes, ways, rels, x0, y0, x1, y1 = _load(source or demo_path())
    per_copy = max(_buildings(ways, rels), 1)
    copies = max(1, math.ceil(n_buildings / per_copy))
    side = math.ceil(math.sqrt(copies))
    dx, dy = (x1 - x0) * 1.02, (y1 - y0) * 1.02
    node_id = {old: i + 1 for i, old in enumerate(sorted(n[0] for n in nodes))}
    way_id = {old: i + 1 for i, old in enumerate(sorted(w[0] for w in ways))}
    rel_id = {old: i + 1 for i, old in enumerate(sorted(r[0] for r in rels))}
    nn, nw, nr = len(node_id), len(way_id), len(rel_id)
    nodes.sort()
    ways.sort(key=lambda w: w[0])
    rels.sort(key=lambda r: r[0])
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part.osm.pbf")
    tmp.unlink(missing_ok=True)
    # the header box (as in real extracts): readers find the extent without a node scan
    rows = math.ceil(copies / side)
    header = osmium.io.Header()
    header.set("generator", "pgcad benchmarks/synthetic_osm.py")
    header.add_box(osmium.osm.Box(x0, y0, x1 + (min(copies, side) - 1) * dx, y1 + (rows - 1) * dy))
    writer = osmium.SimpleWriter(str(tmp), header=header)
    try:
        for k in range(copies):
            ox, oy = (k % side) * dx, (k // side) * dy
            base = k * nn
            for old, lon, lat, tags in nodes:
                writer.add_node(
                    osmium.osm.mutable.Node(
                        id=base + node_id[old], location=(lon + ox, lat + oy), tags=tags
                    )
                )
        for k in range(copies):
            nbase, wbase = k * nn, k * nw
            for old, refs, tags in ways:
                kept = [nbase + node_id[r] for r in refs if r in node_id]
                writer.add_way(
                    osmium.osm.mutable.Way(id=wbase + way_id[old], nodes=kept, tags=tags)
                )
        for k in range(copies):
            base = {"n": (k * nn, node_id), "w": (k * nw, way_id), "r": (k * nr, rel_id)}
            for old, members, tags in rels:
                kept = [
                    (t, base[t][0] + base[t][1][ref], role)
                    for t, ref, role in members
                    if ref in base[t][1]
                ]
                writer.add_relation(
                    osmium.osm.mutable.Relation(id=k * nr + rel_id[old], members=kept, tags=tags)
                )
    finally:
        writer.close()
    tmp.replace(out)
    return {
        "copies": copies,
        "buildings": copies * per_copy,
        "nodes": copies * nn,
        "ways": copies * nw,
        "relations": copies * nr,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=int, help="about how many buildings")
    ap.add_argument("out", type=Path, help="output .osm.pbf")
    args = ap.parse_args()
    t = time.perf_counter()
    counts = write(args.n, args.out)
    dt = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"wrote {args.out}: {counts['buildings']:,} buildings in {counts['copies']} copies, "
        f"{counts['nodes']:,} nodes, {counts['ways']:,} ways, {counts['relations']:,} relations; "
        f"{dt:.1f} s, peak RSS {rss:.0f} MB, {args.out.stat().st_size / 1e6:.1f} MB"
    )


if __name__ == "__main__":
    main()
