"""The progress of a study on stderr: cases done / total, throughput (cases per minute) and
the time left, redrawn in place on a terminal, else a plain line now and then."""
from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 30
#: seconds between lines when stderr is not a terminal (and between redraws on one)
LINE_PERIOD_S = 10.0
REDRAW_PERIOD_S = 0.5


def clock(seconds: float) -> str:
    """``1:02:03`` or ``2:03``."""
    s = int(round(seconds))
    h, m = divmod(s // 60, 60)
    return f"{h}:{m:02d}:{s % 60:02d}" if h else f"{m}:{s % 60:02d}"


class Progress:
    """``update(done)`` after each case; ``total`` cases of which ``before`` were done by an
    earlier run (not counted in the throughput)."""

    def __init__(self, prog: str, total: int, before: int = 0, stream: TextIO | None = None):
        self.prog = prog
        self.total = total
        self.before = before
        self.stream = stream if stream is not None else sys.stderr
        self.tty = self.stream.isatty()
        self.start = time.perf_counter()
        self.last = -float("inf")
        self.shown = False

    def line(self, done: int) -> str:
        elapsed = time.perf_counter() - self.start
        new = done - self.before
        rate = 60.0 * new / elapsed if elapsed > 0.0 and new else 0.0
        eta = clock(60.0 * (self.total - done) / rate) if rate else "?"
        filled = BAR_WIDTH * done // max(1, self.total)
        return (f"{self.prog}: [{'#' * filled}{'.' * (BAR_WIDTH - filled)}] {done}/{self.total} "
                f"cases, {rate:.1f} cases/min, ETA {eta}")

    def update(self, done: int) -> None:
        now = time.perf_counter()
        final = done >= self.total
        if now - self.last < (REDRAW_PERIOD_S if self.tty else LINE_PERIOD_S) and not final:
            return
        self.last = now
        self.shown = True
        # on a terminal: back to the line's start, the line, the rest of the old one cleared
        self.stream.write(f"\r{self.line(done)}\x1b[K" if self.tty else self.line(done) + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.shown and self.tty:
            self.stream.write("\n")
            self.stream.flush()
