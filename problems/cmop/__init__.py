"""Constrained bi-objective test problems: BNH, SRN, TNK, OSY and CTP1-CTP8.

Registers each problem by its lower-case name (``bnh``, ``ctp7``), the frozen
suite ``cmop-v1`` with its stored reference fronts, and a reader of problem
files (a TOML file with a ``[cmop]`` table naming the problem). The problems
have no world: algorithms that plan in one refuse them.
"""

from __future__ import annotations

from .problems import CMOP, PROBLEMS
from .suite import available_suites, load_suite, read_problem_file

__all__ = ["CMOP", "PROBLEMS", "load_suite", "read_problem_file", "register"]


def register(registry) -> None:
    """Offer every problem of the family, its suites and its problem-file reader."""
    for name, cls in PROBLEMS.items():
        registry.add_problem(name, cls)
    for suite in available_suites():
        registry.add_suite(suite, lambda suite=suite: load_suite(suite))
    registry.add_scenario_reader(read_problem_file)
