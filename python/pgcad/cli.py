"""The ``pgcad`` command line.

Each subcommand is a small function registered in :func:`build_parser`; the
work itself lives in the library so that scripts and the CLI share one code path.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

__all__ = ["build_parser", "main"]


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


def _add_city(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "city",
        help="generate a 3D city from GIS data (OSM .pbf/.osm/.osm.bz2, GeoPackage, GeoJSON, ...)",
    )
    p.add_argument("input", nargs="?", help="input GIS file (omit with --demo)")
    p.add_argument("-o", "--output", help="output file: .glb, .gltf, .city.json, .obj, .stl, .ply")
    p.add_argument("--recipe", help="a Python file defining recipe(shapes, city)")
    p.add_argument(
        "--bbox",
        nargs=4,
        type=float,
        metavar=("MINLON", "MINLAT", "MAXLON", "MAXLAT"),
        help="only features intersecting this lon/lat box",
    )
    p.add_argument(
        "--demo",
        action="store_true",
        help="run on the embedded Helsinki extract; writes helsinki.glb and helsinki.png",
    )
    p.add_argument("--png", help="also render a picture of the result (headless Chromium)")
    p.add_argument("--no-png", action="store_true", help="no picture, not even with --demo")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_run_city)


def _run_city(args: argparse.Namespace) -> int:
    from pathlib import Path

    from pgcad.city import run, table

    if args.demo:
        import pgcad.data

        source = pgcad.data.demo_path()
        output = args.output or "helsinki.glb"
        png = None if args.no_png else (args.png or str(Path(output).with_suffix(".png")))
    elif args.input:
        source, output, png = args.input, args.output, args.png
        if output is None:
            print("pgcad city: -o/--output is required (or use --demo)", file=sys.stderr)
            return 2
    else:
        print("pgcad city: give an INPUT file or --demo", file=sys.stderr)
        return 2
    try:
        city, result = run(
            source, output, recipe=args.recipe, bbox=args.bbox, progress=not args.quiet
        )
    except (OSError, ValueError) as e:
        print(f"pgcad city: {e}", file=sys.stderr)
        return 1
    print(table([(Path(str(source)).name, result)]))
    print(f"wrote {result.output}" if result.output else "nothing to write")
    if city.report and len(city.report):
        print(city.report.summary() if hasattr(city.report, "summary") else city.report)
    if png and result.output and str(result.output).endswith((".glb", ".gltf")):
        try:
            from pgcad.viewer import render

            render(result.output, png, size=(1280, 800), camera=(30, 35, 0.9))
            print(f"wrote {png}")
        except Exception as e:  # the picture is a bonus: say why it is missing
            print(f"no picture: {e}", file=sys.stderr)
    return 0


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
        from pgcad.viewer import ViewerError, serve

        try:
            serve(
                args.path,
                port=args.port,
                open_browser=not args.no_browser,
                camera=args.camera,
                color_by=args.color_by,
                verbose=args.verbose,
            )
        except (ViewerError, OSError) as exc:
            print(f"pgcad view: {exc}", file=sys.stderr)
            return 1
        return 0

    p.set_defaults(func=run)


def _add_render(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "render",
        help="render a model to a PNG picture (headless Chromium)",
        description="Render PATH to a PNG with the pgcad viewer in headless Chromium "
        "(needs /usr/bin/chromium and `pip install playwright`).",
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
        from pgcad.viewer import ViewerError, render

        try:
            out = render(
                args.path,
                args.output,
                size=tuple(args.size),
                camera=args.camera,
                color_by=args.color_by,
                background=args.background,
                timeout=args.timeout,
            )
        except (ViewerError, OSError, ValueError) as exc:
            print(f"pgcad render: {exc}", file=sys.stderr)
            return 1
        print(out)
        return 0

    p.set_defaults(func=run)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``pgcad`` command line and return its exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 0
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
