"""Ctrl-C during a run, as a flag the loop checks at clean points."""

from __future__ import annotations

import signal
import threading


class InterruptFlag:
    """Ctrl-C (and a handled SIGTERM) during a run as a flag that the loop checks
    after every return of the integrator, instead of a KeyboardInterrupt raised
    wherever Python happens to be (inside a callback of IDA, a compile, a
    finaliser, where it would be swallowed as "Exception ignored").  The run then
    stops at a clean point with everything computed so far; a second signal
    raises at once.  A handler the program installed itself (the command line's)
    is still told of the signal; a KeyboardInterrupt it raises is replaced by the
    clean stop.  Installed only in the main thread; SIGTERM only where the
    program handles it (otherwise it ends the process, as usual)."""

    def __init__(self):
        self.set = False
        self._saved = {}

    def __enter__(self):
        if threading.current_thread() is not threading.main_thread():
            return self
        for sig in (signal.SIGINT, signal.SIGTERM):
            prev = signal.getsignal(sig)
            if sig == signal.SIGINT and prev is signal.SIG_IGN:
                continue
            if sig == signal.SIGTERM and not callable(prev):
                continue
            self._saved[sig] = signal.signal(sig, self._handler)
        return self

    def _handler(self, signum, frame):
        if self.set:
            raise KeyboardInterrupt
        self.set = True
        prev = self._saved.get(signum)
        if callable(prev) and prev is not signal.default_int_handler:
            try:
                prev(signum, frame)
            except KeyboardInterrupt:
                pass      # the loop stops at its next clean point instead

    def __exit__(self, *exc):
        for sig, prev in self._saved.items():
            signal.signal(sig, prev)
        self._saved = {}
        return False
