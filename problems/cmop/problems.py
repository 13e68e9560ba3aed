"""The constrained bi-objective test problems of the family, each a small vectorised class.

Every problem minimises both objectives; a row is feasible iff every ``G <= 0``
(a constraint ``c(x) >= 0`` of the literature is stored as ``G = -c``; BNH's and
OSY's are divided by their constants, as in pymoo, the others are as defined).
"""

from __future__ import annotations

import abc
import math
from types import MappingProxyType

import numpy as np

from pathbench import Evaluation, Problem

__all__ = [
    "CMOP",
    "BNH",
    "SRN",
    "TNK",
    "OSY",
    "CTP1",
    "CTP2",
    "CTP3",
    "CTP4",
    "CTP5",
    "CTP6",
    "CTP7",
    "CTP8",
    "PROBLEMS",
]


class CMOP(Problem):
    """A constrained bi-objective test problem of fixed size over a box."""

    objective_labels = ("f1", "f2")
    #: The bounds of the box, one value per variable.
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    n_constr = 0

    def __init__(self) -> None:
        self.xl = np.asarray(self.lower, dtype=float)
        self.xu = np.asarray(self.upper, dtype=float)
        self.n_var = int(self.xl.size)
        self.parameters = MappingProxyType({})

    def _evaluate(self, X: np.ndarray) -> Evaluation:
        F, G = self.objectives_constraints(X)
        return Evaluation(F, G)

    @abc.abstractmethod
    def objectives_constraints(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(F, G)`` of a validated batch ``X``."""


class BNH(CMOP):
    """BNH (Binh & Korn 1997): two variables, two constraints, a convex connected front."""

    name = "bnh"
    lower, upper = (0.0, 0.0), (5.0, 3.0)
    n_constr = 2

    def objectives_constraints(self, X):
        x1, x2 = X[:, 0], X[:, 1]
        F = np.column_stack([4 * x1**2 + 4 * x2**2, (x1 - 5) ** 2 + (x2 - 5) ** 2])
        G = np.column_stack(
            [((x1 - 5) ** 2 + x2**2 - 25) / 25, (7.7 - (x1 - 8) ** 2 - (x2 + 3) ** 2) / 7.7]
        )
        return F, G


class SRN(CMOP):
    """SRN (Srinivas & Deb 1994): two variables, two constraints, a front cut by a constraint."""

    name = "srn"
    lower, upper = (-20.0, -20.0), (20.0, 20.0)
    n_constr = 2

    def objectives_constraints(self, X):
        x1, x2 = X[:, 0], X[:, 1]
        F = np.column_stack([2 + (x1 - 2) ** 2 + (x2 - 1) ** 2, 9 * x1 - (x2 - 1) ** 2])
        G = np.column_stack([x1**2 + x2**2 - 225, x1 - 3 * x2 + 10])
        return F, G


class TNK(CMOP):
    """TNK (Tanaka et al. 1995): the front lies on a wavy constraint boundary, in pieces."""

    name = "tnk"
    lower, upper = (0.0, 0.0), (math.pi, math.pi)
    n_constr = 2

    def objectives_constraints(self, X):
        x1, x2 = X[:, 0], X[:, 1]
        # arctan(x1 / x2) of the definition, also where x2 = 0 (the angle is then pi / 2).
        angle = np.arctan2(x1, x2)
        G = np.column_stack(
            [
                1 + 0.1 * np.cos(16 * angle) - x1**2 - x2**2,
                2 * ((x1 - 0.5) ** 2 + (x2 - 0.5) ** 2) - 1,
            ]
        )
        return X.copy(), G


class OSY(CMOP):
    """OSY (Osyczka & Kundu 1995): six variables, six constraints, a front of five pieces."""

    name = "osy"
    lower = (0.0, 0.0, 1.0, 0.0, 1.0, 0.0)
    upper = (10.0, 10.0, 5.0, 6.0, 5.0, 10.0)
    n_constr = 6

    def objectives_constraints(self, X):
        x1, x2, x3, x4, x5, x6 = X.T
        f1 = -(25 * (x1 - 2) ** 2 + (x2 - 2) ** 2 + (x3 - 1) ** 2 + (x4 - 4) ** 2 + (x5 - 1) ** 2)
        f2 = (X**2).sum(axis=1)
        c = np.column_stack(
            [
                (x1 + x2 - 2) / 2,
                (6 - x1 - x2) / 6,
                (2 - x2 + x1) / 2,
                (2 - x1 + 3 * x2) / 2,
                (4 - (x3 - 3) ** 2 - x4) / 4,
                ((x5 - 3) ** 2 + x6 - 4) / 4,
            ]
        )
        return np.column_stack([f1, f2]), -c


def _ctp1_constants(count: int) -> tuple[np.ndarray, np.ndarray]:
    """``(a, b)`` of CTP1's ``count`` constraints, by the construction of Deb et al. (2001):
    each boundary ``a_j exp(-b_j f1)`` meets the one before halfway to the front at
    ``f1 = j / (count + 1)`` (for two: a = 0.858, 0.728; b = 0.541, 0.295)."""
    a, b = [1.0], [1.0]
    step = 1.0 / (count + 1)
    for j in range(count):
        at = (j + 1) * step
        beta = a[j] * math.exp(-b[j] * at)
        a.append((a[j] + beta) / 2)
        b.append(-math.log(beta / a[j + 1]) / at)
    return np.asarray(a[1:]), np.asarray(b[1:])


class CTP1(CMOP):
    """CTP1 (Deb, Pratap & Meyarivan 2001): the front follows two constraint boundaries in part."""

    name = "ctp1"
    lower, upper = (0.0, 0.0), (1.0, 1.0)
    n_constr = 2
    a, b = _ctp1_constants(2)

    def objectives_constraints(self, X):
        f1 = X[:, 0]
        g = 1 + X[:, 1:].sum(axis=1)
        f2 = g * np.exp(-f1 / g)
        G = self.a * np.exp(-np.outer(f1, self.b)) - f2[:, None]
        return np.column_stack([f1, f2]), G


class _CTP(CMOP):
    """A CTP problem of Deb, Pratap & Meyarivan (2001) with the constraint family
    ``cos t (f2 - e) - sin t f1 >= a |sin(b pi (sin t (f2 - e) + cos t f1) ** c)| ** d``."""

    lower, upper = (0.0, 0.0), (1.0, 1.0)
    n_constr = 1
    #: ``(theta, a, b, c, d, e)`` of each constraint.
    shapes: tuple[tuple[float, float, float, float, float, float], ...] = ()

    def objectives_constraints(self, X):
        f1 = X[:, 0]
        g = 1 + X[:, 1:].sum(axis=1)
        f2 = g * (1 - np.sqrt(f1 / g))
        G = np.column_stack([ctp_constraint(f1, f2, *shape) for shape in self.shapes])
        return np.column_stack([f1, f2]), G


def ctp_constraint(f1, f2, theta, a, b, c, d, e) -> np.ndarray:
    """``G`` of one CTP constraint: ``a |sin(b pi v ** c)| ** d - u`` (feasible iff ``<= 0``)."""
    u = math.cos(theta) * (f2 - e) - math.sin(theta) * f1
    v = math.sin(theta) * (f2 - e) + math.cos(theta) * f1
    return a * np.abs(np.sin(b * math.pi * v**c)) ** d - u


class CTP2(_CTP):
    """CTP2: a front of disconnected segments on the constraint boundary."""

    name = "ctp2"
    shapes = ((-0.2 * math.pi, 0.2, 10.0, 1.0, 6.0, 1.0),)


class CTP3(_CTP):
    """CTP3: CTP2 with the feasible patches shrunk to single front points."""

    name = "ctp3"
    shapes = ((-0.2 * math.pi, 0.1, 10.0, 1.0, 0.5, 1.0),)


class CTP4(_CTP):
    """CTP4: CTP3 with deep, narrow feasible tunnels to the front points."""

    name = "ctp4"
    shapes = ((-0.2 * math.pi, 0.75, 10.0, 1.0, 0.5, 1.0),)


class CTP5(_CTP):
    """CTP5: CTP3 with front points spaced unevenly (c = 2)."""

    name = "ctp5"
    shapes = ((-0.2 * math.pi, 0.1, 10.0, 2.0, 0.5, 1.0),)


class CTP6(_CTP):
    """CTP6: infeasible bands across the objective space in front of a connected front."""

    name = "ctp6"
    upper = (1.0, 20.0)
    shapes = ((0.1 * math.pi, 40.0, 0.5, 1.0, 2.0, -2.0),)


class CTP7(_CTP):
    """CTP7: the unconstrained front cut into disconnected pieces."""

    name = "ctp7"
    shapes = ((-0.05 * math.pi, 40.0, 5.0, 1.0, 6.0, 0.0),)


class CTP8(_CTP):
    """CTP8: CTP6's bands and CTP7's cuts together, two constraints."""

    name = "ctp8"
    upper = (1.0, 20.0)
    n_constr = 2
    shapes = (
        (0.1 * math.pi, 40.0, 0.5, 1.0, 2.0, -2.0),
        (-0.05 * math.pi, 40.0, 2.0, 1.0, 6.0, 0.0),
    )


#: Every problem class of the family by registered name.
PROBLEMS: dict[str, type[CMOP]] = {
    cls.name: cls for cls in (BNH, SRN, TNK, OSY, CTP1, CTP2, CTP3, CTP4, CTP5, CTP6, CTP7, CTP8)
}
