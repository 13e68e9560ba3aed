"""The Algorithm protocol, the budget of a run, and what a run returns.

An algorithm is constructed with its parameters only (each stored under its
own name, as scikit-learn estimators do) and does all its work in
:meth:`Algorithm.run`. The base class owns what every algorithm must get
right the same way: the budget, the random generator made from the seed, the
count of evaluations (taken from a counting wrapper, never from the
algorithm's own bookkeeping), the wall time, and the check that the returned
front is feasible.
"""

from __future__ import annotations

import abc
import contextlib
import gc
import inspect
import math
import threading
import time
import weakref
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .abilities import WarmsUp
from .errors import InvalidFront, InvalidHistory
from .params import Constraint, validate_params
from .problem import CountingProblem, Problem

__all__ = [
    "Budget",
    "Generation",
    "RunResult",
    "Algorithm",
    "BudgetExceeded",
    "InvalidFront",
    "InvalidHistory",
    "check_front",
    "check_history",
    "FRONT_RTOL",
    "FRONT_ATOL",
]

#: How closely a front's objectives must match those of re-evaluating its
#: decision vectors: ``|F - F'| <= FRONT_ATOL + FRONT_RTOL * |F'|`` element-wise.
#: Loose enough for an algorithm that sums the same costs in another order,
#: tight enough that a reshaped, swapped or invented objective never passes.
FRONT_RTOL = 1e-6
FRONT_ATOL = 1e-9


@dataclass(frozen=True)
class Budget:
    """How long a run may go, in exactly one of three kinds.

    * ``Budget(generations=G)``: G generations (iterations, rounds, steps:
      what the algorithm calls one step of its loop), a positive integer.
    * ``Budget(evaluations=E)``: E evaluations, counted by
      :class:`~pathbench.problem.CountingProblem` (never by the algorithm
      itself) and never exceeded: :meth:`Algorithm.run` raises
      :class:`BudgetExceeded` for a run that spends more.
    * ``Budget(seconds=S)``: S CPU seconds of the run, a positive finite
      number, read from :meth:`CountingProblem.cpu_time` (the CPU of the
      algorithm's process from the start of the run, and of the child
      processes the run waited for). An algorithm checks it once per
      generation or step (:meth:`exhausted`), so a run may overrun it by at
      most one of them. Such a run depends on the machine; the other two
      kinds do not.
    """

    generations: int | None = None
    evaluations: int | None = None
    seconds: float | None = None

    def __post_init__(self):
        given = [
            (kind, v)
            for kind, v in (
                ("generations", self.generations),
                ("evaluations", self.evaluations),
                ("seconds", self.seconds),
            )
            if v is not None
        ]
        if len(given) != 1:
            raise ValueError(
                "Budget takes exactly one of generations=…, evaluations=… or seconds=…"
            )
        ((kind, value),) = given
        if kind == "seconds":
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float, np.integer, np.floating))
                or not math.isfinite(value)
                or value <= 0
            ):
                raise ValueError(f"Budget seconds must be a positive finite number, got {value!r}")
            object.__setattr__(self, "seconds", float(value))
        elif isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"Budget {kind} must be a positive integer, got {value!r}")

    @property
    def kind(self) -> str:
        """``"generations"``, ``"evaluations"`` or ``"seconds"``."""
        if self.generations is not None:
            return "generations"
        return "evaluations" if self.evaluations is not None else "seconds"

    @property
    def value(self) -> int | float:
        """The count of generations or evaluations (an int), or the CPU seconds (a float)."""
        if self.seconds is not None:
            return float(self.seconds)
        value = self.generations if self.generations is not None else self.evaluations
        assert value is not None  # exactly one of the three, by __post_init__
        return int(value)

    def exhausted(self, problem: CountingProblem, generations: int = 0) -> bool:
        """Whether a run on ``problem`` (the counting wrapper :meth:`Algorithm.run` passes
        to ``_run``) has spent this budget after ``generations`` generations: its
        evaluations, its CPU seconds or its generations, by kind. Called once per
        generation or step, it keeps a run within one of them of the budget."""
        if self.evaluations is not None:
            return problem.count >= self.evaluations
        if self.seconds is not None:
            return problem.cpu_time() >= self.seconds
        assert self.generations is not None
        return generations >= self.generations

    def as_dict(self) -> dict[str, int | float]:
        """``{kind: value}``, which :meth:`from_dict` reads back."""
        return {self.kind: self.value}

    @classmethod
    def from_dict(cls, data: Mapping[str, int | float]) -> Budget:
        """The budget of ``{kind: value}`` (what :meth:`as_dict` gives)."""
        if not isinstance(data, Mapping) or len(data) != 1:
            raise ValueError(f"a budget is one {{kind: value}} pair, got {data!r}")
        ((kind, value),) = data.items()
        if kind not in ("generations", "evaluations", "seconds"):
            raise ValueError(
                f"unknown budget kind {kind!r}; known: generations, evaluations, seconds"
            )
        return cls(**{kind: value})  # type: ignore[arg-type]

    def __str__(self) -> str:
        if self.seconds is not None:
            return f"{self.seconds:g} seconds"
        return f"{self.value} {self.kind}"


