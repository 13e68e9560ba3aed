"""danger-sweep on rasters: the compiled line of sight and the search's shortcuts change nothing.

The raster line-of-sight test has two implementations, numpy's (the one
danger-sweep always had) and a compiled one (numba, when installed and
``PATHBENCH_KERNELS`` is not ``numpy``) doing the same arithmetic segment by
segment; the corner edges a disc may block are found by rows of corners
instead of by the distance of every edge. The answers, the paths of every cap
and the fronts must be the same, bit for bit.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from test_sweep import REGISTRY, ROOT, sweep

from pathbench.indicators import hypervolume

# Slow: danger-sweep on raster maps at the reference settings (skipped by `pytest -m "not slow"`).
pytestmark = pytest.mark.slow

grid = importlib.import_module(sweep.__name__ + ".grid")
compiled = grid.compiled_walk
needs_numba = pytest.mark.skipif(
    compiled() is None, reason="numba is not installed (or PATHBENCH_KERNELS=numpy)"
)


def _kernels(monkeypatch, which: str) -> None:
    """The line of sight of numpy (``"numpy"``) or the compiled one (``"compiled"``)."""
    monkeypatch.setattr(grid, "compiled_walk", (lambda: None) if which == "numpy" else compiled)


def _free_both_ways(planner, a, b, centres, radii, monkeypatch):
    _kernels(monkeypatch, "numpy")
    slow = planner.segments_free(a, b, centres, radii)
    _kernels(monkeypatch, "compiled")
    fast = planner.segments_free(a, b, centres, radii)
    return slow, fast


@st.composite
def rasters_with_segments(draw):
    """A raster of up to 9 x 9 cells (any fill), its origin and resolution, and 300 segments
    whose ends lie on corners, on half cells or anywhere in and a little around the raster, with
    up to two discs."""
    rows, cols = draw(st.integers(1, 9)), draw(st.integers(1, 9))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occupied = rng.random((rows, cols)) < rng.random()
    origin = (draw(st.sampled_from([0.0, -1.25, 3.5])), draw(st.sampled_from([0.0, 0.75, -2.0])))
    res = draw(st.sampled_from([1.0, 0.1, 0.37]))
    n = 300
    size = max(rows, cols)
    kind = rng.integers(0, 3, (2, n, 2))
    ends = []
    for k in kind:
        corner = rng.integers(-1, size + 2, (n, 2)).astype(float)
        half = rng.integers(-2, 2 * size + 3, (n, 2)) / 2.0
        anywhere = rng.uniform(-0.5, size + 0.5, (n, 2))
        g = np.where(k == 0, corner, np.where(k == 1, half, anywhere))
        ends.append(np.asarray(origin) + res * g)
    discs = draw(st.integers(0, 2))
    centres = np.asarray(origin) + res * rng.uniform(0, size, (discs, 2))
    radii = res * rng.uniform(0.2, 2.0, discs)
    return sweep.RasterPlanner(occupied, origin, res, sides=8), ends[0], ends[1], centres, radii


@needs_numba
@settings(max_examples=60, deadline=None)
@given(rasters_with_segments())
def test_compiled_line_of_sight_gives_the_numpy_answer(case):
    planner, a, b, centres, radii = case
    with pytest.MonkeyPatch.context() as monkeypatch:
        slow, fast = _free_both_ways(planner, a, b, centres, radii, monkeypatch)
    np.testing.assert_array_equal(fast, slow)
    # And the same with the discs' test alone left out: the raster's part is compared too.
    with pytest.MonkeyPatch.context() as monkeypatch:
        slow, fast = _free_both_ways(planner, a, b, (), (), monkeypatch)
    np.testing.assert_array_equal(fast, slow)
    assert slow.any() or not (a == b).all()  # the cases hold free segments, not only blocked ones


@settings(max_examples=40, deadline=None)
@given(
    st.integers(3, 14),
    st.integers(3, 14),
    st.lists(st.tuples(st.floats(-2, 16), st.floats(-2, 16), st.floats(0.05, 5)), max_size=4),
    st.sampled_from([1.0, 0.25]),
)
def test_edges_near_discs_hold_every_edge_the_distance_rule_examined(rows, cols, discs, res):
    """The edges ``_edges_near`` hands to the exact distance test include every edge with an
    end within ``radius + one cell`` of a centre (the set the search examined before), so the
    same edges are dropped."""
    rng = np.random.default_rng(rows * 100 + cols)
    planner = sweep.RasterPlanner(rng.random((rows, cols)) < 0.3, (0.5, -1.0), res)
    src, dst, _, _, xy = planner._base_graph()
    centres = np.array([[0.5 + res * x, -1.0 + res * y] for x, y, _ in discs]).reshape(-1, 2)
    radii = np.array([res * r for _, _, r in discs])
    near = planner._edges_near(centres, radii)
    assert np.all(np.diff(near) > 0)
    close = np.zeros(len(src), dtype=bool)
    for c, r in zip(centres, radii, strict=True):
        lim = (r + res) ** 2
        close |= ((xy[src] - c) ** 2).sum(axis=1) < lim
        close |= ((xy[dst] - c) ** 2).sum(axis=1) < lim
    assert set(np.flatnonzero(close)) <= set(near.tolist())
    if len(centres):
        dist = grid.segment_disc_distance(xy[src], xy[dst], centres)
        blocked = np.flatnonzero(~np.all(dist >= radii[None, :], axis=1))
        assert set(blocked.tolist()) <= set(near.tolist())


def _crop_world(rows: slice, cols: slice):
    """Boston_0_256 cut to ``rows`` x ``cols`` cells, with S the problem's own (in the crop), T
    the free cell centre farthest from S among those joined to its cell by free cells, and the
    sources inside the crop plus one of its own between S and T."""
    problem = REGISTRY.load_problem(str(ROOT / "studies" / "maps" / "Boston_0_256.toml"))
    world = sweep.plain_world(problem.world)
    r = world.raster
    occ = r.occupied[rows, cols]
    origin = (r.origin[0] + r.resolution * cols.start, r.origin[1] + r.resolution * rows.start)
    start = np.asarray(world.start, float)
    labels, _ = ndimage.label(~occ)
    s_cell = np.floor(start - origin).astype(int)[::-1]
    assert not occ[tuple(s_cell)]
    free = np.argwhere(labels == labels[tuple(s_cell)])
    centres = np.asarray(origin) + free[:, ::-1] + 0.5
    far = np.hypot(*(centres - start).T)
    target = centres[np.argmax(far)]
    h, w = occ.shape
    inside = (
        (world.positions[:, 0] > origin[0])
        & (world.positions[:, 0] < origin[0] + w)
        & (world.positions[:, 1] > origin[1])
        & (world.positions[:, 1] < origin[1] + h)
    )
    # A source of the crop's own, on a free cell about halfway from S to T.
    own = centres[np.argmin(np.abs(far - 0.5 * far.max()))][None]
    positions = np.vstack([world.positions[inside], own])
    k = len(positions)
    return sweep.PlainWorld(
        start=start,
        target=target,
        bounds=(origin[0], origin[1], origin[0] + w, origin[1] + h),
        polygons=(),
        raster=sweep.RasterData(occ, origin, 1.0),
        positions=positions,
        d_min=np.full(k, 1.0),
        d_max=np.full(k, 3.0),
        beta=3.0,
    )


@needs_numba
def test_crop_of_boston_plans_the_same_path_at_every_cap(monkeypatch):
    """Every cap's planned path (not only the front's) is the same with either line of sight."""
    world = _crop_world(slice(150, 214), slice(0, 64))
    planned = {}
    for kernels in ("numpy", "compiled"):
        _kernels(monkeypatch, kernels)
        cache: dict = {}
        front = sweep.free_path_front(world, levels=16, sides=32, planned=cache)
        planned[kernels] = (cache, front)
    (slow, slow_front), (fast, fast_front) = planned["numpy"], planned["compiled"]
    assert slow.keys() == fast.keys() and len(slow) > 3
    assert sum(p is not None for p in slow.values()) > 3
    for key, path in slow.items():
        if path is None:
            assert fast[key] is None
        else:
            np.testing.assert_array_equal(fast[key], path)
    np.testing.assert_array_equal(fast_front.F, slow_front.F)


@needs_numba
def test_room_front_at_the_reference_settings_is_bit_identical(monkeypatch):
    """room-32-32-4 in the waypoints encoding at levels 64, sides 64: the same decision vectors
    and objectives, so the same hypervolume at the study's reference point."""
    problem_file = str(ROOT / "studies" / "maps" / "room-32-32-4.toml")
    runs = {}
    for kernels in ("numpy", "compiled"):
        _kernels(monkeypatch, kernels)
        problem = REGISTRY.load_problem(problem_file)
        algorithm = REGISTRY.load_algorithm("danger-sweep", levels=64, sides=64)
        runs[kernels] = algorithm.run(problem, seed=0)
    slow, fast = runs["numpy"], runs["compiled"]
    assert len(slow.F) >= 1
    np.testing.assert_array_equal(fast.X, slow.X)
    np.testing.assert_array_equal(fast.F, slow.F)
    ref = (61.774, 2.0)  # studies/maps.toml's hv_ref of room-32-32-4
    assert hypervolume(fast.F, ref) == hypervolume(slow.F, ref) > 0


