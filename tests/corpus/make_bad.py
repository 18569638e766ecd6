"""Write the bad-data corpus ``tests/corpus/bad/``: one small file per failure class.

Run ``python tests/corpus/make_bad.py`` to (re)generate it; the files are committed so
the tests need no generator. ``EXPECT`` (in ``tests/corpus/bad/expect.json``) says
what reading each file must give: ``"error"`` (a :class:`pgcad.FormatError`) or the
report reasons it must contain (the read goes on).
"""

from __future__ import annotations

import base64
import json
import struct
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).parent / "bad"

#: name -> ("error", substring of the message) or ("report", [reasons...])
EXPECT: dict[str, Any] = {}


def osm(body: str) -> str:
    return (
        f"<?xml version='1.0' encoding='UTF-8'?>\n<osm version='0.6' generator='t'>\n{body}</osm>\n"
    )


def square_nodes(first: int, lon: float, lat: float, d: float = 0.0002) -> str:
    pts = [(lon, lat), (lon + d, lat), (lon + d, lat + d), (lon, lat + d)]
    return "".join(
        f"<node id='{first + i}' version='1' lat='{y:.7f}' lon='{x:.7f}'/>\n"
        for i, (x, y) in enumerate(pts)
    )


def way(wid: int, nodes: list[int], tags: dict[str, str]) -> str:
    nd = "".join(f"<nd ref='{n}'/>" for n in nodes)
    tg = "".join(f"<tag k='{k}' v='{v}'/>" for k, v in tags.items())
    return f"<way id='{wid}' version='1'>{nd}{tg}</way>\n"


def good_building(first_node: int, wid: int, lon: float = 24.94, lat: float = 60.17) -> str:
    n = square_nodes(first_node, lon, lat)
    ids = list(range(first_node, first_node + 4))
    return n + way(wid, [*ids, ids[0]], {"building": "yes"})


def put(name: str, data: bytes | str, expect: Any) -> Path:
    p = HERE / name
    p.write_bytes(data.encode() if isinstance(data, str) else data)
    EXPECT[name] = expect
    return p


def to_pbf(xml: Path, pbf: Path) -> None:
    import osmium

    if pbf.exists():
        pbf.unlink()
    w = osmium.SimpleWriter(str(pbf))
    for o in osmium.FileProcessor(str(xml)):
        w.add(o)
    w.close()


