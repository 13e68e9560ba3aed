"""MPSO and WMPSO: the multi-objective particle swarm of Gong, Zhang & Zhang (2011).

Steps 1 to 8 of docs/mpso.md, over the whole swarm at once. Reading of the loop
(step 8: ``t = 1``; after steps 3 to 7, ``t = t + 1``; while ``t < Tmax``
repeat): the initial swarm is generation 1 and steps 3 to 7 run for
``t = 1 .. Tmax - 1``, so a run evaluates ``Tmax`` swarms and records
``Tmax`` generations (history index 0 is the initialisation, index ``t`` the
iteration at ``t``). ``Budget(generations=G)`` sets ``Tmax = G``, the same
count pymoo's ``n_gen`` gives, where the initial population is generation 1.
Under ``Budget(seconds=S)`` the schedules' ``t / Tmax`` is the share of the
S CPU seconds spent when the iteration starts, and iterations go on while
CPU time is left (checked before each one, so a run overruns S by at most
one iteration).
"""

from __future__ import annotations

import inspect

import numpy as np

from pathbench import Algorithm, Budget, Generation, RunResult
from pathbench.params import Boolean, Integer, Optional, Options, Real, Size
from pathbench.warmstart import INITS, initial_population

from .archive import TRUNCATIONS, Archive, update_archive
from .rules import (
    BOUNDS,
    LEADERS,
    MUTANT_CHOICES,
    choose_leaders,
    forward_mutant,
    inertia,
    move,
    mutation_candidates,
    mutation_dimensions,
    mutation_probability,
    mutation_step,
    pbest_replacement,
)

__all__ = ["MPSO", "WMPSO"]

FALLBACK_GENERATIONS = 300
#: The resolution of the inertia and mutation-step schedules under a seconds budget,
#: whose ``t / Tmax`` is the share of the CPU seconds spent.
SCHEDULE_STEPS = 10_000