@dataclass(frozen=True)
class Generation:
    """One generation of a run, as recorded in the history.

    ``F`` holds the objective vectors of the feasible non-dominated solutions
    the algorithm knew at the end of the generation (its feasible archive, or
    the feasible non-dominated members of its population); ``n_evals`` is
    cumulative; ``info`` carries algorithm-specific numbers (archive sizes);
    ``cpu_time`` is the run's CPU seconds at the end of the generation
    (:meth:`CountingProblem.cpu_time`), cumulative too. A plugin fills it
    in; :meth:`Algorithm.run` stamps the generations it reports through
    the callback and left without one.
    """

    index: int
    n_evals: int
    F: np.ndarray
    info: Mapping[str, float] = field(default_factory=dict)
    cpu_time: float | None = None


@dataclass
class RunResult:
    """The outcome of one run: the final feasible front and how it was reached."""

    X: np.ndarray
    F: np.ndarray
    n_evals: int = 0
    wall_time: float = 0.0
    #: CPU seconds of the run (see :meth:`CountingProblem.cpu_time`), filled in by
    #: :meth:`Algorithm.run`: not the set-up before it, not the check of the front.
    cpu_time: float = 0.0
    history: list[Generation] = field(default_factory=list)
    budget: Budget | None = None
    n_generations: int = 0
    info: dict[str, Any] = field(default_factory=dict)
    #: Evaluations spent by :meth:`Algorithm.run` re-evaluating the returned
    #: front (not charged to the budget, not part of ``n_evals``).
    n_check_evals: int = 0

    @property
    def empty(self) -> bool:
        return self.F.shape[0] == 0


class BudgetExceeded(RuntimeError):
    """An algorithm spent more evaluations than its budget allowed."""


Callback = Callable[[Generation], Any]


class _Declared(abc.ABCMeta):
    """The metaclass of :class:`Algorithm`: every construction checks the parameters first."""

    def __call__(cls, *args: Any, **kwargs: Any) -> Any:
        check = getattr(cls, "check_parameters", None)
        if check is not None:
            check(_given(cls, args, kwargs))
        return super().__call__(*args, **kwargs)

    @property
    def __signature__(cls) -> inspect.Signature:
        # What inspect.signature(cls) gives: the constructor's parameters, as for any
        # class (without this, the signature of __call__ above, *args and **kwargs).
        sig = init_signature(cls)
        return sig.replace(parameters=list(sig.parameters.values())[1:])


_SIGNATURES: weakref.WeakKeyDictionary[type, tuple[Any, inspect.Signature]] = (
    weakref.WeakKeyDictionary()
)


def init_signature(cls: type) -> inspect.Signature:
    """``inspect.signature(cls.__init__)``, kept per class while ``__init__`` and its
    ``__signature__`` stay the same objects (a construction reads it several times)."""
    init = cls.__init__  # type: ignore[misc]
    key = (init, getattr(init, "__signature__", None))
    cached = _SIGNATURES.get(cls)
    if cached is not None and cached[0][0] is key[0] and cached[0][1] is key[1]:
        return cached[1]
    sig = inspect.signature(init)
    _SIGNATURES[cls] = (key, sig)
    return sig


def _given(cls: type, args: tuple, kwargs: dict[str, Any]) -> dict[str, Any]:
    """The constructor's arguments by name (``**kwargs`` spread out, ``self`` left out)."""
    sig = init_signature(cls)
    try:
        bound = sig.bind(None, *args, **kwargs).arguments
    except TypeError:
        return dict(kwargs)  # an unknown keyword is named by the check; the rest, by Python
    given: dict[str, Any] = {}
    for i, (name, value) in enumerate(bound.items()):
        kind = sig.parameters[name].kind
        if i == 0 or kind is inspect.Parameter.VAR_POSITIONAL:
            continue
        if kind is inspect.Parameter.VAR_KEYWORD:
            given.update(value)
        else:
            given[name] = value
    return given


