"""The interactive page of a spatial plan (graspidx.plotting.grasp_html), in a real browser.

Two kinds of test:

* the page's content, through the plotly figure it is written from (:func:`grasp_figure`):
  the mesh, the samples' colours against maxima computed here from ``result.composite``, one
  selectable group of traces per top grasp; and that the file is self-contained;
* the page in headless Chromium (``tests/headless_chromium.py``: the DevTools protocol over
  a pipe, WebGL in software through SwiftShader, the network off): it loads with no console
  error, plotly draws into a WebGL canvas, and the canvas is not blank (the standard
  deviation of its screenshot's grey levels). Control pages show that the checks can fail: one
  whose scripts throw and log errors, and a blank one.

Missing plotly or Chromium skips these tests locally (with the reason); with the environment
variable ``CI`` set, or ``GRASPIDX_REQUIRE_BROWSER`` (which ``.ci/run`` sets), it fails them,
so CI cannot pass without running them.
"""

from __future__ import annotations

import importlib
import math
import os
import re
import sys

import numpy as np
import pytest

import graspidx as gi
from graspidx.exceptions import InvalidArgumentError, MissingDependencyError

#: ``CI`` (or ``GRASPIDX_REQUIRE_BROWSER``, which ``.ci/run`` sets) set to anything but "",
#: "0", "false" or "no": what is missing fails these tests instead of skipping them.
IN_CI = any(os.environ.get(name, "").strip().lower() not in ("", "0", "false", "no")
            for name in ("CI", "GRASPIDX_REQUIRE_BROWSER"))


def require(available: bool, reason: str) -> None:
    if available:
        return
    if IN_CI:
        pytest.fail(f"{reason}; CI (or GRASPIDX_REQUIRE_BROWSER) is set, so this test must "
                    "run (.ci/run installs what it needs)", pytrace=False)
    pytest.skip(reason)


def importable(name: str) -> bool:
    try:
        importlib.import_module(name)
    except ImportError:
        return False
    return True


HAVE_PLOTLY = importable("plotly.graph_objects")
HAVE_TRIMESH = importable("trimesh")


def need_plotly() -> None:
    require(HAVE_PLOTLY, 'plotly is not installed (pip install plotly, or "graspidx[viz]")')
    require(HAVE_TRIMESH, "trimesh is not installed (the mug is a mesh)")


def need_chromium() -> str:
    from headless_chromium import find_chromium

    need_plotly()
    exe = find_chromium()
    require(exe is not None, "no headless Chromium on PATH (Debian: apt-get install chromium)")
    assert exe is not None
    return exe


#: The plotly figure has drawn and its scene has a canvas.
READY = ("(() => { const gd = document.querySelector('.js-plotly-plot');"
         " return !!(gd && gd._fullLayout && gd.querySelector('canvas')); })()")

#: Hides everything plotly draws outside WebGL (its SVG layers: legend, colour bar, title,
#: menu, note; the mode bar), so that the screenshot shows the WebGL canvas alone, then
#: reports every canvas of the figure: where it is and whether it holds a WebGL context.
CANVASES = """(() => {
  const gd = document.querySelector('.js-plotly-plot');
  if (!gd) return [];
  gd.querySelectorAll('svg, .modebar-container').forEach(e => e.style.visibility = 'hidden');
  return [...gd.querySelectorAll('canvas')].map(c => {
    const r = c.getBoundingClientRect();
    const gl = c.getContext('webgl') || c.getContext('experimental-webgl');
    return {left: r.left, top: r.top, width: r.width, height: r.height, webgl: !!gl};
  });
})()"""

