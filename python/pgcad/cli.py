"""The ``pgcad`` command line.

Each subcommand is a small function registered in :func:`build_parser`; the work
itself lives in the library so that scripts and the CLI share one code path.

Every command exits 0 only when it wrote what was asked. Any failure, and any run that
writes nothing, prints one line ``pgcad COMMAND: what went wrong`` on standard error
(no traceback; ``PGCAD_TRACEBACK=1`` shows it for unexpected errors) and exits 1 (2 for
bad arguments, 130 on Ctrl-C, 143 on SIGTERM). SIGTERM and SIGINT unwind like errors,
so atomic writes remove their temporary files and ``pgcad view`` its converted model;
temporary files left by a killed run (SIGKILL) are removed by the next run that writes
into the same folder.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import signal
import sys
import tempfile
import threading
import traceback
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from pgcad.heap import keep_freed_memory, no_huge_pages

__all__ = ["DEFAULT_LOD", "FORMATS", "CliError", "build_parser", "main"]

#: ``--lod`` when not given: the LoD3 recipe (facades, windows, doors), at its targets
#: (the Helsinki demo in 2 s, 0.5 ms a building; ``docs/grammar.md``).
DEFAULT_LOD = 3

#: ``--format`` names and the file suffix (for 3D Tiles: the file in the output folder).
FORMATS: dict[str, str] = {
    "glb": ".glb",
    "gltf": ".gltf",
    "cityjson": ".city.json",
    "cityjsonl": ".city.jsonl",
    "obj": ".obj",
    "stl": ".stl",
    "ply": ".ply",
    "3dtiles": "tileset.json",
}
_GLTF = ("glb", "gltf")
#: Inputs that are already 3D models in their own frame: --crs and --bbox do not apply.
_MESH_INPUTS = (".glb", ".gltf", ".city.json", ".cityjson", ".city.jsonl", ".jsonl", ".json")


class CliError(Exception):
    """A failure the command reports in one line, with its exit code (2: bad arguments).

    Examples
    --------
    >>> CliError("no input").code
    1
    """

    def __init__(self, message: str, code: int = 1) -> None:
        super().__init__(message)
        self.code = code


class _Terminated(BaseException):
    """Raised by the SIGTERM handler so that every ``finally`` and cleanup runs."""


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser of the ``pgcad`` command.

    Examples
    --------
    >>> build_parser().prog
    'pgcad'
    """
    from pgcad import __version__

    parser = argparse.ArgumentParser(
        prog="pgcad", description="pgcad: procedural geometry modeling and virtual cities."
    )
    parser.add_argument("--version", action="version", version=f"pgcad {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_city(sub)
    _add_view(sub)
    _add_render(sub)
    return parser


# ---- pgcad city ---------------------------------------------------------------------


def _add_city(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "city",
        help="generate a 3D city from GIS data (OSM .pbf/.osm/.osm.bz2, GeoPackage, GeoJSON, ...)",
        description="Import GIS data, run a city recipe, write a 3D model. Exits non-zero "
        "(with one line on stderr) when anything fails or nothing is written.",
    )
    p.add_argument("input", nargs="?", help="input GIS file (omit with --demo)")
    p.add_argument(
        "-o",
        "--output",
        help="output file (.glb, .gltf, .city.json, .city.jsonl, .obj, .stl, .ply), or a "
        "folder with --format 3dtiles",
    )
    p.add_argument(
        "--format",
        choices=sorted(FORMATS),
        help="output format (default: from the suffix of -o; glb for --demo)",
    )
    p.add_argument("--recipe", help="a Python file defining recipe(shapes, city)")
    p.add_argument(
        "--lod",
        type=int,
        choices=(2, 3),
        help=f"built-in recipe: 2 massing with roofs, 3 with facades (default {DEFAULT_LOD}; "
        "not with --recipe)",
    )
    p.add_argument(
        "--bbox",
        nargs=4,
        type=float,
        metavar=("MINLON", "MINLAT", "MAXLON", "MAXLAT"),
        help="only features intersecting this lon/lat box",
    )
    p.add_argument(
        "--crs",
        metavar="EPSG:XXXX",
        help="projected metric CRS of the output (default: the UTM zone of the data's "
        "centre, or the input's own projected CRS)",
    )
    p.add_argument(
        "--center",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="glTF: move the model's centre to x = z = 0, ground at y = 0 (default: on)",
    )
    p.add_argument(
        "--merge",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="glTF: one mesh per material with a feature per building (default), or "
        "--no-merge: a node per building",
    )
    p.add_argument(
        "--instancing",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="glTF: Insert's copies (LoD3 window frames) as GPU instances, "
        "EXT_mesh_gpu_instancing (default), or --no-instancing: plain triangles",
    )
    p.add_argument(
        "--demo",
        action="store_true",
        help="run on the embedded Helsinki extract: prints the paper's Table 1 rows "
        "(1, 5, 10, 100 ha; on a second core, beside the whole extract) and writes "
        "helsinki.glb and helsinki.png",
    )
    p.add_argument("--png", help="also render a picture of the result (headless Chromium)")
    p.add_argument("--no-png", action="store_true", help="no picture, not even with --demo")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    tiles = p.add_argument_group(
        "tiled runs", "with --tile-size, -o is a folder: one file per tile (or one 3D Tiles "
        "tileset) and manifest.json, the tiles generated in parallel through Dask"
    )  # fmt: skip
    tiles.add_argument(
        "--tile-size", type=float, metavar="METRES",
        help="tile edge in metres (larger tiles cost less CPU per building, with less "
        "halo and fewer per-tile costs, and more memory per worker: 2000-4000 at a "
        "city's density, see docs/scale.md)",
    )  # fmt: skip
    tiles.add_argument(
        "--halo", type=float, metavar="METRES",
        help="context read around each tile (default: the recipe's farthest look, 150 m)",
    )  # fmt: skip
    tiles.add_argument(
        "--workers", type=int, metavar="N",
        help="local worker processes (default: the core count; 0: in this process)",
    )  # fmt: skip
    tiles.add_argument(
        "--scheduler", metavar="ADDRESS",
        help="an existing Dask scheduler, e.g. tcp://host:8786 (default: $PGCAD_SCHEDULER, "
        "else a local cluster)",
    )  # fmt: skip
    tiles.add_argument(
        "--resume", action="store_true", help="skip the tiles an earlier run wrote completely"
    )
    tiles.add_argument(
        "--cache-dir", metavar="FOLDER",
        help="where an OSM PBF input is cut into tiles once (default: .pgcad-cache beside it)",
    )  # fmt: skip
    p.set_defaults(func=_run_city)


def _check_bbox(bbox: Sequence[float] | None) -> tuple[float, ...] | None:
    if bbox is None:
        return None
    b = tuple(float(v) for v in bbox)
    text = " ".join(f"{v:g}" for v in b)
    if not all(math.isfinite(v) for v in b):
        raise CliError(f"--bbox {text}: every value must be a finite number", 2)
    if not (
        -180 <= b[0] <= 180 and -180 <= b[2] <= 180 and -90 <= b[1] <= 90 and -90 <= b[3] <= 90
    ):
        raise CliError(
            f"--bbox {text}: longitudes must be in [-180, 180], latitudes in [-90, 90]", 2
        )
    if b[0] >= b[2] or b[1] >= b[3]:
        raise CliError(
            f"--bbox {text}: need MINLON < MAXLON and MINLAT < MAXLAT (the box is "
            + ("inverted" if b[0] > b[2] or b[1] > b[3] else "empty")
            + ")",
            2,
        )
    return b


def _format_of(path: str) -> str | None:
    name = path.lower()
    if Path(name).name == "tileset.json":
        return "3dtiles"
    best = None
    for fmt, suffix in FORMATS.items():
        if suffix.startswith(".") and name.endswith(suffix):
            if best is None or len(suffix) > len(FORMATS[best]):
                best = fmt
    return best


def _output_path(output: str | None, fmt: str | None, demo: bool) -> tuple[Path, str]:
    """The file to write and its format, from -o and --format."""
    if output is None:
        if not demo:
            raise CliError("-o/--output is required (or use --demo)", 2)
        fmt = fmt or "glb"
        suffix = FORMATS[fmt]
        return (Path("helsinki") / suffix if fmt == "3dtiles" else Path("helsinki" + suffix)), fmt
    named = _format_of(output)
    if fmt is None:
        if named is None:
            known = ", ".join(s for s in FORMATS.values() if s.startswith("."))
            raise CliError(
                f"cannot tell the format of -o {output!r}: give a suffix ({known}) or --format", 2
            )
        return Path(output), named
    if named is not None and named != fmt:
        raise CliError(f"-o {output!r} is {named} but --format is {fmt}", 2)
    if named == fmt:
        return Path(output), fmt
    if fmt == "3dtiles":
        return Path(output) / FORMATS[fmt], fmt
    return Path(output + FORMATS[fmt]), fmt


def _beside(output: Path, fmt: str, suffix: str) -> Path:
    """``helsinki.city.json`` -> ``helsinki.png``; a 3D Tiles folder ``out/`` -> ``out.png``.

    Examples
    --------
    >>> str(_beside(Path("a/helsinki.city.json"), "cityjson", ".png"))
    'a/helsinki.png'
    >>> str(_beside(Path("out/tileset.json"), "3dtiles", ".png"))
    'out.png'
    """
    if fmt == "3dtiles":
        return output.parent.with_name(output.parent.name + suffix)
    return output.with_name(output.name[: -len(FORMATS[fmt])] + suffix)


def _export_options(args: argparse.Namespace, fmt: str) -> dict[str, Any]:
    opts: dict[str, Any] = {}
    for flag in ("center", "merge", "instancing"):
        value = getattr(args, flag)
        if value is None:
            continue
        if fmt not in _GLTF:
            word = flag if value else f"no-{flag}"
            raise CliError(f"--{word} applies to glTF output (.glb/.gltf), not {fmt}", 2)
        opts[flag] = value
    return opts


def _prepare_folder(target: Path, fmt: str) -> bool:
    """Make sure the output folder exists (3D Tiles: create it); remove temporary files
    of killed runs there. Returns whether the folder was created."""
    from pgcad.io.tempnames import remove_stale_temp_files

    folder = target.parent if str(target.parent) else Path(".")
    made = False
    if fmt == "3dtiles" and not folder.exists():
        folder.mkdir(parents=True)
        made = True
    if not folder.is_dir():
        raise CliError(f"cannot write {str(target)!r}: folder {str(folder)!r} does not exist")
    for p in remove_stale_temp_files(folder):
        print(f"removed {p} (left by a killed run)", file=sys.stderr)
    return made


def _run_city(args: argparse.Namespace) -> int:
    bbox = _check_bbox(args.bbox)
    crs = _check_crs(args.crs)
    if args.demo:
        import pgcad.data

        if args.input:
            raise CliError("give an INPUT file or --demo, not both", 2)
        source = pgcad.data.demo_path()
    elif args.input:
        source = Path(args.input)
    else:
        raise CliError("give an INPUT file or --demo", 2)
    if (crs is not None or bbox is not None) and source.name.lower().endswith(_MESH_INPUTS):
        flag = "--crs" if crs is not None else "--bbox"
        raise CliError(f"{flag} applies to GIS inputs (OSM, GeoPackage, GeoJSON, ...), "
                       f"not {source.name!r}", 2)  # fmt: skip
    if args.tile_size is not None:
        return _run_tiled(args, source, crs)
    for flag in ("halo", "workers", "scheduler", "cache_dir"):
        if getattr(args, flag) is not None:
            raise CliError(f"--{flag.replace('_', '-')} applies to tiled runs (--tile-size)", 2)
    if args.resume:
        raise CliError("--resume applies to tiled runs (--tile-size)", 2)
    output, fmt = _output_path(args.output, args.format, args.demo)
    keep_freed_memory()  # one model, then the process ends: reuse freed pages
    no_huge_pages()  # no stalls compacting memory for 2 MiB pages
    opts = _export_options(args, fmt)
    # the demo's Table 1 rows start at once, their process importing pgcad meanwhile
    with _table1_soon(source, (args.lod, args.recipe), crs, fmt, opts, args.demo) as table1:
        from pgcad.city import run, table
        from pgcad.city.generate import same_file

        png = None if args.no_png else args.png
        if args.demo and png is None and not args.no_png:
            png = str(_beside(output, fmt, ".png"))
        for what, path in (("output", output), ("--png", png)):
            if path is not None and same_file(source, path):
                raise CliError(
                    f"refusing to overwrite the input {str(source)!r} with the {what}", 2
                )
        if png is not None and same_file(output, png):
            raise CliError(f"--png {png!r} is the output file", 2)
        made = _prepare_folder(output, fmt)
        if png is not None:
            _prepare_folder(Path(png), "png")
        recipe = _recipe_of(args, by_file=False)
        try:
            city, result = run(
                source,
                output,
                recipe=recipe,
                bbox=bbox,
                crs=crs,
                progress=not args.quiet,
                export_options=opts,
            )
            rows = table1()
        except BaseException:
            if made:
                with contextlib.suppress(OSError):
                    output.parent.rmdir()  # only if empty
            raise
    name = source.name if not args.demo else "whole extract" if bbox is None else "--bbox"
    print(table([*rows, (name, result)]))
    if city.report is not None and len(city.report):
        print(city.report.summary())
    if result.output is None:
        if made:
            with contextlib.suppress(OSError):
                output.parent.rmdir()
        where = " inside --bbox" if bbox is not None else ""
        if result.base_entities == 0:
            raise CliError(f"nothing to write: {source.name!r} has no features{where}")
        raise CliError(
            f"nothing to write: the recipe built no shapes from {result.base_entities} "
            f"features of {source.name!r}"
        )
    print(f"wrote {result.output}")
    if png is not None:
        from pgcad.viewer import ViewerError, render

        try:
            render(result.output, png, size=(1280, 800), camera=(30, 35, 0.9))
        except ViewerError as e:
            hint = " (--no-png skips the picture)" if args.demo else ""
            raise CliError(f"wrote {result.output} but no picture: {_one_line(e)}{hint}") from e
        print(f"wrote {png}")
    return 0


def _run_tiled(args: argparse.Namespace, source: Path, crs: str | None) -> int:
    """``pgcad city INPUT -o OUT/ --tile-size METRES``: :func:`pgcad.scale.run`."""
    if args.bbox is not None:
        raise CliError("--bbox does not apply to tiled runs (the tiles cover the input)", 2)
    if args.demo and args.output is None:
        raise CliError("a tiled run needs -o FOLDER", 2)
    if args.output is None:
        raise CliError("-o/--output FOLDER is required", 2)
    if not (math.isfinite(args.tile_size) and args.tile_size > 0):
        raise CliError(f"--tile-size {args.tile_size:g}: must be a positive number of metres", 2)
    if args.workers is not None and args.workers < 0:
        raise CliError(f"--workers {args.workers}: must be 0 or more", 2)
    if args.halo is not None and not (math.isfinite(args.halo) and args.halo >= 0):
        raise CliError(f"--halo {args.halo:g}: must be 0 or more metres", 2)
    fmt = args.format or "glb"
    url = "://" in args.output  # an fsspec URL (s3://bucket/run): written through fsspec
    out_dir: Path | str = args.output if url else Path(args.output)
    if isinstance(out_dir, Path) and out_dir.suffix and _format_of(str(out_dir)) is not None:
        raise CliError(f"-o {args.output!r}: a tiled run writes a folder (--format {fmt})", 2)
    if isinstance(out_dir, Path) and same_path_inside(source, out_dir):
        raise CliError(f"-o {args.output!r}: the output folder holds the input", 2)
    try:
        from pgcad.scale import DEFAULT_HALO, run
    except ImportError as e:  # dask is the optional 'scale' extra
        raise CliError(f"tiled runs need Dask: pip install 'pgcad[scale]' ({e})") from e
    suffix = "3dtiles" if fmt == "3dtiles" else FORMATS[fmt]
    recipe = _recipe_of(args, by_file=True)
    result = run(
        source, out_dir, tile_size=args.tile_size,
        halo=DEFAULT_HALO if args.halo is None else args.halo, crs=crs, suffix=suffix,
        recipe=recipe, options=_export_options(args, fmt), workers=args.workers,
        scheduler=args.scheduler, resume=args.resume, progress=not args.quiet,
        cache_dir=args.cache_dir,
    )  # fmt: skip
    for r in result.failed:
        print(f"pgcad city: tile {r['name']} skipped: {r['error']}", file=sys.stderr)
    written = sum(1 for r in result.records if r.get("content"))
    print(
        f"{len(result.jobs)} tiles ({result.skipped} already done, {written} written, "
        f"{len(result.failed)} failed), {result.buildings:,} buildings in "
        f"{result.seconds:.1f} s; wrote {result.manifest}"
    )
    if written == 0:
        raise CliError(f"nothing to write: no tile of {source.name!r} built any shape")
    return 1 if result.failed else 0


def same_path_inside(path: Path, folder: Path) -> bool:
    """Whether ``path`` lies inside ``folder`` (after resolving both)."""
    try:
        return path.resolve().is_relative_to(folder.resolve())
    except OSError:
        return False


def _check_crs(crs: str | None) -> str | None:
    if crs is None:
        return None
    from pgcad.crs import metric_crs

    try:
        return metric_crs(crs)
    except ValueError as e:
        raise CliError(f"--crs: {e}", 2) from e


def _recipe_of(args: argparse.Namespace, by_file: bool) -> Any:
    """The recipe of a run: ``--recipe``'s file, else the built-in recipe of ``--lod``
    (:data:`DEFAULT_LOD` when not given): with 3 the LoD3 recipe (its function, or its
    file when ``by_file``: a tile job names its recipe by file), with 2 None (the LoD2
    recipe, the library's default)."""
    if args.recipe is not None:
        if args.lod is not None:
            raise CliError("--lod picks a built-in recipe: give --lod or --recipe", 2)
        return args.recipe
    if (args.lod or DEFAULT_LOD) == 2:
        return None
    from pgcad.city.recipes import detail

    return detail.__file__ if by_file else detail.recipe


@contextlib.contextmanager
def _table1_soon(
    source: Path,
    recipe: tuple[int | None, str | None],
    crs: str | None,
    fmt: str,
    opts: dict[str, Any],
    demo: bool,
) -> Iterator[Callable[[], list[tuple[str, Any]]]]:
    """Start the demo's Table 1 rows (:func:`_table1_rows`; none unless ``demo``) and yield
    a function that waits for them. With a second core they run in a second process
    beside the whole extract, so the demo takes the time of the longer of the two (each
    row is still timed on its own, one core each); else, or when that process cannot be
    started safely or dies without its rows, here, when the function is called. The
    process is stopped on the way out (an error or an interrupt of the main run)."""
    args = (source, recipe, crs, fmt, opts)
    if not demo:
        yield list
        return
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    if (cores or 1) < 2 or not _spawn_is_safe():
        yield lambda: _table1_child(*args)
        return
    import multiprocessing
    from multiprocessing.connection import wait

    import pgcad.cli  # the function by its module's name: run as __main__ too (python -m)

    ctx = multiprocessing.get_context("spawn")
    ours, theirs = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=pgcad.cli._table1_send, args=(theirs, args), daemon=True)
    proc.start()
    theirs.close()

    def rows() -> list[tuple[str, Any]]:
        wait([ours, proc.sentinel])
        if not ours.poll():  # it died without an answer: the rows here instead
            return _table1_child(*args)
        ok, value = ours.recv()
        if not ok:
            raise value
        return value  # type: ignore[no-any-return]

    try:
        yield rows
    finally:
        if proc.is_alive():
            proc.terminate()
        proc.join()
        ours.close()