def make_osm() -> None:
    # A multipolygon whose outer ring self-intersects (a bow tie) beside a good building:
    # the PBF reader used to fail with "Index 0 is missing from the input indices".
    bow = (
        "<node id='101' version='1' lat='60.1700' lon='24.9500'/>\n"
        "<node id='102' version='1' lat='60.1702' lon='24.9502'/>\n"
        "<node id='103' version='1' lat='60.1700' lon='24.9502'/>\n"
        "<node id='104' version='1' lat='60.1702' lon='24.9500'/>\n"
        + way(201, [101, 102, 103, 104, 101], {})
        + "<relation id='301' version='1'><member type='way' ref='201' role='outer'/>"
        "<tag k='type' v='multipolygon'/><tag k='building' v='yes'/></relation>\n"
    )
    # an inner ring outside its outer ring
    far = square_nodes(111, 24.9600, 60.1700) + square_nodes(121, 24.9700, 60.1700)
    far += way(211, [111, 112, 113, 114, 111], {}) + way(212, [121, 122, 123, 124, 121], {})
    far += (
        "<relation id='302' version='1'><member type='way' ref='211' role='outer'/>"
        "<member type='way' ref='212' role='inner'/>"
        "<tag k='type' v='multipolygon'/><tag k='building' v='yes'/></relation>\n"
    )
    # a good courtyard relation after the bad one (the bulk build then met slot 1 alone)
    yard = square_nodes(131, 24.9800, 60.1700, 0.001) + square_nodes(141, 24.9803, 60.1703)
    yard += way(221, [131, 132, 133, 134, 131], {}) + way(222, [141, 142, 143, 144, 141], {})
    yard += (
        "<relation id='303' version='1'><member type='way' ref='221' role='outer'/>"
        "<member type='way' ref='222' role='inner'/>"
        "<tag k='type' v='multipolygon'/><tag k='building' v='yes'/></relation>\n"
    )
    xml = put("bad_multipolygon.osm", osm(good_building(1, 1) + bow + yard + far), None)
    del EXPECT[xml.name]
    to_pbf(xml, HERE / "bad_multipolygon.osm.pbf")
    xml.unlink()
    EXPECT["bad_multipolygon.osm.pbf"] = ("report", ["irregular multipolygon"], 6)

    body = good_building(1, 1) + square_nodes(11, 24.95, 60.17)
    body += way(2, [11, 12, 13, 14, 11], {"building": "yes", "": "empty key"})
    put("empty_tag_key.osm", osm(body), ("report", ["empty tag key"], 2))

    body = good_building(1, 1) + "<node id='11' version='1' lat='nan' lon='24.95'/>\n"
    body += "<node id='12' version='1' lat='60.17' lon='24.9502'/>\n"
    body += "<node id='13' version='1' lat='60.1702' lon='24.9502'/>\n"
    body += way(2, [11, 12, 13, 11], {"building": "yes"})
    put("nan_latitude.osm", osm(body), ("error", "node location"))

    body = good_building(1, 1) + "<node id='11' version='1' lat='60.17' lon='1e30'/>\n"
    body += "<node id='12' version='1' lat='60.17' lon='24.95'/>\n"
    body += "<node id='13' version='1' lat='60.171' lon='24.95'/>\n"
    body += way(2, [11, 12, 13, 11], {"building": "yes"})
    put("huge_longitude.osm", osm(body), ("error", "node location"))
    body = good_building(1, 1) + square_nodes(11, 24.95, 95.0)
    body += way(2, [11, 12, 13, 14, 11], {"building": "yes"})
    put(
        "latitude_beyond_90.osm",
        osm(body),
        ("report", ["incomplete (nodes outside the extract)"], 1),
    )

    body = good_building(1, 1) + square_nodes(11, 24.95, 60.17)
    body += way(2, [11, 12, 13, 14, 11], {"building": "yes", "height": "1000000000"})
    body += square_nodes(21, 24.96, 60.17)
    body += way(3, [21, 22, 23, 24, 21], {"building": "yes", "building:levels": "100000"})
    body += square_nodes(31, 24.97, 60.17)
    body += way(4, [31, 32, 33, 34, 31], {"building": "yes", "min_height": "-5000"})
    put("implausible_height.osm", osm(body), ("report", ["invalid height",
        "invalid building:levels", "invalid min_height"], 4))  # fmt: skip

    put("damaged.osm", osm(good_building(1, 1))[:-30] + "<way id='9'><nd ref=", ("error", ""))
    put("not_osm.osm.pbf", b"\x00\x00\x00\x0dthis is no pbf at all", ("error", ""))

    # A valid PBF cut 2 bytes into the length prefix of its next blob: used to read as
    # a valid file (the blobs before the cut), without a word.
    xml = put("small.osm", osm(good_building(1, 1) + good_building(11, 2, lon=24.95)), None)
    del EXPECT[xml.name]
    pbf = HERE / "small.osm.pbf"
    to_pbf(xml, pbf)
    data = pbf.read_bytes()
    xml.unlink()
    pbf.unlink()
    put("truncated_in_blob_prefix.osm.pbf", data + data[:2], ("error", f"byte {len(data)}"))
    # ... and cut inside a blob
    put("truncated_in_blob.osm.pbf", data[:-7], ("error", "byte"))


def _blob_datasize(header: bytes) -> int:
    """The ``datasize`` (field 3) of an OSM PBF BlobHeader."""
    i = 0
    while i < len(header):
        key = header[i]
        i += 1
        field, wt = key >> 3, key & 7
        if wt == 0:
            v = shift = 0
            while True:
                b = header[i]
                i += 1
                v |= (b & 0x7F) << shift
                shift += 7
                if b < 0x80:
                    break
            if field == 3:
                return v
        elif wt == 2:
            n = shift = 0
            while True:
                b = header[i]
                i += 1
                n |= (b & 0x7F) << shift
                shift += 7
                if b < 0x80:
                    break
            i += n
    raise ValueError("no datasize")


def cityjson(objects: dict[str, Any], vertices: list[Any], **extra: Any) -> str:
    doc = {"type": "CityJSON", "version": "2.0",
           "transform": {"scale": [0.001, 0.001, 0.001], "translate": [0, 0, 0]},
           "CityObjects": objects, "vertices": vertices}  # fmt: skip
    doc.update(extra)
    return json.dumps(doc)


BOX_V = [[0, 0, 0], [10000, 0, 0], [10000, 10000, 0], [0, 10000, 0],
         [0, 0, 10000], [10000, 0, 10000], [10000, 10000, 10000], [0, 10000, 10000]]  # fmt: skip
