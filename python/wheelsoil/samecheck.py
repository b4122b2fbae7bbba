"""Are two sweep tables of the same grid the same physics within the noise? For an
engine change that is not bitwise (issue 10: single-precision contact storage), run
the same config before and after and compare, point by point over seeds:

    python -m wheelsoil.samecheck BEFORE.csv AFTER.csv [--outputs drawbar_pull,...]

Each row: a point (every grid column but the seed), an output, both means over seeds
with their standard errors (``stats.seed_mean``: the larger of the within-run and the
between-seed error), the difference and how many combined standard errors it is.
Exit status 1 when any difference exceeds ``--max-z`` (default 3) standard errors.
"""

import argparse
import math
import sys

from .stats import seed_mean
from .table import finished_rows

__all__ = ["compare", "main"]

OUTPUTS = ("drawbar_pull", "gross_traction", "sinkage", "side_force", "Fz", "Mx", "Mz")
KEY = ("material", "side_slip_deg", "slip", "drive_mode", "soil_model", "fidelity")


def _points(path):
    pts = {}
    for r in finished_rows(path):
        pts.setdefault(tuple(r[k] for k in KEY), []).append(r)
    return pts


def compare(before, after, outputs=OUTPUTS):
    """[(point, output, (mean, se) before, (mean, se) after, difference, z)] over the points
    both tables hold; ValueError when they share none."""
    a, b = _points(before), _points(after)
    common = sorted(set(a) & set(b))
    if not common:
        raise ValueError(f"{before} and {after} share no grid point")
    out = []
    for p in common:
        for o in outputs:
            ma = seed_mean([float(r[f"{o}_mean"]) for r in a[p]], [float(r[f"{o}_sem"]) for r in a[p]])
            mb = seed_mean([float(r[f"{o}_mean"]) for r in b[p]], [float(r[f"{o}_sem"]) for r in b[p]])
            d = mb[0] - ma[0]
            se = math.hypot(ma[1], mb[1])
            out.append((p, o, ma, mb, d, d / se if se > 0 else math.inf))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--outputs", default=",".join(OUTPUTS))
    ap.add_argument("--max-z", type=float, default=3.0)
    args = ap.parse_args(argv)
    try:
        rows = compare(args.before, args.after, args.outputs.split(","))
    except (OSError, ValueError, KeyError) as e:
        print(f"samecheck: {e}", file=sys.stderr)
        return 2
    print("| material | side slip [°] | output | before | after | after − before | standard errors |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    worst = 0.0
    for p, o, ma, mb, d, z in rows:
        scale = 1e3 if o == "sinkage" else 1.0
        name = o + (" [mm]" if o == "sinkage" else "")
        print(
            f"| {p[0]} | {float(p[1]):g} | {name} | {scale * ma[0]:.2f} ± {scale * ma[1]:.2f} | "
            f"{scale * mb[0]:.2f} ± {scale * mb[1]:.2f} | {scale * d:.2f} | {z:.1f} |"
        )
        worst = max(worst, abs(z))
    n_over = sum(abs(z) > args.max_z for *_, z in rows)
    print(f"\n{len(rows)} comparisons, largest {worst:.1f} standard errors, {n_over} above {args.max_z:g}")
    return 1 if n_over else 0


if __name__ == "__main__":
    sys.exit(main())