#: Picks every grasp of the menu in turn (as a click on its button does) and reports the
#: contacts then drawn and how many traces are visible (from plotly's own ``_fullData``: the
#: traces as drawn, with the arrays decoded).
SELECT_ALL = """(async () => {
  const gd = document.querySelector('.js-plotly-plot');
  const buttons = gd.layout.updatemenus[0].buttons;
  const seen = [];
  for (const b of buttons) {
    await Plotly.update(gd, b.args[0], b.args[1]);
    const shown = gd._fullData.filter(t => t.visible === true);
    const contacts = shown.filter(t => t.name === 'contacts')
      .map(t => [Array.from(t.x), Array.from(t.y), Array.from(t.z)]);
    seen.push({visible: shown.length, contacts: contacts, title: gd.layout.title.text});
  }
  return {picks: seen, canvases: CANVASES};
})()""".replace("CANVASES", CANVASES)

#: The standard deviation of the grey levels (0-255) of the screenshot within the WebGL canvas
#: (everything else hidden: :data:`CANVASES`) that the mug page must exceed. Measured here
#: (Chromium 156, SwiftShader, 1000 x 800): the mug page 37.4; a plotly scene with nothing but
#: its axes 11.3; an empty scene 0.0; a blank page 0.0 (the whole screenshot). So the check
#: fails a canvas that shows the axes alone, not only a blank one.
MIN_STD = 20.0


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def mug():
    need_plotly()
    problem, task = gi.scenarios.mug()
    return gi.plan(problem, task, keep="all", top=10), gi.scenarios.mug_mesh()


@pytest.fixture(scope="module")
def mug_best():
    need_plotly()
    problem, task = gi.scenarios.mug(samples=20)
    return gi.plan(problem, task, keep="best", top=8)


@pytest.fixture(scope="module")
def page(mug, tmp_path_factory):
    result, mesh = mug
    path = tmp_path_factory.mktemp("html") / "mug.html"
    from graspidx.plotting import grasp_html

    assert grasp_html(result, mesh, path) == path
    return path


@pytest.fixture(scope="module")
def loaded(page):
    """The mug page as headless Chromium saw it."""
    from headless_chromium import load_page

    exe = need_chromium()
    return load_page(page, ready=READY, probe=CANVASES, chromium=exe)


def canvas_std(seen) -> float:
    """The grey-level standard deviation of the screenshot within the largest WebGL canvas
    (there must be one)."""
    from headless_chromium import pixel_std

    gl = [c for c in seen.probe or [] if c["webgl"] and c["width"] * c["height"] > 100_000]
    assert gl, f"no large WebGL canvas: {seen.probe}"
    c = max(gl, key=lambda c: c["width"] * c["height"])
    return pixel_std(seen.png, (c["left"], c["top"], c["width"], c["height"]))


def traces(fig, name: str) -> list:
    return [t for t in fig.data if t.name == name]


def brute_force_maxima(result) -> list[np.ndarray]:
    """Per finger, the best composite of the candidates using each sample: a loop over the
    flat indices (finger 1 slowest), independent of graspidx.plotting."""
    counts = result.problem.sample_counts
    comp = np.asarray(result.composite, float)
    out = [np.full(c, -np.inf) for c in counts]
    digits = np.array(np.unravel_index(np.arange(comp.size), counts))
    for f in range(len(counts)):
        ok = np.isfinite(comp)
        np.maximum.at(out[f], digits[f][ok], comp[ok])
    return out


# --------------------------------------------------------------------------- the page's content


def test_page_is_self_contained(page):
    text = page.read_text(encoding="utf-8")
    assert text.lstrip().lower().startswith("<!doctype html>") or text.lstrip().startswith(
        "<html")
    # plotly.js itself is in the page (megabytes), and nothing is fetched from anywhere.
    assert len(text) > 1_000_000
    assert re.search(r"<script[^>]*\bsrc\s*=", text, re.I) is None
    assert re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?:", text, re.I) is None
    assert re.search(r"@import\s+url\(\s*[\"']?https?:", text, re.I) is None
    assert "Plotly.newPlot" in text


