"""The pymoo algorithms offered by name, each with its parameters spelled out.

Every class declares what its parameters may be in
``parameter_constraints`` (checked by :class:`pathbench.Algorithm` on every
construction), stores them in ``__init__`` and builds a fresh pymoo
algorithm in ``_pymoo_algorithm``; pymoo is imported only when a run
starts, so listing the plugins stays fast. To offer another pymoo
algorithm, subclass :class:`~.adapter.PymooAlgorithm` the same way (or, for
a genetic algorithm with SBX and polynomial mutation, ``_GeneticAlgorithm``
with ``pymoo_class`` naming it) and add the class to :data:`ALGORITHMS`.

Left out on purpose (pymoo 0.6.2): MOEA/D refuses constrained problems;
NSGA-III and U-NSGA-III break ties between equally infeasible solutions with
an unseeded generator, so a seed does not fix their run; AGE-MOEA needs
numba, which is not a dependency.

Every algorithm takes ``init``: ``random`` (pymoo's uniform sampling, the
default) or ``seeded`` (the problem's ``seed_paths``; see ``sampling``).
"""

from __future__ import annotations

import importlib
import itertools
from typing import ClassVar

import numpy as np

from pathbench.params import Boolean, Optional, Options, Real, Size
from pathbench.warmstart import INITS

from .adapter import PymooAlgorithm
from .sampling import sampling_options

__all__ = ["NSGA2", "SMSEMOA", "SPEA2", "RVEA", "GDE3", "MOPSOCD", "CMOPSO", "ALGORITHMS"]


def _variation(crossover_prob, crossover_eta, mutation_eta) -> dict:
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM

    return {
        "crossover": SBX(prob=float(crossover_prob), eta=float(crossover_eta)),
        "mutation": PM(eta=float(mutation_eta)),
    }


def _reference_directions(n_obj: int, n_points: int) -> np.ndarray:
    """``n_points`` evenly spread weight vectors (exactly ``n_points`` for two objectives)."""
    from pymoo.util.ref_dirs import get_reference_directions

    if n_obj == 2:
        return get_reference_directions("das-dennis", 2, n_partitions=n_points - 1)
    return get_reference_directions("energy", n_obj, n_points, seed=1)


#: The largest population (and offspring, archive or elite) a pymoo algorithm accepts:
#: pymoo's non-dominated sorting holds a matrix of every pair of the merged parents and
#: offspring, so 2,000 of each are 16 million pairs (a few hundred MB), and the memory grows
#: with the square of the size (a population of 10^8 asked for 6.7 GiB before its first
#: generation).
POPULATION_LIMIT = 2_000

#: The parameters of the genetic algorithms, declared once (each class takes some of them).
_GENETIC = {
    "pop_size": Size(ge=2, le=POPULATION_LIMIT),
    "n_offsprings": Optional(Size(le=POPULATION_LIMIT)),
    "crossover_prob": Real(ge=0.0, le=1.0),
    "crossover_eta": Real(gt=0.0),
    "mutation_eta": Real(gt=0.0),
    "normalize": Boolean(),
    "eliminate_duplicates": Boolean(),
    "init": Options(INITS),
}


def _genetic(*names: str) -> dict:
    return {name: _GENETIC[name] for name in names}


class _GeneticAlgorithm(PymooAlgorithm):
    """A pymoo genetic algorithm with SBX crossover and polynomial mutation.

    A subclass names the pymoo class in ``pymoo_class`` (``"module.Class"``,
    imported when a run starts); one with more parameters declares them in
    its own ``__init__`` and ``parameter_constraints``, hands them all to
    :meth:`_store` and adds them to :meth:`_pymoo_options`.
    """

    pymoo_class: ClassVar[str] = ""
    pop_size: int
    crossover_prob: float
    crossover_eta: float
    mutation_eta: float
    eliminate_duplicates: bool
    init: str
    parameter_constraints = _genetic(
        "pop_size",
        "crossover_prob",
        "crossover_eta",
        "mutation_eta",
        "eliminate_duplicates",
        "init",
    )

    def __init__(
        self,
        *,
        pop_size: int = 50,
        crossover_prob: float = 0.9,
        crossover_eta: float = 15.0,
        mutation_eta: float = 20.0,
        eliminate_duplicates: bool = True,
        init: str = "random",
    ):
        self._store(
            pop_size=pop_size,
            crossover_prob=crossover_prob,
            crossover_eta=crossover_eta,
            mutation_eta=mutation_eta,
            eliminate_duplicates=eliminate_duplicates,
            init=init,
        )

    def _store(self, **params) -> None:
        """Store each parameter under its name (checked already, by the declarations)."""
        for name, value in params.items():
            setattr(self, name, value)

    def _pymoo_options(self) -> dict:
        return {
            "pop_size": int(self.pop_size),
            "eliminate_duplicates": self.eliminate_duplicates,
            **_variation(self.crossover_prob, self.crossover_eta, self.mutation_eta),
        }

    def _pymoo_algorithm(self, problem):
        module, _, cls = self.pymoo_class.rpartition(".")
        options = {**self._pymoo_options(), **sampling_options(self.init, problem, self.name)}
        return getattr(importlib.import_module(module), cls)(**options)


