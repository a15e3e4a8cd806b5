"""The grasped object of an execution: its collision geometry (a box or block for the
primitive regions, a mesh's shell decomposition or convex hull), its mass properties, and the
surface checks (is a contact on it, its outward normal there)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .. import _core
from .._checks import numeric_array
from ..exceptions import InvalidArgumentError, InvalidProblemError
from ..scenarios import BOX_HALF

if TYPE_CHECKING:
    from ..problem.mesh import Mesh
    from ..problem.regions import Problem

__all__ = ["SceneObject", "object_for", "SURFACE_TOLERANCE", "DENSITY", "SHELL_RADIUS",
           "SHELL_THICKNESS", "PLANAR_THICKNESS", "COLLISIONS"]

#: A contact farther than this from the object's surface (metres) is not on the object.
SURFACE_TOLERANCE = 1e-4
#: Default density, kg/m^3, when no ``mass`` is given (the block of the seed's Fig. 11 keeps
#: its own mass, 0.1728 kg).
DENSITY = 1000.0
#: A mesh's shell decomposition keeps the faces within this distance (m) of a contact.
SHELL_RADIUS = 0.03
#: Thickness (m) of each convex piece of the shell decomposition (a face and its copy moved
#: this far inwards along the face normal).
SHELL_THICKNESS = 0.002
#: Thickness (m, along z) of the block of a planar problem.
PLANAR_THICKNESS = 0.02
#: What ``collision=`` takes for a mesh.
COLLISIONS = ("shell", "hull")


@dataclass
class SceneObject:
    """The object as the scene needs it (object frame = world frame at ``t = 0``)."""

    kind: str                    # "box", "block" or "mesh"
    collision: str               # a sentence: which geometry collides
    mass: float                  # kg
    com: np.ndarray              # (3,) m
    inertia: np.ndarray          # (3, 3) kg m^2 about the com
    geoms: list[str] = field(default_factory=list)   # MJCF <geom> elements
    assets: list[str] = field(default_factory=list)  # MJCF <mesh> elements
    lo: np.ndarray | None = None  # box / block extents, (3,)
    hi: np.ndarray | None = None
    mesh: Mesh | None = None

    def distance_and_normal(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Distance (m) of ``p`` (3,) from the surface and the outward unit normal there."""
        if self.mesh is not None:
            q, face = self.mesh.nearest(p.tolist())
            return float(np.linalg.norm(q - p)), np.asarray(self.mesh.face_normals[face])
        assert self.lo is not None and self.hi is not None
        lo, hi = self.lo, self.hi
        outside = np.maximum(np.maximum(lo - p, p - hi), 0.0)
        # the face nearest p: signed distance to each of the six planes
        d_faces = np.concatenate([p - lo, hi - p])  # >= 0 inside
        axes = [a for a in range(3) if not (self.kind == "block" and a == 2)]
        best = min((abs(d_faces[s * 3 + a]), s, a) for s in (0, 1) for a in axes)
        n = np.zeros(3)
        n[best[2]] = -1.0 if best[1] == 0 else 1.0
        if np.any(outside > 0):
            return float(np.linalg.norm(outside)), n
        return best[0], n


def _box_inertia(mass: float, size: np.ndarray) -> np.ndarray:
    a, b, c = size
    return np.diag([mass * (b * b + c * c), mass * (a * a + c * c), mass * (a * a + b * b)]) / 12.0


def _region_points(problem: Problem) -> np.ndarray:
    pts = [np.asarray(r.points(n), dtype=float) for r, n in
           zip(problem.regions, problem.samples, strict=True)]
    p = np.vstack(pts)
    if p.shape[1] == 2:
        p = np.hstack([p, np.zeros((len(p), 1))])
    return p


def _on_box(points: np.ndarray, lo: np.ndarray, hi: np.ndarray, axes: range) -> bool:
    inside = np.all((points >= lo - SURFACE_TOLERANCE) & (points <= hi + SURFACE_TOLERANCE),
                    axis=1)
    d = np.min(np.concatenate([np.abs(points[:, axes] - lo[axes]),
                               np.abs(points[:, axes] - hi[axes])], axis=1), axis=1)
    return bool(np.all(inside & (d <= SURFACE_TOLERANCE)))


def _box_extents(problem: Problem, box: object) -> tuple[np.ndarray, np.ndarray, str]:
    """``(lo, hi)`` of the box (spatial) or block (planar; z is the thickness) and where
    they came from."""
    planar = problem.dim == 2
    axes = range(2) if planar else range(3)
    if box is not None:
        b = numeric_array(box, "box")
        if b.shape != (2, problem.dim) or not np.all(np.isfinite(b)) or np.any(b[1] <= b[0]):
            raise InvalidArgumentError(
                f"box must be [[lo...], [hi...]] with {problem.dim} finite coordinates each and "
                f"hi > lo (m, object frame), got {box!r}")
        lo, hi = b[0], b[1]
        source = "given"
    else:
        pts = _region_points(problem)
        if planar:
            d = _core.default_block()
            lo, hi = np.array([-0.5 * d["width"], -d["height"]]), np.array([0.5 * d["width"], 0.0])
            source = "the emulator's block (seed Fig. 11)"
        else:
            lo, hi = -np.array(BOX_HALF), np.array(BOX_HALF)
            source = "graspidx.scenarios.BOX_HALF"
        l3 = np.append(lo, -0.5 * PLANAR_THICKNESS) if planar else lo
        h3 = np.append(hi, 0.5 * PLANAR_THICKNESS) if planar else hi
        if not _on_box(pts, l3, h3, axes):
            lo, hi = pts.min(axis=0)[: problem.dim], pts.max(axis=0)[: problem.dim]
            source = "the bounding box of the regions"
            if np.any(hi - lo <= 1e-9):
                raise InvalidArgumentError(
                    "the regions do not span a box in every axis; give box=[[lo...], [hi...]]")
    if planar:
        lo = np.append(lo, -0.5 * PLANAR_THICKNESS)
        hi = np.append(hi, 0.5 * PLANAR_THICKNESS)
    return np.asarray(lo, float), np.asarray(hi, float), source