def test_figure_mesh_samples_and_grasps(mug):
    from graspidx.plotting import grasp_figure

    result, mesh = mug
    fig = grasp_figure(result, mesh)
    (obj,) = traces(fig, "object")
    assert obj.type == "mesh3d"
    assert len(obj.x) == len(mesh.vertices) and len(obj.i) == len(mesh.faces)
    np.testing.assert_array_equal(np.column_stack([obj.i, obj.j, obj.k]), mesh.faces)

    # keep="all": every sample coloured, by its exact maximum; no grey samples.
    maxima = brute_force_maxima(result)
    points = result.problem.sample_points()
    for f in range(result.problem.fingers):
        (tr,) = traces(fig, f"samples {f + 1}")
        assert traces(fig, f"samples {f + 1} (grey)") == []
        np.testing.assert_allclose(np.column_stack([tr.x, tr.y, tr.z]), points[f])
        np.testing.assert_allclose(np.asarray(tr.marker.color, float), maxima[f], rtol=0,
                                   atol=0)
    top = result.top(10)
    assert max(float(m.max()) for m in maxima) == pytest.approx(top[0].composite, abs=0)

    # One menu entry per top grasp, each showing its own contacts.
    (menu,) = fig.layout.updatemenus
    assert len(menu.buttons) == 10
    contacts = traces(fig, "contacts")
    assert len(contacts) == 10
    for k, (button, grasp) in enumerate(zip(menu.buttons, top, strict=True)):
        vis = button.args[0]["visible"]
        shown = [t for t, v in zip(fig.data, vis, strict=True) if v]
        (c,) = [t for t in shown if t.name == "contacts"]
        np.testing.assert_allclose(np.column_stack([c.x, c.y, c.z]), grasp.positions)
        assert f"candidate {grasp.index}" in button.label
        assert len([t for t in shown if t.name == "grasp polygon"]) == 1
        assert len([t for t in shown if t.name.startswith("friction cones")]) == 1
        assert len([t for t in shown if t.name == "inward normals"]) == 2  # shafts + heads
        assert (c.visible is True) == (k == 0)


def test_friction_cones_open_at_atan_mu(mug):
    from graspidx.plotting import grasp_figure

    result, mesh = mug
    fig = grasp_figure(result, mesh, friction=1.0, top=1)
    (cones,) = [t for t in fig.data if (t.name or "").startswith("friction cones")]
    assert cones.name == "friction cones (mu = 1)"
    v = np.column_stack([cones.x, cones.y, cones.z])
    best = result.best
    per = len(v) // 3  # apex + rim, per contact
    for f in range(3):
        apex, rim = v[f * per], v[f * per + 1 : (f + 1) * per]
        np.testing.assert_allclose(apex, best.positions[f])
        n = result.problem.regions[f].normals(result.problem.samples[f])[best.samples[f]]
        cos = (rim - apex) @ -n / np.linalg.norm(rim - apex, axis=1)
        np.testing.assert_allclose(np.degrees(np.arccos(cos)), 45.0, atol=1e-9)


def test_keep_best_colours_only_the_top_list_samples(mug_best):
    from graspidx.plotting import grasp_figure

    result = mug_best
    fig = grasp_figure(result)  # no mesh: the regions are point sets, drawn as samples
    assert traces(fig, "object") == []
    top = result.top()
    assert len(top) == 8
    for f in range(result.problem.fingers):
        in_top = {}
        for g in top:  # best first: the first grasp using a sample is its best
            in_top.setdefault(g.samples[f], g.composite)
        (col,) = traces(fig, f"samples {f + 1}")
        (grey,) = traces(fig, f"samples {f + 1} (grey)")
        points = result.problem.sample_points()[f]
        got = {tuple(p): c for p, c in zip(np.column_stack([col.x, col.y, col.z]).tolist(),
                                            col.marker.color, strict=True)}
        want = {tuple(points[s].tolist()): c for s, c in in_top.items()}
        assert got == want
        assert len(grey.x) == len(points) - len(in_top)
        assert "at most" in grey.text[0]
    # The page says how the colours are known.
    note = fig.layout.annotations[0].text
    assert "top 8" in note and 'keep="all"' in note


