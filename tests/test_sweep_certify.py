"""The certificate: lower lengths from inscribed polygons, and hv_upper above every front.

A one-disc scene has a closed-form shortest length (tangent, arc, tangent):
the inscribed polygons' path must lie below it and the circumscribed ones'
above, ever closer as the sides grow. On small suite instances, hv_upper
must lie above the hypervolume of danger-sweep's front, of the stored
reference fronts and of short runs of other algorithms.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_sweep import REGISTRY, path_length, sweep

from pathbench import Budget
from pathbench.indicators import hypervolume


def tangent_arc_tangent(r: float, d: float = 3.0) -> float:
    """Shortest length from (-d, 0) to (d, 0) around the disc of radius r at the origin."""
    return 2 * np.sqrt(d * d - r * r) + 2 * r * (np.pi / 2 - np.arccos(r / d))


def test_inscribed_and_circumscribed_paths_bracket_the_exact_length_ever_closer():
    graph = sweep.VisibilityGraph([-3.0, 0.0], [3.0, 0.0], (-5.0, -5.0, 5.0, 5.0), [])
    exact = tangent_arc_tangent(1.0)
    widths = []
    for sides in (8, 16, 32, 64, 128, 256):
        inner = graph.shortest_path(sweep.inscribed_polygons([[0.0, 0.0]], [1.0], sides))
        outer = graph.shortest_path(sweep.circumscribed_polygons([[0.0, 0.0]], [1.0], sides))
        lower, upper = path_length(inner), path_length(outer)
        assert lower <= exact <= upper
        widths.append(upper - lower)
    assert all(b < a for a, b in zip(widths, widths[1:], strict=False))
    assert widths[-1] < 1e-3 * exact


def test_hv_upper_bound_integrates_the_monotone_staircase():
    caps = [0.0, 0.25, 0.5, 1.0]
    # The lower length at 0.25 (8) is below the one at 0.5 (9): the monotone rule raises it.
    lower = [np.inf, 8.0, 9.0, 5.0]
    ref = (10.0, 2.0)
    expected = 0.25 * (10 - 9) + 0.25 * (10 - 9) + 0.5 * (10 - 5) + 1.0 * (10 - 5)
    assert sweep.hv_upper_bound(caps, lower, ref) == pytest.approx(expected, rel=1e-12)
    with pytest.raises(ValueError):
        sweep.hv_upper_bound([0.1, 1.0], [1.0, 1.0], ref)


def test_hv_upper_bound_is_the_hypervolume_of_the_best_front_the_lengths_allow():
    """Paths of the lower length of each strip's upper cap, with the danger of its lower cap
    (the best the lower lengths allow), dominate exactly the staircase."""
    caps = np.array([0.0, 0.2, 0.6, 1.0])
    lower = np.array([9.0, 7.0, 6.0, 4.0])
    ref = (10.0, 2.0)
    front = np.column_stack([lower[1:], caps[:-1]])
    assert hypervolume(front, ref) == pytest.approx(
        sweep.hv_upper_bound(caps, lower, ref), rel=1e-12
    )


def _instance(name):
    from pathbench_plugins.problems.path_planning.suite import load_suite

    (instance,) = [i for i in load_suite("pathbench-v3").instances if i.name == name]
    return instance


CASES = ["paper-exp1.waypoints", "paper-exp1.lines", "traps-2.lines", "maps-3.waypoints"]


@pytest.mark.parametrize("label", CASES)
def test_hv_upper_lies_above_the_sweep_the_reference_and_other_algorithms(label):
    name, encoding = label.split(".")
    instance = _instance(name)
    problem = instance.load_problem(encoding)
    hv_upper, provenance = sweep.certify(problem, instance.hv_ref, levels=8, sides=32, refine=8)
    assert provenance["levels"] == 8 and len(provenance["caps"]) == len(provenance["lower"])
    fronts = [instance.reference(encoding)["F"]]
    fronts.append(
        REGISTRY.load_algorithm("danger-sweep", levels=8, sides=16).run(problem, seed=0).F
    )
    for algorithm in ("mpso", "nsga2"):
        run = REGISTRY.load_algorithm(algorithm).run(problem, seed=1, budget=Budget(generations=5))
        fronts.append(run.F)
    for F in fronts:
        assert hypervolume(np.asarray(F).reshape(-1, 2), instance.hv_ref) <= hv_upper


def test_more_caps_never_raise_the_bound():
    instance = _instance("paper-exp1")
    problem = instance.load_problem("waypoints")
    coarse, _ = sweep.certify(problem, instance.hv_ref, levels=4, sides=32, refine=0)
    refined, prov = sweep.certify(problem, instance.hv_ref, levels=4, sides=32, refine=12)
    assert refined <= coarse
    assert len(prov["caps"]) > len(sweep.danger_levels(3.0, 4))