def _f(v: np.ndarray) -> str:
    return " ".join(f"{x:.12g}" for x in np.ravel(v))


def object_for(problem: Problem, contacts: np.ndarray, *, mesh: Mesh | None, box: object,
               mass: float | None, collision: str | None, friction: float, condim: int,
               torsion: float) -> SceneObject:
    """The object of ``problem``: the ``mesh`` if given, else a box (block if planar)."""
    common = (f'friction="{friction:.12g} {torsion:.12g} 0" condim="{condim}" '
              'contype="1" conaffinity="6" rgba="0.8 0.6 0.4 1"')
    if mesh is not None:
        from ..problem.mesh import Mesh as MeshType

        if not isinstance(mesh, MeshType):
            raise InvalidArgumentError(f"mesh must be a graspidx.Mesh, got {type(mesh).__name__}")
        if problem.dim != 3:
            raise InvalidArgumentError("mesh= needs a spatial problem")
        mode = "shell" if collision is None else collision
        if mode not in COLLISIONS:
            raise InvalidArgumentError(f"collision must be one of {COLLISIONS}, got {collision!r}")
        t = mesh.trimesh
        if mesh.is_watertight:
            props_mesh = t
        else:
            props_mesh = t.convex_hull
        volume = float(props_mesh.volume)
        m = float(mass) if mass is not None else DENSITY * volume
        com = np.asarray(props_mesh.center_mass, dtype=float)
        inertia = np.asarray(props_mesh.moment_inertia, dtype=float) * (m / volume)
        obj = SceneObject("mesh", "", m, com, inertia, mesh=mesh)
        if mode == "hull":
            obj.assets.append(f'<mesh name="hull" vertex="{_f(mesh.vertices)}"/>')
            obj.geoms.append(f'<geom name="obj0" type="mesh" mesh="hull" {common}/>')
            obj.collision = "the mesh's convex hull (one convex geom)"
        else:
            tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)]
            normals = np.asarray(mesh.face_normals)
            centroid = tri.mean(axis=1)
            size = np.linalg.norm(tri - centroid[:, None, :], axis=2).max(axis=1)
            near = np.zeros(len(tri), dtype=bool)
            for c in contacts:
                near |= np.linalg.norm(centroid - c, axis=1) <= SHELL_RADIUS + size
            near &= np.linalg.norm(normals, axis=1) > 0
            for k, j in enumerate(np.flatnonzero(near)):
                v = np.vstack([tri[j], tri[j] - SHELL_THICKNESS * normals[j]])
                obj.assets.append(f'<mesh name="piece{k}" vertex="{_f(v)}" inertia="shell"/>')
                obj.geoms.append(f'<geom name="obj{k}" type="mesh" mesh="piece{k}" {common}/>')
            obj.collision = (f"a shell decomposition of the mesh: {int(near.sum())} convex pieces "
                             f"(each face within {SHELL_RADIUS * 1e3:g} mm of a contact, "
                             f"{SHELL_THICKNESS * 1e3:g} mm thick)")
        return obj
    if collision is not None:
        raise InvalidArgumentError("collision= is for a mesh (mesh=...); a box has one geometry")
    lo, hi, source = _box_extents(problem, box)
    size = hi - lo
    centre = 0.5 * (lo + hi)
    planar = problem.dim == 2
    default_block = _core.default_block()
    is_seed_block = planar and np.allclose(
        size[:2], [default_block["width"], default_block["height"]], atol=1e-12)
    if mass is not None:
        m = float(mass)
    elif is_seed_block:
        m = float(default_block["mass"])
    else:
        m = DENSITY * float(np.prod(size))
    inertia = _box_inertia(m, size)
    if is_seed_block and mass is None:
        inertia[2, 2] = float(default_block["inertia"])
    kind = "block" if planar else "box"
    obj = SceneObject(kind, f"the {kind} [{_f(lo)}] .. [{_f(hi)}] m ({source})", m, centre,
                      inertia, lo=lo, hi=hi)
    obj.geoms.append(f'<geom name="obj0" type="box" pos="{_f(centre)}" size="{_f(0.5 * size)}" '
                     f'{common}/>')
    return obj


def check_contacts(obj: SceneObject, contacts: np.ndarray) -> np.ndarray:
    """The outward unit normals ``(nf, 3)`` at ``contacts (nf, 3)``; an
    :class:`InvalidProblemError` naming the finger for a contact off the object's surface."""
    out = np.empty_like(contacts)
    for i, p in enumerate(contacts):
        dist, n = obj.distance_and_normal(p)
        if dist > SURFACE_TOLERANCE:
            raise InvalidProblemError(
                f"finger {i + 1} contact {np.round(p, 6).tolist()} is {dist * 1e3:.3g} mm from "
                f"the surface of the object ({obj.collision}); contacts must lie on it "
                f"(within {SURFACE_TOLERANCE * 1e3:g} mm)")
        out[i] = n
    return out
