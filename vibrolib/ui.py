"""What the command line shows the user: progress bars, usage errors, a clean stdout.

Below :mod:`vibrolib.cli`, :mod:`vibrolib.figures` and :mod:`vibrolib.sweep`
(none of them imports another for these).  Light at import time: the command
line imports it before the numerical libraries.

* :class:`UsageError` -- a mistake in the command line (exit status 2);
* :class:`ProgressBar` -- a tqdm bar on stderr, shown only on a terminal and
  after a delay (short runs stay silent), hidden with ``--quiet``;
* :func:`c_stdout_to` -- send what C libraries write on file descriptor 1
  (SUNDIALS prints its warnings there) elsewhere, so that stdout carries only
  the JSON or CSV the user asked for.
"""

from __future__ import annotations

import contextlib
import os
import sys


class UsageError(Exception):
    """A mistake in the command line (exit status 2)."""


class ProgressBar:
    """A progress bar on stderr (tqdm), shown only on a terminal.

    Parameters
    ----------
    label : str
        Text before the bar.
    enabled : bool
        ``False`` hides it (``--quiet``).
    delay : float
        Seconds [s] before the bar appears: short tasks stay silent.
    stream : file, optional
        Where to draw (default ``sys.stderr``); a stream that is not a TTY
        hides the bar.
    total : int, optional
        Count the bar in units (cases of a sweep) instead of a fraction.
    unit : str
        The name of a unit (``"case"``).
    mininterval : float
        Least time [s] between two redraws.
    """

    RESOLUTION = 1000    # steps of a fractional bar

    def __init__(self, label: str, enabled: bool = True, delay: float = 1.0, stream=None,
                 total: int | None = None, unit: str = "", mininterval: float = 0.2):
        self.stream = stream if stream is not None else sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.enabled = bool(enabled and isatty is not None and isatty())
        self.counting = total is not None
        self._bar = None
        if self.enabled:
            from tqdm import tqdm
            width, height = _size(self.stream)
            if self.counting:
                self._bar = tqdm(total=total, desc=label, file=self.stream, delay=delay,
                                 unit=f" {unit}" if unit else "it", ncols=width,
                                 nrows=height, ascii=True, leave=False,
                                 mininterval=mininterval)
            else:
                self._bar = tqdm(total=self.RESOLUTION, desc=label, file=self.stream,
                                 delay=delay, ncols=width, nrows=height, leave=False,
                                 ascii=True,
                                 mininterval=mininterval,
                                 bar_format="{desc} {percentage:5.1f}%|{bar}| {postfix} "
                                            "[{elapsed}<{remaining}]")

    def update(self, fraction: float, detail: str = ""):
        """Show ``fraction`` (0..1) done, with a short ``detail`` text."""
        if self._bar is None:
            return
        target = int(round(min(max(fraction, 0.0), 1.0) * self.RESOLUTION))
        if detail:
            self._bar.set_postfix_str(detail, refresh=False)
        if target > self._bar.n:
            self._bar.update(target - self._bar.n)

    def advance(self, count: int = 1, detail: str = ""):
        """A counting bar: ``count`` more units done."""
        if self._bar is None:
            return
        if detail:
            self._bar.set_postfix_str(detail, refresh=False)
        self._bar.update(count)

    def note(self, detail: str):
        """Change the detail text only (e.g. the cases running)."""
        if self._bar is not None:
            self._bar.set_postfix_str(detail)

    def simulation(self, t, t_end):
        """``progress(t, t_end)`` callback for :func:`vibrolib.simulate`."""
        self.update(t / t_end if t_end else 1.0, f"t = {t:.4g} / {t_end:.4g} s")

    def close(self):
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _size(stream) -> tuple[int, int]:
    """Columns and lines of the terminal behind ``stream``; 80 x 24 where it reports
    none (a bare pseudo-terminal says 0 x 0, and tqdm then draws nothing)."""
    try:
        size = os.get_terminal_size(stream.fileno())
        return size.columns or 80, size.lines or 24
    except (AttributeError, OSError, ValueError):
        return 80, 24


@contextlib.contextmanager
def c_stdout_to(target: str | None = "stderr"):
    """Redirect file descriptor 1 (the C-level stdout) for the duration of the block.

    ``target``: ``"stderr"`` (warnings stay visible), ``"devnull"`` (muted) or
    ``None`` (no change).  Python's ``sys.stdout`` is flushed first, so what
    was printed before stays in order.
    """
    if target is None:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        if target == "stderr":
            os.dup2(2, 1)
        else:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, 1)
            os.close(devnull)
        yield
    finally:
        try:
            sys.stdout.flush()
        except (BrokenPipeError, ValueError):      # pragma: no cover - closed stdout
            pass
        os.dup2(saved, 1)
        os.close(saved)


def mute_c_stdout():
    """Mute file descriptor 1 for the rest of the process (worker processes).

    A worker's results travel back to the parent; what SUNDIALS prints on its
    C stdout (a guard resting at zero at the first step, harmless) must not
    reach the user's stdout, which may carry JSON or CSV.
    """
    try:
        sys.stdout.flush()
    except (BrokenPipeError, ValueError):          # pragma: no cover
        pass
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.close(devnull)