class Algorithm(abc.ABC, metaclass=_Declared):
    """Base class of every algorithm plugin.

    Subclasses declare their parameters as keyword arguments of ``__init__``
    with defaults, and what each may be in :attr:`parameter_constraints`;
    ``__init__`` stores each under its own name, and :meth:`_run` does the
    work. The parameters are checked before ``__init__`` runs, on every
    construction (directly, by the registry, in a worker), by
    :meth:`check_parameters`; a rule between parameters goes in
    :meth:`check_parameter_relations`. The first line of the class docstring
    is the one-line description shown by ``pathbench list``.
    """

    name: ClassVar[str] = ""
    #: Whether a run's front depends on nothing but the problem, the budget and the
    #: parameters (never on the seed): a study then runs it once per problem, budget and
    #: parameter set, and the conformance suite checks the claim (two seeds, one front).
    deterministic: ClassVar[bool] = False
    #: What one evaluation of this algorithm counts, for views that compare evaluations
    #: only among algorithms that count the same thing.
    cost_unit: ClassVar[str] = "problem evaluations"
    #: What each parameter of ``__init__`` may be, by name (see :mod:`pathbench.params`).
    #: The conformance suite refuses a plugin that takes a parameter it does not declare.
    parameter_constraints: ClassVar[Mapping[str, Constraint]] = {}

    # -- parameters -------------------------------------------------------
    @classmethod
    def parameter_defaults(cls) -> dict[str, Any]:
        """The default of each parameter of ``__init__`` that has one."""
        names = set(cls.parameter_names())
        return {
            p.name: p.default
            for p in init_signature(cls).parameters.values()
            if p.name in names and p.default is not p.empty
        }

    @classmethod
    def check_parameters(cls, values: Mapping[str, Any]) -> None:
        """Refuse, with a ValidationError naming each, the parameters ``values`` gets wrong.

        ``values`` are the parameters given to the constructor; the others
        take their defaults. Unknown names are refused with the closest known
        one (unless ``__init__`` takes ``**kwargs``), each declared parameter
        is checked against its constraint, and then, if all passed, the
        relations between them.
        """
        takes_any = any(p.kind is p.VAR_KEYWORD for p in init_signature(cls).parameters.values())
        validate_params(
            cls.parameter_constraints,
            {**cls.parameter_defaults(), **values},
            where=cls.name or cls.__name__,
            known=None if takes_any else cls.parameter_names(),
            relations=cls.check_parameter_relations,
        )

    @classmethod
    def check_parameter_relations(cls, params: Mapping[str, Any]) -> list[str]:
        """Sentences refusing what no single parameter's constraint can say (none by default).

        Called with every parameter's value once each has passed its own
        constraint; a subclass returns, e.g., ``["w_min (0.9) must not exceed
        w_max (0.4)"]`` for a range given backwards.
        """
        return []

    @classmethod
    def parameter_names(cls) -> list[str]:
        sig = init_signature(cls)
        return [
            p.name
            for p in sig.parameters.values()
            if p.name != "self" and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)
        ]

    @property
    def params(self) -> dict[str, Any]:
        """The parameters this algorithm was constructed with."""
        return {name: getattr(self, name) for name in self.parameter_names()}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"

    # -- running ----------------------------------------------------------
    def default_budget(self, problem: Problem) -> Budget:
        """The budget used when ``run`` is given none.

        The one a plugin registered for the problem's kind
        (:meth:`~pathbench.registry.Registry.add_default_budget`), else the
        evaluations of a population of 50 over the problem's
        ``default_generations``, else
        :data:`~pathbench.extensions.DEFAULT_EVALUATIONS`.
        """
        from .extensions import DEFAULT_EVALUATIONS, default_budget_of

        registered = default_budget_of(problem)
        if registered is not None:
            return registered
        generations = getattr(problem, "default_generations", None)
        return Budget(evaluations=50 * int(generations) if generations else DEFAULT_EVALUATIONS)

    def run(
        self,
        problem: Problem,
        *,
        seed: int,
        budget: Budget | None = None,
        callback: Callback | None = None,
    ) -> RunResult:
        """Run once on ``problem`` with all randomness drawn from ``seed``."""
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        if budget is None:
            budget = self.default_budget(problem)
        elif not isinstance(budget, Budget):
            raise TypeError(f"budget must be a pathbench.Budget, got {type(budget).__name__}")
        if isinstance(problem, WarmsUp):
            problem.warm_up()  # what its evaluation loads once per process, before the clocks
        self.warm_up(problem)
        counted = CountingProblem(problem)
        rng = np.random.default_rng(seed)

        def stamp(generation: Generation) -> Any:
            # A generation reported without its CPU time gets the clock's reading now
            # (Generation is frozen for its readers; this is its one late field).
            if generation.cpu_time is None:
                object.__setattr__(generation, "cpu_time", counted.cpu_time())
            return callback(generation) if callback is not None else None

        with heap_frozen():
            start = time.perf_counter()
            counted.start_clock()
            result = self._run(counted, rng=rng, seed=int(seed), budget=budget, callback=stamp)
            cpu = counted.cpu_time()
            wall = time.perf_counter() - start
        if budget.evaluations is not None and counted.count > budget.evaluations:
            raise BudgetExceeded(
                f"{self.name}: spent {counted.count} evaluations, budget was {budget.evaluations}"
            )
        check_history(result.history, counted.count, who=self.name)
        result.n_evals = counted.count
        result.wall_time = wall
        result.cpu_time = cpu
        result.budget = budget
        # Through the problem itself, past any counting wrapper (the caller's
        # too): the check is not charged to the budget nor to any count.
        inner = problem
        while isinstance(inner, CountingProblem):
            inner = inner.inner
        result.X, result.F = check_front(inner, result.X, result.F, who=self.name)
        result.n_check_evals = int(result.X.shape[0])
        return result

    def warm_up(self, problem: Problem) -> None:
        """Load what this algorithm's first run in a process would load on ``problem``
        (compiled code, say), so that no run's clocks pay for it: :meth:`run` calls it
        before it starts them. Nothing by default; it must not evaluate the problem in a
        way a run depends on, and should return at once when already done."""

    @abc.abstractmethod
    def _run(
        self,
        problem: CountingProblem,
        *,
        rng: np.random.Generator,
        seed: int,
        budget: Budget,
        callback: Callback | None,
    ) -> RunResult:
        """Do the run. ``problem.count`` is the number of evaluations spent so far and
        ``problem.cpu_time()`` the run's CPU seconds; ``budget.exhausted(problem, g)``
        says whether the budget, of whichever kind, is spent after ``g`` generations.

        Call ``callback`` (never None here) with each generation as it ends. Return a
        :class:`RunResult` with the final feasible front (``X``, ``F``), the history
        and the number of generations; ``n_evals``, ``wall_time``, ``cpu_time`` and
        ``budget`` are filled in by :meth:`run`.
        """


