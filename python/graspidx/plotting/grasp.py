"""The seed's Fig. 8: a grasp on its problem's regions (:func:`plot_grasp`); for a spatial
problem in 3-D, with the object's mesh, the contacts' inward normals and friction cones."""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING, Any

import numpy as np

from ..exceptions import InvalidArgumentError
from ._common import (
    Axes,
    Figure,
    PathLike,
    _as_3d,
    _finish,
    _is_3d,
    _plot_pts,
    _root_figure,
)
from ._spatial import (
    as_grasp,
    contact_normals,
    friction_cone,
    friction_of,
    is_result,
    mesh_arrays,
    torsion_ring,
)

if TYPE_CHECKING:
    from mpl_toolkits.mplot3d.axes3d import Axes3D

__all__ = ["plot_grasp"]

# gid values of the artists, so that callers and tests can find them again.
GID_REGION = "region-{}"
GID_SAMPLES = "samples"
GID_CONTACT = "contact-{}"
GID_POLYGON = "grasp-polygon"
GID_ORIGIN = "origin"
GID_OBJECT = "object"
GID_MESH = "mesh"
GID_NORMAL = "normal-{}"
GID_CONE = "cone-{}"
GID_TORSION = "torsion-{}"

#: Light direction of the mesh's shading (from the viewer's upper left, matplotlib's default
#: view).
_LIGHT = np.array([-0.5, -0.7, 0.9]) / np.linalg.norm([-0.5, -0.7, 0.9])


