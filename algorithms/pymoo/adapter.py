"""Any pymoo multi-objective algorithm behind the pathbench Algorithm protocol.

The adapter drives pymoo's ask/tell interface itself: it asks for a batch,
evaluates it through the counted pathbench problem (wrapped as a pymoo
problem, so pymoo's own evaluations, if any, are counted too) and tells the
batch back. The budget is the adapter's, never pymoo's:

* ``Budget(generations=G)``: G ask/tell rounds; the initial population is
  generation 1 (pymoo's ``n_gen``), so history index 0 is the initial
  population and index ``t`` the round at ``n_gen = t + 1``.
* ``Budget(evaluations=E)``: rounds go on while evaluations remain. When the
  next batch would pass E, only its first ``E - spent`` members are
  evaluated; they are not told to pymoo (its algorithms assume whole
  batches) but join the final front and make a last history record, so a run
  spends exactly E evaluations. A budget that cannot hold what the algorithm
  evaluates before its first generation is completed is refused with a
  ValueError. Any evaluation pymoo makes on its own (MOPSO-CD evaluates one
  swarm in ``setup``) is counted and charged to the budget.
* ``Budget(seconds=S)``: rounds go on while the run's CPU time is below S
  (pymoo's termination is :class:`CpuTermination`, which reads the run's
  clock, and the adapter checks it before each round), so a run overruns S
  by at most one round. The initial population is always completed.

Seeding: pymoo 0.6.2 draws all its randomness from the algorithm's
``random_state`` generator, which the adapter sets to the run's generator;
it never touches numpy's or Python's global random state. Two things still
break same-seed runs in pymoo 0.6.2 and are handled here: operator objects
used as default arguments are shared between instances and keep state
between runs (SPEA2's normalisation), hence each run works on a deep copy
of a freshly built pymoo algorithm; and some helpers fall back to an
unseeded generator when no ``random_state`` is passed to them (CMOPSO's
elite truncation; NSGA-III's tie breaks), which a subclass repairs in
:meth:`PymooAlgorithm._prepare` or, where that is not possible, is not
registered.
"""

from __future__ import annotations

import abc
import copy
import functools
import operator
import warnings
from typing import Any, ClassVar

import numpy as np

from pathbench import Algorithm, Budget, Generation, Problem, RunResult
from pathbench.algorithm import BudgetExceeded
from pathbench.dominance import non_dominated
from pathbench.problem import CountingProblem, Evaluation

__all__ = ["PymooAlgorithm", "EvaluationLimitReached"]


class EvaluationLimitReached(BudgetExceeded):
    """pymoo asked for an evaluation that the budget has no room for."""


class _BudgetGuard(Problem):
    """Forwards to the counted problem, refusing any batch that would pass ``limit``."""

    def __init__(self, counted: CountingProblem, limit: int | None, errors: dict[str, Any] | None):
        self.counted = counted
        self.limit = limit
        self.errors = errors
        self.name = counted.name
        self.n_obj, self.n_var, self.n_constr = counted.n_obj, counted.n_var, counted.n_constr
        self.xl, self.xu = counted.xl, counted.xu

    def _evaluate(self, X: np.ndarray) -> Evaluation:
        if self.limit is not None and self.counted.count + X.shape[0] > self.limit:
            raise EvaluationLimitReached(
                f"{self.name}: a batch of {X.shape[0]} evaluations after {self.counted.count} "
                f"would pass the budget of {self.limit}"
            )
        # X was checked by this problem's evaluate, which checks the result too:
        # counted, it goes to the problem's own _evaluate.
        if self.errors is None:  # the caller's settings hold already
            return self.counted.evaluate_checked(X)
        with np.errstate(**self.errors):  # the problem under the caller's settings
            return self.counted.evaluate_checked(X)