_frozen_lock = threading.Lock()
_frozen_depth = 0
_froze = False


@contextlib.contextmanager
def heap_frozen() -> Iterator[None]:
    """While a run's clocks run, the objects that existed before it are out of the garbage
    collector's reach (:func:`gc.freeze`; back with :func:`gc.unfreeze` when it ends).

    A full collection during a run then scans what the run made, not the worker's
    long-lived heap (its cached problems, its modules): one over 47,000 objects took
    0.08 s of CPU, charged to whichever run it fell in, past its seconds budget.
    Nested and concurrent runs share one freeze (the last to end lifts it). Freezing
    and unfreezing move lists and cost no scan; nothing is collected that would not
    be, only later. A process that froze objects itself (before forking, say) or
    runs without the collector is left as it is.
    """
    global _frozen_depth, _froze
    with _frozen_lock:
        if _frozen_depth == 0:
            _froze = gc.isenabled() and gc.get_freeze_count() == 0
            if _froze:
                gc.freeze()
        _frozen_depth += 1
    try:
        yield
    finally:
        with _frozen_lock:
            _frozen_depth -= 1
            if _frozen_depth == 0 and _froze:
                gc.unfreeze()
                _froze = False


def check_history(history, counted: int, *, who: str = "the algorithm") -> None:
    """Refuse a history whose evaluations disagree with the ``counted`` total.

    Each generation's cumulative ``n_evals`` must be an integer, never below the
    one before it, never above ``counted``, and the last one must equal
    ``counted`` (an empty history says nothing and passes). Otherwise
    :class:`~pathbench.errors.InvalidHistory` names the first generation at fault.
    """
    previous = 0
    for i, generation in enumerate(history):
        n = generation.n_evals
        if isinstance(n, bool) or not (
            isinstance(n, (int, np.integer)) or (isinstance(n, float) and n.is_integer())
        ):
            raise InvalidHistory(
                f"{who}: history generation {i} gives n_evals = {n!r}, not an integer"
            )
        if n < previous:
            raise InvalidHistory(
                f"{who}: history generation {i} gives {int(n)} evaluations, fewer than the "
                f"{previous} of the generation before (n_evals is cumulative)"
            )
        if n > counted:
            raise InvalidHistory(
                f"{who}: history generation {i} gives {int(n)} evaluations, more than the "
                f"{counted} the run spent"
            )
        previous = int(n)
    if history and previous != counted:
        raise InvalidHistory(
            f"{who}: the history's last generation gives {previous} evaluations, but the run "
            f"spent {counted}"
        )