def plot_grasp(
    problem: Any,
    grasp: Any = None,
    *,
    ax: Axes | None = None,
    path: PathLike | None = None,
    title: str | None = None,
    show_samples: bool = True,
    box: Any = None,
    mesh: Any = None,
    friction: float | None = None,
    show_normals: bool = True,
    show_cones: bool = True,
) -> Figure:
    """Draw a grasp on its problem: the seed's Fig. 8.

    Draws the feasible grasp region of every finger (a segment as a thick line, in the finger's
    colour), the candidate sample points (small dots, if ``show_samples``), the contacts of
    ``grasp`` (large markers labelled 1..nf in finger order), the grasp polygon (the contacts
    joined in finger order and closed) and the object frame origin ``O_o``. Axes are in metres
    with equal aspect. Planar problems (``problem.dim == 2``) draw in a 2-D axes, spatial ones
    in a 3-D axes.

    A spatial problem's picture also has, where the contact's region has normals (every mesh
    region, patch and point set with normals; a spatial segment only when given one):

    * the inward unit normal at each contact, an arrow in the finger's colour that ends at the
      contact, pointing into the object (``show_normals``);
    * the friction cone (``show_cones``): apex at the contact, opening outwards round the
      normal, half-angle ``atan(friction)``: the directions a finger may push from without
      slipping. None for frictionless contacts (``problem.contact == "frictionless"``); a
      soft finger's (``"soft_finger"``) also has a ring round the normal for the torsion it
      transmits;
    * the object's ``mesh``, if given, as a light translucent shaded surface (one polygon
      collection: a mesh of 10k faces adds about 0.1-0.4 s to the 0.5 s a picture takes
      to draw and save).

    Args:
        problem: a :class:`graspidx.Problem`, or a plan result (:class:`graspidx.Result`):
            then ``grasp`` defaults to ``result.best`` and ``friction`` to
            ``result.task.friction``.
        grasp: a :class:`graspidx.Grasp` (only ``.positions``, an (nf, dim) array in metres, is
            required; ``.index`` and ``.composite`` go into the default title, ``.samples``
            finds the normals) or an ``(nf, dim)`` array of positions (the normals are then
            those of the samples at the positions, if they are samples).
        ax: an axes to draw into (a 3-D axes for a spatial problem); a new figure if ``None``.
        path: file to save the figure to, format from the suffix.
        title: the axes title; by default the grasp's flat index and composite index.
        show_samples: draw the sample points of every region.
        box: half-sizes ``(hx, hy[, hz])`` of a box-shaped object centred on ``O_o`` to
            outline (a rectangle in the plane, a wire-frame box in space), e.g.
            ``graspidx.scenarios.BOX_HALF`` for :func:`graspidx.scenarios.box_grasp`.
        mesh: the object (spatial problems): a :class:`graspidx.Mesh`, or anything with
            ``vertices`` and ``faces`` in the problem's frame ``O_o``.
        friction: the friction coefficient of the cones (spatial); default: the result's
            task's, else :class:`graspidx.Task`'s default, 0.5.
        show_normals: draw the contacts' inward normals (spatial).
        show_cones: draw the friction cones (and soft fingers' torsion rings; spatial).

    Returns:
        The figure drawn on.

    Raises:
        InvalidArgumentError: ``grasp.positions`` does not match the problem, ``ax`` has the
            wrong projection for the problem's dimension, no grasp is given with a problem, a
            mesh is given for a planar problem, or ``mesh`` or ``friction`` is malformed.
    """
    result = problem if is_result(problem) else None
    if result is not None:
        problem = result.problem
        if grasp is None:
            grasp = result.best
    if grasp is None:
        raise InvalidArgumentError("plot_grasp needs a grasp (or a plan result as its first "
                                   "argument)")
    grasp = as_grasp(grasp)
    samples = [np.asarray(s, float) for s in problem.sample_points()]
    dim = problem.dim
    positions = np.asarray(grasp.positions, float)
    regions = tuple(problem.regions)
    nf = len(regions)
    if positions.ndim != 2 or positions.shape != (nf, dim):
        raise InvalidArgumentError(
            f"grasp.positions has shape {positions.shape}, expected ({nf}, {dim}) for this problem"
        )

    if mesh is not None and dim != 3:
        raise InvalidArgumentError("mesh= draws with spatial problems only (this one is planar)")
    mesh_v, mesh_f = mesh_arrays(mesh) if mesh is not None else (None, None)
    mu = friction_of(result, friction) if dim == 3 else 0.0

    if ax is None:
        fig = Figure(figsize=(6.4, 5.6) if dim == 2 else (7.0, 6.4), layout="constrained")
        if dim == 3:
            import mpl_toolkits.mplot3d  # noqa: F401, PLC0415 - registers the "3d" projection

            ax = fig.add_subplot(projection="3d")
        else:
            ax = fig.add_subplot()
    else:
        fig = _root_figure(ax)
        if (dim == 3) != _is_3d(ax):
            want = "a 3-D axes (projection='3d')" if dim == 3 else "a 2-D axes"
            raise InvalidArgumentError(f"a problem with dim={dim} needs {want}, got {ax.name!r}")

    # The object's outline, if given.
    if box is not None:
        half = np.asarray(box, float)
        if half.shape != (dim,) or not np.all(half > 0):
            raise InvalidArgumentError(f"box must be {dim} positive half-sizes, got {box!r}")
        corners = np.array(list(itertools.product(*[(-h, h) for h in half])))
        for a, b in itertools.combinations(range(len(corners)), 2):
            if np.count_nonzero(corners[a] != corners[b]) == 1:  # an edge of the box
                _plot_pts(ax, corners[[a, b]], "-", lw=1.0, color="0.55", gid=GID_OBJECT,
                          label="_object", zorder=0)

    # The object's mesh, if given.
    if mesh_v is not None and mesh_f is not None:
        _draw_mesh(_as_3d(ax), mesh_v, mesh_f)

    # Feasible grasp regions, one colour per finger.
    for i, region in enumerate(regions):
        pts, style = region.drawing()
        common = dict(color=f"C{i}", label=f"region {i + 1}", gid=GID_REGION.format(i + 1),
                      zorder=1)
        if style == "line":
            _plot_pts(ax, pts, "-", lw=7, alpha=0.45, solid_capstyle="round", **common)
        else:
            _plot_pts(ax, pts, "s", ls="none", ms=7, alpha=0.45, **common)

    # Candidate samples.
    if show_samples and samples:
        allpts = np.vstack([s.reshape(-1, dim) for s in samples])
        _plot_pts(ax, allpts, ".", ls="none", ms=4, color="0.15", label="samples",
                  gid=GID_SAMPLES, zorder=3)

    # Grasp polygon: contacts in finger order, closed back to finger 1.
    closed = np.vstack([positions, positions[:1]])
    _plot_pts(ax, closed, "-", lw=1.6, color="k", label="grasp polygon", gid=GID_POLYGON, zorder=2)

    # Contacts, labelled 1..nf.
    centroid = positions.mean(axis=0)
    everything = np.vstack([closed] + [s.reshape(-1, dim) for s in samples])
    extent = float(np.ptp(everything, axis=0).max()) or 1.0
    for i, p in enumerate(positions):
        _plot_pts(
            ax, p[None, :], "o", ls="none", ms=12, color=f"C{i}", mec="k", mew=1.2,
            label=f"_contact {i + 1}", gid=GID_CONTACT.format(i + 1), zorder=4,
        )
        away = p - centroid
        norm = float(np.linalg.norm(away))
        away = away / norm if norm > 0 else np.zeros(dim)
        if dim == 2:
            ax.annotate(
                str(i + 1), xy=(p[0], p[1]), xytext=(14 * away[0], 14 * away[1]),
                textcoords="offset points", ha="center", va="center",
                fontsize=12, fontweight="bold", zorder=5,
            )
        else:
            q = p + 0.12 * extent * away
            _as_3d(ax).text(q[0], q[1], q[2], str(i + 1), ha="center", va="center",
                            fontsize=12, fontweight="bold", zorder=5)

    # Inward normals, friction cones and torsion rings at the contacts (spatial).
    if dim == 3 and (show_normals or show_cones):
        scene = [closed] + [s.reshape(-1, dim) for s in samples]
        if mesh_v is not None:
            scene.append(mesh_v)
        length = 0.2 * float(np.ptp(np.vstack(scene), axis=0).max() or 1.0)
        _draw_contact_frames(_as_3d(ax), problem, grasp, positions, length, mu,
                             show_normals, show_cones)

    # Object frame origin O_o.
    origin = np.zeros((1, dim))
    _plot_pts(ax, origin, "+", ls="none", ms=14, mew=2, color="k", label="$O_o$", gid=GID_ORIGIN,
              zorder=4)
    if dim == 2:
        arrow = 0.12 * extent
        for vec, name in (((arrow, 0.0), "x"), ((0.0, arrow), "y")):
            ax.annotate("", xy=vec, xytext=(0.0, 0.0),
                        arrowprops=dict(arrowstyle="->", color="0.3", lw=1.2))
            ax.annotate(f"${name}_o$", xy=vec, xytext=(3, 3), textcoords="offset points",
                        color="0.3", fontsize=9)
        ax.annotate("$O_o$", xy=(0.0, 0.0), xytext=(-6, -6), textcoords="offset points",
                    ha="right", va="top", fontsize=11)
        # Annotations take no part in autoscaling: keep the frame arrows in view.
        ax.update_datalim([(-0.25 * arrow, -0.25 * arrow), (1.3 * arrow, 1.3 * arrow)])
        ax.autoscale_view()
    else:
        _as_3d(ax).text(0.0, 0.0, 0.0, "  $O_o$", fontsize=11)

    # Axes in metres, equal aspect.
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if dim == 3:
        _as_3d(ax).set_zlabel("z [m]")
        shown = [closed, origin] + [s.reshape(-1, dim) for s in samples]
        if mesh_v is not None:
            shown.append(mesh_v)
        _equal_3d(_as_3d(ax), np.vstack(shown))
    else:
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, lw=0.4, alpha=0.5)
    if title is None:
        index = getattr(grasp, "index", None)
        composite = getattr(grasp, "composite", None)
        parts = []
        if index is not None:
            parts.append(f"grasp #{int(index)}")
        if composite is not None and np.isfinite(composite):
            parts.append(f"$I_G$ = {float(composite):.3f}")
        title = ", ".join(parts) if parts else "grasp"
    ax.set_title(title)
    # "best" in 3-D would test every polygon of a mesh against the legend: slow, and
    # meaningless in a projection; the upper left corner is clear at the default view.
    ax.legend(loc="best" if dim == 2 else "upper left", fontsize=8, framealpha=0.85)
    return _finish(fig, path)


