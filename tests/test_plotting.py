"""Tests of graspidx.plotting: the seed's Figs. 7, 8 and 9 and the --plot report.

The figures are checked through their artists (found by gid), against values that come from
the problem and the plan, not from the plotting code: the contacts and the closed grasp polygon
must sit at the grasp's positions, the regions at the seed's Table 1 segments, the optimum of
Fig. 7 at ``result.best``.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402
from matplotlib.image import imread  # noqa: E402

import graspidx as gi  # noqa: E402
from graspidx import plotting  # noqa: E402
from graspidx.exceptions import InvalidArgumentError  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"

# The seed's Table 1, Fig. 6(a) (the seed's Section 4.1), in finger order.
TABLE1_A = [
    ((-0.03, -0.07), (-0.03, -0.03)),
    ((0.03, -0.07), (0.03, -0.04)),
    ((-0.02, -0.1), (0.02, -0.1)),
]


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def peg():
    problem, task = gi.scenarios.peg_in_hole("a")
    return problem, task


@pytest.fixture(scope="module")
def result_all(peg):
    problem, task = peg
    return gi.plan(problem, task, keep="all", top=10)


@pytest.fixture(scope="module")
def result_best(peg):
    problem, task = peg
    return gi.plan(problem, task, keep="best", top=10)


@pytest.fixture(scope="module")
def problem3d():
    # Three edges on three different faces of the box [-0.05, 0.05]^3 (metres).
    return gi.Problem(
        regions=[
            gi.Segment((-0.05, -0.03, 0.0), (-0.05, 0.03, 0.0)),  # face x = -0.05
            gi.Segment((0.05, -0.03, 0.02), (0.05, 0.03, 0.02)),  # face x = +0.05
            gi.Segment((-0.02, -0.05, -0.03), (0.02, -0.05, 0.03)),  # face y = -0.05
        ],
        samples=3,
    )


def assert_png(path: Path) -> None:
    path = Path(path)
    assert path.is_file(), f"{path} was not written"
    data = path.read_bytes()
    assert len(data) > len(PNG_SIGNATURE)
    assert data[: len(PNG_SIGNATURE)] == PNG_SIGNATURE, f"{path} is not a PNG"
    image = imread(path)  # decodes: a truncated or corrupt file raises here
    assert image.ndim == 3 and image.shape[0] > 50 and image.shape[1] > 50


def lines_by_gid(ax, prefix: str) -> list:
    return [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith(prefix)]


def xy(line) -> np.ndarray:
    x, y = line.get_data()
    return np.column_stack([np.asarray(x, float), np.asarray(y, float)])


# --------------------------------------------------------------------------- plot_grasp


def test_plot_grasp_returns_figure_and_writes_png(peg, result_all, tmp_path):
    problem, _ = peg
    target = tmp_path / "grasp.png"
    fig = plotting.plot_grasp(problem, result_all.best, path=target)
    assert isinstance(fig, Figure)
    assert_png(target)


def test_plot_grasp_accepts_str_path_and_format_from_suffix(peg, result_all, tmp_path):
    problem, _ = peg
    target = tmp_path / "grasp.svg"
    plotting.plot_grasp(problem, result_all.best, path=str(target))
    text = target.read_text()
    assert "<svg" in text
    assert not text.startswith("\x89PNG")


def test_plot_grasp_contacts_and_closed_polygon(peg, result_all):
    problem, _ = peg
    best = result_all.best
    positions = np.asarray(best.positions, float)
    nf = positions.shape[0]
    assert nf == 3

    fig = plotting.plot_grasp(problem, best)
    (ax,) = fig.axes
    contacts = lines_by_gid(ax, "contact-")
    assert len(contacts) == nf
    for i, line in enumerate(sorted(contacts, key=lambda ln: ln.get_gid())):
        assert line.get_gid() == f"contact-{i + 1}"
        assert line.get_marker() not in (None, "", "None", " ")
        np.testing.assert_allclose(xy(line), positions[i : i + 1])

    polygons = lines_by_gid(ax, "grasp-polygon")
    assert len(polygons) == 1
    data = xy(polygons[0])
    assert data.shape == (nf + 1, 2)
    np.testing.assert_allclose(data, np.vstack([positions, positions[:1]]))

    # Contacts labelled 1..nf.
    texts = {t.get_text() for t in ax.texts}
    assert {str(i) for i in range(1, nf + 1)} <= texts


def test_plot_grasp_polygon_of_hand_given_contacts(peg):
    # A grasp given by hand (not from the planner): the polygon must follow finger order.
    problem, _ = peg
    contacts = np.array([[-0.03, -0.034], [0.03, -0.055], [0.0, -0.1]])
    grasp = SimpleNamespace(positions=contacts, index=1149, composite=0.628)
    fig = plotting.plot_grasp(problem, grasp, title="hand-made")
    (ax,) = fig.axes
    (polygon,) = lines_by_gid(ax, "grasp-polygon")
    np.testing.assert_allclose(
        xy(polygon), [[-0.03, -0.034], [0.03, -0.055], [0.0, -0.1], [-0.03, -0.034]]
    )
    assert ax.get_title() == "hand-made"


def test_plot_grasp_regions_samples_origin_and_aspect(peg, result_all):
    problem, _ = peg
    fig = plotting.plot_grasp(problem, result_all.best)
    (ax,) = fig.axes

    regions = sorted(lines_by_gid(ax, "region-"), key=lambda ln: ln.get_gid())
    assert len(regions) == 3
    for line, (start, end) in zip(regions, TABLE1_A, strict=True):
        np.testing.assert_allclose(xy(line), [start, end], atol=1e-12)

    (samples,) = lines_by_gid(ax, "samples")
    expected = np.vstack([np.asarray(s, float) for s in problem.sample_points()])
    assert expected.shape == (33, 2)  # 11 samples on each of 3 segments
    np.testing.assert_allclose(xy(samples), expected)

    (origin,) = lines_by_gid(ax, "origin")
    np.testing.assert_allclose(xy(origin), [[0.0, 0.0]])

    assert ax.get_aspect() == 1.0
    assert "[m]" in ax.get_xlabel() and "[m]" in ax.get_ylabel()


def test_plot_grasp_without_samples(peg, result_all):
    problem, _ = peg
    fig = plotting.plot_grasp(problem, result_all.best, show_samples=False)
    assert lines_by_gid(fig.axes[0], "samples") == []


def test_plot_grasp_into_given_axes(peg, result_all):
    problem, _ = peg
    fig = Figure()
    ax1, ax2 = fig.subplots(1, 2)
    out = plotting.plot_grasp(problem, result_all.best, ax=ax2)
    assert out is fig
    assert len(lines_by_gid(ax2, "contact-")) == 3
    assert lines_by_gid(ax1, "contact-") == []


def test_plot_grasp_rejects_positions_of_wrong_shape(peg):
    problem, _ = peg
    bad = SimpleNamespace(positions=np.zeros((2, 2)), index=0, composite=0.0)
    with pytest.raises(InvalidArgumentError):
        plotting.plot_grasp(problem, bad)


def test_plot_grasp_3d_problem_uses_3d_axes(problem3d, tmp_path):
    assert problem3d.dim == 3
    result = gi.plan(problem3d, gi.Task(weights=(1, 1, 1, 1, 1)), keep="best")
    positions = np.asarray(result.best.positions, float)
    assert positions.shape == (3, 3)

    target = tmp_path / "grasp3d.png"
    fig = plotting.plot_grasp(problem3d, result.best, path=target)
    assert isinstance(fig, Figure)
    (ax,) = fig.axes
    assert ax.name == "3d"
    assert_png(target)

    contacts = sorted(lines_by_gid(ax, "contact-"), key=lambda ln: ln.get_gid())
    assert len(contacts) == 3
    for i, line in enumerate(contacts):
        np.testing.assert_allclose(np.column_stack(line.get_data_3d()), positions[i : i + 1])
    (polygon,) = lines_by_gid(ax, "grasp-polygon")
    np.testing.assert_allclose(
        np.column_stack(polygon.get_data_3d()), np.vstack([positions, positions[:1]])
    )
    regions = lines_by_gid(ax, "region-")
    assert len(regions) == 3
    (samples,) = lines_by_gid(ax, "samples")
    assert np.column_stack(samples.get_data_3d()).shape == (9, 3)


def test_plot_grasp_3d_problem_rejects_2d_axes(problem3d):
    grasp = SimpleNamespace(
        positions=np.array([[-0.05, 0.0, 0.0], [0.05, 0.0, 0.02], [0.0, -0.05, 0.0]]),
        index=0,
        composite=0.5,
    )
    ax = Figure().add_subplot()
    with pytest.raises(InvalidArgumentError):
        plotting.plot_grasp(problem3d, grasp, ax=ax)


# --------------------------------------------------------------------------- plot_composite


def test_plot_composite_marks_the_optimum(result_all, tmp_path):
    target = tmp_path / "composite.png"
    fig = plotting.plot_composite(result_all, path=target)
    assert isinstance(fig, Figure)
    assert_png(target)
    (ax,) = fig.axes

    best = result_all.best
    (optimum,) = lines_by_gid(ax, "optimum")
    np.testing.assert_allclose(xy(optimum), [[best.index, best.composite]])

    composite = np.asarray(result_all.composite, float)
    (curve,) = [ln for ln in ax.get_lines() if ln.get_gid() == "composite"]
    data = xy(curve)
    np.testing.assert_array_equal(data[:, 0], np.arange(composite.size))
    np.testing.assert_allclose(data[:, 1], composite, equal_nan=True)

    # The marker sits on the curve, at its maximum.
    assert composite[best.index] == pytest.approx(best.composite)
    assert np.nanmax(composite) == pytest.approx(best.composite)

    labels = " ".join(t.get_text() for t in ax.texts)
    assert str(best.index) in labels
    assert f"{best.composite:.3f}" in labels


def test_plot_composite_needs_keep_all(result_best):
    with pytest.raises(InvalidArgumentError, match="keep='all'"):
        plotting.plot_composite(result_best)


@pytest.mark.parametrize("composite", [None, np.zeros((0,)), np.zeros((3, 2))])
def test_plot_composite_rejects_missing_or_malformed_composite(composite):
    stand_in = SimpleNamespace(
        composite=composite, best=SimpleNamespace(index=0, composite=0.0)
    )
    with pytest.raises(InvalidArgumentError):
        plotting.plot_composite(stand_in)


# --------------------------------------------------------------------------- plot_radar


def test_plot_radar_one_closed_polygon_per_grasp(result_all, tmp_path):
    grasps = result_all.top(4)
    assert len(grasps) == 4
    labels = [f"g{i}" for i in range(len(grasps))]
    target = tmp_path / "radar.png"
    fig = plotting.plot_radar(grasps, labels=labels, path=target)
    assert isinstance(fig, Figure)
    assert_png(target)
    (ax,) = fig.axes
    assert ax.name == "polar"

    polygons = sorted(lines_by_gid(ax, "radar-"), key=lambda ln: ln.get_gid())
    assert len(polygons) == len(grasps)
    k = len(gi.INDEX_NAMES)
    for line, grasp in zip(polygons, grasps, strict=True):
        theta, r = (np.asarray(a, float) for a in line.get_data())
        assert theta.shape == r.shape == (k + 1,)
        assert r[0] == r[-1] and theta[0] == theta[-1]  # closed
        assert len(np.unique(np.round(theta[:-1], 12))) == k  # one vertex per axis
        normalized = np.asarray(grasp.normalized, float)
        np.testing.assert_allclose(r, np.append(normalized, normalized[0]))

    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == labels
    ticks = [t.get_text() for t in ax.get_xticklabels()]
    assert len(ticks) == k and all(ticks)
    assert "Stability" in ticks[0]


def test_plot_radar_checks_its_arguments(result_all):
    grasps = result_all.top(2)
    with pytest.raises(InvalidArgumentError):
        plotting.plot_radar([])
    with pytest.raises(InvalidArgumentError):
        plotting.plot_radar(grasps, labels=["only one"])
    with pytest.raises(InvalidArgumentError):
        plotting.plot_radar(grasps, ax=Figure().add_subplot())  # not polar


# --------------------------------------------------------------------------- plot_report


def test_plot_report_writes_all_three(result_all, tmp_path):
    out = tmp_path / "new" / "plots"  # does not exist yet
    written = plotting.plot_report(result_all, out)
    assert [Path(p).name for p in written] == ["grasp.png", "composite.png", "radar.png"]
    for p in written:
        assert Path(p).parent == out
        assert_png(p)


def test_plot_report_without_composite_skips_it(result_best, tmp_path):
    written = plotting.plot_report(result_best, tmp_path)
    assert [Path(p).name for p in written] == ["grasp.png", "radar.png"]
    assert not (tmp_path / "composite.png").exists()
    for p in written:
        assert_png(p)


def test_plot_report_with_fewer_than_five_kept(peg, tmp_path):
    problem, task = peg
    result = gi.plan(problem, task, keep="best", top=2)
    written = plotting.plot_report(result, tmp_path)
    assert [Path(p).name for p in written] == ["grasp.png", "radar.png"]
    for p in written:
        assert_png(p)


def test_object_outline_in_the_plane_and_in_space():
    import graspidx as gi
    from graspidx import plotting
    from graspidx.exceptions import InvalidArgumentError

    problem, task = gi.scenarios.box_grasp(4, samples=2)
    best = gi.plan(problem, task).best
    fig = plotting.plot_grasp(problem, best, box=gi.scenarios.BOX_HALF)
    edges = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == "object"]
    assert len(edges) == 12  # a box has 12 edges
    problem, task = gi.scenarios.four_finger_hybrid(3)
    fig = plotting.plot_grasp(problem, gi.plan(problem, task).best, box=(0.04, 0.03))
    edges = [ln for ln in fig.axes[0].get_lines() if ln.get_gid() == "object"]
    assert len(edges) == 4
    xs = sorted({x for ln in edges for x in ln.get_xdata()})
    assert xs == [-0.04, 0.04]
    with pytest.raises(InvalidArgumentError):
        plotting.plot_grasp(problem, gi.plan(problem, task).best, box=(0.04, -0.03))
