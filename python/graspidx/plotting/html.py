"""A spatial plan as a self-contained interactive web page (:func:`grasp_html`, plotly)."""

from __future__ import annotations

import html as _html
import math
import numbers
import os
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import InvalidArgumentError, MissingDependencyError, import_optional
from ._common import PathLike
from ._spatial import (
    UNKNOWN_COLOUR,
    Cone,
    SampleBest,
    as_grasp,
    contact_normals,
    friction_cone,
    friction_of,
    is_result,
    mesh_arrays,
    sample_best,
    scene_extent,
    torsion_ring,
)

__all__ = ["grasp_html", "grasp_figure", "plotly_available", "PLOTLY_HINT"]

#: What to install for :func:`grasp_html`.
PLOTLY_HINT = 'pip install plotly  (from an index, also: pip install "graspidx[viz]")'

#: The fingers' colours: matplotlib's C0, C1, ... (the same as :func:`plot_grasp`'s).
FINGER_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b",
                  "#e377c2", "#7f7f7f", "#bcbd22", "#17becf")

#: The colour scale of the samples' best composite.
COLOURSCALE = "Viridis"


def _plotly() -> Any:
    """``plotly.graph_objects``, or a :class:`MissingDependencyError` saying what to install."""
    return import_optional("plotly.graph_objects", "grasp_html needs", PLOTLY_HINT, "plotly")


def plotly_available() -> bool:
    """Whether :func:`grasp_html` can run (plotly is importable)."""
    try:
        _plotly()
    except MissingDependencyError:
        return False
    return True


def _colour(i: int) -> str:
    return FINGER_COLOURS[i % len(FINGER_COLOURS)]


def _lines(segments: list[np.ndarray]) -> tuple[list[float | None], ...]:
    """x, y, z lists of several polylines for one Scatter3d trace (None between them)."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    zs: list[float | None] = []
    for seg in segments:
        for p in seg:
            xs.append(float(p[0]))
            ys.append(float(p[1]))
            zs.append(float(p[2]))
        xs.append(None)
        ys.append(None)
        zs.append(None)
    return xs, ys, zs


def _cone_mesh(cones: list[Cone]) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and triangles of several cones' sides for one Mesh3d trace."""
    verts: list[np.ndarray] = []
    tri: list[tuple[int, int, int]] = []
    base = 0
    for cone in cones:
        m = len(cone.rim)
        verts.append(np.vstack([cone.apex[None, :], cone.rim]))
        tri += [(base, base + 1 + j, base + 1 + (j + 1) % m) for j in range(m)]
        base += m + 1
    return np.vstack(verts), np.array(tri, dtype=np.int64)


def _below(best: SampleBest) -> float:
    return float("nan") if best.below is None else best.below


def _fmt(v: float) -> str:
    return f"{v:.4f}" if np.isfinite(v) else "n/a"


def grasp_html(
    result_or_grasp: Any,
    mesh: Any = None,
    path: PathLike = "grasp.html",
    *,
    problem: Any = None,
    top: int = 10,
    friction: float | None = None,
    title: str | None = None,
) -> Path:
    """Write a spatial plan as a self-contained interactive page (plotly): rotate, zoom and
    hover in any browser, offline.

    The page shows the object's ``mesh`` (if given; otherwise each region's outline: a segment,
    a polyline, a patch's edge), every region's samples coloured by the best composite ``I_G``
    a candidate using that sample reaches, and the top grasps, one at a time, picked from a
    menu: the contacts (labelled 1..nf in finger order), the grasp polygon, the inward normals
    (arrows ending at the contacts) and the friction cones (half-angle ``atan(friction)``,
    opening outwards; none for frictionless contacts; a ring round the normal for a soft
    finger's torsion).

    How the samples' colours are known (the page says which):

    * from a plan made with ``keep="all"``: the maximum over every candidate that uses the
      sample, exact for every sample (grey: every candidate using it was excluded);
    * from ``keep="best"`` (only the top list is kept): a sample that is in the top list gets
      the composite of the best top-list grasp using it, which is exact too (a better candidate
      using the sample would rank higher and be in the list itself); the other samples are
      grey: their best is at most the last top-list grasp's composite, and no more is known;
    * from a single grasp: every sample is grey.

    plotly.js is written into the page (``include_plotlyjs=True``, about 5 MB): it needs no
    network.

    Args:
        result_or_grasp: a plan result (:class:`graspidx.Result`) of a spatial problem, or a
            single grasp (a :class:`graspidx.Grasp`, or an ``(nf, 3)`` array of positions)
            together with ``problem``.
        mesh: the object: a :class:`graspidx.Mesh` (or anything with ``vertices`` and
            ``faces``) in the problem's frame ``O_o``.
        path: the file to write (``.html``); its directory must exist.
        problem: the problem, with a single grasp (ignored with a result).
        top: how many of the result's top grasps to offer (at most those kept).
        friction: the friction coefficient of the cones; default: the result's task's, else
            :class:`graspidx.Task`'s default, 0.5.
        title: the page's title; by default what was planned.

    Returns:
        ``path``, as a :class:`pathlib.Path`.

    Raises:
        MissingDependencyError: plotly is not installed (an :class:`ImportError`).
        InvalidArgumentError: a planar problem, a grasp without ``problem``, positions that do
            not match the problem, a malformed ``mesh``, ``top`` or ``friction``.
    """
    fig = grasp_figure(result_or_grasp, mesh, problem=problem, top=top, friction=friction,
                       title=title)
    out = Path(os.fspath(path))
    fig.write_html(str(out), include_plotlyjs=True, full_html=True,
                   config={"displaylogo": False, "responsive": True})
    return out


