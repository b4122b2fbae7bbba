#!/usr/bin/env python3
"""Compare the wheel's Fx, Fz and My between our engine and LIGGGHTS.

    compare.py --window 0.7 1.2 --hold 0.36 0.4 --plunge 0.15 0.24 --x0 0.28 --vx 0.2352 \
        --settle 0.4 --wzs-lig 0.4748 --ndown 2404 3154 --out table \
        30mm@0.28 ours_30_x0.28.csv lig_30_x0.28.txt 45mm@0.28 ours_45_x0.28.csv lig_45_x0.28.txt ...

(run.sh calls it so.) Inputs: our CSV (examples/liggghts_wheel.rs: t,x,z,fx,fy,fz,mx,my,mz; soil force
on the wheel and its moment about the wheel centre, world frame, each row the
mean of 100 DEM steps) and the LIGGGHTS `fix ave/time` file (step, force and
torque on the mesh about `reference_point`, each row the mean of 100 steps).

The LIGGGHTS torque is taken about the wheel centre in two readings: the
reference point moved with the mesh (then it stays at the centre) or fixed
where it started (then M_c = M_ref - (c - ref) x F, c the centre at that time
from the prescribed motion). run.sh prints both; the one whose mean does not
drift with the travel is the right one, and the table uses `--ref moving`
unless told otherwise.

Means over each window, with the standard error of the mean of an
autocorrelated series from its lag-1 autocorrelation (an AR(1) model, as the
crate's `scene::run::ar1_sem`), and a batch-means error as a check (10
batches). Difference in standard errors: (ours - LIGGGHTS) / sqrt(se_o^2 + se_l^2); and
paired, row by row (both sides sample the same times): the mean of
ours_k - LIGGGHTS_k with its AR(1) error, which removes what both share (the
plunge's ramp of the force with depth).
Writes OUT.md and OUT.csv.

Cases labelled `NAME@X0` (the wheel's start x, overriding --x0 for that case)
that share NAME are also pooled: each code's mean over the placements, with
the larger of two errors: the within-run errors combined, sqrt(sum se^2)/n,
and the scatter of the placements' means, sd/sqrt(n). A placement is another
realisation of the contact network under the wheel; for forces set by a
jammed network (the wheel at rest) that scatter is far larger than any one
run's standard error. In pooled rows the *_se_batch column holds that scatter.
"""
import argparse
import csv
import math


def ar1_sem(x):
    m = len(x)
    if m == 0:
        return float("nan")
    mean = sum(x) / m
    d = [v - mean for v in x]
    var = sum(v * v for v in d) / m
    rho = 0.0
    if m > 2 and var > 0:
        rho = sum(d[i] * d[i + 1] for i in range(m - 1)) / (m - 1) / var
        rho = min(max(rho, 0.0), 0.99)
    n_eff = m * (1 - rho) / (1 + rho)
    return math.sqrt(var / max(n_eff, 1.0))


def batch_sem(x, batches=10):
    n = len(x) // batches
    if n < 1:
        return float("nan")
    means = [sum(x[k * n:(k + 1) * n]) / n for k in range(batches)]
    mu = sum(means) / batches
    return math.sqrt(sum((v - mu) ** 2 for v in means) / (batches - 1) / batches)


def read_ours(path):
    rows = list(csv.DictReader(open(path)))
    return [(float(r["t"]), float(r["fx"]), float(r["fz"]), float(r["my"])) for r in rows]


def read_lig(path, a, ndown):
    out = []
    step0 = None
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        s, fx, fy, fz, tx, ty, tz = (float(v) for v in line.split())
        # The step count goes on from the restart's; the first row ends the first 100 steps.
        if step0 is None:
            step0 = s - 100
        t = (s - step0) * 1e-4
        # The centre from the prescribed motion (at the end of the row's 100 steps;
        # the correction is linear in time, so the row's midpoint would differ by
        # half a row, 50 steps x 0.2352 m/s x Fz = 1.2e-3 m x Fz).
        tm = t - 0.005
        cx = a.x0 + a.vx * max(tm - a.settle, 0.0)
        down = min(tm / 1e-4, ndown) * 2e-5
        cz = a.wzs_lig - down
        dx, dz = cx - a.x0, cz - a.wzs_lig
        my_fixed = ty - (dz * fx - dx * fz)
        out.append((t, fx, fz, ty, my_fixed))
    return out


def window(rows, lo, hi):
    return [r for r in rows if lo - 1e-9 < r[0] <= hi + 1e-9]


