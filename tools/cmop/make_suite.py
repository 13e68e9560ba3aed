"""Write the frozen suite cmop-v1: its problem files, reference fronts and suite.toml.

Run once when the suite was made (``python tools/cmop/make_suite.py [folder]``);
never imported at run time. Each front is computed from the problem's
definition (see ``FRONTS``), evaluated through the problem's own
``evaluate``, kept only where feasible there, and reduced to its
non-dominated points. The hypervolume reference point follows one rule
(:func:`reference_point`).
"""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pathbench_plugins.problems.cmop.problems import CMOP, CTP1, PROBLEMS, ctp_constraint

from pathbench.dominance import non_dominated
from pathbench.indicators import hypervolume

SUITE = "cmop-v1"
ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "problems" / "cmop" / "suites" / SUITE
#: At most this many points per stored front (evenly spaced along f1 when there are more).
MAX_POINTS = 1000
HV_RULE = (
    "each coordinate: the reference front's largest value plus a tenth of its range "
    "(largest minus smallest)"
)


def reference_point(F: np.ndarray) -> tuple[float, float]:
    """The hypervolume reference point of a front: ``nadir + (nadir - ideal) / 10``."""
    high, low = F.max(axis=0), F.min(axis=0)
    ref = high + (high - low) / 10
    return float(ref[0]), float(ref[1])


# -- the fronts, as decision vectors ---------------------------------------------------


def bnh_front() -> np.ndarray:
    """x1 = x2 in [0, 3], then x1 in [3, 5] with x2 = 3."""
    t = np.linspace(0.0, 3.0, 301)
    s = np.linspace(3.0, 5.0, 201)[1:]
    return np.vstack([np.column_stack([t, t]), np.column_stack([s, np.full_like(s, 3.0)])])


def srn_front() -> np.ndarray:
    """Three pieces, from the smallest f1 on: the second constraint's boundary x2 = (x1 + 10)
    / 3 for x1 from 1.1 (the point of it nearest the unconstrained optimum of f1, (2, 1)) down
    to -2.5; the line x1 = -2.5 (where the gradients of f1 and f2 are opposite) up to the
    first constraint's circle x1^2 + x2^2 = 225; the circle itself while f2 still falls, down
    to the x1 where 9 + 2 x1 (s - 1) / s = 0 with s = sqrt(225 - x1^2). Each point is moved
    1e-12 into the feasible side of its boundary."""
    a = np.linspace(1.1, -2.5, 400)
    low = np.column_stack([a, (a + 10) / 3 + 1e-12])
    top = math.sqrt(225 - 6.25) * (1 - 1e-12)
    b = np.linspace(2.5, top, 500)[1:-1]
    line = np.column_stack([np.full_like(b, -2.5), b])

    def slope(x1):
        s = np.sqrt(225 - x1**2)
        return 9 + 2 * x1 * (s - 1) / s

    end = float(_bisect(lambda x: slope(x) >= 0, np.array([-10.0]), np.array([-2.5]))[0])
    c = np.linspace(-2.5, end, 100)
    circle = np.column_stack([c, np.sqrt(225 - c**2) * (1 - 1e-12)])
    return np.vstack([low, line, circle])


def tnk_front() -> np.ndarray:
    """The first constraint's boundary, r^2 = 1 + 0.1 cos(16 phi) at the angle phi from the
    x2 axis, pushed out by 1e-12 of r so that it is feasible in floating point."""
    phi = np.linspace(0.0, math.pi / 2, 200001)
    r = np.sqrt(1 + 0.1 * np.cos(16 * phi)) * (1 + 1e-12)
    return np.column_stack([r * np.sin(phi), r * np.cos(phi)])


