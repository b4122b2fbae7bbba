"""The paper's trends from a sweep table of ``python/configs/trends.toml`` (README,
"The paper's trends"; asserted by ``tests/python/test_dem_trends.py``).

    python -m wheelsoil.trends out/sweeps/trends.csv
    python -m wheelsoil.trends out/sweeps/trends_cal.csv --materials 1311-cal,1111-cal

Each trend is a difference with its standard error. A difference between side slips
is taken seed by seed (the same bed at 0 and 12 degrees, so much of a bed's own
offset cancels); the standard error of a mean over seeds is the larger of the
combined within-run errors and the scatter over seeds, as the sweep report's. A
trend *stands* when it is more than 3 standard errors above zero.
"""

import argparse
import math
import sys

import numpy as np

from .stats import seed_mean
from .table import finished_rows

__all__ = ["load", "evaluate", "main", "MATERIALS"]

MATERIALS = ("1311", "1111")
LOAD = 980.33


def load(path):
    """{(material, side slip [deg], seed): row} of a sweep table; ValueError on a failed row."""
    rows = finished_rows(path)
    return {(r["material"], round(float(r["side_slip_deg"])), int(r["seed"])): r for r in rows}


def _v(r, out):
    return float(r[f"{out}_mean"]), float(r[f"{out}_sem"])


def _seeds(runs):
    return sorted({k[2] for k in runs})


def _stat(d, var):
    return seed_mean(d, np.sqrt(var))


def paired(runs, out, a, b, materials=MATERIALS):
    """Mean over materials and seeds of out(side slip a) - out(side slip b), and its error."""
    d, w = [], []
    for m in materials:
        for s in _seeds(runs):
            (xa, sa), (xb, sb) = _v(runs[(m, a, s)], out), _v(runs[(m, b, s)], out)
            d.append(xa - xb)
            w.append(sa * sa + sb * sb)
    return _stat(d, w)


def mean(runs, out, materials, beta):
    """Mean over materials and seeds of out at side slip beta, and its error."""
    v = [_v(runs[(m, beta, s)], out) for m in materials for s in _seeds(runs)]
    return _stat([x for x, _ in v], [s * s for _, s in v])


def between_materials(runs, out, a, b):
    """Mean over side slips and seeds of out(material a) - out(material b), and its error."""
    d, w = [], []
    for beta in (0, 12):
        for s in _seeds(runs):
            (xa, sa), (xb, sb) = _v(runs[(a, beta, s)], out), _v(runs[(b, beta, s)], out)
            d.append(xa - xb)
            w.append(sa * sa + sb * sb)
    return _stat(d, w)


def evaluate(runs, materials=MATERIALS, materials_resolved=False):
    """[(trend, difference, standard error, asserted by the test)] in the paper's order.

    ``materials`` names the two materials in the roles of 1311 and 1111 (the
    higher and the lower particle friction), e.g. the calibrated presets;
    ``materials_resolved`` marks the two material trends as asserted (the
    calibrated presets resolve them, the literal pair does not)."""
    hi, lo = materials
    out = [("drawbar pull at 0° minus 12° (both materials)", *paired(runs, "drawbar_pull", 0, 12, materials), True)]
    for m in materials:
        out.append((f"drawbar pull at 0° minus 12°, {m}", *paired(runs, "drawbar_pull", 0, 12, (m,)), False))
    out.append((f"sinkage {lo} minus {hi} [mm] (both side slips)",
                *(1000 * x for x in between_materials(runs, "sinkage", lo, hi)), materials_resolved))
    out.append((f"drawbar pull {hi} minus {lo} (both side slips)",
                *between_materials(runs, "drawbar_pull", hi, lo), materials_resolved))
    for m in materials:
        for o in ("Fy", "Mx"):
            out.append((f"{o} at 12° minus 0°, {m}", *paired(runs, o, 12, 0, (m,)), True))
    mx, mz = mean(runs, "Mx", materials, 12), mean(runs, "Mz", materials, 12)
    out.append(("Mz at 12° (both materials)", *mz, True))
    out.append(("0.4 Mx minus Mz at 12° (both materials)", 0.4 * mx[0] - mz[0], math.hypot(0.4 * mx[1], mz[1]), True))
    return out


def load_carried(runs, tol=0.02):
    """[(key, Fz, se)] of the runs whose mean Fz misses the load by more than 3 SE + tol."""
    bad = []
    for k, r in sorted(runs.items()):
        fz, se = _v(r, "Fz")
        if abs(fz - LOAD) >= 3.0 * se + tol * LOAD:
            bad.append((k, fz, se))
    return bad


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m wheelsoil.trends", description=__doc__.split("\n\n")[0])
    p.add_argument("table", help="results CSV of wheelsoil-sweep --config python/configs/trends.toml")
    p.add_argument("--materials", default=",".join(MATERIALS),
                   help="the two materials in the roles of 1311 and 1111 (default: %(default)s), "
                        "e.g. 1311-cal,1111-cal for python/configs/trends_cal.toml")
    a = p.parse_args(argv)
    materials = tuple(a.materials.split(","))
    if len(materials) != 2 or not all(materials):
        print(f"trends: --materials {a.materials!r} must name two materials, comma-separated", file=sys.stderr)
        return 2
    try:
        runs = load(a.table)
        # The calibrated presets' sweep resolves the material trends and the
        # test asserts them; the literal pair's does not.
        rows = evaluate(runs, materials, materials != MATERIALS)
    except (OSError, ValueError, KeyError) as e:
        print(f"trends: {a.table}: {e}", file=sys.stderr)
        return 2
    print("| trend | difference | standard errors | asserted |")
    print("| --- | --- | --- | --- |")
    for name, d, se, asserted in rows:
        print(f"| {name} | {d:.2f} ± {se:.2f} | {d / se:.1f} | {'yes' if asserted else 'no'} |")
    bad = load_carried(runs)
    print(f"\nload carried (Fz within 3 standard errors + 2 % of {LOAD} N) in {len(runs) - len(bad)} of {len(runs)} runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