BOX = [[[[0, 3, 2, 1]], [[4, 5, 6, 7]], [[0, 1, 5, 4]], [[1, 2, 6, 5]], [[2, 3, 7, 6]],
        [[3, 0, 4, 7]]]]  # fmt: skip


def box_object() -> dict[str, Any]:
    return {"type": "Building", "geometry": [{"type": "Solid", "lod": "1", "boundaries": BOX}]}


def make_cityjson() -> None:
    doc = cityjson({"b": box_object()}, BOX_V)
    deep = "[" * 3000 + "1" + "]" * 3000
    # read or refused depending on the JSON parser (orjson reads it): never a RecursionError
    put("deep_nesting.city.json", doc[:-1] + ', "x": ' + deep + "}", ("any", None))
    o = box_object()
    o["attributes"] = {"a": "DEEP"}
    deep_d = '{"b": ' * 3000 + "1" + "}" * 3000
    put(
        "deep_attributes.city.json",
        cityjson({"b": o}, BOX_V).replace('"DEEP"', deep_d),
        ("error", "depth"),  # orjson refuses nesting beyond its depth limit
    )
    o = box_object()
    o["geometry"].append({"type": "MultiSurface", "lod": "2", "boundaries": "DEEP"})
    put(
        "deep_boundaries.city.json",
        cityjson({"b": o}, BOX_V).replace('"DEEP"', deep),
        ("error", "depth"),
    )
    d = json.loads(cityjson({"b": box_object()}, BOX_V))
    d["transform"]["scale"] = [1e300, 1e300, 1e300]
    put("scale_1e300.city.json", json.dumps(d), ("report", ["invalid vertices"], 0))
    d["transform"]["scale"] = ["a", 1, 1]
    put("scale_not_number.city.json", json.dumps(d), ("error", "/transform/scale"))
    put("vertex_strings.city.json", cityjson({"b": box_object()}, [["a", "b", "c"]] * 8),
        ("error", "/vertices"))  # fmt: skip
    put("vertex_pairs.city.json", cityjson({"b": box_object()}, [[1, 2]] * 8),
        ("error", "/vertices"))  # fmt: skip
    # A 10 x 10 surface with a "hole" outside it: read as area 300 before.
    v = [[0, 0, 0], [10000, 0, 0], [10000, 10000, 0], [0, 10000, 0],
         [20000, 0, 0], [20000, 10000, 0], [30000, 10000, 0], [30000, 0, 0]]  # fmt: skip
    obj = {"type": "Building", "geometry": [{"type": "MultiSurface", "lod": "1",
           "boundaries": [[[0, 1, 2, 3], [4, 5, 6, 7]]]}]}  # fmt: skip
    put("hole_outside.city.json", cityjson({"b": obj}, v),
        ("report", ["hole outside its outer ring"], 1))  # fmt: skip
    app = {"textures": [{"type": "PNG", "image": "../../secret/x.png"},
                        {"type": "PNG", "image": "/etc/passwd"}],
           "vertices-texture": [[0, 0], [1, 0], [1, 1], [0, 1]]}  # fmt: skip
    put("texture_outside.city.json", cityjson({"b": box_object()}, BOX_V, appearance=app),
        ("report", ["texture outside the dataset's folder"], 1))  # fmt: skip
    o = box_object()
    o["geometry"][0]["boundaries"] = [[[[0, 3, 2, 99]], *BOX[0][1:]]]
    put("bad_vertex_index.city.json", cityjson({"b": o, "c": box_object()}, BOX_V),
        ("report", ["bad surface"], 2))  # fmt: skip


def glb(doc: dict[str, Any], binary: bytes) -> bytes:
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    binary += b"\x00" * (-len(binary) % 4)
    body = (
        struct.pack("<II", len(js), 0x4E4F534A)
        + js
        + struct.pack("<II", len(binary), 0x004E4942)
        + binary
    )
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def two_triangles(nan: bool = False) -> tuple[dict[str, Any], bytes]:
    """Two nodes (one triangle each) whose positions share one buffer view."""
    import numpy as np

    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 0, -1], [5, 0, 0], [6, 0, 0], [5, 0, -1]],
                   dtype=np.float32)  # fmt: skip
    if nan:
        pos[4, 0] = np.nan
    data = pos.tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]},
                   {"primitives": [{"attributes": {"POSITION": 1}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3,
             "type": "VEC3"},
        ],
        "bufferViews": [{"buffer": 0, "byteLength": len(data)}],
        "buffers": [{"byteLength": len(data)}],
    }  # fmt: skip
    return doc, data