def osy_front() -> np.ndarray:
    """The five pieces of Deb (2001), all with x4 = x6 = 0: x1 = 5, x2 = 1, x3 in [1, 5] with
    x5 = 5 and with x5 = 1; x1 in [4.056, 5], x2 = (x1 - 2) / 3, x3 = x5 = 1; x1 = 0, x2 = 2,
    x3 in [1, 3.732], x5 = 1; x1 in [0, 1], x2 = 2 - x1, x3 = x5 = 1."""
    t = np.linspace(0.0, 1.0, 201)
    pieces = []

    def piece(x1, x2, x3, x5):
        n = t.size
        cols = [np.broadcast_to(v, n) for v in (x1, x2, x3, 0.0, x5, 0.0)]
        pieces.append(np.column_stack(cols))

    piece(5.0, 1.0, 1 + 4 * t, 5.0)
    piece(5.0, 1.0, 1 + 4 * t, 1.0)
    x1 = 4.056 + (5 - 4.056) * t
    piece(x1, (x1 - 2) / 3, 1.0, 1.0)
    piece(0.0, 2.0, 1 + (3.732 - 1) * t, 1.0)
    piece(t, 2 - t, 1.0, 1.0)
    return np.vstack(pieces)


def _bisect(feasible: Callable[[np.ndarray], np.ndarray], lo, hi, steps: int = 60):
    """Per row, the boundary between an infeasible ``lo`` and a feasible ``hi``: the feasible
    end of the last bracket."""
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    for _ in range(steps):
        mid = (lo + hi) / 2
        ok = feasible(mid)
        hi = np.where(ok, mid, hi)
        lo = np.where(ok, lo, mid)
    return hi


def ctp1_front() -> np.ndarray:
    """For each f1 = x1, the smallest f2 that the constraints allow, f2 = max(exp(-f1),
    a_j exp(-b_j f1)), reached by g in [1, 2] (f2 = g exp(-f1 / g) grows with g)."""
    x1 = np.linspace(0.0, 1.0, 1001)
    need = np.max(
        np.vstack(
            [np.exp(-x1), *(a * np.exp(-b * x1) for a, b in zip(CTP1.a, CTP1.b, strict=True))]
        ),
        axis=0,
    )
    g = _bisect(lambda g: g * np.exp(-x1 / g) >= need, np.ones_like(x1), np.full_like(x1, 2.0))
    g[np.exp(-x1) >= need] = 1.0
    return np.column_stack([x1, g - 1])


def ctp_front(problem: CMOP, *, rows: int = 20001, levels: int = 4001) -> np.ndarray:
    """For each x1 of ``rows`` evenly spaced, the smallest feasible g: the first feasible of
    ``levels`` values of g - 1 (denser near 0: quadratic spacing up to the bound), refined by
    bisection against the infeasible value before it (f2 = g (1 - sqrt(f1 / g)) grows with
    g, so the smallest feasible g gives the smallest f2 of that f1)."""
    x1 = np.linspace(0.0, 1.0, rows)
    top = float(problem.xu[1])
    s = top * np.linspace(0.0, 1.0, levels) ** 2

    def feasible(x1, s):
        g = 1 + s
        f2 = g * (1 - np.sqrt(x1 / g))
        G = np.stack([ctp_constraint(x1, f2, *shape) for shape in problem.shapes])
        return np.all(G <= 0, axis=0)

    first = np.full(rows, -1)
    for start in range(0, rows, 500):
        block = slice(start, start + 500)
        ok = feasible(x1[block, None], s[None, :])
        has = ok.any(axis=1)
        first[block] = np.where(has, ok.argmax(axis=1), -1)
    keep = first >= 0
    x1, first = x1[keep], first[keep]
    lo = s[np.maximum(first - 1, 0)]
    hi = s[first]
    refined = _bisect(lambda v: feasible(x1, v), lo, hi)
    refined[first == 0] = 0.0
    return np.column_stack([x1, refined])


