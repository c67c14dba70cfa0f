"""The records of ``graindem verify``: a test (:class:`Record`) and its checked quantities (:class:`Check`,
:class:`Bound`)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass
class Check:
    """One checked quantity."""

    quantity: str
    measured: float
    expected: float
    tolerance: float  # on |rel_error|, or on the sign for qualitative checks (tolerance 0)
    qualitative: bool = False

    @property
    def rel_error(self) -> float:
        if self.qualitative:
            return math.nan
        return self.measured / self.expected - 1.0 if self.expected else math.inf

    @property
    def passed(self) -> bool:
        if self.qualitative:
            return math.copysign(1.0, self.measured) == math.copysign(1.0, self.expected)
        return abs(self.rel_error) <= self.tolerance

    def as_dict(self) -> dict:
        return {"quantity": self.quantity, "measured": self.measured, "expected": self.expected,
                "rel_error": self.rel_error, "tolerance": self.tolerance, "qualitative": self.qualitative,
                "passed": self.passed}


@dataclass
class Record:
    """One verification test."""

    name: str
    title: str
    checks: list[Check] = field(default_factory=list)
    figure: str = ""
    notes: str = ""
    seconds: float = 0.0

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def as_dict(self) -> dict:
        return {"name": self.name, "title": self.title, "passed": self.passed, "figure": self.figure,
                "notes": self.notes, "seconds": self.seconds, "checks": [c.as_dict() for c in self.checks]}


@dataclass
class Bound(Check):
    """A check that a value stays within a bound: ``measured <= expected`` (``upper``) or ``>=``."""

    upper: bool = True

    @property
    def rel_error(self) -> float:
        return math.nan

    @property
    def passed(self) -> bool:
        return self.measured <= self.expected if self.upper else self.measured >= self.expected


__all__ = ["Bound", "Check", "Record"]
