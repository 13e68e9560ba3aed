"""The per-generation rules of MPSO, each a small function over the whole swarm.

Every function takes arrays for all particles at once and draws its random
numbers from the generator it is given, in a fixed order, so a run is fixed
by its seed.
"""

from __future__ import annotations

import numpy as np

from pathbench.dominance import constrained_dominates, dominates

__all__ = [
    "LEADERS",
    "BOUNDS",
    "inertia",
    "choose_leaders",
    "move",
    "apply_bounds",
    "mutation_probability",
    "mutation_dimensions",
    "mutation_step",
    "mutation_candidates",
    "forward_mutant",
    "pbest_replacement",
]

LEADERS = ("crowding", "tournament")
BOUNDS = ("reverse", "zero", "absorb")
MUTANT_CHOICES = ("c-dominance", "feasibility")


def inertia(t: int, tmax: int, w_max: float, w_min: float) -> float:
    """Inertia weight ``w(t) = w_max - t / tmax * (w_max - w_min)``."""
    return w_max - t / tmax * (w_max - w_min)


def _pick_members(crowding: np.ndarray, count: int, rng: np.random.Generator, method: str):
    """``count`` member indices of one archive, chosen by crowding distance."""
    if method == "crowding":
        # Largest distance; ties (the two extremes are both infinite) uniformly at random.
        best = np.flatnonzero(crowding == crowding.max())
        return best[rng.integers(best.size, size=count)]
    if method == "tournament":
        # Binary tournament: two members uniformly at random, the more isolated wins
        # (the first drawn on a tie, which is itself uniformly random).
        a = rng.integers(crowding.size, size=count)
        b = rng.integers(crowding.size, size=count)
        return np.where(crowding[b] > crowding[a], b, a)
    raise ValueError(f"leader must be one of {LEADERS}, got {method!r}")


def choose_leaders(
    n: int,
    feasible_crowding: np.ndarray,
    infeasible_crowding: np.ndarray,
    rng: np.random.Generator,
    method: str = "crowding",
) -> tuple[np.ndarray, np.ndarray]:
    """The global leader of each of ``n`` particles.

    Returns ``(from_feasible, member)``: whether particle ``i`` follows the
    feasible archive (else the infeasible one) and the index of its leader in
    that archive. With both archives non-empty each particle picks one with
    probability 1/2; with one empty, all use the other. Both empty is the
    caller's case (``member`` would have nothing to index) and is refused.
    """
    n_feasible, n_infeasible = feasible_crowding.size, infeasible_crowding.size
    if n_feasible == 0 and n_infeasible == 0:
        raise ValueError("choose_leaders needs at least one non-empty archive")
    if n_feasible and n_infeasible:
        from_feasible = rng.random(n) < 0.5
    else:
        from_feasible = np.full(n, n_feasible > 0)
    member = np.empty(n, dtype=np.intp)
    k = int(from_feasible.sum())
    if k:
        member[from_feasible] = _pick_members(feasible_crowding, k, rng, method)
    if k < n:
        member[~from_feasible] = _pick_members(infeasible_crowding, n - k, rng, method)
    return from_feasible, member


def apply_bounds(X, V, xl, xu, mode: str = "reverse"):
    """Positions put back into ``[xl, xu]`` and the velocities that go with them.

    A coordinate outside is set to the bound it crossed; its velocity
    component is then reversed (``reverse``), set to zero (``zero``) or left
    as it is (``absorb``: the position is absorbed by the wall, the velocity
    is kept).
    """
    outside = (X < xl) | (X > xu)
    X = np.clip(X, xl, xu)
    if mode == "reverse":
        V = np.where(outside, -V, V)
    elif mode == "zero":
        V = np.where(outside, 0.0, V)
    elif mode != "absorb":
        raise ValueError(f"bounds must be one of {BOUNDS}, got {mode!r}")
    return X, V