def _spawn_is_safe() -> bool:
    """Whether a spawned process may import this process's main module: it has none
    (``python -c``, an interactive session) or it is pgcad's own command (``pgcad``,
    ``python -m pgcad.cli``). A script calling :func:`main` may lack the ``__main__``
    guard, and a spawned process would run it again."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    file = getattr(main, "__file__", None)
    return file is None or getattr(spec, "name", None) == "pgcad.cli" or Path(file).stem == "pgcad"


def _table1_send(conn: Any, args: tuple[Any, ...]) -> None:
    """In the second process: :func:`_table1_child`'s rows, or its error, sent back."""
    keep_freed_memory()  # four runs, then the process ends: reuse freed pages
    no_huge_pages()
    try:
        out: tuple[bool, Any] = (True, _table1_child(*args))
    except Exception as e:  # sent whole when it pickles, else as a RuntimeError
        out = (False, e)
    try:
        conn.send(out)
    except Exception as e:
        conn.send((False, RuntimeError(f"{type(out[1]).__name__}: {out[1]} ({e})")))
    finally:
        conn.close()


def _table1_child(
    source: Path,
    recipe: tuple[int | None, str | None],
    crs: str | None,
    fmt: str,
    opts: dict[str, Any],
) -> list[tuple[str, Any]]:
    """:func:`_table1_rows` of the recipe of ``(--lod, --recipe)``, its warnings one line
    each (in the second process)."""
    warnings.formatwarning = _warning_format("city")
    lod, path = recipe
    chosen = _recipe_of(argparse.Namespace(lod=lod, recipe=path), by_file=False)
    return _table1_rows(source, chosen, crs, fmt, opts)