#: name -> (decision vectors of the front, its provenance)
FRONTS: dict[str, tuple[Callable[[], np.ndarray], str]] = {
    "bnh": (
        bnh_front,
        "analytic: Pareto set x1 = x2 in [0, 3], then x1 in [3, 5] with x2 = 3 (Binh & Korn "
        "1997; Deb 2001, Multi-Objective Optimization Using Evolutionary Algorithms)",
    ),
    "srn": (
        srn_front,
        "analytic, from the optimality conditions of the definition (Srinivas & Deb 1994): the "
        "Pareto set x1 = -2.5 often quoted (Deb 2001), 2.5 <= x2 <= sqrt(225 - 6.25), extended at "
        "both ends by the pieces of the constraint boundaries where f1 and f2 still trade off: "
        "x2 = (x1 + 10) / 3 for -2.5 <= x1 <= 1.1, and the circle x1^2 + x2^2 = 225 for x1 from "
        "-2.5 down to about -4.84, where f2 stops falling",
    ),
    "tnk": (
        tnk_front,
        "analytic: the non-dominated points of the boundary x1^2 + x2^2 = 1 + 0.1 cos(16 "
        "arctan(x1 / x2)) that satisfy (x1 - 0.5)^2 + (x2 - 0.5)^2 <= 0.5 (Tanaka et al. 1995; "
        "Deb 2001), sampled at 200,001 angles",
    ),
    "osy": (
        osy_front,
        "analytic: the non-dominated points of the five pieces of the Pareto set in Deb "
        "(2001), x4 = x6 = 0 (Osyczka & Kundu 1995)",
    ),
    "ctp1": (
        ctp1_front,
        "analytic: f2 = max(exp(-f1), a_j exp(-b_j f1)) for f1 in [0, 1], the lower envelope of "
        "the unconstrained front and the constraint boundaries (Deb, Pratap & Meyarivan 2001); "
        "g found by bisection",
    ),
    **{
        name: (
            lambda name=name: ctp_front(PROBLEMS[name]()),
            "computed from the definition (Deb, Pratap & Meyarivan 2001): for each of 20,001 "
            "evenly spaced x1, the smallest feasible g among 4,001 values of g - 1 (spaced "
            "quadratically up to the bound), refined by 60 bisections on the constraint "
            "boundary; the non-dominated points",
        )
        for name in ("ctp2", "ctp3", "ctp4", "ctp5", "ctp6", "ctp7", "ctp8")
    },
}

CLASSES = {"bnh": "classic", "srn": "classic", "tnk": "classic", "osy": "classic"}
NOTES = {
    "bnh": "Binh & Korn: 2 variables, 2 constraints; a convex, connected front",
    "srn": "Srinivas & Deb: 2 variables, 2 constraints; a front of three pieces, two on boundaries",
    "tnk": "Tanaka: 2 variables, 2 constraints; a front of pieces on a wavy boundary",
    "osy": "Osyczka & Kundu: 6 variables, 6 constraints; a front of five pieces",
    "ctp1": "Deb et al.: the front follows two exponential constraint boundaries in part",
    "ctp2": "Deb et al.: a front of disconnected segments on the constraint boundary",
    "ctp3": "Deb et al.: a front of isolated points",
    "ctp4": "Deb et al.: isolated front points at the end of narrow feasible tunnels",
    "ctp5": "Deb et al.: isolated front points, unevenly spaced",
    "ctp6": "Deb et al.: infeasible bands in front of a connected front",
    "ctp7": "Deb et al.: the unconstrained front cut into disconnected pieces",
    "ctp8": "Deb et al.: infeasible bands and cut pieces together",
}