def test_kept_verdicts_of_long_segments_give_the_same_answers(monkeypatch):
    """numpy's line of sight keeps the raster verdicts of long segments across calls: asked
    again (among other segments, with other discs), it answers as a planner that kept none."""
    _kernels(monkeypatch, "numpy")
    world = _crop_world(slice(150, 214), slice(0, 64))
    r = world.raster
    rng = np.random.default_rng(7)
    a = np.asarray(r.origin) + rng.integers(0, 65, (4000, 2)).astype(float)
    b = np.asarray(r.origin) + rng.integers(0, 65, (4000, 2)).astype(float)
    kept = sweep.RasterPlanner(r.occupied, r.origin, r.resolution)
    first = kept.segments_free(a, b)
    assert first.any() and not first.all()
    assert len(kept._verdicts) > 100
    pick = rng.permutation(len(a))[:2500]
    centres, radii = world.positions[:2], np.array([2.0, 1.5])
    again = kept.segments_free(a[pick], b[pick], centres, radii)
    fresh = sweep.RasterPlanner(r.occupied, r.origin, r.resolution)
    np.testing.assert_array_equal(again, fresh.segments_free(a[pick], b[pick], centres, radii))
    np.testing.assert_array_equal(kept.segments_free(a, b), first)


def test_the_sweep_loads_its_line_of_sight_before_a_raster_runs_clocks(monkeypatch):
    """danger-sweep's warm_up (called by Algorithm.run before the clocks) loads the compiled
    line of sight on a raster world, where the first call would compile it inside the run,
    and leaves it alone on a polygon world."""
    calls = []
    monkeypatch.setattr(grid, "compiled_walk", lambda: calls.append(1))
    algorithm = REGISTRY.load_algorithm("danger-sweep")
    algorithm.warm_up(REGISTRY.load_problem(str(ROOT / "studies" / "maps" / "room-32-32-4.toml")))
    assert calls == [1]
    algorithm.warm_up(REGISTRY.load_problem("paper-exp1", encoding="waypoints"))
    assert calls == [1]