def _distinct_members(*groups) -> tuple[list, int]:
    """The individuals of the groups, each object once, and how many came from the first."""
    # Keyed on identity (pymoo's individuals compare by identity too); a population
    # is an object array, whose tolist() is quicker to walk than the array itself.
    first = groups[0].tolist() if groups[0] is not None else []
    seen = {id(ind): ind for ind in first}
    n_first = len(seen)
    for group in groups[1:]:
        if group is not None:
            for ind in group.tolist() if hasattr(group, "tolist") else group:
                seen.setdefault(id(ind), ind)
    return list(seen.values()), n_first


def _first_occurrences(X: np.ndarray) -> np.ndarray:
    """Indices of the rows of ``X`` equal to no earlier row, in order (as ``np.unique`` keeps)."""
    n = X.shape[0]
    if n < 2:
        return np.arange(n)
    order = np.lexsort(X.T[::-1])  # stable: the first of equal rows comes first
    S = X[order]
    repeated = np.zeros(n, dtype=bool)
    repeated[1:] = np.all(S[1:] == S[:-1], axis=1)
    return np.sort(order[~repeated])


_FRONT_RULES: dict[tuple, bool] = {}  # _optimum_is_population_front's answer per kind of algorithm


def _optimum_is_population_front(algorithm) -> bool:
    """Whether pymoo sets ``algorithm.opt`` to the feasible non-dominated members of its
    population whenever one is feasible.

    True for the two ways pymoo 0.6 does it: the base class's
    ``filter_optimum(pop)``, and NSGA-II's rank 0 of its rank-and-crowding
    survival with infeasible members filtered out first (that survival sorts
    the feasible members alone, so rank 0 of the survivors is their
    non-dominated set). Both keep equal objective vectors alike, as
    :func:`~pathbench.dominance.non_dominated` does. Any other algorithm takes
    the general gathering. The answer depends on classes only and is kept.
    """
    survival = getattr(algorithm, "survival", None)
    key = (type(algorithm), type(survival), bool(getattr(survival, "filter_infeasible", False)))
    known = _FRONT_RULES.get(key)
    if known is None:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.algorithm import Algorithm as PymooBase
        from pymoo.operators.survival.rank_and_crowding import RankAndCrowding

        set_optimum = type(algorithm)._set_optimum
        known = set_optimum is PymooBase._set_optimum or (
            set_optimum is NSGA2._set_optimum and key[1] is RankAndCrowding and key[2]
        )
        _FRONT_RULES[key] = known
    return known


def _front_from_optimum(algorithm, n_obj: int, n_constr: int) -> tuple[np.ndarray, int] | None:
    """``(F, population_feasible)`` of the history front read from pymoo's optimum, or None.

    The front is the optimum's members in population order, which is what the
    general gathering gives when the optimum is the population's feasible
    non-dominated set (:func:`_optimum_is_population_front`): it is used only
    when every optimum member is a distinct, feasible member of the
    population, their objectives are finite and no two are equal (equal ones
    are told apart by their decision vectors, in the general gathering).
    """
    pop, opt = algorithm.pop, algorithm.opt
    if pop is None or opt is None or len(opt) == 0:
        return None
    # The record is made every generation, on a few dozen members: its cost is
    # mostly the fixed cost of each Python step, so the members' arrays are joined
    # by one concatenation each and compared in NumPy, not read one by one.
    members, chosen = pop.tolist(), opt.tolist()
    n, k = len(members), len(chosen)
    found = _positions(members, chosen)
    if found is None:
        return None  # an object twice, or an optimum member outside the population or twice
    where, chosen = found
    get_G, get_F = _getters()
    if n_constr:
        G = np.concatenate(list(map(get_G, members)))
        if G.shape != (n * n_constr,):
            return None
        feasible = G <= 0.0 if n_constr == 1 else np.all(G.reshape(n, n_constr) <= 0.0, axis=1)
        n_feasible = int(np.count_nonzero(feasible))  # NaN is not feasible
        if n_feasible == 0:
            return np.zeros((0, n_obj)), 0  # the optimum is the least infeasible member
        if n_feasible < n and not feasible[where].all():
            return None
    else:
        n_feasible = n
    F = np.concatenate(list(map(get_F, chosen))).astype(float, copy=False)
    if F.shape != (k * n_obj,):
        return None
    F = F.reshape(k, n_obj)
    if not np.isfinite(F).all() or len(set(map(tuple, F.tolist()))) != k:
        return None
    return F, n_feasible