class NSGA2(_GeneticAlgorithm):
    """NSGA-II (pymoo): non-dominated sorting and crowding, SBX and polynomial mutation."""

    name = "nsga2"
    pymoo_class = "pymoo.algorithms.moo.nsga2.NSGA2"


class SMSEMOA(_GeneticAlgorithm):
    """SMS-EMOA (pymoo): survival by least hypervolume contribution, SBX and polynomial mutation."""

    name = "sms-emoa"
    pymoo_class = "pymoo.algorithms.moo.sms.SMSEMOA"
    n_offsprings: int | None
    normalize: bool
    parameter_constraints = _genetic(
        "pop_size",
        "n_offsprings",
        "crossover_prob",
        "crossover_eta",
        "mutation_eta",
        "normalize",
        "eliminate_duplicates",
        "init",
    )

    def __init__(
        self,
        *,
        pop_size: int = 50,
        n_offsprings: int | None = None,
        crossover_prob: float = 0.9,
        crossover_eta: float = 15.0,
        mutation_eta: float = 20.0,
        normalize: bool = True,
        eliminate_duplicates: bool = True,
        init: str = "random",
    ):
        self._store(
            pop_size=pop_size,
            n_offsprings=n_offsprings,
            crossover_prob=crossover_prob,
            crossover_eta=crossover_eta,
            mutation_eta=mutation_eta,
            normalize=normalize,
            eliminate_duplicates=eliminate_duplicates,
            init=init,
        )

    def _pymoo_options(self) -> dict:
        return {
            **super()._pymoo_options(),
            "n_offsprings": None if self.n_offsprings is None else int(self.n_offsprings),
            "normalize": self.normalize,
        }


class SPEA2(_GeneticAlgorithm):
    """SPEA2 (pymoo): strength Pareto fitness, nearest-neighbour density, SBX and PM."""

    name = "spea2"
    pymoo_class = "pymoo.algorithms.moo.spea2.SPEA2"


class RVEA(PymooAlgorithm):
    """RVEA (pymoo): reference vectors with angle-penalised distance, pop_size vectors."""

    name = "rvea"
    parameter_constraints = {
        "init": Options(INITS),
        "pop_size": Size(ge=2, le=POPULATION_LIMIT),
        "alpha": Real(gt=0.0),
        "adapt_freq": Real(gt=0.0, le=1.0),
        "crossover_eta": Real(gt=0.0),
        "mutation_eta": Real(gt=0.0),
    }

    def __init__(
        self,
        *,
        pop_size: int = 50,
        alpha: float = 2.0,
        adapt_freq: float = 0.1,
        crossover_eta: float = 30.0,
        mutation_eta: float = 20.0,
        init: str = "random",
    ):
        self.pop_size = pop_size
        self.alpha = alpha
        self.adapt_freq = adapt_freq
        self.crossover_eta = crossover_eta
        self.mutation_eta = mutation_eta
        self.init = init

    def _pymoo_algorithm(self, problem):
        from pymoo.algorithms.moo.rvea import RVEA as Pymoo

        return Pymoo(
            ref_dirs=_reference_directions(problem.n_obj, int(self.pop_size)),
            alpha=float(self.alpha),
            adapt_freq=float(self.adapt_freq),
            **_variation(1.0, self.crossover_eta, self.mutation_eta),
            **sampling_options(self.init, problem, self.name),
        )


_DE_VARIANTS = [
    f"DE/{base}/{n}/{cross}"
    for base, n, cross in itertools.product(
        ("rand", "best", "current-to-best", "current-to-rand", "ranked"), (1, 2), ("bin", "exp")
    )
]


class GDE3(PymooAlgorithm):
    """GDE3 (pymoo): differential evolution with one-to-one dominance replacement and crowding."""

    name = "gde3"
    parameter_constraints = {
        "init": Options(INITS),
        "pop_size": Size(ge=6, le=POPULATION_LIMIT),
        "variant": Options(_DE_VARIANTS),
        "cr": Real(ge=0.0, le=1.0),
        "scale_low": Real(ge=0.0),
        "scale_high": Real(ge=0.0),
    }

    def __init__(
        self,
        *,
        pop_size: int = 50,
        variant: str = "DE/rand/1/bin",
        cr: float = 0.5,
        scale_low: float = 0.0,
        scale_high: float = 1.0,
        init: str = "random",
    ):
        self.pop_size = pop_size
        self.variant = variant
        self.cr = cr
        self.scale_low = scale_low
        self.scale_high = scale_high
        self.init = init

    @classmethod
    def check_parameter_relations(cls, params) -> list[str]:
        low, high = params["scale_low"], params["scale_high"]
        if low > high:
            return [f"scale_low ({low}) must not exceed scale_high ({high})"]
        return []

    def _pymoo_algorithm(self, problem):
        from pymoo.algorithms.moo.gde3 import GDE3 as Pymoo

        low, high = float(self.scale_low), float(self.scale_high)
        return Pymoo(
            pop_size=int(self.pop_size),
            variant=self.variant,
            CR=float(self.cr),
            F=low if low == high else (low, high),
            **sampling_options(self.init, problem, self.name),
        )