def _warning_format(name: str) -> Callable[..., str]:
    """A ``warnings.formatwarning`` writing ``pgcad NAME: warning: ...`` on one line."""

    def one_line_warning(message: Any, category: Any, *rest: Any, **kw: Any) -> str:
        return f"pgcad {name}: warning: {_one_line(Warning(message))}\n"

    return one_line_warning


def _table1_rows(
    source: Path, recipe: Any, crs: str | None, fmt: str, opts: dict[str, Any]
) -> list[tuple[str, Any]]:
    """The paper's Table 1 rows: squares of 1, 5, 10 and 100 ha cut from the demo data,
    each imported, generated and exported (into a temporary folder)."""
    from pgcad.city import run
    from pgcad.city.generate import DEMO_CENTRE, TABLE1_HECTARES, square_bbox

    rows = []
    with tempfile.TemporaryDirectory(prefix="pgcad-table1-") as tmp:
        for ha in TABLE1_HECTARES:
            name = f"{ha} ha"
            out = Path(tmp) / f"{ha}ha" / FORMATS[fmt] if fmt == "3dtiles" else None
            if out is None:
                out = Path(tmp) / f"{ha}ha{FORMATS[fmt]}"
            else:
                out.parent.mkdir()
            _city, r = run(
                source,
                out,
                recipe=recipe,
                bbox=square_bbox(DEMO_CENTRE, ha),
                crs=crs,
                export_options=opts,
            )
            rows.append((name, r))
    return rows