def _positions(members: list, chosen: list) -> tuple[list[int], list] | None:
    """The positions in ``members`` of the objects ``chosen``, ascending, and the chosen in
    that order; None when two members are one object, or one chosen is not a member or is
    chosen twice.

    pymoo's NSGA-II takes its optimum from the population with a mask, so it
    comes in population order: often the whole population (one comparison of
    the two lists), else one walk finds it; any other order goes through an
    index.
    """
    n, k = len(members), len(chosen)
    if len(set(map(id, members))) != n:
        return None
    if k == n and all(map(operator.is_, members, chosen)):
        return list(range(n)), chosen
    where: list[int] = []
    j = 0
    for i, ind in enumerate(members):
        if j < k and ind is chosen[j]:
            where.append(i)
            j += 1
    if j == k:
        return where, chosen
    index = {id(ind): i for i, ind in enumerate(members)}
    where = sorted([index.get(id(ind), -1) for ind in chosen])
    if where[0] < 0 or any(a == b for a, b in zip(where, where[1:], strict=False)):
        return None
    return where, [members[i] for i in where]


@functools.cache
def _getters() -> tuple[Any, Any]:
    """Readers of an individual's ``G`` and ``F``: pymoo 0.6 keeps them in ``_G`` and
    ``_F`` behind properties, read directly (no Python call per member) once a probe
    shows the properties return exactly those; else the properties."""
    from pymoo.core.individual import Individual

    probe = Individual()
    probe.set("G", np.array([1.0]))
    probe.set("F", np.array([1.0, 2.0]))
    direct = getattr(probe, "_G", None) is probe.G and getattr(probe, "_F", None) is probe.F
    names = ("_G", "_F") if direct else ("G", "F")
    return operator.attrgetter(names[0]), operator.attrgetter(names[1])


# The caller's NumPy settings under which pymoo's own floating-point warnings are
# filtered (see PymooAlgorithm._run), NumPy's messages for a division by zero and an
# invalid value, and pymoo's modules.
_ONLY_WARN = ("warn", "ignore")
_FP_MESSAGES = r"(divide by zero|invalid value) encountered"
_PYMOO_MODULES = r"pymoo(\.|$)"


def cpu_termination(problem, seconds: float):
    """A pymoo termination that ends once ``problem``'s run has spent ``seconds`` of CPU
    (see :meth:`pathbench.problem.CountingProblem.cpu_time`); its progress is the share
    spent.

    It is a generation termination whose ``n_max_gen`` is the generations the run
    would reach at its pace so far (generations / share of the seconds spent), so an
    algorithm whose schedule reads ``n_gen / n_max_gen`` (RVEA's penalty and its
    adaptation period) follows the share of the CPU seconds spent, as MPSO's does.
    """
    from pymoo.termination.max_gen import MaximumGenerationTermination

    class CpuTermination(MaximumGenerationTermination):
        def __init__(self) -> None:
            self.n_gen = 0
            super().__init__()

        @property
        def n_max_gen(self) -> float:
            share = problem.cpu_time() / seconds
            return self.n_gen / share if self.n_gen and share > 0 else float("inf")

        @n_max_gen.setter
        def n_max_gen(self, value) -> None:
            pass  # set by the base class's constructor; read from the clock instead

        def _update(self, algorithm) -> float:
            self.n_gen = int(getattr(algorithm, "n_gen", None) or 0)
            return max(0.0, problem.cpu_time() / seconds)

    return CpuTermination()


def _under(errors: dict[str, Any], callback):
    """``callback`` run under the floating-point error settings ``errors``."""

    def call(generation):
        with np.errstate(**errors):
            return callback(generation)

    return call


