"""The results table: a CSV file, one row per finished point, keyed by ``point_id``.

Rows are appended as points finish, each written as one line and flushed to disk,
so a sweep that is stopped (Ctrl-C, a killed job, a power cut) loses at most the
points in flight. Opening the table again repairs a last line that was cut off
mid-write and adds any new columns (the file is rewritten once, rows unchanged).
A point id that appears twice (a point re-run with ``--retry-errors``) counts
with its last row. Floats are written with Python's repr, so they read back
bit for bit.
"""

from __future__ import annotations

import csv
import io
import os

__all__ = ["ResultsTable", "read_rows", "latest_by_id", "to_number"]


def to_number(s):
    """A CSV cell as int, float, or the string itself ('' stays '')."""
    if not isinstance(s, str) or s == "":
        return s
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        return s


def _read(path):
    """(header, rows as dicts of strings, byte length of the complete lines)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.rfind(b"\n") + 1  # a last line without its newline was cut off mid-write
    text = data[:end].decode("utf-8")
    r = csv.reader(io.StringIO(text, newline=""))
    lines = list(r)
    if not lines:
        return [], [], end
    header = lines[0]
    rows = [dict(zip(header, ln)) for ln in lines[1:] if len(ln) == len(header)]
    return header, rows, end


def read_rows(path, numbers=True):
    """All complete rows of a results table, as dicts (numbers converted)."""
    _, rows, _ = _read(path)
    if numbers:
        rows = [{k: to_number(v) for k, v in r.items()} for r in rows]
    return rows


def latest_by_id(rows):
    """{point_id: its last row}."""
    out = {}
    for r in rows:
        out[r["point_id"]] = r
    return out


def finished_rows(path):
    """The last row of each point of a results table (strings, in table order of
    their last write); ValueError naming the first failed point."""
    rows = list(latest_by_id(read_rows(path, numbers=False)).values())
    bad = [r["error"] for r in rows if r.get("error")]
    if bad:
        raise ValueError(f"{path}: {len(bad)} failed point(s): {bad[0]}")
    return rows


class ResultsTable:
    """Append-only CSV results table with the given columns (more are added to the
    header when an existing table lacks them)."""

    def __init__(self, path, columns):
        self.path = path
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        self.rows = []
        header = []
        if os.path.exists(path) and os.path.getsize(path) > 0:
            header, self.rows, end = _read(path)
            if end < os.path.getsize(path):
                with open(path, "r+b") as f:
                    f.truncate(end)
        merged = list(header) + [c for c in columns if c not in header]
        if "point_id" not in merged:
            merged.insert(0, "point_id")
        self.columns = merged
        if merged != header:
            tmp = path + ".tmp"
            with open(tmp, "w", newline="", encoding="utf-8") as f:
                w = csv.DictWriter(f, fieldnames=merged, restval="", extrasaction="raise")
                w.writeheader()
                for r in self.rows:
                    w.writerow(r)
                f.flush()
                os.fsync(f.fileno())
            os.replace(tmp, path)

    def done(self, include_errors=True):
        """Point ids that have a row (with include_errors=False: a row without error)."""
        last = latest_by_id(self.rows)
        return {k for k, r in last.items() if include_errors or not r.get("error")}

    def append(self, row):
        """Write one row as one line, flushed and synced; unknown keys are an error."""
        unknown = set(row) - set(self.columns)
        if unknown:
            raise KeyError(f"columns {sorted(unknown)} are not in the table {self.path}")
        buf = io.StringIO(newline="")
        csv.DictWriter(buf, fieldnames=self.columns, restval="").writerow(
            {k: ("" if v is None else v) for k, v in row.items()})
        with open(self.path, "a", newline="", encoding="utf-8") as f:
            f.write(buf.getvalue())
            f.flush()
            os.fsync(f.fileno())
        self.rows.append({k: ("" if row.get(k) is None else str(row.get(k, "")))
                          for k in self.columns})
