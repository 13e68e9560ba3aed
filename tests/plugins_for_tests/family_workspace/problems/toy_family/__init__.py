"""Binh and Korn's constrained bi-objective problem (BNH), as a family with a frozen suite.

A ``.bnh`` file is a TOML table ``scale = s``: BNH with both objectives times s.
"""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np

from pathbench import Budget, Evaluation, Problem
from pathbench.study.providers import ReferenceProvider

HERE = Path(__file__).resolve().parent


class BNH(Problem):
    """Binh and Korn (1997): two quadratics over [0, 5] x [0, 3] with two constraints."""

    n_var, n_constr = 2, 2
    xl, xu = np.zeros(2), np.array([5.0, 3.0])

    def __init__(self, scale: float = 1.0):
        self.scale = float(scale)
        self.name = f"bnh-{scale:g}"

    def _evaluate(self, X):
        x1, x2 = X[:, 0], X[:, 1]
        F = self.scale * np.column_stack([4 * x1**2 + 4 * x2**2, (x1 - 5) ** 2 + (x2 - 5) ** 2])
        G = np.column_stack([(x1 - 5) ** 2 + x2**2 - 25, 7.7 - (x1 - 8) ** 2 - (x2 + 3) ** 2])
        return Evaluation(F, G)


def read_bnh(path: Path, **overrides):
    if path.suffix != ".bnh":
        raise AssertionError(f"asked about {path.name}, not of the suffix it declared")
    return BNH(**(tomllib.loads(path.read_text()) | overrides))


class Suite:
    description = "BNH at two scales"

    def members(self, classes=None, encodings=None, *, where=""):
        return [
            {
                "label": f"bnh-{s}",
                "id": f"toy-v1/bnh-{s}",
                "class": "quadratic",
                "note": f"BNH, objectives times {s}",
                "scenario": HERE / "suite" / f"bnh-{s}.bnh",
                "overrides": {},
                "hv_ref": [140.0 * s, 50.0 * s],
                "front": HERE / "suite" / f"bnh-{s}.json",
            }
            for s in (1, 2)
            if not classes or "quadratic" in classes
        ]

    def excluded(self):
        return []


def corner_front(registry, entry, config):
    """The two ends of BNH's front, (0, 0) and (5, 3)."""
    problem = registry.load_problem(entry.name, **entry.overrides)
    X = np.array([[0.0, 0.0], [5.0, 3.0]])
    return X, problem.evaluate(X).F


def local_again(**options):
    from pathbench.study.executors import EXECUTORS

    return EXECUTORS["local"](**options)


def register(registry):
    registry.add_problem("toy-bnh", BNH)
    registry.add_suite("toy-v1", Suite)
    registry.add_scenario_reader(read_bnh, suffixes=(".bnh",))
    registry.add_reference_provider(ReferenceProvider("corners", {}, corner_front))
    registry.add_default_budget(BNH, lambda problem: Budget(evaluations=400))
    registry.add_figure_kind("bnh-constraints", "the constraint boundaries of BNH")
    registry.add_executor("local-again", local_again)


def write_suite():
    """The suite's files (run once; the fronts are BNH's two ends)."""
    for s in (1, 2):
        (HERE / "suite" / f"bnh-{s}.bnh").write_text(f"scale = {s}.0\n")
        X = [[0.0, 0.0], [5.0, 3.0]]
        F = BNH(s).evaluate(np.array(X)).F.tolist()
        (HERE / "suite" / f"bnh-{s}.json").write_text(json.dumps({"F": F, "X": X}) + "\n")


if __name__ == "__main__":
    write_suite()