class MPSO(Algorithm):
    """Multi-objective particle swarm with self-adaptive mutation (Gong, Zhang & Zhang 2011).

    Parameters are the paper's (see docs/mpso.md); ``vmax`` is a
    fraction of each dimension's range; ``generations=None`` takes the
    problem's ``default_generations`` (300 when it has none). The ablation
    switches: ``mutation`` (off is WMPSO), ``infeasible_archive``, ``leader``
    (``crowding`` | ``tournament``), ``truncation`` (``iterative`` |
    ``one-shot``), ``bounds`` (``reverse`` | ``zero`` | ``absorb``).
    ``mutant_choice``: which of a mutating particle's two mutants it becomes,
    ``c-dominance`` (the paper's) or ``feasibility`` (the one of smaller
    violation, the paper's rule between equal ones; see
    :func:`~.rules.forward_mutant`).
    ``init``: ``random`` (the paper's uniform swarm) or ``seeded`` (the
    problem's ``seed_paths``, a warm start; see :mod:`pathbench.warmstart`).

    Budgets. ``Budget(generations=G)``: ``Tmax = G`` (see the module note).
    ``Budget(evaluations=E)``: ``Tmax = E // swarm_size`` drives the inertia
    and mutation-step schedules; a generation starts only if its swarm
    evaluation fits in what is left, and the mutation batch of a generation
    is cut to the first mutating particles (by index) whose two evaluations
    fit, so a run never spends more than ``E``. MPSO may therefore stop
    before ``Tmax``; WMPSO spends ``swarm_size * (E // swarm_size)``.
    ``Budget(seconds=S)``: iterations while the run's CPU time is below S,
    the schedules following the share of S spent (see the module note).

    Mutation on a problem that reports no ``collisions`` extra picks the
    mutated dimension uniformly among all dimensions. When no archive has a
    member (possible only with ``infeasible_archive=False``), a particle's
    leader is its own personal best.
    """

    name = "mpso"
    parameter_constraints = {
        # Sizes up to pathbench.params.SIZE_LIMIT: the swarm's memory and the 2-D archive
        # updates grow linearly with them.
        "swarm_size": Size(),
        "c1": Real(ge=0),
        "c2": Real(ge=0),
        "w_max": Real(),
        "w_min": Real(),
        "gamma": Real(gt=0),
        "archive_size": Size(),
        "infeasible_archive_size": Size(),
        "vmax": Real(gt=0),
        "generations": Optional(Integer(ge=1)),
        "mutation": Boolean(),
        "infeasible_archive": Boolean(),
        "leader": Options(LEADERS),
        "truncation": Options(TRUNCATIONS),
        "bounds": Options(BOUNDS),
        "mutant_choice": Options(MUTANT_CHOICES),
        "init": Options(INITS),
    }

    def __init__(
        self,
        *,
        swarm_size: int = 50,
        c1: float = 2.0,
        c2: float = 2.0,
        w_max: float = 0.9,
        w_min: float = 0.4,
        gamma: float = 7.0,
        archive_size: int = 8,
        infeasible_archive_size: int = 8,
        vmax: float = 0.05,
        generations: int | None = None,
        mutation: bool = True,
        infeasible_archive: bool = True,
        leader: str = "crowding",
        truncation: str = "iterative",
        bounds: str = "reverse",
        mutant_choice: str = "c-dominance",
        init: str = "random",
    ):
        self.swarm_size = swarm_size
        self.c1 = c1
        self.c2 = c2
        self.w_max = w_max
        self.w_min = w_min
        self.gamma = gamma
        self.archive_size = archive_size
        self.infeasible_archive_size = infeasible_archive_size
        self.vmax = vmax
        self.generations = generations
        self.mutation = mutation
        self.infeasible_archive = infeasible_archive
        self.leader = leader
        self.truncation = truncation
        self.bounds = bounds
        self.mutant_choice = mutant_choice
        self.init = init

    @property
    def label(self) -> str:
        return "mpso" if self.mutation else "wmpso"

    @classmethod
    def check_parameter_relations(cls, params) -> list[str]:
        w_max, w_min = params["w_max"], params["w_min"]
        if w_min > w_max:
            return [f"w_min ({w_min}) must not exceed w_max ({w_max})"]
        return []

    # -- budget -------------------------------------------------------------
    def default_generations(self, problem) -> int:
        if self.generations is not None:
            return int(self.generations)
        return int(getattr(problem, "default_generations", None) or FALLBACK_GENERATIONS)

    def default_budget(self, problem) -> Budget:
        return Budget(generations=self.default_generations(problem))

    # -- run ----------------------------------------------------------------
    def _run(self, problem, *, rng, seed, budget, callback) -> RunResult:
        N, d, k = int(self.swarm_size), problem.n_var, problem.n_obj
        xl = np.asarray(problem.xl, dtype=float)
        xu = np.asarray(problem.xu, dtype=float)
        span = xu - xl
        vmax = self.vmax * span
        seconds = budget.seconds
        if budget.generations is not None:
            tmax, cap = budget.generations, None
        elif seconds is not None:
            tmax, cap = SCHEDULE_STEPS, None
        else:
            assert budget.evaluations is not None
            cap = budget.evaluations
            tmax = cap // N
            if tmax < 1:
                raise ValueError(
                    f"{self.label}: a budget of {cap} evaluations cannot hold the initial swarm "
                    f"of {N} (swarm_size)"
                )

        def left() -> int | None:
            return None if cap is None else cap - problem.count

        def position(t: int) -> int:
            """Where iteration ``t`` is in the schedules of ``tmax`` steps."""
            if seconds is None:
                return t
            return min(tmax - 1, int(problem.cpu_time() / seconds * tmax))

        def go_on(t: int) -> bool:
            return t < tmax if seconds is None else not budget.exhausted(problem)

        # Step 2: uniform (or seeded) positions, zero velocities, personal best = self.
        X = initial_population(problem, N, rng, self.init, where=self.label)
        V = np.zeros((N, d))
        ev = problem.evaluate(X)
        F, cr = ev.F, ev.violation
        P, PF, Pcr = X.copy(), F.copy(), cr.copy()
        feasible = Archive.empty(d, k)
        infeasible = Archive.empty(d, k)
        feasible, infeasible = self._update_archives(feasible, infeasible, X, F, cr)
        history: list[Generation] = []
        self._record(history, callback, 0, problem, feasible, infeasible, 0)
        total_mutations = 0

        t = 1
        while go_on(t):
            if cap is not None and cap - problem.count < N:
                break
            at = position(t)
            # Step 3: leaders.
            G = self._leaders(feasible, infeasible, P, rng)
            # Step 4: fly and evaluate.
            w = inertia(at, tmax, self.w_max, self.w_min)
            X, V = move(
                X,
                V,
                P,
                G,
                w=w,
                c1=self.c1,
                c2=self.c2,
                vmax=vmax,
                xl=xl,
                xu=xu,
                rng=rng,
                bounds=self.bounds,
            )
            ev = problem.evaluate(X)
            F, cr = ev.F, ev.violation
            # Step 5: self-adaptive mutation of infeasible particles.
            n_mutated = 0
            if self.mutation:
                X, F, cr, n_mutated = self._mutate(
                    problem, X, F, cr, ev, at, tmax, span, xl, xu, rng, left()
                )
                total_mutations += n_mutated
            # Step 6: personal bests.
            replace = pbest_replacement(F, cr, PF, Pcr, rng)
            P[replace], PF[replace], Pcr[replace] = X[replace], F[replace], cr[replace]
            # Step 7: archives.
            feasible, infeasible = self._update_archives(feasible, infeasible, X, F, cr)
            self._record(history, callback, t, problem, feasible, infeasible, n_mutated)
            t += 1

        return RunResult(
            X=feasible.X.copy(),
            F=feasible.F.copy(),
            history=history,
            n_generations=len(history),
            info={
                "algorithm": self.label,
                "init": self.init,
                "tmax": tmax if seconds is None else len(history),
                "mutations": total_mutations,
                "infeasible_archive": len(infeasible),
            },
        )

    # -- steps ----------------------------------------------------------------
    def _update_archives(self, feasible, infeasible, X, F, cr):
        ok = cr <= 0.0
        feasible = update_archive(
            feasible,
            X[ok],
            F[ok],
            cr[ok],
            capacity=self.archive_size,
            constrained=False,
            truncation=self.truncation,
        )
        if self.infeasible_archive:
            bad = ~ok
            infeasible = update_archive(
                infeasible,
                X[bad],
                F[bad],
                cr[bad],
                capacity=self.infeasible_archive_size,
                constrained=True,
                truncation=self.truncation,
            )
        return feasible, infeasible

    def _leaders(self, feasible: Archive, infeasible: Archive, P, rng) -> np.ndarray:
        if len(feasible) == 0 and len(infeasible) == 0:
            return P.copy()
        from_feasible, member = choose_leaders(
            P.shape[0], feasible.crowding, infeasible.crowding, rng, self.leader
        )
        G = np.empty_like(P)
        if len(feasible):
            G[from_feasible] = feasible.X[member[from_feasible]]
        if len(infeasible):
            G[~from_feasible] = infeasible.X[member[~from_feasible]]
        return G

    def _mutate(self, problem, X, F, cr, ev, t, tmax, span, xl, xu, rng, left):
        p_m = mutation_probability(cr, self.gamma)
        chosen = np.flatnonzero((rng.random(X.shape[0]) < p_m) & (cr > 0.0))
        if left is not None:
            chosen = chosen[: max(left, 0) // 2]
        if chosen.size == 0:
            return X, F, cr, 0
        collisions = ev.extras.get("collisions")
        if collisions is None:
            allowed = np.zeros((chosen.size, X.shape[1]), dtype=bool)
        else:
            collisions = np.asarray(collisions, dtype=bool)
            if collisions.shape != X.shape:
                raise RuntimeError(
                    f"{self.label}: problem {problem.name!r} reports collisions of shape "
                    f"{collisions.shape}; expected {X.shape} (one flag per particle and dimension)"
                )
            allowed = collisions[chosen]
        dims = mutation_dimensions(allowed, rng)
        step = mutation_step(p_m[chosen], span[dims], t, tmax)
        z = rng.standard_normal(chosen.size)
        XM, XN = mutation_candidates(X[chosen], dims, step, z, xl, xu)
        both = problem.evaluate(np.concatenate([XM, XN]))  # one batch: 2 evaluations each
        n = chosen.size
        FM, FN = both.F[:n], both.F[n:]
        crM, crN = both.violation[:n], both.violation[n:]
        forward = forward_mutant(FM, crM, FN, crN, self.mutant_choice)
        X, F, cr = X.copy(), F.copy(), cr.copy()
        X[chosen] = np.where(forward[:, None], XM, XN)
        F[chosen] = np.where(forward[:, None], FM, FN)
        cr[chosen] = np.where(forward, crM, crN)
        return X, F, cr, n

    def _record(self, history, callback, index, problem, feasible, infeasible, n_mutated):
        generation = Generation(
            index=index,
            n_evals=int(problem.count),
            cpu_time=problem.cpu_time(),
            F=feasible.F.copy(),
            info={
                "feasible_archive": len(feasible),
                "infeasible_archive": len(infeasible),
                "mutations": int(n_mutated),
            },
        )
        history.append(generation)
        if callback is not None:
            callback(generation)


_MPSO_INIT = inspect.signature(MPSO.__init__)


class WMPSO(MPSO):
    """Multi-objective particle swarm without mutation (MPSO with mutation off)."""

    name = "wmpso"
    parameter_constraints = {k: v for k, v in MPSO.parameter_constraints.items() if k != "mutation"}

    def __init__(self, **params):
        # The names were checked against the signature below (mutation is not among them).
        super().__init__(mutation=False, **params)


# WMPSO takes exactly MPSO's parameters but mutation, with the same defaults.
WMPSO.__init__.__signature__ = _MPSO_INIT.replace(  # type: ignore[attr-defined]
    parameters=[p for n, p in _MPSO_INIT.parameters.items() if n != "mutation"]
)
