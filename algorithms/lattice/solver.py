"""The lattice solver: the exact Pareto front of a path problem on a lattice of ordinates."""

from __future__ import annotations

import numpy as np

from pathbench import Algorithm, Generation, RunResult
from pathbench.dominance import non_dominated
from pathbench.params import AnyOf, Boolean, Integer, Options

from .sweep import Stopped, pareto_sweep
from .tables import covers_every_row, lattice_values, path_model, segment_tables

__all__ = ["LatticeSolver"]

# Objectives recomputed by the problem must match the sweep's to this (relative to the scale).
AGREEMENT = 1e-9


class LatticeSolver(Algorithm):
    """Exact Pareto front of (length, danger) under cr = 0 with ordinates on a lattice.

    Each ordinate takes one of ``levels`` evenly spaced values from ``y_low``
    to ``y_up`` inclusive; with ``rows=True``, also the midpoint of every
    grid row that holds none of them; with ``levels="rows"``, the row
    midpoints alone (one ordinate per row). The solver returns every
    Pareto-optimal lattice path (one per front point) by an exact sweep of
    layered shortest paths (see ``sweep.py``), a reference front for the
    other algorithms.

    A certificate of infeasibility: the constraint cr depends only on the
    grid row of each ordinate, so when every row holds a lattice ordinate
    (``info["complete"]``, always so with ``levels="rows"`` or ``rows=True``)
    the lattice has a feasible path iff the problem has one, and an empty
    front proves that no path of the problem is feasible. An empty front of
    an incomplete lattice proves nothing: a feasible path may pass through
    rows the lattice misses.

    It is deterministic and ignores the seed. The search reads the problem's
    per-segment model and makes no evaluation; the front found is then
    re-evaluated once through ``problem.evaluate`` (``len(front)``
    evaluations) and checked against the search's own numbers. Under an
    evaluation budget smaller than the front, that re-evaluation is skipped
    and the front is returned with the search's objectives
    (``info["verified"]`` is then False); a generation budget is ignored.
    A run records one generation.

    Under a seconds budget it refines: the lattices of 3, 5, 9, 17, ...
    (``2 m - 1`` after ``m``) levels below ``levels``, then ``levels``, each
    solved exactly (one generation each) while CPU seconds are left, and
    returns the non-dominated union of the fronts it solved, exact for the
    finest lattice reached (``info["levels"]``) unless that lattice's sweep was
    cut short (``info["stopped"]``, below). The clock is read
    column by column inside a lattice too (its tables, its sorting, each
    programme of its sweep), so a run stops within one column's work of its
    seconds: a lattice stopped while built adds nothing, one stopped inside
    its sweep adds the front points found before (its most dangerous ones),
    and the run ends there. With ``levels = "rows"``
    there is one lattice, solved whatever the budget.
    """

    name = "lattice"
    deterministic = True
    cost_unit = "front re-evaluations"
    conformance_xfail = {
        "generation_budget": "an exact solver runs to completion; it has no generations to count",
    }

    parameter_constraints = {
        # values per ordinate, or "rows": one per grid row
        "levels": AnyOf(Integer(ge=2), Options(["rows"])),
        "rows": Boolean(),
    }

    def __init__(self, *, levels: int | str = 201, rows: bool = False):
        self.levels = levels if levels == "rows" else int(levels)
        self.rows = rows

    def _run(self, problem, *, rng, seed, budget, callback):
        model = path_model(problem)
        history: list[Generation] = []
        Xs, Fs = [np.empty((0, problem.n_var))], [np.empty((0, 2))]
        info: dict = {}
        stop = None
        if budget.seconds is not None and self.levels != "rows":
            stop = lambda: bool(budget.exhausted(problem))  # noqa: E731
        for index, levels in enumerate(self._refinements(budget)):
            if index and budget.exhausted(problem):
                break
            try:
                X, F, lattice_info = self._solve(problem, model, levels, budget, stop)
            except Stopped:  # stopped while the lattice was built: it adds nothing
                break
            info = lattice_info
            Xs.append(X)
            Fs.append(F)
            X, F = _union(np.concatenate(Xs), np.concatenate(Fs))
            Xs, Fs = [X], [F]
            generation = Generation(
                index, getattr(problem, "count", 0), F.copy(), info, problem.cpu_time()
            )
            history.append(generation)
            if callback is not None:
                callback(generation)
        X, F = Xs[0], Fs[0]
        info = {**info, "front_size": len(F), "lattices": len(history)}
        return RunResult(X=X, F=F, history=history, n_generations=len(history), info=info)

    def _refinements(self, budget) -> list:
        """The lattices a run solves in turn: ``levels`` alone, unless the budget is in
        seconds (see the class docstring)."""
        if budget.seconds is None or self.levels == "rows":
            return [self.levels]
        out, levels = [], 3
        while levels < int(self.levels):
            out.append(levels)
            levels = 2 * levels - 1
        return [*out, self.levels]

    def _solve(self, problem, model, levels, budget, stop=None):
        """The exact front of the lattice of ``levels`` ordinates: ``(X, F, info)``; with
        ``stop``, its first points only when the sweep was stopped (:class:`Stopped` when
        stopped before)."""
        values = lattice_values(model, levels, rows=self.rows)
        tables = segment_tables(model, values, stop)
        scale = max(1.0, float(model.length))
        front = pareto_sweep(tables, tol=1e-12 * scale, stop=stop)
        X = tables.values[front.indices]
        F = np.column_stack([front.length, front.danger])
        affordable = budget.evaluations is None or budget.evaluations >= len(X)
        if len(X) and affordable:
            ev = problem.evaluate(X)
            if not np.all(ev.feasible):
                bad = int(np.flatnonzero(~ev.feasible)[0])
                raise RuntimeError(f"lattice: front path {bad} is infeasible when evaluated")
            gap = np.abs(ev.F - F).max()
            if gap > AGREEMENT * scale:
                raise RuntimeError(
                    f"lattice: evaluated objectives differ from the sweep's by {gap}"
                )
            F = ev.F
        info = {
            "levels": len(values),
            "complete": covers_every_row(model, values),
            "sweeps": front.sweeps,
            "front_size": len(F),
            "verified": bool(affordable),
        }
        if front.stopped:
            info["stopped"] = True
        return X, F, info


def _union(X: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The non-dominated points of ``(X, F)``, each objective vector once, by length."""
    if len(F) == 0:
        return X, F
    keep = np.flatnonzero(non_dominated(F))
    _, first = np.unique(F[keep], axis=0, return_index=True)
    keep = keep[np.sort(first)]
    keep = keep[np.argsort(F[keep, 0], kind="stable")]
    return X[keep], F[keep]