def move(X, V, P, G, *, w, c1, c2, vmax, xl, xu, rng, bounds="reverse"):
    """One velocity and position update of the whole swarm.

    ``V = w V + c1 r1 (P - X) + c2 r2 (G - X)`` with ``r1, r2 ~ U[0, 1]`` per
    particle and dimension, clamped to ``[-vmax, vmax]``; ``X = X + V``; then
    the bound handling. Returns the new ``(X, V)``.
    """
    r1 = rng.random(X.shape)
    r2 = rng.random(X.shape)
    V = w * V + c1 * r1 * (P - X) + c2 * r2 * (G - X)
    V = np.clip(V, -vmax, vmax)
    return apply_bounds(X + V, V, xl, xu, bounds)


def mutation_probability(cr, gamma: float) -> np.ndarray:
    """``p_m = (1 - exp(-gamma cr)) / (1 + exp(-gamma cr))``: 0 for a feasible particle."""
    e = np.exp(-gamma * np.asarray(cr, dtype=float))
    return (1.0 - e) / (1.0 + e)


def mutation_dimensions(allowed: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """For each row of the boolean mask ``allowed`` (k, d), one True column uniformly at random.

    A row with no True column (a problem that reports no collision points)
    draws among all ``d`` columns.
    """
    allowed = np.asarray(allowed, dtype=bool).copy()
    allowed[~allowed.any(axis=1)] = True
    keys = np.where(allowed, rng.random(allowed.shape), -1.0)
    return keys.argmax(axis=1)


def mutation_step(p_m, span_j, t: int, tmax: int) -> np.ndarray:
    """``s = range (1 - t / tmax)`` with ``range = (y_up - y_low) p_m`` in the mutated dimension."""
    return span_j * p_m * (1.0 - t / tmax)


def mutation_candidates(X, dims, step, z, xl, xu):
    """The forward and reverse mutants ``XM``, ``XN`` of the rows of ``X``.

    Row ``i`` moves in dimension ``dims[i]`` by ``+z[i] step[i]`` (forward) and
    ``-z[i] step[i]`` (reverse), clipped to the bounds.
    """
    rows = np.arange(X.shape[0])
    delta = z * step
    lo, hi = xl[dims], xu[dims]
    XM, XN = X.copy(), X.copy()
    XM[rows, dims] = np.clip(X[rows, dims] + delta, lo, hi)
    XN[rows, dims] = np.clip(X[rows, dims] - delta, lo, hi)
    return XM, XN


def forward_mutant(FM, crM, FN, crN, rule: str = "c-dominance") -> np.ndarray:
    """Whether each mutating particle becomes its forward mutant ``XM`` (else ``XN``).

    ``c-dominance`` (the paper's): iff ``XM`` c-dominates ``XN``; an
    infeasible mutant whose objectives dominate a feasible one's is then
    kept, and the feasible one is lost. ``feasibility``: the mutant of the
    smaller violation ``cr``; between equal violations (both feasible, say)
    the paper's rule.
    """
    paper = constrained_dominates(FM, crM, FN, crN)
    if rule == "c-dominance":
        return paper
    if rule != "feasibility":
        raise ValueError(f"mutant_choice must be one of {MUTANT_CHOICES}, got {rule!r}")
    crM, crN = np.asarray(crM, dtype=float), np.asarray(crN, dtype=float)
    return np.where(crM == crN, paper, crM < crN)


def pbest_replacement(F, cr, PF, Pcr, rng: np.random.Generator) -> np.ndarray:
    """Which personal bests the new positions replace.

    The new position replaces the personal best if it c-dominates it; if
    neither c-dominates the other, a fair coin decides (drawn for every
    particle, so the random stream does not depend on the outcome).
    """
    # constrained_dominates both ways, sharing the two Pareto comparisons.
    new_better, old_better = dominates(F, PF), dominates(PF, F)
    neither = ~new_better & ~old_better
    new_wins = (new_better & (cr <= Pcr)) | (neither & (cr < Pcr))
    old_wins = (old_better & (Pcr <= cr)) | (neither & (Pcr < cr))
    coin = rng.random(F.shape[0]) < 0.5
    return new_wins | (~old_wins & coin)