# ---- pgcad view / render ------------------------------------------------------------


def _add_view(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "view",
        help="show a model in the browser (offline three.js viewer on 127.0.0.1)",
        description="Serve PATH (.glb/.gltf, or any format pgcad.io reads, converted first) "
        "with the offline pgcad viewer on 127.0.0.1 and open it in the browser; Ctrl-C stops.",
    )
    p.add_argument("path", metavar="PATH", help="model file (.glb, .gltf, .city.json, ...)")
    p.add_argument("--port", type=int, default=0, help="port to listen on (default: a free one)")
    p.add_argument("--no-browser", action="store_true", help="only print the URL")
    p.add_argument(
        "--camera",
        nargs=3,
        type=float,
        metavar=("AZIMUTH", "ELEVATION", "DISTANCE"),
        help="initial camera: degrees, degrees, factor of the framing distance",
    )
    p.add_argument("--color-by", metavar="KEY", help="colour the shapes by this label key")
    p.add_argument("--verbose", action="store_true", help="log every request")

    def run(args: argparse.Namespace) -> int:
        from pgcad.viewer import serve

        serve(
            args.path,
            port=args.port,
            open_browser=not args.no_browser,
            camera=args.camera,
            color_by=args.color_by,
            verbose=args.verbose,
        )
        return 0

    p.set_defaults(func=run)


