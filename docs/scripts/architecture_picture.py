"""Draw the layers of the package and the imports between its units into docs/img/architecture.png.

Run from the repository root: ``python docs/scripts/architecture_picture.py`` (matplotlib
only). The layers and the imports come from ``tests/test_layers.py``, the test that keeps
them true: each band is a layer (bottom: primitives), each box a unit (a module or
subpackage of ``pgcad``) with its line count, each line an import between two units
(every import of the source, lazy ones included). All lines go down or stay in a band.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
from tests.test_layers import LAYERS, PACKAGE, layer_of, unit_graph  # noqa: E402

OUT = ROOT / "docs" / "img" / "architecture.png"


def unit_lines() -> dict[str, int]:
    """Lines of code per unit (top-level module or subpackage)."""
    lines: dict[str, int] = {}
    for p in PACKAGE.rglob("*.py"):
        parts = p.relative_to(PACKAGE).with_suffix("").parts
        unit = parts[0]
        if unit == "__init__":
            continue
        lines[unit] = lines.get(unit, 0) + len(p.read_text(encoding="utf-8").splitlines())
    return lines


def main() -> None:
    lines = unit_lines()
    graph = unit_graph()
    units_by_layer: list[list[str]] = [[] for _ in LAYERS]
    for unit in sorted(lines):
        layer = layer_of(unit)
        if layer is not None:
            units_by_layer[layer].append(unit)
    fig, ax = plt.subplots(figsize=(12, 8.5), dpi=110)
    pos: dict[str, tuple[float, float]] = {}
    for k, (name, _) in enumerate(LAYERS):
        units = units_by_layer[k]
        y = k * 1.0
        ax.add_patch(plt.Rectangle((-0.5, y - 0.42), 11.0, 0.84, color=(0.93, 0.94, 0.97)))
        ax.text(-0.45, y + 0.3, name, fontsize=10, weight="bold", color=(0.25, 0.3, 0.45))
        for i, unit in enumerate(units):
            x = 1.4 + (i + 0.5) * (9.0 / max(len(units), 1))
            pos[unit] = (x, y)
    for a, targets in graph.items():
        for b in targets:
            if a in pos and b in pos:
                (x0, y0), (x1, y1) = pos[a], pos[b]
                up = layer_of(b) > layer_of(a)  # type: ignore[operator]
                ax.plot(
                    [x0, x1],
                    [y0, y1],
                    color="red" if up else (0.55, 0.6, 0.7),
                    lw=1.4 if up else 0.5,
                    alpha=0.9 if up else 0.45,
                    zorder=1,
                )
    for unit, (x, y) in pos.items():
        label = f"{unit}\n{lines[unit]:,} lines"
        ax.text(
            x,
            y,
            label,
            ha="center",
            va="center",
            fontsize=7.5,
            zorder=3,
            bbox={"boxstyle": "round,pad=0.3", "fc": "white", "ec": (0.35, 0.4, 0.55)},
        )
    ax.set_xlim(-0.6, 10.6)
    ax.set_ylim(-0.6, len(LAYERS) - 0.4)
    ax.axis("off")
    ax.set_title("pgcad: layers (bottom to top) and the imports between units", fontsize=12)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(OUT)
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