class PymooAlgorithm(Algorithm):
    """Base class of the adapters to pymoo: subclasses build the pymoo algorithm.

    A subclass declares its parameters as keyword-only arguments of
    ``__init__`` (stored under their own names, declared in
    ``parameter_constraints``), sets ``name`` and a one-line docstring, and
    implements :meth:`_pymoo_algorithm`. Everything else (budget, counting,
    seeding, history, the feasible front) is done here.
    """

    name: ClassVar[str] = ""

    @abc.abstractmethod
    def _pymoo_algorithm(self, problem: Problem):
        """A new pymoo algorithm object with this adapter's parameters, for ``problem``."""

    def _prepare(self, algorithm, random_state: np.random.Generator) -> None:
        """Adjust the pymoo algorithm after ``setup`` (a hook; nothing by default)."""

    # -- running ----------------------------------------------------------
    def _run(self, problem, *, rng, seed, budget: Budget, callback) -> RunResult:
        # Some pymoo survivals divide by a zero range when the feasible members
        # are one point or share an objective value (SPEA2's normalisation,
        # RVEA's vector adaptation); pymoo runs on with NaN there, which is
        # transient. Those floating-point warnings are silenced inside pymoo
        # only: the problem is evaluated under the caller's settings. Where
        # the caller's settings for division and invalid values only warn (or
        # ignore), the warnings raised in pymoo's own modules are filtered out
        # and NumPy's settings are left alone: entering np.errstate around
        # each batch cost about 0.8 % of an NSGA-II run (NumPy keeps its
        # settings in a context variable that each ufunc call looks up). Where
        # they raise, call, print or log, pymoo runs under np.errstate(divide="ignore",
        # invalid="ignore") and the problem under the caller's settings.
        errors: dict[str, Any] = dict(np.geterr())
        if errors["divide"] in _ONLY_WARN and errors["invalid"] in _ONLY_WARN:
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", _FP_MESSAGES, RuntimeWarning, _PYMOO_MODULES)
                return self._drive(problem, rng, budget, callback, None)
        with np.errstate(divide="ignore", invalid="ignore"):
            return self._drive(problem, rng, budget, callback, errors)

    def _drive(
        self, problem, rng, budget: Budget, callback, errors: dict[str, Any] | None
    ) -> RunResult:
        from pymoo.termination import get_termination

        limit = budget.evaluations
        guard = _BudgetGuard(problem, limit, errors)
        if callback is not None and errors is not None:
            callback = _under(errors, callback)
        pymoo_problem = guard.to_pymoo()
        # A deep copy: pymoo's default operator objects are shared between
        # instances and some keep state from one run to the next.
        algorithm = copy.deepcopy(self._pymoo_algorithm(problem))
        if budget.seconds is not None:
            termination = cpu_termination(problem, budget.seconds)
        elif limit is None:
            termination = get_termination("n_gen", budget.generations)
        else:
            termination = get_termination("n_eval", limit)
        try:
            # default_rng(rng) returns rng itself: pymoo draws from the run's generator.
            algorithm.setup(pymoo_problem, seed=rng, termination=termination, verbose=False)
        except EvaluationLimitReached as exc:
            raise self._too_small(budget, problem.count) from exc
        self._prepare(algorithm, algorithm.random_state)

        history: list[Generation] = []
        untold = None  # a last, partial batch: evaluated, not told to pymoo
        stop = "budget"
        rounds = budget.generations  # None: as many as the evaluations or seconds allow
        while rounds is None or len(history) < rounds:
            if limit is not None and problem.count >= limit:
                break
            if budget.seconds is not None and history and termination.update(algorithm) >= 1.0:
                break
            infills = algorithm.ask()
            if infills is None or len(infills) == 0:
                stop = "no offspring"  # pymoo could not produce a new batch (all duplicates)
                break
            room = None if limit is None else limit - problem.count
            if room is not None and len(infills) > room:
                if not algorithm.is_initialized:
                    raise self._too_small(budget, problem.count, len(infills))
                untold = infills[:room]
                algorithm.evaluator.eval(pymoo_problem, untold)
                history.append(self._record(algorithm, problem, len(history), untold, callback))
                break
            algorithm.evaluator.eval(pymoo_problem, infills)
            algorithm.tell(infills=infills)
            history.append(self._record(algorithm, problem, len(history), None, callback))

        X, F, _ = self._front(algorithm, problem, untold)
        assert X is not None  # _front returns the decision vectors unless need_X=False
        return RunResult(
            X=X,
            F=F,
            history=history,
            n_generations=len(history),
            info={"pymoo_class": type(algorithm).__name__, "stop": stop},
        )

    def _too_small(self, budget: Budget, spent: int, batch: int = 0) -> ValueError:
        need = spent + batch
        return ValueError(
            f"{self.name}: a budget of {budget} cannot hold what the algorithm evaluates before "
            f"its first generation is complete ({need} evaluations or more)"
        )

    # -- fronts -------------------------------------------------------------
    def _front(
        self, algorithm, problem: Problem, extra=None, *, need_X: bool = True
    ) -> tuple[np.ndarray | None, np.ndarray, int]:
        """The feasible non-dominated members of the population, the optimum and ``extra``.

        Also returns how many members of the population are feasible. Equal
        decision vectors held by distinct objects (an archive's copies) count
        once, the first in the order population, optimum, ``extra``. With
        ``need_X=False`` the decision vectors are not returned (None) and are
        read only when two non-dominated members have equal objectives.
        """
        n_var, n_obj, n_constr = problem.n_var, problem.n_obj, problem.n_constr
        if not need_X and extra is None and _optimum_is_population_front(algorithm):
            quick = _front_from_optimum(algorithm, n_obj, n_constr)
            if quick is not None:
                return None, *quick
        # The optimum is mostly made of population members: read each object once.
        members, n_pop = _distinct_members(algorithm.pop, algorithm.opt, extra)
        n = len(members)
        if n == 0:
            return np.zeros((0, n_var)), np.zeros((0, n_obj)), 0
        # pymoo keeps one object per individual; its properties are the quickest way
        # to gather them (three times quicker than Population.get).
        if n_constr:
            G = np.array([ind.G for ind in members], dtype=float).reshape(n, n_constr)
            feasible = np.all(G <= 0.0, axis=1)
            n_pop_feasible = int(np.count_nonzero(feasible[:n_pop]))
            members = [ind for ind, ok in zip(members, feasible.tolist(), strict=True) if ok]
            n = len(members)
        else:
            n_pop_feasible = min(n, n_pop)
        if n == 0:
            return np.zeros((0, n_var)), np.zeros((0, n_obj)), n_pop_feasible
        F = np.array([ind.F for ind in members], dtype=float).reshape(n, n_obj)
        # Non-dominated first, then duplicates: equal decision vectors have equal
        # objectives, so they are dominated or not together, and the order of the
        # two filters does not change the result; the non-dominated ones are few.
        nd = np.flatnonzero(non_dominated(F))
        if not need_X and _first_occurrences(F[nd]).size == nd.size:
            # No two share their objectives, so no two share their decision vectors.
            return None, F[nd], n_pop_feasible
        X = np.array([members[i].X for i in nd.tolist()], dtype=float).reshape(-1, n_var)
        keep = _first_occurrences(X)
        return X[keep], F[nd[keep]], n_pop_feasible

    def _record(self, algorithm, problem, index: int, extra, callback) -> Generation:
        _, F, n_pop_feasible = self._front(algorithm, problem, extra, need_X=False)
        generation = Generation(
            index=index,
            n_evals=problem.count,
            F=F,
            info={"population_feasible": n_pop_feasible},
            cpu_time=problem.cpu_time(),
        )
        if callback is not None:
            callback(generation)
        return generation