def _row(values: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.10g}" for v in values) + "]"


def check_front(
    problem: Problem, X, F, *, who: str = "the algorithm"
) -> tuple[np.ndarray, np.ndarray]:
    """``(X, F)`` as float arrays of shape ``(N, n_var)`` and ``(N, n_obj)`` once confirmed.

    A final front is confirmed when its arrays have exactly those shapes (an
    empty front may be given as any empty array; nothing is reshaped), every
    value is finite, every ``X`` lies within the problem's bounds, evaluating
    ``X`` through ``problem`` reproduces ``F`` (within :data:`FRONT_RTOL` and
    :data:`FRONT_ATOL`) and finds every point feasible, and no point of ``F``
    is Pareto-dominated by another (equal points may repeat). Otherwise
    :class:`~pathbench.errors.InvalidFront` names the first fault found.
    The re-evaluation costs ``N`` evaluations of ``problem``.
    """
    from .dominance import dominates

    n_var, n_obj = problem.n_var, problem.n_obj
    X, F = np.asarray(X, dtype=float), np.asarray(F, dtype=float)
    if X.size == 0 and F.size == 0:
        return np.empty((0, n_var)), np.empty((0, n_obj))
    if (
        X.ndim != 2
        or F.ndim != 2
        or X.shape[1] != n_var
        or F.shape[1] != n_obj
        or (X.shape[0] != F.shape[0])
    ):
        raise InvalidFront(
            f"{who} returned a front with X of shape {X.shape} and F of shape {F.shape}; "
            f"expected (N, {n_var}) and (N, {n_obj}) with the same N"
        )
    bad = ~np.all(np.isfinite(F), axis=1)
    if np.any(bad):
        rows = np.flatnonzero(bad)
        raise InvalidFront(
            f"{who} returned a front with non-finite objectives (NaN or inf) in {rows.size} "
            f"of {F.shape[0]} rows, first at row {rows[0]}: {F[rows[0]].tolist()}"
        )
    bad = ~np.all(np.isfinite(X), axis=1)
    if np.any(bad):
        row = int(np.flatnonzero(bad)[0])
        raise InvalidFront(f"{who} returned non-finite decision vectors, first at row {row}")
    xl, xu = np.asarray(problem.xl, dtype=float), np.asarray(problem.xu, dtype=float)
    slack = 1e-9 * np.maximum(xu - xl, 1.0)
    outside = np.any((X < xl - slack) | (X > xu + slack), axis=1)
    if np.any(outside):
        row = int(np.flatnonzero(outside)[0])
        raise InvalidFront(
            f"{who} returned a front whose X[{row}] lies outside the problem's bounds"
        )
    ev = problem.evaluate(X)
    faults = []
    differ = ~np.all(np.isclose(F, ev.F, rtol=FRONT_RTOL, atol=FRONT_ATOL), axis=1)
    if np.any(differ):
        row = int(np.flatnonzero(differ)[0])
        faults.append(
            f"objectives that its decision vectors do not have in {int(differ.sum())} of "
            f"{F.shape[0]} rows, first F[{row}] = {_row(F[row])} where evaluating X[{row}] "
            f"gives {_row(ev.F[row])}"
        )
    infeasible = ~ev.feasible
    if np.any(infeasible):
        row = int(np.flatnonzero(infeasible)[0])
        faults.append(
            f"{int(infeasible.sum())} infeasible point(s) of {F.shape[0]}, first X[{row}] "
            f"(constraint violation {ev.violation[row]:.6g})"
        )
    for i in range(F.shape[0]):  # one row at a time: fronts are small, memory stays O(N)
        by = dominates(F, F[i])
        if np.any(by):
            j = int(np.flatnonzero(by)[0])
            faults.append(
                f"dominated points, first F[{i}] = {_row(F[i])} dominated by F[{j}] = {_row(F[j])}"
            )
            break
    if faults:
        raise InvalidFront(f"{who} returned a front with " + "; and ".join(faults))
    return X, F