def grasp_figure(
    result_or_grasp: Any,
    mesh: Any = None,
    *,
    problem: Any = None,
    top: int = 10,
    friction: float | None = None,
    title: str | None = None,
) -> Any:
    """The ``plotly.graph_objects.Figure`` that :func:`grasp_html` writes (the same
    arguments, without ``path``): show it in a notebook (``fig.show()``) or change it before
    writing it yourself.

    The traces: the mesh (``Mesh3d``, name ``"object"``) or the regions' outlines
    (``"region i"``), each finger's samples (``"samples i"``: coloured by the best composite;
    ``"samples i (grey)"``: not known), then per offered grasp ``k`` a group (``legendgroup``
    ``"g{k}"``, visible only for the grasp picked): ``"grasp polygon"``, ``"contacts"``,
    ``"inward normals"`` (shafts, then arrowheads), ``"friction cones (mu = ...)"`` and
    ``"torsion (soft finger)"``. ``layout.updatemenus[0].buttons`` picks the grasp.
    """
    go = _plotly()
    result = result_or_grasp if is_result(result_or_grasp) else None
    if result is not None:
        problem = result.problem
        if isinstance(top, bool) or not isinstance(top, numbers.Integral) or top < 1:
            raise InvalidArgumentError(f"top must be an integer >= 1, got {top!r}")
        kept = len(result.top())
        grasps = list(result.top())[: int(top)]
        best: SampleBest | None = sample_best(result)
    else:
        if problem is None:
            raise InvalidArgumentError("grasp_html of a single grasp needs problem=")
        grasps = [as_grasp(result_or_grasp)]
        best = None
        kept = 0
    dim = int(problem.dim)
    if dim != 3:
        raise InvalidArgumentError(f"grasp_html draws spatial problems, this one has dim={dim}")
    regions = tuple(problem.regions)
    nf = len(regions)
    for g in grasps:
        shape = np.shape(g.positions)
        if shape != (nf, 3):
            raise InvalidArgumentError(
                f"grasp.positions has shape {shape}, expected ({nf}, 3) for this problem"
            )
    mu = friction_of(result, friction)
    contact = str(getattr(problem, "contact", "point_friction"))
    samples = [np.asarray(s, float).reshape(-1, 3) for s in problem.sample_points()]
    mesh_v, mesh_f = mesh_arrays(mesh) if mesh is not None else (None, None)
    scene_pts: list[np.ndarray] = [*samples, *[np.asarray(g.positions, float) for g in grasps]]
    if mesh_v is not None:
        scene_pts.append(mesh_v)
    length = 0.2 * scene_extent(scene_pts)

    traces: list[Any] = []
    # -- always shown: the object, the samples --------------------------------------------
    if mesh_v is not None and mesh_f is not None:
        traces.append(go.Mesh3d(
            x=mesh_v[:, 0], y=mesh_v[:, 1], z=mesh_v[:, 2],
            i=mesh_f[:, 0], j=mesh_f[:, 1], k=mesh_f[:, 2],
            color="#c9ced8", opacity=0.4, flatshading=True, name="object",
            lighting=dict(ambient=0.55, diffuse=0.7, specular=0.05, roughness=0.9),
            hoverinfo="skip", showlegend=True,
        ))
    else:
        outlines = [r.outline() for r in regions]
        for i, pts in enumerate(outlines):
            if pts is None:
                continue
            traces.append(go.Scatter3d(
                x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="lines",
                line=dict(color=_colour(i), width=8), opacity=0.5,
                name=f"region {i + 1}", hoverinfo="skip",
            ))

    per_finger: list[np.ndarray] = best.values if best is not None else []
    coloured = [v for v in per_finger if np.isfinite(v).any()]
    if coloured:
        allv = np.concatenate([v[np.isfinite(v)] for v in coloured])
        cmin, cmax = float(allv.min()), float(allv.max())
        if cmax <= cmin:
            cmin, cmax = cmin - 0.5e-3, cmax + 0.5e-3
    else:
        cmin, cmax = 0.0, 1.0
    scale_shown = False
    for f, pts in enumerate(samples):
        values = best.values[f] if best is not None else np.full(len(pts), np.nan)
        known = np.isfinite(values)
        ids = np.arange(len(pts))
        if known.any():
            hover = [f"finger {f + 1}, sample {s}<br>best I_G {values[s]:.4f}" for s in ids[known]]
            traces.append(go.Scatter3d(
                x=pts[known, 0], y=pts[known, 1], z=pts[known, 2], mode="markers",
                marker=dict(size=4, color=values[known], colorscale=COLOURSCALE, cmin=cmin,
                            cmax=cmax, showscale=not scale_shown,
                            colorbar=dict(title=dict(text="best I_G"), len=0.6, x=1.0),
                            line=dict(width=0)),
                name=f"samples {f + 1}", text=hover, hoverinfo="text",
            ))
            scale_shown = True
        if (~known).any():
            if best is None:
                why = "a single grasp: not known"
            elif best.source == "top":
                why = f"in none of the top {kept}: at most {_fmt(_below(best))}"
            else:
                why = "every candidate using it excluded"
            hover = [f"finger {f + 1}, sample {s}<br>best I_G: {why}" for s in ids[~known]]
            traces.append(go.Scatter3d(
                x=pts[~known, 0], y=pts[~known, 1], z=pts[~known, 2], mode="markers",
                marker=dict(size=3, color=UNKNOWN_COLOUR, line=dict(width=0)),
                name=f"samples {f + 1} (grey)", text=hover, hoverinfo="text",
            ))
    fixed = len(traces)

    # -- one group of traces per grasp: shown when picked ---------------------------------
    groups: list[tuple[int, int]] = []
    labels: list[str] = []
    for k, g in enumerate(grasps):
        start = len(traces)
        pos = np.asarray(g.positions, float)
        normals = contact_normals(problem, g, pos)
        index, comp = getattr(g, "index", None), getattr(g, "composite", None)
        head = f"#{k + 1}" if result is not None else "grasp"
        if index is not None:
            head += f": candidate {int(index)}"
        if comp is not None and np.isfinite(comp):
            head += f", I_G = {float(comp):.4f}"
        labels.append(head)
        closed = np.vstack([pos, pos[:1]])
        traces.append(go.Scatter3d(
            x=closed[:, 0], y=closed[:, 1], z=closed[:, 2], mode="lines",
            line=dict(color="black", width=4), name="grasp polygon", hoverinfo="skip",
            legendgroup=f"g{k}", visible=k == 0,
        ))
        traces.append(go.Scatter3d(
            x=pos[:, 0], y=pos[:, 1], z=pos[:, 2], mode="markers+text",
            marker=dict(size=8, color=[_colour(i) for i in range(nf)],
                        line=dict(color="black", width=2)),
            text=[str(i + 1) for i in range(nf)], textposition="top center",
            textfont=dict(size=16, color="black"),
            hovertext=[f"finger {i + 1}: ({p[0]:.4g}, {p[1]:.4g}, {p[2]:.4g}) m"
                       for i, p in enumerate(pos)], hoverinfo="text",
            name="contacts", legendgroup=f"g{k}", visible=k == 0,
        ))
        have = [(i, p, n) for i, (p, n) in enumerate(zip(pos, normals, strict=True))
                if n is not None]
        if have:
            shafts = [np.vstack([p - length * n, p - 0.3 * length * n]) for _, p, n in have]
            xs, ys, zs = _lines(shafts)
            traces.append(go.Scatter3d(
                x=xs, y=ys, z=zs, mode="lines", line=dict(color="#333333", width=5),
                name="inward normals", hoverinfo="skip", legendgroup=f"g{k}", visible=k == 0,
            ))
            # Arrowheads: narrow cones with their tips at the contacts.
            heads = [friction_cone(p, n, math.tan(math.radians(14.0)), 0.3 * length)
                     for _, p, n in have]
            hv, ht = _cone_mesh([h for h in heads if h is not None])
            traces.append(go.Mesh3d(
                x=hv[:, 0], y=hv[:, 1], z=hv[:, 2], i=ht[:, 0], j=ht[:, 1], k=ht[:, 2],
                color="#333333", opacity=1.0, flatshading=True, hoverinfo="skip",
                name="inward normals", showlegend=False, legendgroup=f"g{k}", visible=k == 0,
            ))
        if have and contact != "frictionless" and mu > 0:
            cones = [(i, friction_cone(p, n, mu, 0.8 * length)) for i, p, n in have]
            vv, tt = _cone_mesh([c for _, c in cones if c is not None])
            face_colours = [_colour(i) for i, c in cones if c is not None
                            for _ in range(len(c.rim))]
            traces.append(go.Mesh3d(
                x=vv[:, 0], y=vv[:, 1], z=vv[:, 2], i=tt[:, 0], j=tt[:, 1], k=tt[:, 2],
                facecolor=face_colours, opacity=0.35, flatshading=True,
                name=f"friction cones (mu = {mu:g})", showlegend=True, hoverinfo="skip",
                legendgroup=f"g{k}", visible=k == 0,
            ))
        if have and contact == "soft_finger":
            xs, ys, zs = _lines([torsion_ring(p, n, 0.3 * length) for _, p, n in have])
            traces.append(go.Scatter3d(
                x=xs, y=ys, z=zs, mode="lines", line=dict(color="#555555", width=3),
                name="torsion (soft finger)", hoverinfo="skip", legendgroup=f"g{k}",
                visible=k == 0,
            ))
        groups.append((start, len(traces)))

    # -- the page -------------------------------------------------------------------------
    if title is None:
        title = "graspidx plan" if result is None else (
            f"graspidx plan: {nf} fingers, {int(result.count)} candidates")
    if best is None:
        colours = ["samples grey: the best composite of a candidate using them is not known "
                   "(a single grasp)"]
    elif best.source == "all":
        colours = ["sample colour: the best composite I_G of any candidate using the sample "
                   "(every candidate was kept: exact)",
                   "grey: every candidate using the sample was excluded"]
    else:
        colours = [f"sample colour: the best I_G of the top {kept} grasps using the sample "
                   "(exact for these samples)",
                   f"grey: in none of the top {kept}, best I_G at most {_fmt(_below(best))} "
                   '(plan with keep="all" to colour every sample)']
    note = "<br>".join(_html.escape(line, quote=False) for line in colours)

    def visible(k: int) -> list[bool]:
        lo, hi = groups[k]
        return [t < fixed or lo <= t < hi for t in range(len(traces))]

    safe = _html.escape(title, quote=False)
    buttons = [dict(label=labels[k], method="update",
                    args=[{"visible": visible(k)}, {"title.text": f"{safe}<br>{labels[k]}"}])
               for k in range(len(grasps))]
    fig = go.Figure(data=traces)
    fig.update_layout(
        title=dict(text=f"{safe}<br>{labels[0]}", x=0.02, font=dict(size=15)),
        scene=dict(
            aspectmode="data",
            xaxis=dict(title=dict(text="x [m]")),
            yaxis=dict(title=dict(text="y [m]")),
            zaxis=dict(title=dict(text="z [m]")),
        ),
        margin=dict(l=0, r=0, t=70, b=50),
        legend=dict(x=0.0, y=0.92, bgcolor="rgba(255,255,255,0.7)"),
        updatemenus=[dict(buttons=buttons, direction="down", x=0.99, xanchor="right", y=1.0,
                          yanchor="top", showactive=True, active=0)],
        annotations=[dict(text=note, showarrow=False, xref="paper", yref="paper", x=0.0, y=0.0,
                          xanchor="left", yanchor="bottom", align="left",
                          font=dict(size=11, color="#444444"))],
        paper_bgcolor="white",
    )
    return fig
