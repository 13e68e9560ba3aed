"""pathbench-v3: best-known lines fronts of pathbench-v1's instances, v2's waypoints fronts.

``recipes/pathbench-v3.toml`` holds the danger-sweep settings united with v1's lattice front;
``python -m tools.path_suites pathbench-v3 [INSTANCE ...]`` writes the named instances'
fronts, then the manifest.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from pathbench.registry import get_registry

from pathbench_plugins.problems.path_planning.suite import SUITES_DIR, load_suite  # isort: skip

from .common import (
    BEST_KNOWN_PROVIDERS,
    _Candidates,
    _instance_toml,
    _take_new_front,
    _write_front,
    recipe,
    v1_front_source,
    write_manifest,
)
from .v2 import V2

RECIPE = recipe("pathbench-v3")

V3 = "pathbench-v3"
#: The danger-sweep settings (levels, sides) whose lines fronts the lines reference unites
#: with v1's lattice front (see the recipe).
V3_LINES_SWEEPS = tuple((int(a), int(b)) for a, b in RECIPE["lines"]["sweeps"])


def best_known_lines_front(
    problem, *, sweeps=V3_LINES_SWEEPS, known=(), registry=None, log=None
) -> dict[str, Any]:
    """pathbench-v3's reference front of a lines problem, with each point's provenance.

    The candidates: the front of danger-sweep's run at every setting of
    ``sweeps`` (``fit = "run"``: shortest free paths on the problem's grid
    model, put into the encoding and polished by SLSQP within the free rows,
    see ``algorithms/sweep/lines.py``), then the ``known`` ``(source, X)``
    pairs (pathbench-v3 passes v1's lattice front, exact on its lattice of
    ordinates). Every candidate is evaluated by the problem and kept only if
    feasible and exactly feasible; the front is their non-dominated union
    (:func:`union_front`), so it weakly dominates every known front.
    """
    registry = registry or get_registry()
    candidates = _Candidates(problem)
    for levels, sides in sweeps:
        algorithm = registry.load_algorithm("danger-sweep", levels=levels, sides=sides)
        params = {"levels": levels, "sides": sides}
        X = algorithm.run(problem, seed=0).X
        candidates.add({"algorithm": "danger-sweep", "params": params, "seed": 0, "fit": "run"}, X)
        if log:
            log(f"  danger-sweep {params}: {len(X)} points")
    for source, X in known:
        candidates.add(dict(source), X)
    return candidates.front({})


def write_v3_front(name: str, folder: Path | None = None, *, log=print, **options) -> Path:
    """Compute pathbench-v3's lines front of instance ``name`` (:func:`best_known_lines_front`)
    into ``folder/fronts/<name>.lines.json``, with v1's reference point; its path."""
    instance = {i.name: i for i in load_suite("pathbench-v1").instances}[name]
    front = best_known_lines_front(
        instance.load_problem("lines"),
        log=log,
        known=[v1_front_source(instance, "lines")],
        **options,
    )
    return _write_front(front, instance, "lines", folder or SUITES_DIR / V3, log)


def write_v3_manifest(folder: Path | None = None) -> Path:
    """pathbench-v3's ``suite.toml``: v2's instances and waypoints fronts (their files, by
    relative path), the lines fronts of ``folder/fronts``; refuses a front that moves a
    reference point by the suite's rule."""
    folder = Path(folder) if folder is not None else SUITES_DIR / V3
    v2 = tomllib.loads((SUITES_DIR / V2 / "suite.toml").read_text(encoding="utf-8"))
    up = Path("..") / V2
    reasons: list[str] = []
    lines = [
        f"# {V3}: a frozen suite of path-planning instances. Never edited in place:",
        "# a change of instance, model or reference solver makes the next version.",
        f'name = "{V3}"',
        f"description = \"pathbench-v1's {len(v2['instances'])} instances with best-known "
        'reference fronts in both encodings"',
        "",
        "[rules]",
        'instances = "pathbench-v1\'s scenario files, unchanged"',
        "lines = \"reference front: the non-dominated union of danger-sweep's lines front at "
        "(levels, sides) in " + ", ".join(f"({a}, {b})" for a, b in V3_LINES_SWEEPS) + " and "
        "pathbench-v1's lattice front (levels = 201, rows = true); every point feasible and "
        'exactly feasible"',
        "waypoints = \"pathbench-v2's, unchanged (" + v2["rules"]["waypoints"] + ')"',
        f'hv_ref = "{v2["rules"]["hv_ref"]}"',
        f'map_danger = "{v2["rules"]["map_danger"]}"',
        "",
        *BEST_KNOWN_PROVIDERS,
    ]
    for entry in v2["instances"]:
        entry = dict(entry)
        # v2's scenario paths lead into pathbench-v1 from a sibling folder: the same from here.
        if "front" in entry["waypoints"]:
            front_file = (up / entry["waypoints"]["front"]).as_posix()
            entry["waypoints"] = {**entry["waypoints"], "front": front_file}
        if not _take_new_front(entry, "lines", folder, "v3", reasons):
            continue
        lines += _instance_toml(entry)
    return write_manifest(folder, lines, reasons)


def build(only: list[str] | None = None, folder: Path | None = None) -> Path:
    """The recipe's build: the lines fronts of the instances ``only``, then the manifest."""
    for name in only or ():
        write_v3_front(name, folder)
    return write_v3_manifest(folder)