def _add_render(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render a model to a PNG picture (headless Chromium)",
        description="Render PATH to a PNG with the pgcad viewer in headless Chromium "
        "(the system browser, e.g. /usr/bin/chromium; no other package needed).",
    )
    p.add_argument("path", metavar="PATH", help="model file (.glb, .gltf, .city.json, ...)")
    p.add_argument("-o", "--output", required=True, metavar="PNG", help="picture to write")
    p.add_argument(
        "--size", nargs=2, type=int, default=(1024, 768), metavar=("W", "H"), help="pixels"
    )
    p.add_argument(
        "--camera",
        nargs=3,
        type=float,
        metavar=("AZIMUTH", "ELEVATION", "DISTANCE"),
        help="degrees around the vertical, degrees above the horizon, factor of the "
        "framing distance (default 45 30 1)",
    )
    p.add_argument("--color-by", metavar="KEY", help="colour the shapes by this label key")
    p.add_argument("--background", metavar="CSS", help="background colour, e.g. white")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds (default 60)")

    def run(args: argparse.Namespace) -> int:
        from pgcad.city.generate import same_file
        from pgcad.viewer import render

        if same_file(args.path, args.output):
            raise CliError(f"refusing to overwrite the input {args.path!r} with the picture", 2)
        _prepare_folder(Path(args.output), "png")
        out = render(
            args.path,
            args.output,
            size=tuple(args.size),
            camera=args.camera,
            color_by=args.color_by,
            background=args.background,
            timeout=args.timeout,
        )
        print(out)
        return 0

    p.set_defaults(func=run)


