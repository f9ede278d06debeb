"""A sweep's rows in a Parquet file, with nothing lost when the sweep is cut short.

A Parquet file cannot be appended to row by row, so the rows go first to a
journal beside it, ``<out>.journal.csv`` (a results CSV like that of
``--out r.csv``: one row per finished case, flushed and fsynced as it
arrives).  The Parquet file is written from every row, those it held and the
journal's, when the sweep ends, also after Ctrl-C or SIGTERM; it is written
to a temporary file and renamed over the old one, so it is never half
written, and only then the journal is removed.  A killed process leaves the
journal: the next run reads the Parquet file and the journal, computes only
the cases in neither, and folds the journal in.

Needs pyarrow (``pip install pyarrow`` or ``pip install "vibrolib[parquet]"``);
:func:`require_pyarrow` says so before any run.
"""

from __future__ import annotations

import math
import os

from .errors import ParameterError
from .sweep import _parse_row, _read_done, _Writer

SUFFIX = ".parquet"


def is_parquet(path) -> bool:
    """Whether a results path asks for Parquet (its suffix, in any case)."""
    return os.fspath(path).lower().endswith(SUFFIX)


def require_pyarrow(path):
    """Raise a :class:`~vibrolib.ParameterError` naming the fix when pyarrow is missing."""
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ParameterError(
            f"out {os.fspath(path)!r}: writing Parquet needs pyarrow, which is not installed; "
            "pip install pyarrow (or pip install \"vibrolib[parquet]\"), or give a .csv "
            "file") from None


class ParquetStore:
    """The rows of a results Parquet file and its journal (see the module docstring).

    Parameters
    ----------
    path : str
        The Parquet file (need not exist).
    columns : list of str
        The sweep's columns; a file with other columns is refused.
    """

    def __init__(self, path, columns):
        require_pyarrow(path)
        self.path, self.columns = os.fspath(path), list(columns)
        self.journal = self.path + ".journal.csv"
        self.writer = None
        self.changed = False        # rows the Parquet file does not hold yet

    def done(self) -> dict:
        """Finished rows by case_id: the Parquet file's, then the journal's."""
        rows = {}
        if os.path.exists(self.path) and os.path.getsize(self.path) > 0:
            rows.update(self._read_parquet())
        if os.path.exists(self.journal) and os.path.getsize(self.journal) > 0:
            journal = _read_done(self.journal, self.columns)
            rows.update({cid: _parse_row(row, self.columns) for cid, row in journal.items()})
            self.changed = True             # left by a killed process: fold it in
        return rows

    def _read_parquet(self) -> dict:
        import pyarrow.parquet as pq
        try:
            frame = pq.read_table(self.path).to_pandas()
        except Exception as exc:            # noqa: BLE001 - pyarrow's errors vary by version
            raise ParameterError(f"results file {self.path!r} is not a readable Parquet file "
                                 f"({type(exc).__name__}: {exc}); give another --out or "
                                 "remove the file") from None
        if list(frame.columns) != self.columns:
            raise ParameterError(
                f"results file {self.path!r} holds other columns (another scene, other "
                "parameters or an older vibrolib); give another --out or remove the file")
        # missing values come back as NaN: None, as in a computed row
        return {row["case_id"]: {k: _none_for_nan(v) for k, v in row.items()}
                for row in frame.to_dict("records")}

    def open(self):
        """Refuse, before any run, a folder where the file cannot be written."""
        folder = os.path.dirname(os.path.abspath(self.path))
        if not os.access(folder, os.W_OK):
            raise ParameterError(f"out {self.path!r}: the folder {folder!r} is not writable")

    def write(self, row):
        """Journal one finished row (flushed and fsynced)."""
        if self.writer is None:
            fresh = not (os.path.exists(self.journal) and os.path.getsize(self.journal) > 0)
            self.writer = _Writer(self.journal, self.columns, fresh=fresh)
        self.writer.write(row)
        self.changed = True

    def close(self, rows):
        """Write the Parquet file from ``rows`` (every row, in file order), drop the journal."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
        if not self.changed:
            return
        import pandas as pd
        frame = _arrow_safe(pd.DataFrame(list(rows), columns=self.columns))
        tmp = self.path + ".tmp"
        frame.to_parquet(tmp, engine="pyarrow", index=False)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, self.path)
        _fsync_dir(self.path)           # the rename is on disk before the journal goes
        if os.path.exists(self.journal):
            os.remove(self.journal)
        self.changed = False


def _none_for_nan(value):
    return None if isinstance(value, float) and math.isnan(value) else value


def _arrow_safe(frame):
    """Text where a column mixes text and numbers (Arrow wants one type per column)."""
    for name in frame.columns:
        if frame[name].dtype == object:
            kinds = {isinstance(v, str) for v in frame[name] if v is not None}
            if len(kinds) > 1:
                frame[name] = [None if v is None else str(v) for v in frame[name]]
    return frame


def _fsync_dir(path):
    try:
        fd = os.open(os.path.dirname(os.path.abspath(path)), os.O_RDONLY)
    except OSError:                     # no directory handles on this platform
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
