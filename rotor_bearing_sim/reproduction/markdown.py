"""The Markdown of the reproduction report: a report :class:`Section` and its tables."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from .checks import Check


@dataclass
class Section:
    """One item of the report: its title, Markdown lines and the summary checks."""

    title: str
    body: list[str] = field(default_factory=list)
    checks: tuple[Check, ...] = ()


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> list[str]:
    """A markdown table (a '|' inside a cell is escaped)."""
    def line(cells) -> str:
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"

    return [line(header), "|" + "---|" * len(header)] + [line(row) for row in rows] + [""]


def mark(ok: bool | None) -> str:
    return {True: "yes", False: "**no**", None: "–"}[ok]


def statements_table(statements: Sequence[Check], what: str = "statement",
                     reference: str = "paper") -> list[str]:
    return table([what, reference, "ours", "agrees"],
                 [[s.name, s.paper, s.ours, "" if s.passed is None else mark(s.passed)]
                  for s in statements])
