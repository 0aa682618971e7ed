"""The one progress display of long work: a line on stderr with rate and time left."""

from __future__ import annotations

import math
import sys
import time

__all__ = ["Progress"]


class Progress:
    """Progress of ``total`` items on stderr: done/total, rate, seconds left and an
    optional status (``update(n, status=...)``); redrawn in place on a terminal,
    one line every 2 s otherwise (logs stay short)."""

    def __init__(self, total: int, label: str = "evaluations", enabled: bool = True, done: int = 0):
        self.total, self.done, self.label = int(total), int(done), label
        self.start_done = self.done
        self.enabled = enabled and self.total > 0
        self.t0 = time.perf_counter()
        self._last = 0.0
        self.tty = sys.stderr.isatty()
        self.status = ""

    def update(self, n: int, status: str | None = None) -> None:
        self.done += int(n)
        if status is not None:
            self.status = status
        if not self.enabled:
            return
        now = time.perf_counter()
        if not self.tty and now - self._last < 2.0 and self.done < self.total:
            return
        self._last = now
        el = now - self.t0
        rate = (self.done - self.start_done) / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 30
        filled = int(width * min(self.done, self.total) / self.total)
        bar = "#" * filled + "-" * (width - filled)
        msg = (f"[{bar}] {self.done}/{self.total} {self.label}, {rate:.1f}/s, "
               f"{'%.0f' % eta if math.isfinite(eta) else '?'} s left")
        if self.status:
            msg += f", {self.status}"
        end = "\r" if self.tty and self.done < self.total else "\n"
        print(msg, end=end, file=sys.stderr, flush=True)