def make_gltf() -> None:
    doc, data = two_triangles(nan=True)
    put("nan_vertex.glb", glb(doc, data), ("report", ["non-finite vertices"], 1))
    doc, data = two_triangles()
    doc["accessors"][1]["count"] = 300  # beyond its buffer
    put("short_buffer.glb", glb(doc, data), ("report", ["broken primitive"], 1))
    doc, data = two_triangles()
    doc["nodes"][1]["matrix"] = [0.0] * 16  # singular: no inverse for normals
    doc["meshes"][1]["primitives"][0]["attributes"]["NORMAL"] = 1
    put("singular_matrix.glb", glb(doc, data), ("report", ["broken primitive"], 1))
    doc, data = two_triangles()
    doc["nodes"][1]["mesh"] = 7
    put("missing_mesh.glb", glb(doc, data), ("report", ["broken mesh"], 1))
    doc, data = two_triangles()
    doc["meshes"][1]["primitives"][0]["indices"] = 2
    doc["accessors"].append({"bufferView": 1, "componentType": 5123, "count": 3,
                             "type": "SCALAR"})  # fmt: skip
    doc["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": 6})
    idx = struct.pack("<HHH", 0, 1, 900)
    doc["bufferViews"][1]["byteOffset"] = len(data)
    doc["buffers"][0]["byteLength"] = len(data) + 8
    put("index_out_of_range.glb", glb(doc, data + idx + b"\0\0"),
        ("report", ["broken primitive"], 1))  # fmt: skip
    uris = {
        "uri_parent.gltf": "../../secret/x.bin",
        "uri_absolute.gltf": "/etc/passwd",
        "uri_file_url.gltf": "file:///etc/passwd",
        "uri_http.gltf": "http://example.com/x.bin",
    }
    for name, uri in uris.items():
        doc, data = two_triangles()
        doc["buffers"][0]["uri"] = uri
        put(name, json.dumps(doc), ("error", "/buffers/0/uri"))
    doc, data = two_triangles()
    doc["buffers"][0]["uri"] = (
        "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    )
    doc["images"] = [{"uri": "../x.png"}]
    doc["textures"] = [{"source": 0}]
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    doc["meshes"][0]["primitives"][0]["material"] = 0
    put("image_outside.gltf", json.dumps(doc), ("error", "/images/0/uri"))
    put("not_utf8.gltf", b'{"asset": {"version": "2.0"}, "x": "\xff\xfe"}', ("error", "UTF-8"))
    put("truncated.glb", glb(*two_triangles())[:30], ("error", ""))


def make_vector() -> None:
    def fc(features: list[Any], **extra: Any) -> str:
        return json.dumps({"type": "FeatureCollection", "features": features, **extra})

    def poly(rings: Any, **props: Any) -> dict[str, Any]:
        return {"type": "Feature", "properties": props,
                "geometry": {"type": "Polygon", "coordinates": rings}}  # fmt: skip

    sq = [[[24.94, 60.17], [24.9402, 60.17], [24.9402, 60.1702], [24.94, 60.1702],
           [24.94, 60.17]]]  # fmt: skip
    unclosed = [[[24.95, 60.17], [24.9502, 60.17], [24.9502, 60.1702], [24.95, 60.1702]]]
    put("unclosed_ring.geojson", fc([poly(sq, id=1), poly(unclosed, id=2)]),
        ("report", ["unreadable geometry"], 2))  # fmt: skip
    beyond = [[[24.95, 95.0], [24.9502, 95.0], [24.9502, 95.0002], [24.95, 95.0002],
               [24.95, 95.0]]]  # fmt: skip
    put("latitude_beyond_90.geojson", fc([poly(sq, id=1), poly(beyond, id=2)]),
        ("report", ["coordinates out of range"], 1))  # fmt: skip
    put("bad_crs.geojson", fc([poly(sq, id=1)], crs={"type": "name",
        "properties": {"name": "urn:ogc:def:crs:EPSG::999999"}}), ("any", None))  # fmt: skip
    put("not_json.geojson", "{ this is not json", ("error", ""))


def main() -> None:
    HERE.mkdir(exist_ok=True)
    for p in HERE.iterdir():
        if p.name != "expect.json":
            p.unlink()
    make_osm()
    make_cityjson()
    make_gltf()
    make_vector()
    (HERE / "expect.json").write_text(json.dumps(EXPECT, indent=1, sort_keys=True) + "\n")
    total = sum(p.stat().st_size for p in HERE.iterdir())
    print(f"{len(EXPECT)} files, {total} bytes in {HERE}", file=sys.stderr)


if __name__ == "__main__":
    main()
