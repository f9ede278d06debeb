"""Compile generated C with the system compiler, cached on disk by the source's hash.

A shared object is compiled once per distinct source and reused by every later
process: it is named by a SHA-256 of the source, the flags and this module's
format version, under ``$VIBROLIB_CACHE_DIR`` (default
``$XDG_CACHE_HOME/vibrolib`` or ``~/.cache/vibrolib``).  Two processes may
compile the same source at once (sweep workers entering the same mode): each
compiles into a temporary file of its own in the cache directory and renames it
into place with :func:`os.replace`, which is atomic, so a reader sees either no
file or a complete one.

The flags keep IEEE semantics (no ``-ffast-math``; ``-ffp-contract=off``: no fused
multiply-adds, so that the C functions round as the Python ones do).

``VIBROLIB_COMPILE=0`` switches compilation off; the compiler is ``$CC``, else
sysconfig's ``CC``, else ``cc``/``gcc`` on the path.  Nothing here raises for a
missing or failing compiler: :func:`build` returns ``(None, reason)`` and the
caller uses its Python functions.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shlex
import shutil
import subprocess
import sysconfig
import tempfile
import time

FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off", "-fno-fast-math")
FORMAT = "vibrolib-c-1"      # change when the generated code's conventions change
COMPILE_TIMEOUT = 300.0      # s

#: seconds spent compiling and loading in this process (for the benchmarks)
timings = {"compile_s": 0.0, "compiles": 0, "load_s": 0.0, "loads": 0}


def disabled_reason() -> str | None:
    """Why compilation is off (``VIBROLIB_COMPILE`` set to 0/no/false/off), or None."""
    value = os.environ.get("VIBROLIB_COMPILE", "").strip().lower()
    if value in ("0", "no", "false", "off"):
        return f"VIBROLIB_COMPILE={os.environ['VIBROLIB_COMPILE']}"
    return None


def cache_dir() -> str:
    """The directory of the compiled objects (created on first use)."""
    path = os.environ.get("VIBROLIB_CACHE_DIR")
    if not path:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                 ".cache")
        path = os.path.join(base, "vibrolib")
    return path


def compiler() -> list[str] | None:
    """The C compiler's command (split), or None if none is found."""
    for cmd in (os.environ.get("CC"), sysconfig.get_config_var("CC"), "cc", "gcc"):
        if not cmd:
            continue
        parts = shlex.split(cmd)
        if parts and shutil.which(parts[0]):
            return parts
        if os.environ.get("CC") == cmd:
            return parts        # an explicit $CC is used as given (and may fail)
    return None


def object_path(source: str, name: str) -> str:
    key = hashlib.sha256("\0".join((FORMAT, " ".join(FLAGS), source)).encode()).hexdigest()
    return os.path.join(cache_dir(), f"{name}-{key[:32]}.so")


def build(source: str, name: str):
    """``(library, None)`` with the compiled ``source`` loaded (:class:`ctypes.PyDLL`:
    the GIL stays held, IDA may call back into Python), or ``(None, reason)``."""
    reason = disabled_reason()
    if reason:
        return None, reason
    path = object_path(source, name)
    if not os.path.exists(path):
        reason = _compile(source, path)
        if reason:
            return None, reason
    t0 = time.perf_counter()
    try:
        lib = ctypes.PyDLL(path)
    except OSError as exc:
        return None, f"the compiled callbacks could not be loaded ({exc})"
    timings["load_s"] += time.perf_counter() - t0
    timings["loads"] += 1
    return lib, None


def _compile(source: str, path: str) -> str | None:
    cc = compiler()
    if cc is None:
        return "no C compiler found (set CC)"
    folder = os.path.dirname(path)
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        return f"the cache directory {folder} cannot be created ({exc})"
    t0 = time.perf_counter()
    tmp_c = tmp_so = None
    try:
        fd, tmp_c = tempfile.mkstemp(suffix=".c", prefix=".tmp-", dir=folder)
        with os.fdopen(fd, "w") as f:
            f.write(source)
        fd, tmp_so = tempfile.mkstemp(suffix=".so", prefix=".tmp-", dir=folder)
        os.close(fd)
        try:
            run = subprocess.run([*cc, *FLAGS, "-o", tmp_so, tmp_c, "-lm"],
                                 capture_output=True, text=True, timeout=COMPILE_TIMEOUT)
        except (OSError, subprocess.SubprocessError) as exc:
            return f"the C compiler {cc[0]} could not be run ({exc})"
        if run.returncode != 0 or os.path.getsize(tmp_so) == 0:
            first = (run.stderr or run.stdout or "").strip().splitlines()
            detail = f": {first[0]}" if first else ""
            return f"the C compiler {cc[0]} failed (exit {run.returncode}){detail}"
        os.replace(tmp_so, path)      # atomic: a concurrent reader sees all or nothing
        tmp_so = None
    except OSError as exc:
        return f"the compiled callbacks could not be written to {folder} ({exc})"
    finally:
        for leftover in (tmp_c, tmp_so):
            if leftover:
                try:
                    os.unlink(leftover)
                except OSError:
                    pass
    timings["compile_s"] += time.perf_counter() - t0
    timings["compiles"] += 1
    return None