def stats(x):
    m = sum(x) / len(x)
    return m, ar1_sem(x), batch_sem(x)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--window", nargs=2, type=float, required=True)
    p.add_argument("--hold", nargs=2, type=float)
    p.add_argument("--plunge", nargs=2, type=float)
    p.add_argument("--x0", type=float, required=True)
    p.add_argument("--vx", type=float, required=True)
    p.add_argument("--settle", type=float, required=True)
    p.add_argument("--wzs-lig", type=float, required=True, dest="wzs_lig")
    p.add_argument("--ndown", type=int, nargs="+", required=True, help="one per case")
    p.add_argument("--ref", choices=["moving", "fixed"], default="moving")
    p.add_argument("--out", required=True)
    p.add_argument("cases", nargs="+")
    a = p.parse_args()
    cases = [a.cases[i:i + 3] for i in range(0, len(a.cases), 3)]
    table = []
    x0_default = a.x0
    for k, (label, ours_p, lig_p) in enumerate(cases):
        a.x0 = float(label.split("@")[1]) if "@" in label else x0_default
        ours = read_ours(ours_p)
        lig = read_lig(lig_p, a, a.ndown[k] if len(a.ndown) > 1 else a.ndown[0])
        wins = [("rolling", a.window)] + ([("hold", a.hold)] if a.hold else []) \
            + ([("plunge", a.plunge)] if a.plunge else [])
        for wname, (lo, hi) in wins:
            wo, wl = window(ours, lo, hi), window(lig, lo, hi)
            if not wo or not wl:
                continue
            for name, io, il in [("Fx", 1, 1), ("Fz", 2, 2), ("My", 3, 3 if a.ref == "moving" else 4),
                                 ("My (LIGGGHTS ref fixed)", None, 4 if a.ref == "moving" else 3)]:
                so = stats([r[io] for r in wo]) if io is not None else (float("nan"),) * 3
                sl = stats([r[il] for r in wl])
                diff = so[0] - sl[0]
                z = diff / math.sqrt(so[1] ** 2 + sl[1] ** 2) if io is not None else float("nan")
                # Row by row (the same times on both sides): the plunge's common ramp cancels.
                if io is not None and len(wo) == len(wl):
                    d = [ro[io] - rl[il] for ro, rl in zip(wo, wl)]
                    pd, pse = sum(d) / len(d), ar1_sem(d)
                else:
                    pd, pse = float("nan"), float("nan")
                table.append(dict(case=label, window=f"{wname} {lo}-{hi} s", quantity=name,
                                  ours=so[0], ours_se=so[1], ours_se_batch=so[2],
                                  liggghts=sl[0], liggghts_se=sl[1], liggghts_se_batch=sl[2],
                                  diff=diff, diff_se=z, paired=pd, paired_se=pse,
                                  samples=f"{len(wo)}/{len(wl)}"))
    groups = {}
    for r in table:
        if "@" in r["case"] and not math.isnan(r["ours"]):
            groups.setdefault((r["case"].split("@")[0], r["window"], r["quantity"]), []).append(r)
    for (name, win, q), rs in groups.items():
        if len(rs) < 2:
            continue
        n = len(rs)
        row = dict(case=f"{name} pooled ({n})", window=win, quantity=q)
        for side in ("ours", "liggghts"):
            ms = [r[side] for r in rs]
            mu = sum(ms) / n
            within = math.sqrt(sum(r[side + "_se"] ** 2 for r in rs)) / n
            between = math.sqrt(sum((m - mu) ** 2 for m in ms) / (n - 1) / n)
            row[side], row[side + "_se"], row[side + "_se_batch"] = mu, max(within, between), between
        row["diff"] = row["ours"] - row["liggghts"]
        row["diff_se"] = row["diff"] / math.sqrt(row["ours_se"] ** 2 + row["liggghts_se"] ** 2)
        ps = [r["paired"] for r in rs]
        row["paired"] = sum(ps) / n
        row["paired_se"] = max(math.sqrt(sum(r["paired_se"] ** 2 for r in rs)) / n,
                               math.sqrt(sum((v - row["paired"]) ** 2 for v in ps) / (n - 1) / n))
        row["samples"] = "+".join(r["samples"] for r in rs)
        table.append(row)
    keys = list(table[0].keys())
    with open(a.out + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in table:
            w.writerow({k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in r.items()})
    lines = ["| case | window | quantity | ours | LIGGGHTS | ours − LIGGGHTS | in SE | paired diff | in SE | rows |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in table:
        o = "-" if math.isnan(r["ours"]) else f"{r['ours']:.1f} ± {r['ours_se']:.1f}"
        d = "-" if math.isnan(r["diff"]) else f"{r['diff']:+.1f}"
        z = "-" if math.isnan(r["diff_se"]) else f"{r['diff_se']:+.1f}"
        pz = "-" if math.isnan(r["paired"]) else f"{r['paired'] / r['paired_se']:+.1f}"
        pdv = "-" if math.isnan(r["paired"]) else f"{r['paired']:+.1f} ± {r['paired_se']:.1f}"
        lines.append(f"| {r['case']} | {r['window']} | {r['quantity']} | {o} | "
                     f"{r['liggghts']:.1f} ± {r['liggghts_se']:.1f} | {d} | {z} | {pdv} | {pz} | {r['samples']} |")
    open(a.out + ".md", "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