class MOPSOCD(PymooAlgorithm):
    """MOPSO-CD (pymoo): particle swarm with a crowding-distance archive of leaders.

    pymoo's MOPSO-CD ignores constraints in its archive and evaluates one
    extra swarm during setup; both are kept as pymoo does them (the setup
    swarm is counted), and the front returned here holds its feasible members.
    """

    name = "mopso-cd"
    parameter_constraints = {
        "init": Options(INITS),
        "pop_size": Size(ge=2, le=POPULATION_LIMIT),
        "w": Real(ge=0.0),
        "c1": Real(ge=0.0),
        "c2": Real(ge=0.0),
        "max_velocity_rate": Real(gt=0.0, le=1.0),
        "archive_size": Size(le=POPULATION_LIMIT),
    }

    def __init__(
        self,
        *,
        pop_size: int = 50,
        w: float = 0.6,
        c1: float = 2.0,
        c2: float = 2.0,
        max_velocity_rate: float = 0.5,
        archive_size: int = 200,
        init: str = "random",
    ):
        self.pop_size = pop_size
        self.w = w
        self.c1 = c1
        self.c2 = c2
        self.max_velocity_rate = max_velocity_rate
        self.archive_size = archive_size
        self.init = init

    def _pymoo_algorithm(self, problem):
        from pymoo.algorithms.moo.mopso_cd import MOPSO_CD as Pymoo

        return Pymoo(
            pop_size=int(self.pop_size),
            w=float(self.w),
            c1=float(self.c1),
            c2=float(self.c2),
            max_velocity_rate=float(self.max_velocity_rate),
            archive_size=int(self.archive_size),
            **sampling_options(self.init, problem, self.name),
        )


class CMOPSO(PymooAlgorithm):
    """CMOPSO (pymoo): competitive-mechanism particle swarm, elite archive, SPEA2 survival."""

    name = "cmopso"
    parameter_constraints = {
        "init": Options(INITS),
        "pop_size": Size(ge=2, le=POPULATION_LIMIT),
        "max_velocity_rate": Real(gt=0.0, le=1.0),
        "elite_size": Size(le=POPULATION_LIMIT),
        "initial_velocity": Options(("random", "zero")),
        "mutation_rate": Real(ge=0.0, le=1.0),
    }

    def __init__(
        self,
        *,
        pop_size: int = 50,
        max_velocity_rate: float = 0.2,
        elite_size: int = 10,
        initial_velocity: str = "random",
        mutation_rate: float = 0.5,
        init: str = "random",
    ):
        self.pop_size = pop_size
        self.max_velocity_rate = max_velocity_rate
        self.elite_size = elite_size
        self.initial_velocity = initial_velocity
        self.mutation_rate = mutation_rate
        self.init = init

    def _pymoo_algorithm(self, problem):
        from pymoo.algorithms.moo.cmopso import CMOPSO as Pymoo

        return Pymoo(
            pop_size=int(self.pop_size),
            max_velocity_rate=float(self.max_velocity_rate),
            elite_size=int(self.elite_size),
            initial_velocity=self.initial_velocity,
            mutation_rate=float(self.mutation_rate),
            **sampling_options(self.init, problem, self.name),
        )

    def _prepare(self, algorithm, random_state):
        # pymoo truncates the elite archive through a survival called without a
        # random_state, i.e. with an unseeded generator: hand it the run's one.
        truncation = algorithm.elites.truncation
        algorithm.elites.truncation = _SeededTruncation(
            truncation.survival, truncation.problem, random_state
        )


class _SeededTruncation:
    """Archive truncation by a pymoo survival, drawing from a given generator."""

    def __init__(self, survival, problem, random_state):
        self.survival = survival
        self.problem = problem
        self.random_state = random_state

    def __call__(self, sols, k):
        return self.survival.do(self.problem, sols, n_survive=k, random_state=self.random_state)


ALGORITHMS: tuple[type[PymooAlgorithm], ...] = (NSGA2, SMSEMOA, SPEA2, RVEA, GDE3, MOPSOCD, CMOPSO)
