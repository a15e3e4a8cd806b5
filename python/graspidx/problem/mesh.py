"""Meshes (STL, OBJ, PLY) as grasp regions: evenly spread surface points with inward normals,
patches around a point, chosen faces, and the outlines of planar sections.

Needs trimesh (``pip install "graspidx[mesh]"``), imported when a mesh is first made, so that
``import graspidx`` works without it. ``docs/meshes.md`` is the how-to.
"""

from __future__ import annotations

import io
import math
import os
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from .._checks import _check_int, as_float, as_positive, numeric_array, show
from ..exceptions import GraspWarning, InvalidProblemError, import_optional
from .regions import Points, Polyline

__all__ = ["Mesh", "Outline", "plane_axes", "MESH_FORMATS", "ORIGINS", "MAX_SAMPLES"]

#: The file formats :meth:`Mesh.load` reads (by file extension, any case).
MESH_FORMATS: tuple[str, ...] = (".stl", ".obj", ".ply")
#: The named choices of a mesh's ``origin`` (else a 3-vector).
ORIGINS: tuple[str, ...] = ("centroid", "bbox", "file")
#: The most points one mesh region may have (the spreading costs ``n`` passes over the pool).
MAX_SAMPLES: int = 10_000
#: The pool of uniform surface points the spread points are picked from: ``POOL_FACTOR * n``,
#: clamped to ``[POOL_MIN, POOL_MAX]``.
POOL_FACTOR, POOL_MIN, POOL_MAX = 32, 8192, 2**17

INSTALL_HINT = 'pip install trimesh  (from an index, also: pip install "graspidx[mesh]")'


def _trimesh() -> Any:
    """The ``trimesh`` module, or a :class:`MissingDependencyError` saying what to install."""
    return import_optional("trimesh", "meshes need", INSTALL_HINT)


# ---------------------------------------------------------------------------------------------
# Geometry on triangle arrays (numpy only)


def _vector3(value: object, what: str) -> np.ndarray:
    """``value`` as 3 finite numbers."""
    arr = numeric_array(value, what, InvalidProblemError)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InvalidProblemError(f"{what} must be 3 finite numbers, got {show(value)}")
    return arr


def _unit3(value: object, what: str) -> np.ndarray:
    """``value`` as a unit 3-vector (any non-zero length is normalized)."""
    arr = _vector3(value, what)
    length = float(np.linalg.norm(arr))
    if length == 0.0:
        raise InvalidProblemError(f"{what} must not be the zero vector")
    return arr / length