def _equal_3d(ax: Axes3D, pts: np.ndarray) -> None:
    """Give a 3-D axes equal scale on x, y and z around ``pts``."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float((hi - lo).max()) / 2, 1e-9) * 1.1
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))


def _draw_mesh(ax: Axes3D, vertices: np.ndarray, faces: np.ndarray) -> None:
    """The mesh as one translucent polygon collection, each face shaded by how it faces
    :data:`_LIGHT` (two-sided: the inside of a wall shades like its outside)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: PLC0415

    tri = vertices[faces]
    normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    lit = np.abs(normals @ _LIGHT) / np.where(lengths > 0, lengths, 1.0)
    shade = 0.62 + 0.3 * lit
    colours = np.column_stack([shade * 0.80, shade * 0.84, shade * 0.90, np.full(len(tri), 0.22)])
    coll = Poly3DCollection(tri, facecolors=colours, edgecolors="none", linewidths=0.0,
                            gid=GID_MESH, label="object", zorder=0)
    ax.add_collection3d(coll)


def _draw_contact_frames(ax: Axes3D, problem: Any, grasp: Any, positions: np.ndarray,
                         length: float, friction: float, show_normals: bool,
                         show_cones: bool) -> None:
    """Each contact's inward normal (an arrow ending at the contact), friction cone (apex at
    the contact, opening outwards) and, for soft fingers, torsion ring."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: PLC0415

    contact = str(getattr(problem, "contact", "point_friction"))
    normals = contact_normals(problem, grasp, positions)
    labelled: set[str] = set()

    def label(name: str) -> str:
        if name in labelled:
            return "_" + name
        labelled.add(name)
        return name

    for i, (p, n) in enumerate(zip(positions, normals, strict=True)):
        if n is None:
            continue
        colour = f"C{i}"
        if show_normals:
            tail = p - length * n
            ax.quiver(tail[0], tail[1], tail[2], n[0], n[1], n[2], length=length,
                      normalize=False, arrow_length_ratio=0.25, color=colour, lw=2.0,
                      gid=GID_NORMAL.format(i + 1), label=label("inward normal"), zorder=4)
        if not show_cones or contact == "frictionless":
            continue
        cone = friction_cone(p, n, friction, 0.8 * length)
        if cone is not None:
            coll = Poly3DCollection(cone.triangles(), facecolors=colour, edgecolors="none",
                                    alpha=0.25, gid=GID_CONE.format(i + 1),
                                    label=label(f"friction cone ($\\mu$ = {friction:g})"),
                                    zorder=3)
            ax.add_collection3d(coll)
            rim = np.vstack([cone.rim, cone.rim[:1]])
            _plot_pts(ax, rim, "-", lw=0.8, color=colour, alpha=0.7, label="_cone rim",
                      gid=GID_CONE.format(i + 1) + "-rim", zorder=3)
        if contact == "soft_finger":
            ring = torsion_ring(p, n, 0.3 * length)
            _plot_pts(ax, ring, "-", lw=1.4, color=colour, label=label("torsion (soft finger)"),
                      gid=GID_TORSION.format(i + 1), zorder=4)