# ---- errors, signals, main ----------------------------------------------------------


def _one_line(exc: BaseException, command: str | None = None) -> str:
    """The message of ``exc`` on one line, without a repeated ``pgcad COMMAND:`` prefix."""
    text = " ".join(str(exc).split())
    if command is not None:
        for prefix in (f"pgcad {command}:", f"pgcad {command}"):
            if text.lower().startswith(prefix):
                text = text[len(prefix) :].lstrip(" :")
    return text or type(exc).__name__


def _where(exc: BaseException) -> str:
    """`` (file.py line N)`` of the innermost frame outside pgcad and the standard
    library: e.g. the line of a user's recipe that raised."""
    import pgcad

    root = str(Path(pgcad.__file__).parent)
    stdlib = os.path.dirname(os.__file__)
    for f in reversed(traceback.extract_tb(exc.__traceback__)):
        if not f.filename.startswith((root, stdlib, "<")) and "site-packages" not in f.filename:
            return f" (in {f.filename} line {f.lineno})"
    return ""


@contextlib.contextmanager
def _signals_unwind() -> Iterator[None]:
    """SIGTERM raises :class:`_Terminated` (SIGINT already raises KeyboardInterrupt), so
    that temporary files and folders are removed as on any error."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def on_term(signum: int, frame: Any) -> None:
        raise _Terminated

    old = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pgcad`` command line and return its exit code.

    Examples
    --------
    >>> main(["city", "--demo", "--bbox", "25", "60", "24", "61"])
    2
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    from pgcad.blas import one_blas_thread
    from pgcad.errors import PgcadError

    one_blas_thread()  # (tiny matrices: a BLAS pool's idle threads only take cores)

    name = args.command
    warnings.formatwarning = _warning_format(name)
    try:
        with _signals_unwind():
            return int(args.func(args) or 0)
    except CliError as e:
        print(f"pgcad {name}: {_one_line(e, name)}", file=sys.stderr)
        return e.code
    except KeyboardInterrupt:
        print(f"pgcad {name}: interrupted", file=sys.stderr)
        return 130
    except _Terminated:
        print(f"pgcad {name}: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except (PgcadError, OSError, ValueError, ImportError, SyntaxError) as e:
        print(f"pgcad {name}: {_one_line(e, name)}{_where(e)}", file=sys.stderr)
        return 1
    except Exception as e:
        if os.environ.get("PGCAD_TRACEBACK"):
            traceback.print_exc()
        else:
            hint = " (PGCAD_TRACEBACK=1 shows the traceback)"
            print(f"pgcad {name}: {type(e).__name__}: {_one_line(e)}{_where(e)}{hint}",
                  file=sys.stderr)  # fmt: skip
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