def _normals_areas(tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each triangle's outward unit normal ``(b - a) x (c - a)`` normalized (zero for a
    degenerate triangle) and its area."""
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(cross, axis=1)
    normals = np.zeros_like(cross)
    ok = length > 0
    normals[ok] = cross[ok] / length[ok, None]
    return normals, 0.5 * length


def _closest_on_triangles(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """The point of each triangle ``(F, 3, 3)`` nearest ``p`` ``(3,)``: ``(F, 3)`` (by the
    triangle's Voronoi regions: a vertex, an edge or the inside)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, ac = b - a, c - a
    ap, bp, cp = p - a, p - b, p - c
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        out = a + ab * (vb / denom)[:, None] + ac * (vc / denom)[:, None]
        # The regions in reverse order of precedence: the first that holds wins.
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        on_bc = (va <= 0) & (d4 - d3 >= 0) & (d5 - d6 >= 0)
        out = np.where(on_bc[:, None], b + (c - b) * w_bc[:, None], out)
        on_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        out = np.where(on_ac[:, None], a + ac * (d2 / (d2 - d6))[:, None], out)
        out = np.where(((d6 >= 0) & (d5 <= d6))[:, None], c, out)
        on_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        out = np.where(on_ab[:, None], a + ab * (d1 / (d1 - d3))[:, None], out)
        out = np.where(((d3 >= 0) & (d4 <= d3))[:, None], b, out)
        out = np.where(((d1 <= 0) & (d2 <= 0))[:, None], a, out)
    return out


def _distances_to_triangles(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """The distance from ``p`` to each triangle (infinite for a degenerate one)."""
    d = np.linalg.norm(_closest_on_triangles(p, tri) - p, axis=1)
    return np.where(np.isfinite(d), d, np.inf)


def _distances_to_segments(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The distance from ``p`` to each segment ``a_i b_i``."""
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(den > 0, np.einsum("ij,ij->i", p - a, ab) / den, 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(a + ab * t[:, None] - p, axis=1)


def _split4(tri: np.ndarray) -> np.ndarray:
    """Each triangle cut into its 4 midpoint triangles (same winding)."""
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    ab, bc, ca = 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)
    parts = ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))
    return np.stack([np.stack(t, axis=1) for t in parts], axis=1).reshape(-1, 3, 3)


def _uniform_points(
    tri: np.ndarray, areas: np.ndarray, count: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """``count`` points uniform over the triangles (by area) and the triangle of each."""
    cdf = np.cumsum(areas)
    which = np.searchsorted(cdf, rng.random(count) * cdf[-1], side="right")
    which = np.minimum(which, len(areas) - 1)
    r1, r2 = rng.random(count), rng.random(count)
    s = np.sqrt(r1)
    t = tri[which]
    pts = (
        (1.0 - s)[:, None] * t[:, 0]
        + (s * (1.0 - r2))[:, None] * t[:, 1]
        + (s * r2)[:, None] * t[:, 2]
    )
    return pts, which


def _farthest_points(pool: np.ndarray, n: int, first: int = 0) -> tuple[np.ndarray, float]:
    """Farthest-point selection: ``n`` indices into ``pool`` ``(M, 3)``, starting at ``first``,
    each next one the pool point farthest from those chosen so far; and the covering radius
    ``h``, the largest distance from a pool point to its nearest chosen point. Every two chosen
    points are at least ``h`` apart (docs/meshes.md)."""
    cols = [np.ascontiguousarray(pool[:, k]) for k in range(3)]
    d = np.zeros(len(pool))
    tmp = np.empty_like(d)
    chosen = np.empty(n, dtype=np.int64)
    j = first
    for i in range(n):
        chosen[i] = j
        acc = np.zeros_like(d)
        for col in cols:
            np.subtract(col, col[j], out=tmp)
            np.multiply(tmp, tmp, out=tmp)
            acc += tmp
        d = acc if i == 0 else np.minimum(d, acc, out=d)
        j = int(np.argmax(d))
    return chosen, math.sqrt(float(d[j]))


def _pool_size(n: int) -> int:
    return min(max(POOL_FACTOR * n, POOL_MIN), POOL_MAX)


def plane_axes(normal: Sequence[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The in-plane axes ``(u, v)`` and the unit normal ``n`` of a section plane: ``u`` is the
    x axis projected into the plane (the y axis when the normal is within about 25 degrees of
    x), ``v = n x u``. So normal ``+z`` gives ``(x, y)``, ``-z`` ``(x, -y)``, ``+y``
    ``(x, -z)``, ``-y`` ``(x, z)``, ``+x`` ``(y, z)`` and ``-x`` ``(y, -z)``."""
    n = _unit3(normal, "section normal")
    ref = np.array([0.0, 1.0, 0.0]) if abs(n[0]) > 0.9 else np.array([1.0, 0.0, 0.0])
    u = ref - (ref @ n) * n
    u /= np.linalg.norm(u)
    return u, np.cross(n, u), n


def _readonly(arr: np.ndarray) -> np.ndarray:
    out = np.array(arr)
    out.setflags(write=False)
    return out


# ---------------------------------------------------------------------------------------------
# Sections


class Outline:
    """One closed outline where a plane cuts a mesh (:meth:`Mesh.section`), in the plane's 2-D
    coordinates ``(a, b) = ((p - origin) . u, (p - origin) . v)`` (:func:`plane_axes`): the
    plane's ``origin`` is the 2-D origin ``O_o`` of a planar problem.

    The outline runs with the object's material on its left: an outer boundary counter-
    clockwise, the boundary of a hole clockwise. Vertex 0 is its start, where the line
    ``b = b_c`` through its centroid meets it with the largest ``a`` (for a convex outline
    around its centre: straight along ``+u``). Positions along it are arc-length fractions in
    ``[0, 1]`` from that start, in its running direction.

    :meth:`part` gives the stretch a finger may touch as a :class:`~graspidx.Polyline`;
    :meth:`points` the same stretch as a :class:`~graspidx.Points` region with the outline's
    own inward normals (a ``Polyline`` takes each edge's normal on the side of ``O_o``, which
    is inward only where ``O_o`` is on the material's side of the edge)."""

    #: The mesh and the section's task-file keys (plane and outline) when
    #: :meth:`Mesh.section` made the outline; its parts remember them (``made_on``).
    made_on: tuple[Mesh, dict[str, Any]] | None = None

    def __init__(
        self, vertices: np.ndarray, origin: np.ndarray, u: np.ndarray, v: np.ndarray
    ) -> None:
        self.vertices = _readonly(vertices)
        self.origin, self.u, self.v = _readonly(origin), _readonly(u), _readonly(v)
        edges = np.roll(self.vertices, -1, axis=0) - self.vertices
        lengths = np.linalg.norm(edges, axis=1)
        self._cum = np.concatenate([[0.0], np.cumsum(lengths)])
        self.normals = _readonly(np.stack([-edges[:, 1], edges[:, 0]], axis=1) / lengths[:, None])
        x, y = self.vertices[:, 0], self.vertices[:, 1]
        self._signed_area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))

    @property
    def length(self) -> float:
        """The perimeter, metres."""
        return float(self._cum[-1])

    @property
    def area(self) -> float:
        """The area the outline encloses, m^2 (positive for a hole too)."""
        return abs(self._signed_area)

    @property
    def is_hole(self) -> bool:
        """Whether the outline bounds a hole (it runs clockwise)."""
        return self._signed_area < 0

    @property
    def polyline(self) -> Polyline:
        """The whole closed outline as a :class:`~graspidx.Polyline` (vertex 0 repeated at
        the end)."""
        return Polyline(np.vstack([self.vertices, self.vertices[:1]]).tolist())

    def to_3d(self, points: npt.ArrayLike) -> np.ndarray:
        """Plane coordinates ``(k, 2)`` as mesh-frame positions ``(k, 3)``."""
        p = np.atleast_2d(numeric_array(points, "points", InvalidProblemError))
        if p.ndim != 2 or p.shape[1] != 2:
            raise InvalidProblemError(f"points must have shape (k, 2), got {p.shape}")
        return self.origin + p[:, :1] * self.u + p[:, 1:] * self.v

    def _fraction(self, value: object, name: str) -> float:
        f = as_float(name, value, InvalidProblemError)
        if not 0.0 <= f <= 1.0:
            raise InvalidProblemError(f"{name} must be an arc-length fraction in [0, 1], got {f}")
        return f

    def _span(self, start: object, end: object) -> tuple[float, float]:
        """Arc lengths ``a < b`` of the stretch (``b`` past the perimeter when it wraps)."""
        s0, s1 = self._fraction(start, "start"), self._fraction(end, "end")
        if s0 == s1:
            raise InvalidProblemError(f"start and end must differ, got {s0} for both")
        length = self.length
        return s0 * length, (s1 if s1 > s0 else s1 + 1.0) * length

    def _at(self, s: float) -> tuple[np.ndarray, int]:
        """The point at arc length ``s`` (taken modulo the perimeter; a vertex within 1e-12 of
        the perimeter is returned exactly) and the edge it lies on."""
        length = self.length
        k = len(self.vertices)
        s = s - length * math.floor(s / length)
        i = int(np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, k - 1))
        tol = 1e-12 * length
        if s - self._cum[i] <= tol:
            return self.vertices[i].copy(), i
        if self._cum[i + 1] - s <= tol:
            return self.vertices[(i + 1) % k].copy(), (i + 1) % k
        t = (s - self._cum[i]) / (self._cum[i + 1] - self._cum[i])
        return self.vertices[i] + t * (self.vertices[(i + 1) % k] - self.vertices[i]), i

    def at(self, fraction: float) -> np.ndarray:
        """The point at arc-length ``fraction`` (in [0, 1]) of the outline."""
        return self._at(self._fraction(fraction, "fraction") * self.length)[0]

    def part(self, start: float, end: float) -> Polyline:
        """The stretch from arc-length fraction ``start`` to ``end`` as a
        :class:`~graspidx.Polyline`, in the outline's running direction: ``start < end`` the
        stretch between them, ``start > end`` the stretch through vertex 0 (from ``start`` to
        the end of the outline and on from its start to ``end``); ``part(0, 1)`` is the whole
        outline. Warns (:class:`~graspidx.GraspWarning`) when the Polyline's normals, taken on
        the side of ``O_o``, are not the outline's inward normals on some edge (see
        :meth:`points`)."""
        a, b = self._span(start, end)
        length, k = self.length, len(self.vertices)
        tol = 1e-12 * length
        pts = [self._at(a)[0]]
        for j in range(2 * k + 1):
            s = self._cum[j % k] + length * (j // k)
            if s > b - tol:
                break
            if s > a + tol:
                pts.append(self.vertices[j % k].copy())
        pts.append(self._at(b)[0])
        poly = np.array(pts)
        edges = np.diff(poly, axis=0)
        left = np.stack([-edges[:, 1], edges[:, 0]], axis=1)
        side = -np.einsum("ij,ij->i", left, poly[:-1]) / np.linalg.norm(left, axis=1)
        bad = int(
            np.count_nonzero(side <= 1e-12 * np.maximum(np.linalg.norm(poly[:-1], axis=1), 1.0))
        )
        if bad:
            warnings.warn(
                f"on {bad} of {len(edges)} edges of this stretch the 2-D origin is not on the "
                "material's side, so the Polyline's normals (taken towards the origin) are not "
                "inward there; use outline.points(start, end, n) for inward normals where the "
                "contact model or a measure needs them",
                GraspWarning,
                stacklevel=2,
            )
        region = Polyline(poly.tolist())
        if self.made_on is not None:
            mesh, table = self.made_on
            region.made_on = (mesh, {**table, "start": float(start), "end": float(end)})
        return region

    def points(self, start: float, end: float, n: int) -> Points:
        """The stretch of :meth:`part` as a :class:`~graspidx.Points` region of ``n`` points
        evenly spread by arc length, both ends included (one point: the middle), as a
        ``Polyline`` samples it, each with the outline's inward unit normal (its edge's)."""
        a, b = self._span(start, end)
        n = _check_int("n", n, 1, InvalidProblemError)
        arcs = [0.5 * (a + b)] if n == 1 else list(a + (b - a) * np.arange(n) / (n - 1))
        pts, nrm = [], []
        for j, s in enumerate(arcs):
            p, edge = self._at(s)
            if n > 1 and j == n - 1:  # the end point: the edge that ends there
                edge = self._at(s - 1e-9 * (b - a))[1]
            pts.append(p)
            nrm.append(self.normals[edge])
        return Points(np.array(pts), np.array(nrm))

    def __repr__(self) -> str:
        kind = "hole" if self.is_hole else "outline"
        return (
            f"Outline({kind}, {len(self.vertices)} vertices, length {self.length:.6g} m, "
            f"area {self.area:.6g} m^2)"
        )


def _chain(pairs: np.ndarray) -> tuple[list[list[int]], list[list[int]], int]:
    """Closed loops of the undirected graph whose segments are ``pairs`` ``(m, 2)`` of node
    ids: each loop as its node sequence and the segment joining each node to the next; and how
    many open chains were left out."""
    incident: dict[int, list[int]] = {}
    for s, (p, q) in enumerate(pairs.tolist()):
        incident.setdefault(p, []).append(s)
        incident.setdefault(q, []).append(s)
    if any(len(segs) > 2 for segs in incident.values()):
        raise InvalidProblemError(
            "the section plane cuts an edge shared by more than two faces (the mesh is not "
            "manifold there); move the plane"
        )
    used = np.zeros(len(pairs), dtype=bool)

    def walk(node: int, seg: int) -> tuple[list[int], list[int]]:
        nodes, segs = [node], []
        while True:
            used[seg] = True
            segs.append(seg)
            p, q = pairs[seg]
            node = int(q if p == node else p)
            nxt = [s for s in incident[node] if not used[s]]
            if not nxt:
                return nodes, segs
            nodes.append(node)
            seg = nxt[0]

    opened = 0
    for node, segs in sorted(incident.items()):
        if len(segs) == 1 and not used[segs[0]]:
            walk(node, segs[0])
            opened += 1
    loops: list[list[int]] = []
    loop_segs: list[list[int]] = []
    for seg in range(len(pairs)):
        if not used[seg]:
            nodes, segs = walk(int(pairs[seg][0]), seg)
            loops.append(nodes)
            loop_segs.append(segs)
    return loops, loop_segs, opened


def _drop_straight(pts: np.ndarray) -> np.ndarray:
    """The loop ``pts`` ``(k, 2)`` without the vertices in the middle of a straight run (where
    a face's diagonal met the plane)."""
    while len(pts) > 3:
        e1 = pts - np.roll(pts, 1, axis=0)
        e2 = np.roll(pts, -1, axis=0) - pts
        cross = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1)
        straight = (np.abs(cross) <= 1e-12 * scale) & (np.einsum("ij,ij->i", e1, e2) > 0)
        if not straight.any():
            break
        pts = pts[~straight]
    return pts


