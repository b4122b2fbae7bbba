"""One Markdown table from several ``wheelsoil calibrate`` runs (README, "The 1311 fit
and the 1111 hold-out"): each candidate of each run's ``calibration.csv`` as a row
with its particle choices, density and repose, the wheel responses at every slip of
its targets (mean ± standard error over the seeds) and its score.

    python -m wheelsoil.calsummary out/calibrate/1311_table4 out/calibrate/1311_table4_shape ...

A run is named by its folder; a row of ``--mm`` columns prints sinkage in mm.
"""

import argparse
import csv
import math
import re
import sys
from pathlib import Path

from .report import _f

__all__ = ["load", "table", "main"]


def load(folder):
    """The rows of ``folder/calibration.csv`` as dicts (ValueError names a missing file)."""
    p = Path(folder) / "calibration.csv"
    if not p.is_file():
        raise ValueError(f"{p}: no calibration table (run `wheelsoil calibrate FILE --out {folder}` first)")
    with open(p, newline="") as f:
        return list(csv.DictReader(f))


def _pm(row, key, scale=1.0, digits=1):
    m, s = _f(row.get(f"{key}_mean")) * scale, _f(row.get(f"{key}_sem")) * scale
    if not math.isfinite(m):
        return "–"
    return f"{m:.{digits}f} ± {s:.{digits}f}" if math.isfinite(s) else f"{m:.{digits}f}"


def _slips(header):
    """Wheel points of a table, in column order: [(slip label, side slip label)]."""
    out = []
    for h in header:
        m = re.fullmatch(r"dbp_s(-?[0-9.]+)_b(-?[0-9.]+)_mean", h)
        if m:
            out.append((m.group(1), m.group(2)))
    return out


def _choice(r):
    shape = r["shape"] if r["shape"] != "line" else f"line of {r['spheres']}"
    size = "one size" if _f(r["size_spread"]) == 0 else f"{r['size_distribution']} {r['size_spread']}"
    # Tables written before the radius ratio was searched have no such column.
    q = _f(r.get("radius_ratio", "1") or "1")
    last = "" if q == 1 else f", last sphere {q:g} r"
    return (f"{shape}, d {_f(r['distance_r']):.2f} r{last}, V {_f(r['mean_volume_ratio']):.2f}, {size}, "
            f"μr,pp {r['rolling_friction_pp_surrogate']}")


def table(folders):
    """The Markdown lines of the summary of ``folders``."""
    runs = [(Path(f).name, load(f)) for f in folders]
    points = []
    for _, rows in runs:
        for p in _slips(rows[0].keys() if rows else []):
            if p not in points:
                points.append(p)
    head = ["run", "#", "choice", "seeds", "density [kg/m³]", "draw-down [°]"]
    for s, b in points:
        head += [f"DBP {s} % [N]", f"GTE {s} % [N]", f"sinkage {s} % [mm]"]
    head += ["score"]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for name, rows in runs:
        for r in rows:
            cells = [name, r["candidate"] + (" (best)" if r.get("best") == "true" else ""), _choice(r),
                     r["seeds"], _pm(r, "bulk_density", digits=0), _pm(r, "repose_drawdown_deg")]
            for s, b in points:
                k = f"s{s}_b{b}"
                cells += [_pm(r, f"dbp_{k}"), _pm(r, f"gte_{k}"), _pm(r, f"sink_{k}", 1000.0)]
            cells.append(f"{_f(r['score']):.2f}")
            lines.append("| " + " | ".join(cells) + " |")
    targets = {}
    for name, rows in runs:
        if rows:
            r = rows[0]
            t = [f"density {_f(r.get('bulk_density_target')):.0f} ± {_f(r.get('bulk_density_tol')):.0f}",
                 f"draw-down {_f(r.get('repose_drawdown_deg_target')):.0f} ± {_f(r.get('repose_drawdown_deg_tol')):.0f}°"]
            for s, b in _slips(r.keys()):
                k = f"s{s}_b{b}"
                t.append(f"{s} %: DBP {_f(r[f'dbp_{k}_target']):.1f} ± {_f(r[f'dbp_{k}_tol']):.1f} N, "
                         f"GTE {_f(r[f'gte_{k}_target']):.1f} ± {_f(r[f'gte_{k}_tol']):.1f} N, "
                         f"sinkage {1000 * _f(r[f'sink_{k}_target']):.1f} ± {1000 * _f(r[f'sink_{k}_tol']):.1f} mm")
            targets.setdefault("; ".join(t), []).append(name)
    return lines, [f"{', '.join(names)}: {text}" for text, names in targets.items()]


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m wheelsoil.calsummary", description=__doc__.split("\n\n")[0])
    p.add_argument("folders", nargs="+", help="--out folders of wheelsoil calibrate runs")
    a = p.parse_args(argv)
    try:
        lines, targets = table(a.folders)
    except ValueError as e:
        print(f"calsummary: {e}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    print()
    for t in targets:
        print(f"- targets of {t}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