def front_of(name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(X, F)`` of the front of problem ``name``: feasible through its own evaluate,
    non-dominated, distinct, sorted by f1, at most MAX_POINTS points."""
    problem = PROBLEMS[name]()
    X = np.clip(FRONTS[name][0](), problem.xl, problem.xu)
    ev = problem.evaluate(X)
    X, F = X[ev.feasible], ev.F[ev.feasible]
    keep = np.flatnonzero(non_dominated(F))
    _, first = np.unique(F[keep], axis=0, return_index=True)
    keep = keep[np.sort(first)]
    keep = keep[np.lexsort((F[keep, 1], F[keep, 0]))]
    keep = keep[_spread(F[keep], MAX_POINTS)]
    return X[keep], F[keep]


def _spaced(F: np.ndarray, step: float) -> np.ndarray:
    """Indices of the points of ``F`` (non-dominated, sorted by f1) kept when walking along
    it: the first, each one at least ``step`` (in the front's range-normalised objectives, by
    the largest coordinate difference) from the last kept, and the last. Along such a front
    f1 rises and f2 falls, so that difference grows with the index: the next kept point is
    found by two binary searches."""
    Z = (F - F.min(axis=0)) / np.maximum(F.max(axis=0) - F.min(axis=0), 1e-300)
    rising, falling = Z[:, 0], -Z[:, 1]
    chosen = [0]
    while True:
        i = chosen[-1]
        nxt = min(
            int(np.searchsorted(rising, rising[i] + step, side="left")),
            int(np.searchsorted(falling, falling[i] + step, side="left")),
        )
        if nxt >= len(Z):
            break
        chosen.append(max(nxt, i + 1))
    if chosen[-1] != len(Z) - 1:
        chosen.append(len(Z) - 1)
    return np.asarray(chosen)


def _spread(F: np.ndarray, most: int) -> np.ndarray:
    """At most ``most`` points of the sorted front ``F``, evenly spread along it: the
    smallest step of :func:`_spaced` (by bisection) that keeps no more. Isolated pieces and
    points are kept, unlike an even choice by index."""
    if len(F) <= most:
        return np.arange(len(F))
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = (lo + hi) / 2
        if len(_spaced(F, mid)) > most:
            lo = mid
        else:
            hi = mid
    return _spaced(F, hi)


def write(folder: Path = FOLDER) -> None:
    (folder / "problems").mkdir(parents=True, exist_ok=True)
    (folder / "fronts").mkdir(parents=True, exist_ok=True)
    tables = []
    for name, (_, provenance) in FRONTS.items():
        X, F = front_of(name)
        ref = reference_point(F)
        hv = hypervolume(F, ref)
        doc = (PROBLEMS[name].__doc__ or "").strip().splitlines()[0]
        (folder / "problems" / f"{name}.toml").write_text(
            f'# {doc}\n[cmop]\nproblem = "{name}"\n', encoding="utf-8"
        )
        data = {
            "provider": "analytic" if provenance.startswith("analytic") else "computed",
            "provenance": provenance,
            "points": int(F.shape[0]),
            "hv_ref": list(ref),
            "hv": hv,
            "F": F.tolist(),
            "X": X.tolist(),
        }
        (folder / "fronts" / f"{name}.json").write_text(json.dumps(data) + "\n", encoding="utf-8")
        tables.append(
            "\n".join(
                [
                    "[[problems]]",
                    f'name = "{name}"',
                    f'class = "{CLASSES.get(name, "ctp")}"',
                    f'note = "{NOTES[name]}"',
                    f'problem = "problems/{name}.toml"',
                    f"hv_ref = [{ref[0]!r}, {ref[1]!r}]",
                    f'front = "fronts/{name}.json"',
                    f'provider = "{data["provider"]}"',
                    f"points = {F.shape[0]}",
                    f"hv = {hv!r}",
                ]
            )
        )
        print(f"{name}: {F.shape[0]} points, ref {ref}, hv {hv:.6g}")
    head = [
        f"# {SUITE}: a frozen suite of constrained bi-objective test problems. Never edited in",
        "# place: a change of problem or front makes the next version.",
        f'name = "{SUITE}"',
        'description = "BNH, SRN, TNK, OSY and CTP1-CTP8 with fronts from their definitions"',
        "",
        "[rules]",
        "fronts = \"each front point is feasible and reproduces its F through the problem's own "
        'evaluate; the provenance of each is in its front file"',
        f'hv_ref = "{HV_RULE}"',
        "",
    ]
    text = "\n".join(head) + "\n" + "\n\n".join(tables) + "\n"
    (folder / "suite.toml").write_text(text, encoding="utf-8")


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else FOLDER)
