"""The verdicts of the reproduction: a number of ours beside a reference value
(:class:`Comparison`), a check against a statement or a tolerance (:class:`Check`) and the
summary of a list of checks (:func:`held`)."""
from __future__ import annotations

from dataclasses import dataclass

from .text import pct, plural


@dataclass(frozen=True)
class Comparison:
    """One number of ours beside the paper's: ``error_pct`` = 100 (ours − paper)/paper."""

    name: str
    paper: float
    ours: float

    @property
    def error_pct(self) -> float:
        return pct(self.ours, self.paper)


@dataclass(frozen=True)
class Check:
    """A check against the paper or a theory: ``name`` (the statement or quantity), ``paper``
    (the reference value or 'yes', with the tolerance), ``ours`` (what we found, as text) and
    ``passed`` (True / False; None where the reference gives nothing to compare)."""

    name: str
    paper: str
    ours: str
    passed: bool | None


def held(name: str, statements: tuple[Check, ...]) -> Check:
    """The summary check of a list of statements: how many of those with a verdict hold."""
    judged = [s for s in statements if s.passed is not None]
    count = sum(bool(s.passed) for s in judged)
    return Check(name, plural(len(judged), "statement"), f"{count} of {len(judged)} hold",
                 count == len(judged))
