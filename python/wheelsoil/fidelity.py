"""The fidelity trade: for every point that was run at ``dem.fidelity = paper``, each
other preset's cost (wall seconds per simulated second) and its error against
``paper`` (mean difference with the standard error of the difference), as a
Markdown table and a plot of error against cost (``fidelity_trade.png``).

Rows from one sweep table (``wheelsoil.table``); several seeds of a point and
preset are averaged with ``report.aggregate`` (the larger of the combined per-run
error and the scatter between seeds).
"""

import math
import os

from .report import _f, _pm, aggregate

OUTPUTS = [  # (column, label, scale, digits)
    ("drawbar_pull", "drawbar pull [N]", 1.0, 1),
    ("gross_traction", "gross traction [N]", 1.0, 1),
    ("sinkage", "sinkage [mm]", 1e3, 2),
    ("side_force", "lateral force [N]", 1.0, 1),
    ("Mx", "Mx [N m]", 1.0, 2),
]
POINT = ("material", "side_slip_deg", "slip")
ORDER = ["preview", "standard", "custom", "paper"]


def compare(rows):
    """{point: {fidelity: {output: (mean, sem), 'wall_per_sim': (mean, sem), 'n': seeds}}} for
    the points that have a ``paper`` row, and the errors
    {point: {fidelity: {output: (diff, sem of diff)}}} against it."""
    dem = [r for r in rows if r.get("soil_model") == "dem" and r.get("drive_mode") == "prescribed"
           and r.get("fidelity", "") != "" and not r.get("error")]
    for r in dem:
        r.setdefault("wall_per_sim_mean", r.get("wall_per_sim"))
        r.setdefault("wall_per_sim_sem", "nan")
    agg = aggregate(dem, list(POINT) + ["fidelity"], [o for o, *_ in OUTPUTS] + ["wall_per_sim"])
    by_point = {}
    for k, v in agg.items():
        point = (str(k[0]), _f(k[1]), _f(k[2]))
        by_point.setdefault(point, {})[str(k[3])] = v
    by_point = {p: v for p, v in by_point.items() if "paper" in v}
    errors = {}
    for p, levels in by_point.items():
        ref = levels["paper"]
        errors[p] = {}
        for lev, v in levels.items():
            if lev == "paper":
                continue
            e = {}
            for o, *_ in OUTPUTS:
                (m, s), (m0, s0) = v[o], ref[o]
                e[o] = (m - m0, math.sqrt(s * s + s0 * s0))
            errors[p][lev] = e
    return by_point, errors


def _levels(d):
    return sorted(d, key=lambda x: (ORDER.index(x) if x in ORDER else len(ORDER), x))


def section(plt, rows, outdir):
    """Markdown lines (empty when no point was run at ``paper``) and the plot."""
    by_point, errors = compare(rows)
    if not by_point:
        return []
    md = ["## Fidelity presets against `paper`", "",
          "Each preset's means (over its seeds) and wall seconds per simulated second; below each, "
          "its difference from `paper` with the standard error of the difference.", ""]
    head = "| point | fidelity | seeds | wall/sim | " + " | ".join(lbl for _, lbl, *_ in OUTPUTS) + " |"
    md += [head, "| " + " | ".join(["---"] * (4 + len(OUTPUTS))) + " |"]
    for p in sorted(by_point):
        name = f"{p[0]}, {p[1]:g}°, {100 * p[2]:.1f} %"
        for lev in _levels(by_point[p]):
            v = by_point[p][lev]
            wall = v["wall_per_sim"][0]
            cells = [_pm(v[o], s, d) for o, _, s, d in OUTPUTS]
            md.append(f"| {name} | {lev} | {v['n']} | {wall:.1f} | " + " | ".join(cells) + " |")
            if lev != "paper":
                e = errors[p][lev]
                cells = [("Δ " + _pm(e[o], s, d)) for o, _, s, d in OUTPUTS]
                md.append(f"| | vs paper | | {by_point[p]['paper']['wall_per_sim'][0] / wall:.0f}× faster | "
                          + " | ".join(cells) + " |")
    md.append("")
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for ax, (o, lbl, s, _) in zip(axes, OUTPUTS[:3]):
        for p in sorted(errors):
            ref = by_point[p]["paper"]
            for lev in _levels(errors[p]):
                cost = by_point[p][lev]["wall_per_sim"][0]
                d, se = errors[p][lev][o]
                rel = 100 * abs(d) / max(abs(ref[o][0]), 1e-12)
                rel_se = 100 * se / max(abs(ref[o][0]), 1e-12)
                ax.errorbar([cost], [rel], yerr=[rel_se], fmt="o", capsize=3)
                ax.annotate(lev, (cost, rel), textcoords="offset points", xytext=(4, 4), fontsize=8)
            ax.axvline(ref["wall_per_sim"][0], color="0.6", ls="--", lw=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("wall s per simulated s (dashed: paper)")
        ax.set_ylabel("|error| against paper [%]")
        ax.set_title(lbl.split(" [")[0])
        ax.grid(True, alpha=0.3)
    fig.suptitle("fidelity presets: error against cost")
    fig.tight_layout()
    path = os.path.join(outdir, "fidelity_trade.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    md += ["![fidelity trade](fidelity_trade.png)", ""]
    return md