def _start_at_centre_line(pts: np.ndarray) -> np.ndarray:
    """The loop ``pts`` ``(k, 2)`` rotated (and a vertex inserted) so that it starts where the
    line ``b = b_c`` through its centroid meets it with the largest ``a``."""
    x, y = pts[:, 0], pts[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area = 0.5 * cross.sum()
    yc = float(np.sum((y + yn) * cross) / (6.0 * area))
    best, best_i = -np.inf, 0
    start = pts[0]
    for i in range(len(pts)):
        y0, y1 = y[i], yn[i]
        if (y0 - yc) * (y1 - yc) > 0 or y0 == y1:
            continue
        xi = x[i] + (yc - y0) / (y1 - y0) * (xn[i] - x[i])
        if xi > best:
            best, best_i, start = xi, i, np.array([xi, yc])
    size = float(np.max(np.abs(pts))) + 1.0
    i = best_i
    if np.linalg.norm(start - pts[i]) <= 1e-12 * size:
        return np.roll(pts, -i, axis=0)
    nxt = (i + 1) % len(pts)
    if np.linalg.norm(start - pts[nxt]) <= 1e-12 * size:
        return np.roll(pts, -nxt, axis=0)
    return np.vstack([start, pts[nxt:], pts[:nxt]])


# ---------------------------------------------------------------------------------------------
# Meshes


class Mesh:
    """A triangle mesh of an object, in metres, in the object frame ``O_o`` graspidx plans in.

    ``Mesh(vertices, faces)`` from arrays ``(k, 3)`` and ``(m, 3)`` (vertex indices, wound
    counter-clockwise seen from outside), :meth:`load` from an STL, OBJ or PLY file,
    :meth:`from_trimesh` from a ``trimesh.Trimesh``. Coincident vertices are merged.

    ``scale`` multiplies the coordinates (e.g. ``0.001`` for a file in millimetres). ``origin``
    puts ``O_o``: ``"centroid"`` (the volume centroid of a watertight mesh, else the area
    centroid of its surface), ``"bbox"`` (the centre of its bounding box), ``"file"`` (where
    the file has it) or a point ``(x, y, z)`` in the file's axes in metres (after ``scale``).
    :attr:`offset` is that point; every position the mesh and its regions give is
    ``scale * file position - offset``.

    A mesh that is not watertight (or whose faces' winding is inconsistent) loads with a
    :class:`~graspidx.GraspWarning`: its inside and outside are then each face's winding's. A
    watertight mesh wound inside out is turned the right way, with a warning. Anything that is
    not a usable mesh (no faces, zero area, a non-finite vertex, a face index out of range) is
    an :class:`~graspidx.InvalidProblemError`.
    """

    def __init__(
        self,
        vertices: npt.ArrayLike,
        faces: npt.ArrayLike,
        *,
        scale: float = 1.0,
        origin: str | Sequence[float] = "centroid",
    ) -> None:
        self._setup(vertices, faces, scale, origin, None, stacklevel=3)

    @classmethod
    def load(
        cls,
        path: str | os.PathLike,
        *,
        scale: float = 1.0,
        origin: str | Sequence[float] = "centroid",
    ) -> Mesh:
        """Reads an STL (binary or ASCII), OBJ or PLY file (by its extension). A missing,
        unreadable, empty or malformed file, or one with no triangles, is an
        :class:`~graspidx.InvalidProblemError` naming it."""
        name = os.fspath(path)
        what = f"mesh file {name!r}"
        ext = os.path.splitext(name)[1].lower()
        if ext not in MESH_FORMATS:
            raise InvalidProblemError(
                f"{what}: unknown mesh format {ext or '(no extension)'!r} "
                f"(known: {', '.join(MESH_FORMATS)})"
            )
        try:
            with open(name, "rb") as fh:
                data = fh.read()
        except OSError as exc:
            raise InvalidProblemError(f"cannot read {what}: {exc.strerror}") from exc
        if not data.strip():
            raise InvalidProblemError(f"{what} is empty")
        tm = _trimesh()
        try:
            loaded = tm.load(io.BytesIO(data), file_type=ext[1:], force="mesh", process=False)
        except Exception as exc:  # a parser's failure, whatever its type
            raise InvalidProblemError(
                f"{what} is not a readable {ext[1:].upper()} mesh: {exc}"
            ) from exc
        if not isinstance(loaded, tm.Trimesh) or len(loaded.faces) == 0:
            raise InvalidProblemError(f"{what} holds no triangles (not a {ext[1:].upper()} mesh)")
        mesh = cls.__new__(cls)
        mesh._setup(loaded.vertices, loaded.faces, scale, origin, name, stacklevel=3)
        return mesh

    @classmethod
    def from_trimesh(
        cls, mesh: Any, *, scale: float = 1.0, origin: str | Sequence[float] = "centroid"
    ) -> Mesh:
        """From a ``trimesh.Trimesh`` (its vertices and faces; the object is not changed)."""
        tm = _trimesh()
        if not isinstance(mesh, tm.Trimesh):
            raise InvalidProblemError(
                f"from_trimesh needs a trimesh.Trimesh, got {type(mesh).__name__}"
            )
        out = cls.__new__(cls)
        out._setup(mesh.vertices, mesh.faces, scale, origin, None, stacklevel=3)
        return out

    def _setup(
        self,
        vertices: Any,
        faces: Any,
        scale: object,
        origin: object,
        source: str | None,
        stacklevel: int,
    ) -> None:
        what = "mesh" if source is None else f"mesh file {source!r}"
        tm = _trimesh()
        factor = as_positive("scale", scale, InvalidProblemError)
        v = numeric_array(vertices, f"{what}: vertices", InvalidProblemError)
        if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
            raise InvalidProblemError(
                f"{what}: vertices must have shape (k, 3) with k >= 3, got {v.shape}"
            )
        bad = ~np.all(np.isfinite(v), axis=1)
        if bad.any():
            raise InvalidProblemError(
                f"{what}: {int(bad.sum())} vertices are not finite (NaN or infinite), the first "
                f"is vertex {int(np.argmax(bad))}"
            )
        f = np.asarray(faces)
        if f.dtype.kind not in "iu" or f.ndim != 2 or f.shape[1] != 3 or f.shape[0] == 0:
            raise InvalidProblemError(
                f"{what}: faces must be integer vertex indices of shape (m, 3) with m >= 1, got "
                f"{f.dtype.name} of shape {f.shape}"
            )
        if f.min() < 0 or f.max() >= len(v):
            raise InvalidProblemError(
                f"{what}: a face refers to vertex {int(f.max() if f.max() >= len(v) else f.min())}"
                f" outside 0..{len(v) - 1}"
            )
        file_v = v * factor
        t = tm.Trimesh(vertices=file_v, faces=f.astype(np.int64), process=True)
        tri = np.asarray(t.triangles, dtype=float)
        _, areas = _normals_areas(tri)
        diag = float(np.linalg.norm(np.ptp(file_v, axis=0)))
        if not areas.sum() > 1e-18 * diag**2:
            raise InvalidProblemError(f"{what} has zero area (every triangle is degenerate)")
        watertight = bool(t.is_watertight and t.is_winding_consistent)
        volume = 0.0
        if watertight:
            c0 = 0.5 * (tri.min(axis=(0, 1)) + tri.max(axis=(0, 1)))
            rel = tri - c0
            tet = np.einsum("ij,ij->i", rel[:, 0], np.cross(rel[:, 1], rel[:, 2])) / 6.0
            volume = float(tet.sum())
            if volume < 0:
                warnings.warn(
                    f"{what} is wound inside out (negative volume): its faces were reversed",
                    GraspWarning,
                    stacklevel=stacklevel,
                )
                t.invert()
                tri, volume, tet = np.asarray(t.triangles, dtype=float), -volume, -tet
                rel = tri - c0
            if not abs(volume) > 1e-12 * diag**3:
                watertight = False
        if not watertight:
            warnings.warn(
                f"{what} is not watertight (or its faces' winding is inconsistent): inside and "
                "outside then follow each face's winding (the outward normal is "
                "(b - a) x (c - a)), and it has no volume",
                GraspWarning,
                stacklevel=stacklevel,
            )
        if isinstance(origin, str):
            if origin not in ORIGINS:
                raise InvalidProblemError(
                    f'origin must be "centroid", "bbox", "file" or 3 numbers, got {origin!r}'
                )
            if origin == "file":
                offset = np.zeros(3)
            elif origin == "bbox":
                offset = 0.5 * (tri.min(axis=(0, 1)) + tri.max(axis=(0, 1)))
            elif watertight:
                offset = c0 + np.einsum("i,ij->j", tet, rel.sum(axis=1) / 4.0) / volume
            else:
                offset = np.einsum("i,ij->j", areas, tri.sum(axis=1) / 3.0) / areas.sum()
        else:
            try:
                offset = _vector3(origin, "origin")
            except InvalidProblemError:
                raise InvalidProblemError(
                    f'origin must be "centroid", "bbox", "file" or 3 numbers, got {show(origin)}'
                ) from None
        t.apply_translation(-offset)
        self._t = t
        self._source = source
        self._scale = factor
        self._offset = _readonly(offset)
        self._origin: str | list[float] = origin if isinstance(origin, str) else offset.tolist()
        self._watertight = watertight
        self._volume = volume if watertight else None
        self._tri = np.asarray(t.triangles, dtype=float)
        normals, self._areas = _normals_areas(self._tri)
        self._normals = _readonly(normals)
        self._areas.setflags(write=False)
        self._area = float(self._areas.sum())

    # -- properties ---------------------------------------------------------------------------

    @property
    def vertices(self) -> np.ndarray:
        """The vertices ``(k, 3)``, metres, object frame (coincident ones merged)."""
        return _readonly(self._t.vertices)

    @property
    def faces(self) -> np.ndarray:
        """The triangles ``(m, 3)`` as vertex indices, counter-clockwise seen from outside."""
        return _readonly(self._t.faces)

    @property
    def face_normals(self) -> np.ndarray:
        """The outward unit normal of each face ``(m, 3)`` (zero for a degenerate face)."""
        return self._normals

    @property
    def face_areas(self) -> np.ndarray:
        """The area of each face ``(m,)``, m^2."""
        return self._areas

    @property
    def area(self) -> float:
        """The surface area, m^2."""
        return self._area

    @property
    def volume(self) -> float | None:
        """The enclosed volume, m^3, of a watertight mesh; None for one that is not."""
        return self._volume

    @property
    def bounds(self) -> np.ndarray:
        """The bounding box ``[[xmin, ymin, zmin], [xmax, ymax, zmax]]``, object frame."""
        return _readonly(np.stack([self._tri.min(axis=(0, 1)), self._tri.max(axis=(0, 1))]))

    @property
    def is_watertight(self) -> bool:
        """Whether every edge joins exactly two faces, wound consistently, enclosing a volume:
        then inside and outside are well defined."""
        return self._watertight

    @property
    def offset(self) -> np.ndarray:
        """Where ``O_o`` is in the file's axes, metres (after ``scale``): a position ``p``
        graspidx gives is the file's ``scale * p_file - offset``."""
        return self._offset

    @property
    def origin(self) -> str | list[float]:
        """How ``O_o`` was chosen: ``"centroid"``, ``"bbox"``, ``"file"`` or the point given
        (file axes, metres)."""
        return self._origin

    @property
    def scale(self) -> float:
        """The factor the file's coordinates were multiplied by."""
        return self._scale

    @property
    def source(self) -> str | None:
        """The file the mesh was loaded from, or None."""
        return self._source

    @property
    def trimesh(self) -> Any:
        """The underlying ``trimesh.Trimesh``, in the object frame (read it; changing it
        does not change this mesh's regions)."""
        return self._t

    # -- regions ------------------------------------------------------------------------------

    def nearest(self, point: Sequence[float]) -> tuple[np.ndarray, int]:
        """The surface point nearest ``point`` (object frame) and the face it lies on."""
        p = _vector3(point, "point")
        d = _distances_to_triangles(p, self._tri)
        face = int(np.argmin(d))
        return _closest_on_triangles(p, self._tri[face : face + 1])[0], face

    def facing(self, normal: Sequence[float], angle: float) -> np.ndarray:
        """A boolean mask of the faces whose outward normal is within ``angle`` degrees of
        ``normal`` (e.g. ``mesh.facing((0, 0, 1), 10)``: the faces that look up)."""
        n = _unit3(normal, "normal")
        deg = as_float("angle", angle, InvalidProblemError)
        if not 0.0 <= deg <= 180.0:
            raise InvalidProblemError(f"angle must be in [0, 180] degrees, got {deg}")
        cos = math.cos(math.radians(deg))
        return (self._areas > 0) & (self._normals @ n >= cos - 1e-12)

    def _spread(
        self,
        tri: np.ndarray,
        normals: np.ndarray,
        n: int,
        seed: int,
        start: tuple[np.ndarray, np.ndarray] | None = None,
        ball: tuple[np.ndarray, float] | None = None,
    ) -> Points:
        """``n`` farthest-point-spread points of a uniform pool on the triangles ``tri`` (each
        with its own outward normal), optionally within the ball ``(q, r)`` and starting at
        the point ``start = (p, outward normal)``."""
        rng = np.random.default_rng(seed)
        _, areas = _normals_areas(tri)
        size = _pool_size(n)
        if ball is None:
            pool, which = _uniform_points(tri, areas, size, rng)
        else:
            q, r = ball
            got, faces, total = [], [], 0
            for _ in range(64):
                pts, w = _uniform_points(tri, areas, size, rng)
                keep = np.linalg.norm(pts - q, axis=1) <= r
                got.append(pts[keep])
                faces.append(w[keep])
                total += int(keep.sum())
                if total >= size:
                    break
            pool, which = np.concatenate(got)[:size], np.concatenate(faces)[:size]
        pool_n = normals[which]
        if start is not None:
            pool = np.vstack([start[0], pool])
            pool_n = np.vstack([start[1], pool_n])
        if len(pool) < n:
            raise InvalidProblemError(
                f"n = {n} points cannot be spread on this piece of surface (the pool holds "
                f"only {len(pool)} points): ask for fewer"
            )
        chosen, _ = _farthest_points(pool, n)
        return Points(pool[chosen], -pool_n[chosen])

    @staticmethod
    def _count(n: object) -> int:
        count = _check_int("n", n, 1, InvalidProblemError)
        if count > MAX_SAMPLES:
            raise InvalidProblemError(f"n must be at most {MAX_SAMPLES}, got {count}")
        return count

    def sample(self, n: int, *, seed: int = 0) -> Points:
        """``n`` points spread evenly over the whole surface, with inward unit normals (the
        faces' normals, flipped), as a :class:`~graspidx.Points` region.

        Blue noise: the points are picked from a uniform random pool of surface points
        (``seed`` makes it; the same seed gives the same points), each the pool point farthest
        from those picked before, so no two are closer than the largest gap they leave, about
        ``0.75 sqrt(area / n)`` on a smooth or flat surface (docs/meshes.md derives and tests
        the bound)."""
        n = self._count(n)
        seed = _check_int("seed", seed, 0, InvalidProblemError)
        ok = self._areas > 0
        return self._spread(self._tri[ok], self._normals[ok], n, seed)

    def faces_region(self, faces: npt.ArrayLike, n: int, *, seed: int = 0) -> Points:
        """``n`` points spread evenly (as :meth:`sample`) over the given faces: face indices,
        or a boolean mask with one entry per face, e.g.
        ``mesh.faces_region(mesh.face_normals @ (0, 0, 1) > 0.9, 50)``."""
        n = self._count(n)
        seed = _check_int("seed", seed, 0, InvalidProblemError)
        count = len(self._tri)
        sel = np.asarray(faces)
        if sel.dtype == bool:
            if sel.shape != (count,):
                raise InvalidProblemError(
                    f"faces: a boolean mask needs one entry per face ({count}), got shape "
                    f"{sel.shape}"
                )
            idx = np.flatnonzero(sel)
        else:
            if sel.dtype.kind not in "iu" or sel.ndim != 1:
                raise InvalidProblemError(
                    f"faces must be face indices (ints) or a boolean mask, got {show(faces)}"
                )
            if sel.size and (sel.min() < 0 or sel.max() >= count):
                raise InvalidProblemError(f"faces: an index is outside 0..{count - 1}")
            idx = np.unique(sel)
        idx = idx[self._areas[idx] > 0]
        if idx.size == 0:
            raise InvalidProblemError("faces selects no face of non-zero area")
        return self._spread(self._tri[idx], self._normals[idx], n, seed)

    def patch(self, centre: Sequence[float], radius: float, n: int, *, seed: int = 0) -> Points:
        """``n`` points spread evenly (as :meth:`sample`) over the connected piece of surface
        around ``q``, the surface point nearest ``centre``, within distance ``radius`` of
        ``q``: the faces that reach into the ball joined to ``q``'s face through edges that
        reach into it (so a wall's other side, or a handle across a gap, is not part of it).
        The first point is ``q`` itself.

        The region is a :class:`~graspidx.Points` set whose centre for the uncertainty index
        is ``q`` and whose half-extent is ``radius``."""
        c = _vector3(centre, "centre")
        r = as_positive("radius", radius, InvalidProblemError)
        n = self._count(n)
        seed = _check_int("seed", seed, 0, InvalidProblemError)
        dist = _distances_to_triangles(c, self._tri)
        face0 = int(np.argmin(dist))
        q = _closest_on_triangles(c, self._tri[face0 : face0 + 1])[0]
        near = _distances_to_triangles(q, self._tri) <= r
        near[face0] = True
        adj = np.asarray(self._t.face_adjacency, dtype=np.int64).reshape(-1, 2)
        edges = np.asarray(self._t.face_adjacency_edges, dtype=np.int64).reshape(-1, 2)
        verts = np.asarray(self._t.vertices, dtype=float)
        links = near[adj[:, 0]] & near[adj[:, 1]]
        adj, edges = adj[links], edges[links]
        adj = adj[_distances_to_segments(q, verts[edges[:, 0]], verts[edges[:, 1]]) <= r]
        reached = np.zeros(len(self._tri), dtype=bool)
        reached[face0] = True
        while True:
            grow = reached[adj[:, 0]] != reached[adj[:, 1]]
            if not grow.any():
                break
            reached[adj[grow].ravel()] = True
        piece = np.flatnonzero(reached & (self._areas > 0))
        if piece.size == 0:
            piece = np.array([face0])
        tri, parent = self._ball_triangles(self._tri[piece], q, r)
        normals = self._normals[piece][parent]
        spread = self._spread(tri, normals, n, seed, start=(q, self._normals[face0]), ball=(q, r))
        region = Points(spread.coords, spread.normal_vectors, centre=q, half_extent=r)
        region.made_on = (self, {"kind": "mesh_patch", "centre": c.tolist(), "radius": r,
                                 "samples": n, "seed": seed})
        return region

    @staticmethod
    def _ball_triangles(tri: np.ndarray, q: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
        """The triangles cut (by midpoint splits) into pieces that reach into the ball
        ``(q, r)`` and are either inside it or small beside it, so that a uniform pool can be
        drawn by rejection; and the index of each piece's triangle."""
        parent = np.arange(len(tri))
        done_t, done_p = [], []
        for _ in range(48):
            keep = _distances_to_triangles(q, tri) <= r
            tri, parent = tri[keep], parent[keep]
            inside = np.all(np.linalg.norm(tri - q, axis=2) <= r, axis=1)
            longest = np.max(np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2), axis=1)
            split = ~inside & (longest > r / 8.0)
            done_t.append(tri[~split])
            done_p.append(parent[~split])
            if not split.any() or len(tri) > 1_000_000:
                break
            tri, parent = _split4(tri[split]), np.repeat(parent[split], 4)
        return np.concatenate(done_t), np.concatenate(done_p)

    # -- sections -----------------------------------------------------------------------------

    def section(
        self, origin: Sequence[float] = (0.0, 0.0, 0.0), normal: Sequence[float] = (0.0, 0.0, 1.0)
    ) -> list[Outline]:
        """The closed outlines where the plane through ``origin`` with normal ``normal``
        (object frame) cuts the mesh, as :class:`Outline` objects in the plane's 2-D
        coordinates (:func:`plane_axes`; normal ``+z`` gives x and y, and ``origin`` is the 2-D
        origin), largest enclosed area first; an empty list when the plane misses the mesh.

        A vertex on the plane counts as on its ``normal`` side. Where the mesh is open, the
        pieces of the cut that do not close are left out with a
        :class:`~graspidx.GraspWarning`."""
        o = _vector3(origin, "section origin")
        u, v, n = plane_axes(normal)
        t = self._t
        verts = np.asarray(t.vertices, dtype=float)
        d = (verts - o) @ n
        up = d >= 0
        edges = np.asarray(t.edges_unique, dtype=np.int64)
        face_edges = np.asarray(t.faces_unique_edges, dtype=np.int64)
        crossing = up[edges[:, 0]] != up[edges[:, 1]]
        cut = crossing[face_edges].sum(axis=1) == 2
        if not cut.any():
            return []
        da, db = d[edges[:, 0]], d[edges[:, 1]]
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.where(crossing, da / (da - db), 0.0)
        p3 = verts[edges[:, 0]] + w[:, None] * (verts[edges[:, 1]] - verts[edges[:, 0]])
        p2 = np.stack([(p3 - o) @ u, (p3 - o) @ v], axis=1)
        cut_faces = np.flatnonzero(cut)
        fe = face_edges[cut_faces]
        pairs = fe[crossing[fe]].reshape(-1, 2)  # each cut face crosses two of its edges
        loops, loop_segs, opened = _chain(pairs)
        if opened:
            warnings.warn(
                f"the section has {opened} open pieces (the mesh is open there); they are left out",
                GraspWarning,
                stacklevel=2,
            )
        # The in-plane direction that keeps the material on the left: along n x N_f.
        along = np.cross(n, self._normals[cut_faces])
        along2 = np.stack([along @ u, along @ v], axis=1)
        size = float(np.linalg.norm(np.ptp(verts, axis=0)))
        out = []
        for nodes, segs in zip(loops, loop_segs, strict=True):
            pts = p2[nodes]
            steps = np.roll(pts, -1, axis=0) - pts
            # segs[i] joins nodes[i] and nodes[i + 1]: the step from pts[i].
            if np.einsum("ij,ij->", steps, along2[segs]) < 0:
                pts = pts[::-1]
            keep = np.linalg.norm(np.roll(pts, -1, axis=0) - pts, axis=1) > 1e-12 * size
            pts = _drop_straight(pts[keep])
            if len(pts) < 3:
                continue
            x, y = pts[:, 0], pts[:, 1]
            if abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) <= 1e-18 * size**2:
                continue
            out.append(Outline(_start_at_centre_line(pts), o, u, v))
        out.sort(key=lambda ol: -ol.area)
        plane = {"origin": o.tolist(), "normal": np.asarray(normal, dtype=float).tolist()}
        for i, outline in enumerate(out):
            outline.made_on = (self, {"kind": "mesh_section", **plane, "outline": i})
        return out

    def __repr__(self) -> str:
        src = "arrays" if self._source is None else repr(self._source)
        return (
            f"Mesh({src}, {len(self._tri)} faces, area {self._area:.6g} m^2, "
            f"{'watertight' if self._watertight else 'not watertight'})"
        )
