"""Study files: TOML in, a validated :class:`StudySpec` out.

A study file names the problems (each under a label, with overrides), the
algorithms (each under a label, with parameters and an optional budget), the
number of runs, the base seed, the budget and the indicators::

    name = "paper"
    runs = 30
    seed = 2011
    budget = { generations = 300 }   # optional; per algorithm below wins; or
                                     # { evaluations = N } or { seconds = S } (CPU)
    timeout = 600                    # optional, seconds per run from its start

    [problems.paper-exp1]            # a bare label is its own registry name
    [problems.exp1-fine]
    name = "paper-exp1"              # the registry name when the label differs
    lines = 19                       # every other key is an override

    [algorithms.nsga2]
    budget = { evaluations = 15000 }
    timeout = 60                     # optional; this algorithm's own, wins too
    pop_size = 50                    # every key but name, budget and timeout is a parameter

    [indicators.hv]
    ref = [200.0, 2.0]

    reference_front = "lattice"      # optional: "lattice" or "union", or a table
                                     # { provider = "lattice", levels = 201 }

``reference_front`` names where the reference front of each problem comes
from (see :mod:`pathbench.study.references`): the exact front of the
problem's lattice (the ``lattice`` algorithm, ``levels`` ordinates per line)
or the non-dominated union of every successful run's final front. It does
not change what a run holds, so it is outside the configuration hash: a
changed reference is recomputed without running anything again.

Parameter grids: a problem override or an algorithm parameter written as
``{ grid = [...] }`` is a grid; the entry then stands for the Cartesian
product of its grids, one entry per combination, labelled
``<label>[k=v,k2=v2]`` with the varied keys in file order
(``mpso[vmax=0.05]``, ``exp1[lines=19,rows=200]``)::

    [algorithms.mpso]
    vmax = { grid = [0.02, 0.05, 0.1] }   # mpso[vmax=0.02], mpso[vmax=0.05], ...

Every other value, an array included, is one value: ``y_bounds = [-50, 50]``
is one pair of bounds and ``y_bounds = { grid = [[-50, 50], [-60, 60]] }`` a
grid of two. An array for a parameter whose default is a single value
(``vmax = [0.02, 0.05]``, the earlier spelling of a grid) is refused with the
grid spelling to write; where a plugin's signature gives no default, its own
check refuses the array and the reason adds the grid spelling. A reason
about one combination names its expanded label. Each
expanded entry keeps its ``group`` (the label before expansion) and its
``grid`` (the varied values); seeds follow the expanded labels. See
:mod:`pathbench.study.spec.grids`. An entry holds at most ``MAX_GRID``
(10,000) combinations. A problem is validated by building it: while the
study's problem builds stay within ``MAX_PROBLEM_BUILDS`` (200) every
combination is built; beyond, each distinct value of a grid is built once (in
its entry's first combination) and the other combinations only by their
runs, and a study whose distinct problem values alone are more than 200 is
refused before anything is built. The same value twice in a grid is refused.

An algorithm entry with ``init = "seeded"`` (a warm start, see
:mod:`pathbench.warmstart`) always shows it in its label, grid or not:
``[algorithms.fast]`` with ``init = "seeded"`` is ``fast[init=seeded]``.

Scenario files: a problem entry may name a file instead of a registered
problem, relative to the study file, with overrides (and grids) as for a
registered scenario::

    [problems.world]
    file = "maps/world.toml"
    lines = 11

The configuration hash covers the file's content (its SHA-256 digest), not
its absolute path: an edited scenario is a changed study, refused on resume
with the diff, and every worker rebuilds the problem only from that content
(the entry's name is the file's absolute path with ``@sha256:<digest>``, see
:meth:`pathbench.registry.Registry.scenario_file_entry`).

``problems`` and ``algorithms`` may also be arrays of names. The top-level
settings may instead sit in a ``[study]`` table. Every problem found is
reported at once in one :class:`~pathbench.errors.ValidationError`, each
reason naming the file and the field.

The sections live in their own modules: :mod:`~.settings` (top-level keys,
budget, baseline, limits), :mod:`~.problems` (tables, scenario files,
suites), :mod:`~.algorithms`, :mod:`~.grids`, :mod:`~.indicators`,
:mod:`~.reference_front`, :mod:`~.claims`, :mod:`~.model` (the entries, the
normalised form and the configuration hash), :mod:`~.diff` and
:mod:`~.reading` (files and workspaces); :func:`parse_study` in
:mod:`~.parse` calls them in turn.
"""

from __future__ import annotations

from ._base import INT64, MAX_GRID, MAX_JOBS, MAX_PROBLEM_BUILDS, MAX_RUNS
from .diff import spec_diff
from .grids import format_value, grid_label
from .indicators import INDICATORS
from .model import UNHASHED, AlgorithmEntry, ProblemEntry, StudySpec
from .parse import parse_study
from .reading import default_registry, is_study_file, load_study, resolve_workspace
from .reference_front import REFERENCE_PROVIDERS
from .settings import BUDGET_KEYS, SETTINGS_KEYS, TOP_LEVEL_KEYS

__all__ = [
    "ProblemEntry",
    "AlgorithmEntry",
    "StudySpec",
    "load_study",
    "parse_study",
    "is_study_file",
    "spec_diff",
    "default_registry",
    "resolve_workspace",
    "format_value",
    "grid_label",
    "MAX_RUNS",
    "MAX_GRID",
    "MAX_JOBS",
    "MAX_PROBLEM_BUILDS",
    "INT64",
    "UNHASHED",
    "INDICATORS",
    "REFERENCE_PROVIDERS",
    "TOP_LEVEL_KEYS",
    "SETTINGS_KEYS",
    "BUDGET_KEYS",
]