def test_exact_per_sample_maxima_from_the_top_list_agree_with_keep_all():
    """The top list's per-sample values are exact: they equal keep="all"'s maxima."""
    from graspidx.plotting import _spatial

    need_plotly()
    problem, task = gi.scenarios.mug(samples=10)
    full = _spatial.sample_best(gi.plan(problem, task, keep="all"))
    part = _spatial.sample_best(gi.plan(problem, task, keep="best", top=25))
    assert full.source == "all" and part.source == "top"
    for a, b in zip(full.values, part.values, strict=True):
        known = np.isfinite(b)
        assert known.any() and not known.all()
        np.testing.assert_array_equal(a[known], b[known])
        assert np.all(a[~known] <= part.below)


def test_contact_models(tmp_path):
    from graspidx.plotting import grasp_figure, grasp_html

    need_plotly()
    for contact, cones, rings in (("point_friction", 1, 0), ("frictionless", 0, 0),
                                  ("soft_finger", 1, 1)):
        problem, task = gi.scenarios.box_grasp(fingers=3, samples=3, contact=contact)
        fig = grasp_figure(gi.plan(problem, task), top=1)
        assert len([t for t in fig.data if (t.name or "").startswith("friction")]) == cones
        assert len(traces(fig, "torsion (soft finger)")) == rings
        assert len(traces(fig, "inward normals")) == 2
        # Patches without a mesh: their outlines.
        assert len([t for t in fig.data if (t.name or "").startswith("region ")]) == 3
    assert grasp_html(gi.plan(problem, task), path=tmp_path / "box.html").is_file()


def test_single_grasp_needs_the_problem(mug):
    from graspidx.plotting import grasp_figure

    result, mesh = mug
    with pytest.raises(InvalidArgumentError, match="problem"):
        grasp_figure(result.best, mesh)
    fig = grasp_figure(result.best.positions, mesh, problem=result.problem)
    assert len(traces(fig, "contacts")) == 1
    assert all(len(traces(fig, f"samples {f + 1}")) == 0 for f in range(3))
    assert all(len(traces(fig, f"samples {f + 1} (grey)")) == 1 for f in range(3))


def test_rejects_planar_problems_and_bad_arguments(mug):
    from graspidx.plotting import grasp_figure

    need_plotly()
    problem, task = gi.scenarios.peg_in_hole("a")
    with pytest.raises(InvalidArgumentError, match="spatial"):
        grasp_figure(gi.plan(problem, task))
    result, _ = mug
    for bad in (0, -1, 2.5, True):
        with pytest.raises(InvalidArgumentError, match="top"):
            grasp_figure(result, top=bad)
    with pytest.raises(InvalidArgumentError, match="mesh"):
        grasp_figure(result, mesh=42)


