"""Render the city pictures of the README and docs/grammar.md with pgcad's own viewer.

Run from the repository root: ``python docs/scripts/city_pictures.py``. It generates a
5 ha box of the embedded Helsinki demo at LoD 3 (``pgcad city --demo --lod 3``) and at
LoD 2, then renders each GLB in headless Chromium (``pgcad render``, the system browser),
256 colours to keep the repository small. Needs Chromium; writes
``docs/img/helsinki_lod3.png`` and ``docs/img/helsinki_lod2.png``.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

from pgcad.city.generate import DEMO_CENTRE, square_bbox

IMG = Path(__file__).resolve().parents[1] / "img"


def picture(lod: int, out: Path, hectares: float = 5.0) -> None:
    """Generate the demo box at ``lod`` and render it to ``out``."""
    bbox = [str(v) for v in square_bbox(DEMO_CENTRE, hectares)]
    with tempfile.TemporaryDirectory() as tmp:
        glb = Path(tmp) / "city.glb"
        png = Path(tmp) / "city.png"
        cli = [sys.executable, "-m", "pgcad.cli"]
        subprocess.run(
            [*cli, "city", "--demo", "--lod", str(lod), "--bbox", *bbox, "-o", str(glb),
             "--quiet", "--no-png"],
            check=True,
        )  # fmt: skip
        subprocess.run(
            [*cli, "render", str(glb), "-o", str(png), "--size", "1200", "750",
             "--camera", "215", "28", "0.55"],
            check=True,
        )  # fmt: skip
        Image.open(png).convert("RGB").quantize(256).save(out, optimize=True)
    print(f"wrote {out}")


def main() -> None:
    picture(3, IMG / "helsinki_lod3.png")
    picture(2, IMG / "helsinki_lod2.png")


if __name__ == "__main__":
    main()
