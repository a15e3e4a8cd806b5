"""Writes ``examples/mug.stl``, the example mug of :func:`graspidx.scenarios.mug_mesh`: an
8 cm mug (4 mm wall, 6 mm bottom) with a handle on the +x side, one watertight surface, in
metres, its bottom at z = 0 and its axis the z axis.

The mug is built as one surface (a wall of revolution with two holes joined by a swept
handle) rather than as trimesh primitives joined by a boolean union, which would need a
boolean engine (manifold3d or Blender) that a minimal trimesh install does not have.

    python examples/make_mug.py [OUT.stl]
"""

from __future__ import annotations

import sys
from pathlib import Path

from graspidx.scenarios import mug_mesh


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else Path(__file__).with_name("mug.stl")
    mesh = mug_mesh(origin="file")
    mesh.trimesh.export(out)
    print(f"wrote {out}: {mesh}, volume {mesh.volume:.4g} m^3, bounds {mesh.bounds.tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