def test_missing_plotly_says_what_to_install(mug, monkeypatch, tmp_path):
    from graspidx.plotting import grasp_html, html

    result, mesh = mug
    for name in [m for m in sys.modules if m == "plotly" or m.startswith("plotly.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "plotly", None)  # import plotly now raises ImportError
    assert html.plotly_available() is False
    with pytest.raises(MissingDependencyError, match="pip install plotly") as info:
        grasp_html(result, mesh, tmp_path / "x.html")
    assert isinstance(info.value, ImportError)
    assert not (tmp_path / "x.html").exists()


# --------------------------------------------------------------------------- in Chromium


def test_page_loads_without_console_errors(loaded):
    assert loaded.ready, "plotly never drew the figure:\n" + "\n".join(loaded.messages)
    assert loaded.errors == [], "\n".join(loaded.errors)


def test_webgl_canvas_is_not_blank(loaded):
    inside = canvas_std(loaded)
    print(f"mug page: grey-level std in the WebGL canvas {inside:.2f}")
    assert inside > MIN_STD, f"the WebGL canvas looks blank (std {inside:.2f})"


def test_a_scene_with_only_axes_fails_the_variance_check(tmp_path):
    """The control: plotly's 3-D scene with one invisible point (so only the axes, in WebGL)
    stays below :data:`MIN_STD`; an empty scene draws nothing at all."""
    exe = need_chromium()
    import plotly.graph_objects as go

    from headless_chromium import load_page

    stds = {}
    for name, trace in (("axes", go.Scatter3d(x=[0, 1], y=[0, 1], z=[0, 1], mode="markers",
                                              marker=dict(size=1, opacity=0))),
                        ("empty", go.Scatter3d(x=[], y=[], z=[]))):
        path = tmp_path / f"{name}.html"
        go.Figure(trace).write_html(str(path), include_plotlyjs=True)
        seen = load_page(path, ready=READY, probe=CANVASES, chromium=exe)
        assert seen.ready and seen.errors == [], seen.errors
        stds[name] = canvas_std(seen)
    print(f"control scenes: grey-level std in the WebGL canvas {stds}")
    assert stds["axes"] < MIN_STD and stds["empty"] < 1.0


def test_every_top_grasp_can_be_picked(page, mug):
    from headless_chromium import load_page

    exe = need_chromium()
    result, mesh = mug
    seen = load_page(page, ready=READY, probe=SELECT_ALL, chromium=exe)
    assert seen.errors == [], "\n".join(seen.errors)
    picks = seen.probe["picks"]
    top = result.top(10)
    assert len(picks) == len(top)
    for pick, grasp in zip(picks, top, strict=True):
        (contacts,) = pick["contacts"]
        np.testing.assert_allclose(np.array(contacts, float).T, grasp.positions)
        assert f"candidate {grasp.index}" in pick["title"]
    assert len({p["visible"] for p in picks}) == 1  # the same kinds of trace for each grasp
    seen.probe = seen.probe["canvases"]
    assert canvas_std(seen) > MIN_STD  # the last grasp's picture


def test_console_errors_are_caught(tmp_path):
    """A page whose scripts throw, log an error and load a missing file: each is caught."""
    from headless_chromium import load_page

    exe = need_chromium()
    bad = tmp_path / "broken.html"
    bad.write_text(
        "<!doctype html><html><body><p>broken</p>"
        "<script>console.warn('only a warning'); console.error('logged error');</script>"
        "<script src='missing.js'></script>"
        "<script>null.boom();</script>"
        "<script>Promise.reject(new Error('rejected'));</script>"
        "</body></html>"
    )
    seen = load_page(bad, chromium=exe)
    text = "\n".join(seen.errors)
    assert len(seen.errors) == 4, text
    assert "logged error" in text
    assert "missing.js" in text
    assert "boom" in text
    assert "rejected" in text
    assert "only a warning" not in text  # warnings are not errors
    assert any("only a warning" in m for m in seen.messages)


def test_network_is_off_and_a_fetch_is_an_error(tmp_path):
    from headless_chromium import load_page

    exe = need_chromium()
    remote = tmp_path / "remote.html"
    remote.write_text("<!doctype html><html><body>"
                      "<script src='https://cdn.plot.ly/plotly-2.35.2.min.js'></script>"
                      "</body></html>")
    seen = load_page(remote, chromium=exe)
    assert any("cdn.plot.ly" in e for e in seen.errors), seen.errors


def test_blank_page_fails_the_variance_check(tmp_path):
    from headless_chromium import load_page, pixel_std

    exe = need_chromium()
    blank = tmp_path / "blank.html"
    blank.write_text("<!doctype html><html><body></body></html>")
    seen = load_page(blank, ready=READY, probe=CANVASES, chromium=exe, timeout=2.0)
    assert seen.errors == []
    assert not seen.ready and seen.probe == []
    std = pixel_std(seen.png)
    print(f"blank page: grey-level std {std:.2f}")
    assert std < MIN_STD and math.isclose(std, 0.0, abs_tol=1e-9)
