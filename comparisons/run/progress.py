"""Progress of many runs on the terminal: the runner's events as one refreshed status line, or as
a line per event off a terminal."""

from __future__ import annotations

import sys


class ProgressPrinter:
    """Progress of the runs on a stream: one refreshed status line on a terminal, else a line per start/finish
    (and per quarter of a long run), so CI logs stay short.

    Use as the ``events`` hook of `comparisons.run.runner.run_jobs` (and of every command built on it);
    `line` prints a message between the status lines.
    """

    def __init__(self, total: int | None = None, stream=None):
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.total = total
        self.done = 0
        self.running: dict[str, str] = {}
        self.quarters: dict[str, int] = {}
        self.numbers: dict[str, int] = {}  # a run keeps the number it started with
        self.started = 0

    def __call__(self, event: str, run, info) -> None:
        if event == "plan":
            self.total = (self.total or 0) + info["total"]  # commands that plan twice add up
            self.line(f"{info['total']} runs to do")
            return
        if event == "start":
            self.started += 1
            self.numbers[run.key] = self.started
            self.running[run.key] = "starting"
            if not self.tty:
                self.line(f"[{self.started:>2}/{self.total or '?'}] {run.label or run.key}: started")
        elif event == "progress":
            t, t_end = info["t"], info["t_end"]
            self.running[run.key] = f"{run.label or run.key} {100 * t / t_end:3.0f}% (t = {t:.2f}/{t_end:g} s)"
            quarter = int(4 * t / t_end) if t_end > 0 else 0
            if not self.tty and 0 < quarter < 4 and quarter > self.quarters.get(run.key, 0):
                self.quarters[run.key] = quarter
                self.line(f"        {run.label or run.key}: {25 * quarter}% (t = {t:.2f} of {t_end:g} s)")
        elif event == "done":
            self.done += 1
            self.running.pop(run.key, None)
            o = info["outcome"]
            extra = "" if o.status == "ok" else f" {o.status.upper()}: {o.message}"
            number = self.numbers.get(run.key, self.done)
            self.line(f"[{number:>2}/{self.total or '?'}] {run.label or run.key}: {o.status} in {o.wall_time:.1f} s{extra} "
                       f"({self.done} of {self.total or '?'} done)")
        if self.tty:
            status = " | ".join(v for v in self.running.values() if v != "starting")
            self.stream.write("\r\033[K" + f"running: {status}"[: 200])
            self.stream.flush()

    def line(self, text: str) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\r\033[K")
            self.stream.flush()
