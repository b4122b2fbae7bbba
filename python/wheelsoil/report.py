"""``wheelsoil-report``: the paper's figures (PNG) and a Markdown report from a results
table of ``wheelsoil-sweep``.

    wheelsoil-report --table out/sweeps/tiny.csv --out out/reports/tiny
    wheelsoil-report --config python/configs/paper_fig4.toml

Writes into ``--out``:

* ``fig4_<setup>.png``: drawbar pull, gross traction and sinkage against slip, one line
  per side slip, one column per material (prescribed-slip rows);
* ``fig5_<setup>.png``: lateral force (``side_force``), Mx/R and Mz/R against slip;
* ``fig6_stress_profiles.png``: normal and shear stress against the rim angle of every
  point with a stress CSV, averaged over the run's averaging window, with the
  tilted-sine fit (eqs. 17-18) over the normal stress;
* ``fig8_stress_angles.png``: peak normal stress, entry, exit and peak angles against
  slip (from the tilted-sine fit; without the fits, from the profile and the FMU's
  entry/exit angle outputs);
* ``fig7_velocities.png`` and ``fig9_velocities.png``: the particle velocities at and
  under the rim of every point with a velocity CSV (``wheelsoil.velocity``);
* ``bekker_fit.json`` (``{material: {bekker.* : value}}``, with ``bekker.source = 2``)
  and ``bekker_fit_<material>.json`` (flat: loads straight into the FMU as start
  values) when the table has enough points of the fitted soil model;
* ``report.md``: the tables (means ± standard errors), the fits, our Table 4 beside the
  paper's, the failed points.

A ``<setup>`` is one combination of everything but material, side slip, slip and seed
(soil model, DEM knobs, protocol): each gets its own figures 4 and 5. Several seeds of
one point are averaged; their standard error is the larger of the combined per-run
standard errors and the scatter between the seeds.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import math
import os
import pathlib
import re
import sys
import textwrap

import numpy as np

from .stats import seed_mean
from .table import latest_by_id, read_rows

__all__ = ["main", "build_report", "paper_table4", "average_profile"]

ROOT = pathlib.Path(__file__).resolve().parents[2]
WHEEL_RADIUS = 0.5349 / 2.0
WHEEL_LOAD = 980.33

#: Grid keys that are the axes of one figure, not part of its setup.
FIGURE_AXES = {"material", "side_slip_deg", "slip", "seed", "drive_mode"}
#: Columns that are results or bookkeeping, never setup.
NOT_SETUP_SUFFIX = ("_mean", "_sem")
META = {"point_id", "n_samples", "wall_s", "wall_per_sim", "stress_csv", "velocity_csv", "git_commit",
        "fmu_guid", "fmu_sha256", "finished_utc", "worker", "error"}

#: Most stress profiles figure 6 shows.
MAX_PROFILES = 12

TABLE4_KEYS = ["kc", "kphi", "n", "kx", "ky", "d", "e", "mu_rr", "alpha"]
TABLE4_LABEL = {"kc": "kc [N/m^(n+1)]", "kphi": "kphi [kN/m^(n+2)]", "n": "n", "kx": "Kx [m]",
                "ky": "Ky [m]", "d": "D", "e": "E", "mu_rr": "mu_rr", "alpha": "alpha"}


def _fits():
    """wheelsoil.fits, or None while it is not there."""
    try:
        from . import fits
        return fits
    except ImportError:
        return None


def paper_table4(path=None):
    """{material: {bekker.* name: value}} of the paper's Table 4 as the FMU's presets
    hold it (resources/materials.txt; kphi in N/m^(n+2)). {} when the file is absent."""
    path = pathlib.Path(path or ROOT / "resources" / "materials.txt")
    if not path.is_file():
        return {}
    out, cur = {}, None
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        m = re.fullmatch(r"\[(.+)\]", line)
        if m:
            cur = out.setdefault(m.group(1), {})
        elif cur is not None and "=" in line:
            k, v = (s.strip() for s in line.split("=", 1))
            if k.startswith("bekker."):
                cur[k] = float(v)
    return {k: v for k, v in out.items() if v}


def _f(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return float("nan")
    return v


def _setup_keys(header):
    keys = []
    for c in header:
        if c in META or c in FIGURE_AXES or c.endswith(NOT_SETUP_SUFFIX):
            continue
        keys.append(c)
    return keys


def _slug(s):
    return re.sub(r"[^A-Za-z0-9.+-]+", "_", s).strip("_")


def _setups(rows, keys):
    """{setup tuple: rows}, and {setup tuple: file-name slug}."""
    groups = {}
    for r in rows:
        groups.setdefault(tuple((k, r.get(k, "")) for k in keys), []).append(r)
    by_model = {}
    for s in groups:
        by_model.setdefault(dict(s).get("soil_model", ""), []).append(s)
    slugs = {}
    for model, ss in by_model.items():
        for s in ss:
            slug = _slug(str(model) or "setup")
            if len(ss) > 1:
                slug += "_" + hashlib.sha256(repr(s).encode()).hexdigest()[:6]
            slugs[s] = slug
    return groups, slugs


def _describe(setup):
    return ", ".join(f"{k} = {v}" for k, v in setup if v != "")


def aggregate(rows, keys, outputs):
    """Rows averaged over seeds: {key tuple: {out: (mean, sem), 'n': seeds, 'rows': [...]}}."""
    groups = {}
    for r in rows:
        groups.setdefault(tuple(r.get(k, "") for k in keys), []).append(r)
    out = {}
    for k, rs in groups.items():
        d = {"n": len(rs), "rows": rs}
        for o in outputs:
            m = np.array([_f(r.get(f"{o}_mean")) for r in rs])
            s = np.array([_f(r.get(f"{o}_sem")) for r in rs])
            ok = np.isfinite(m)
            if not ok.any():
                d[o] = (float("nan"), float("nan"))
                continue
            d[o] = seed_mean(m[ok], s[ok])
        out[k] = d
    return out


def _plot_vs_slip(plt, agg, materials, panels, title, path):
    """One column per material, one row per panel (label, output, scale)."""
    fig, axes = plt.subplots(len(panels), len(materials), figsize=(4.2 * len(materials), 2.8 * len(panels)),
                             squeeze=False, sharex=True)
    betas = sorted({k[1] for k in agg})
    cmap = plt.get_cmap("viridis")
    for j, mat in enumerate(materials):
        for i, (label, out, scale) in enumerate(panels):
            ax = axes[i][j]
            for bi, beta in enumerate(betas):
                pts = sorted((k[2], v[out]) for k, v in agg.items() if k[0] == mat and k[1] == beta)
                if not pts:
                    continue
                x = np.array([p[0] for p in pts]) * 100.0
                y = np.array([p[1][0] for p in pts]) * scale
                e = np.array([p[1][1] for p in pts]) * scale
                ax.errorbar(x, y, yerr=np.where(np.isfinite(e), e, 0.0), marker="o", ms=3,
                            capsize=2, color=cmap(bi / max(len(betas) - 1, 1)),
                            label=f"{beta:g}°")
            ax.axhline(0.0, color="0.8", lw=0.6, zorder=0)
            ax.set_ylabel(label)
            if i == 0:
                ax.set_title(f"material {mat}")
            if i == len(panels) - 1:
                ax.set_xlabel("slip [%]")
            ax.grid(alpha=0.3)
    axes[0][-1].legend(title="side slip", fontsize=7, title_fontsize=7)
    fig.suptitle(textwrap.fill(title, width=60 * len(materials)), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def average_profile(path, t_from):
    """The stress profile of a stress CSV averaged over its records after ``t_from``
    (weighted by DEM steps): (theta_deg, normal_pa, shear_pa, records used), or None."""
    acc = {}
    times = set()
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
            if t <= t_from + 1e-9:
                continue
            times.add(t)
            w = float(row.get("steps") or 1.0)
            a = acc.setdefault(float(row["theta_deg"]), [0.0, 0.0, 0.0])
            a[0] += w * float(row["normal_stress_pa"])
            a[1] += w * float(row["shear_stress_pa"])
            a[2] += w
    if not acc:
        return None
    th = np.array(sorted(acc))
    wsum = np.array([acc[t][2] for t in th])
    wsum[wsum == 0] = 1.0
    n = np.array([acc[t][0] for t in th]) / wsum
    s = np.array([acc[t][1] for t in th]) / wsum
    return th, n, s, len(times)


def _case_label(r):
    dm = r.get("drive_mode", "")
    if dm == "prescribed":
        return f"{r['material']} {_f(r['side_slip_deg']):g}° slip {100 * _f(r['slip']):.1f} %"
    return f"{r['material']} {_f(r['side_slip_deg']):g}° {dm} (slip {100 * _f(r.get('slip_ratio_mean')):.1f} %)"


def _stress_rows(rows, table_dir, select=None, column="stress_csv", load=None):
    """(row, averaged profile) of the rows with a stress CSV, filtered by ``select``
    ({"materials": [...], "side_slips_deg": [...], "slips": [...]}: the slips filter
    prescribed-slip rows only; a missing or empty entry keeps all). With ``column``
    ``"velocity_csv"`` and ``load`` :func:`wheelsoil.velocity.average_field`: the rows
    with a velocity CSV and their averaged fields."""
    load = load or average_profile
    select = select or {}
    mats = {str(m) for m in select.get("materials") or []}
    betas = [float(b) for b in select.get("side_slips_deg") or []]
    slips = [float(x) for x in select.get("slips") or []]
    out = []
    for r in rows:
        rel = r.get(column)
        if not rel:
            continue
        p = os.path.join(table_dir, str(rel))
        if not os.path.isfile(p):
            continue
        if mats and str(r.get("material")) not in mats:
            continue
        if betas and not any(abs(_f(r["side_slip_deg"]) - b) < 1e-9 for b in betas):
            continue
        if slips and r.get("drive_mode") == "prescribed":
            if not any(abs(_f(r["slip"]) - s) < 1e-6 for s in slips):
                continue
        prof = load(p, _f(r["stop_time"]) - _f(r["average_window"]))
        if prof is None:
            continue
        out.append((r, prof))
    order = {"prescribed": 0, "towed": 1, "self_propelled": 2}
    out.sort(key=lambda x: (str(x[0]["material"]), _f(x[0]["side_slip_deg"]),
                            order.get(x[0].get("drive_mode"), 3), _f(x[0].get("slip"))))
    return out


def _stress_figures(plt, srows, outdir, fits):
    """fig6 and fig8; returns the stress fit table rows."""
    fit_rows = []
    n = len(srows)
    fig, axes = plt.subplots(2, n, figsize=(3.3 * n, 5.2), squeeze=False, sharey="row")
    for j, (r, (th, sn, ss, nrec)) in enumerate(srows):
        fit = None
        if fits is not None:
            try:
                fit = fits.fit_tilted_sine(np.radians(th), sn)
            except Exception as e:  # a fit that fails is reported, not fatal
                fit = {"error": str(e)}
        ax = axes[0][j]
        ax.plot(th, sn / 1e3, "o", ms=3, color="tab:blue", label="DEM")
        if fit and "error" not in fit and hasattr(fits, "tilted_sine"):
            tt = np.linspace(th.min(), th.max(), 400)
            ax.plot(tt, fits.tilted_sine(np.radians(tt), fit["theta1"], fit["theta2"], fit["t"],
                                         fit["sigma_max"]) / 1e3, "-", color="tab:red",
                    lw=1.2, label=f"tilted sine, R² {fit['r2']:.2f}")
        ax.set_title(_case_label(r), fontsize=8)
        ax.legend(fontsize=6)
        ax.grid(alpha=0.3)
        axes[1][j].plot(th, ss / 1e3, "s-", ms=3, lw=0.8, color="tab:green")
        axes[1][j].axhline(0.0, color="0.7", lw=0.6)
        axes[1][j].set_xlabel("angle from bottom, forward [deg]")
        axes[1][j].grid(alpha=0.3)
        k = int(np.argmax(sn))
        fit_rows.append({"row": r, "records": nrec, "fit": fit, "peak_direct": (th[k], sn[k])})
    axes[0][0].set_ylabel("normal stress [kPa]")
    axes[1][0].set_ylabel("shear stress [kPa]")
    fig.suptitle("stress profiles along the rim (means over the averaging window)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig6_stress_profiles.png"), dpi=110)
    plt.close(fig)

    # figure 8: peak stress and the angles against the measured slip
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(5.0, 5.6), sharex=True)
    mats = sorted({str(f["row"]["material"]) for f in fit_rows})
    for mat in mats:
        pts = []
        for f in fit_rows:
            if str(f["row"]["material"]) != mat:
                continue
            slip = _f(f["row"].get("slip_ratio_mean")) * 100
            fit = f["fit"]
            if fit and "error" not in fit:
                pts.append((slip, fit["sigma_max"], math.degrees(fit["theta1"]),
                            math.degrees(fit["theta2"]), math.degrees(fit["theta_m"])))
            else:  # no fit: the profile's own peak and the FMU's angle outputs
                pts.append((slip, f["peak_direct"][1], math.degrees(_f(f["row"].get("entry_angle_mean"))),
                            -math.degrees(_f(f["row"].get("exit_angle_mean"))), f["peak_direct"][0]))
        pts.sort()
        p = np.array(pts)
        a1.plot(p[:, 0], p[:, 1] / 1e3, "o-", label=f"{mat}")
        a2.plot(p[:, 0], p[:, 2], "^-", label=f"{mat} entry θ1")
        a2.plot(p[:, 0], p[:, 3], "v-", label=f"{mat} exit θ2")
        a2.plot(p[:, 0], p[:, 4], "o--", label=f"{mat} peak θm")
    src = "tilted-sine fit" if fits is not None else "profile peak and FMU entry/exit angles (no fits)"
    a1.set_ylabel("max normal stress [kPa]")
    a1.set_title(f"figure 8: {src}", fontsize=9)
    a1.legend(fontsize=7)
    a2.set_ylabel("angle [deg]")
    a2.set_xlabel("slip [%] (measured)")
    a2.legend(fontsize=6, ncol=2)
    for a in (a1, a2):
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig8_stress_angles.png"), dpi=110)
    plt.close(fig)
    return fit_rows


def _pm(v, scale=1.0, digits=1):
    m, s = v
    if not math.isfinite(m):
        return "–"
    if not math.isfinite(s) or s == 0.0:
        return f"{m * scale:.{digits}f}"
    return f"{m * scale:.{digits}f} ± {s * scale:.{digits}f}"


def _fit_rows_for(rows, material):
    out = []
    for r in rows:
        if str(r.get("material")) != material:
            continue
        slip = _f(r.get("slip_ratio_mean"))
        out.append({"slip": slip if math.isfinite(slip) else _f(r.get("slip")),
                    "slip_angle_deg": _f(r.get("side_slip_deg")),
                    "wheel_load": _f(r.get("wheel.load")) if r.get("wheel.load", "") != "" else WHEEL_LOAD,
                    **({"wheel_diameter": _f(r["wheel.diameter"])} if r.get("wheel.diameter", "") != "" else {}),
                    **({"wheel_width": _f(r["wheel.width"])} if r.get("wheel.width", "") != "" else {}),
                    **{k: _f(r.get(f"{k}_mean")) for k in
                       ("drawbar_pull", "gross_traction", "sinkage", "side_force")}})
    return out


def _enough_for_fit(rows, min_points):
    slips = {round(_f(r["slip"]), 9) for r in rows}
    betas = {round(_f(r["slip_angle_deg"]), 9) for r in rows}
    return len(rows) >= min_points and len(slips) >= 3 and len(betas) >= 2 and 0.0 in betas


def build_report(table, outdir, stress=None, fit_soil_model="dem", fit_seed=0,
                 min_fit_points=12, fit=True):
    """Write the figures, the fits and report.md for the results table; returns the
    report's path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(outdir, exist_ok=True)
    table_dir = os.path.dirname(os.path.abspath(table))
    with open(table, newline="") as f:
        header = next(csv.reader(f), [])
    rows = list(latest_by_id(read_rows(table)).values())
    ok = [r for r in rows if not r.get("error")]
    failed = [r for r in rows if r.get("error")]
    fits = _fits()
    md = [f"# Sweep report: `{os.path.basename(table)}`", ""]
    gits = sorted({str(r.get("git_commit", "")) for r in rows} - {""})
    guids = sorted({str(r.get("fmu_guid", "")) for r in rows} - {""})
    wall = sum(_f(r.get("wall_s")) for r in rows if math.isfinite(_f(r.get("wall_s"))))
    md += [f"{len(rows)} points, {len(ok)} finished, {len(failed)} failed; "
           f"{wall:.1f} s of worker wall time in all. Commit(s) {', '.join(gits) or '–'}; "
           f"FMU GUID(s) {', '.join(guids) or '–'}.", "",
           "Means over each run's averaging window; ± is the standard error of the mean "
           "(autocorrelation-corrected; over seeds: the larger of the combined per-run error "
           "and the scatter between seeds). Bekker/Janosi rows are steady, so they show none.", ""]

    keys = _setup_keys(header)
    pres = [r for r in ok if r.get("drive_mode") == "prescribed"]
    groups, slugs = _setups(pres, keys)
    outputs = ["drawbar_pull", "gross_traction", "sinkage", "side_force", "Mx", "Mz", "Fz",
               "wall_per_sim"]
    for setup, grows in sorted(groups.items(), key=lambda kv: slugs[kv[0]]):
        slug = slugs[setup]
        for r in grows:  # wall_per_sim as an output with no error
            r["wall_per_sim_mean"], r["wall_per_sim_sem"] = r.get("wall_per_sim"), float("nan")
        agg = aggregate(grows, ["material", "side_slip_deg", "slip"], outputs)
        agg = {(str(k[0]), _f(k[1]), _f(k[2])): v for k, v in agg.items()}
        mats = sorted({k[0] for k in agg})
        desc = _describe(setup)
        d = _f(dict(setup).get("wheel.diameter"))
        r_over = 2.0 / d if math.isfinite(d) and d > 0 else 1.0 / WHEEL_RADIUS
        _plot_vs_slip(plt, agg, mats, [("drawbar pull [N]", "drawbar_pull", 1.0),
                                       ("gross traction [N]", "gross_traction", 1.0),
                                       ("sinkage [mm]", "sinkage", 1e3)],
                      f"figure 4: {desc}", os.path.join(outdir, f"fig4_{slug}.png"))
        _plot_vs_slip(plt, agg, mats, [("lateral force [N]", "side_force", 1.0),
                                       ("Mx / R [N]", "Mx", r_over), ("Mz / R [N]", "Mz", r_over)],
                      f"figure 5: {desc}", os.path.join(outdir, f"fig5_{slug}.png"))
        md += [f"## {desc}", "", f"![figure 4](fig4_{slug}.png)", "", f"![figure 5](fig5_{slug}.png)", "",
               "| material | side slip [°] | slip [%] | seeds | drawbar pull [N] | gross traction [N] "
               "| sinkage [mm] | lateral force [N] | Mx [N m] | Mz [N m] | Fz [N] | wall/sim |",
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for k in sorted(agg):
            v = agg[k]
            md.append(f"| {k[0]} | {k[1]:g} | {100 * k[2]:.1f} | {v['n']} | {_pm(v['drawbar_pull'])} "
                      f"| {_pm(v['gross_traction'])} | {_pm(v['sinkage'], 1e3, 2)} | {_pm(v['side_force'])} "
                      f"| {_pm(v['Mx'], 1, 2)} | {_pm(v['Mz'], 1, 2)} | {_pm(v['Fz'])} "
                      f"| {_pm(v['wall_per_sim'], 1, 2)} |")
        md.append("")

    others = [r for r in ok if r.get("drive_mode") != "prescribed"]
    if others:
        md += ["## Towed and self-propelled points", "",
               "| material | side slip [°] | drive mode | soil model | slip [%] (measured) | drawbar pull [N] "
               "| gross traction [N] | sinkage [mm] | lateral force [N] |",
               "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in sorted(others, key=lambda r: (str(r["material"]), _f(r["side_slip_deg"]), r["drive_mode"])):
            g = lambda o, s=1.0, d=1: _pm((_f(r.get(f"{o}_mean")), _f(r.get(f"{o}_sem"))), s, d)  # noqa: E731
            md.append(f"| {r['material']} | {_f(r['side_slip_deg']):g} | {r['drive_mode']} | {r['soil_model']} "
                      f"| {g('slip_ratio', 100)} | {g('drawbar_pull')} | {g('gross_traction')} "
                      f"| {g('sinkage', 1e3, 2)} | {g('side_force')} |")
        md.append("")

    srows = _stress_rows(ok, table_dir, stress)
    if len(srows) > MAX_PROFILES:
        md += [f"{len(srows)} points have stress profiles; figure 6 shows the first {MAX_PROFILES} "
               "(choose with [report] stress_materials, stress_side_slips_deg, stress_slips).", ""]
        srows = srows[:MAX_PROFILES]
    if srows:
        fit_rows = _stress_figures(plt, srows, outdir, fits)
        md += ["## Stress profiles (figures 6 and 8)", "", "![figure 6](fig6_stress_profiles.png)", "",
               "![figure 8](fig8_stress_angles.png)", ""]
        if fits is None:
            md += ["The tilted-sine fit (`wheelsoil.fits`) is not installed: figure 8 shows the "
                   "profile's own peak and the FMU's entry/exit angle outputs.", ""]
        md += ["Angles from the bottom of the wheel; θ1, θ2 and θm on one axis, positive forward "
               "(eq. 18: θ2 < 0 when the rim leaves the soil behind the bottom); the FMU's "
               "`exit_angle` output is measured backward. Records: stress-CSV records averaged.", "",
               "| case | records | entry θ1 [°] | exit θ2 [°] | peak θm [°] | max normal stress [kPa] "
               "| fit R² | FMU entry_angle / exit_angle [°] |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for f in fit_rows:
            r, tfit = f["row"], f["fit"]
            fmu_angles = (f"{math.degrees(_f(r.get('entry_angle_mean'))):.1f} / "
                          f"{math.degrees(_f(r.get('exit_angle_mean'))):.1f}")
            if tfit and "error" not in tfit:
                md.append(f"| {_case_label(r)} | {f['records']} | {math.degrees(tfit['theta1']):.1f} "
                          f"| {math.degrees(tfit['theta2']):.1f} | {math.degrees(tfit['theta_m']):.1f} "
                          f"| {tfit['sigma_max'] / 1e3:.1f} | {tfit['r2']:.3f} | {fmu_angles} |")
            else:
                why = tfit["error"] if tfit else "no fit"
                md.append(f"| {_case_label(r)} | {f['records']} | – | – | {f['peak_direct'][0]:.1f} "
                          f"| {f['peak_direct'][1] / 1e3:.1f} | – ({why}) | {fmu_angles} |")
        md.append("")

    md += _velocity_section(plt, ok, table_dir, stress, outdir)

    from .fidelity import section as fidelity_section

    md += fidelity_section(plt, ok, outdir)

    md += _table4_section(ok, outdir, fits, fit, fit_soil_model, fit_seed, min_fit_points)

    if failed:
        md += ["## Failed points", "", "| point | inputs | error |", "| --- | --- | --- |"]
        for r in failed:
            inputs = ", ".join(f"{k} = {r[k]}" for k in ("material", "side_slip_deg", "slip", "drive_mode",
                                                            "soil_model") if r.get(k, "") != "")
            err = str(r["error"]).replace("|", "\\|")
            md.append(f"| `{r['point_id']}` | {inputs} | {err[:400]} |")
        md.append("")
    path = os.path.join(outdir, "report.md")
    with open(path, "w") as f:
        f.write("\n".join(md))
    return path


def _velocity_section(plt, ok, table_dir, select, outdir):
    """Figures 7 and 9 from the rows with a velocity CSV (the stress selection applies)."""
    from . import velocity as V

    vrows = _stress_rows(ok, table_dir, select, "velocity_csv", V.average_field)[:MAX_PROFILES]
    if not vrows:
        return []

    def radius(r):
        d = _f(r.get("wheel.diameter"))
        return d / 2.0 if math.isfinite(d) and d > 0 else WHEEL_RADIUS

    def stress(r):
        rel = r.get("stress_csv")
        p = os.path.join(table_dir, str(rel)) if rel else ""
        prof = average_profile(p, _f(r["stop_time"]) - _f(r["average_window"])) if os.path.isfile(p) else None
        return prof[:3] if prof else None

    rows = V.velocity_figures(plt, vrows, outdir, radius, _case_label, stress)
    md = ["## Particle velocities (figures 7 and 9)", "", "![figure 7](fig7_velocities.png)", "",
          "![figure 9](fig9_velocities.png)", "",
          "Particle-centre velocities in the wheel's mid-plane slab (|y| < width/2), binned on the "
          "wheel-centred grid of `dem.velocity_csv` (x along the heading, z up) and averaged over the "
          "records of the averaging window, weighted by samples; figure 9 in the ground frame, "
          "figure 7 relative to the rim surface at the bins next to the rim.", "",
          "| case | records | particle samples | mean speed next to the rim [mm/s] | wheel v_x [mm/s] "
          "| rim speed ω r [mm/s] |", "| --- | --- | --- | --- | --- | --- |"]
    for label, nrec, vmag, wvx, rim, n in rows:
        md.append(f"| {label} | {nrec} | {n} | {1e3 * vmag:.1f} | {1e3 * wvx:.1f} | {1e3 * rim:.1f} |")
    return md + [""]


def _table4_section(ok, outdir, fits, fit, soil_model, seed, min_points):
    md = ["## Bekker/Janosi parameters: our Table 4 beside the paper's", ""]
    paper = paper_table4()
    src = [r for r in ok if r.get("soil_model") == soil_model and r.get("drive_mode") == "prescribed"]
    mats = sorted({str(r["material"]) for r in src} | set(paper))
    ours, skipped = {}, []
    if not fit:
        skipped.append("fits switched off (--no-fit)")
    elif fits is None or not hasattr(fits, "fit_bekker_janosi"):
        skipped.append("`wheelsoil.fits.fit_bekker_janosi` is not installed")
    else:
        for mat in mats:
            rows = _fit_rows_for(src, mat)
            if not rows:
                continue
            if not _enough_for_fit(rows, min_points):
                skipped.append(f"{mat}: {len(rows)} {soil_model} rows, need {min_points} with 3 slips "
                               "and side slip 0 plus another")
                continue
            try:
                ours[mat] = fits.fit_bekker_janosi(rows, material=mat if mat in paper else None, seed=seed)
            except Exception as e:  # a fit that fails is reported, not fatal
                skipped.append(f"{mat}: the fit failed: {e}")
    cols = []
    for mat in mats:
        if mat in paper:
            cols.append((f"paper {mat}", paper[mat]))
        if mat in ours:
            cols.append((f"ours {mat}", ours[mat]["params"]))
    if ours:
        md += [f"Fitted to the `{soil_model}` rows (prescribed slip) by `wheelsoil.fits.fit_bekker_janosi` "
               f"(seed {seed}); the paper's values are the FMU's presets (resources/materials.txt).", ""]
    if cols:
        md += ["| parameter | " + " | ".join(c[0] for c in cols) + " |",
               "| --- |" + " --- |" * len(cols)]
        for k in TABLE4_KEYS:
            scale = 1e-3 if k == "kphi" else 1.0
            cells = []
            for _, p in cols:
                v = p.get(f"bekker.{k}")
                cells.append("–" if v is None else f"{v * scale:.4g}")
            md.append(f"| {TABLE4_LABEL[k]} | " + " | ".join(cells) + " |")
        for out in ("drawbar_pull", "gross_traction", "sinkage", "side_force"):
            cells = []
            for name, _ in cols:
                mat = name.split(" ", 1)[1]
                r2 = ours[mat].get("r2", {}).get(out) if name.startswith("ours") else None
                cells.append("–" if r2 is None else f"{r2:.3f}")
            if any(c != "–" for c in cells):
                md.append(f"| R² {out} | " + " | ".join(cells) + " |")
        md.append("")
    for s in skipped:
        md.append(f"- not fitted: {s}")
    if skipped:
        md.append("")
    if ours:
        nested = {}
        for mat, res in ours.items():
            flat = {"bekker.source": 2, **{k: float(v) for k, v in res["params"].items()}}
            nested[mat] = flat
            with open(os.path.join(outdir, f"bekker_fit_{_slug(mat)}.json"), "w") as f:
                json.dump(flat, f, indent=1)
        with open(os.path.join(outdir, "bekker_fit.json"), "w") as f:
            json.dump(nested, f, indent=1)
        md += ["`bekker_fit.json` holds `{material: {bekker.* : value}}`; each "
               "`bekker_fit_<material>.json` loads straight into the FMU as start values (with "
               "`bekker.source = 2`), e.g. `simulate_fmu(fmu, start_values={**json.load(f), "
               "\"material\": \"1311\"})`.", ""]
    return md


def main(argv=None):
    p = argparse.ArgumentParser(prog="wheelsoil-report",
                                description="The paper's figures and a Markdown report from a sweep table.")
    p.add_argument("--config", help="a sweep TOML file: its [output] table and [report] settings")
    p.add_argument("--table", help="results CSV of wheelsoil-sweep")
    p.add_argument("--out", help="output folder (default: <table stem>_report beside the table)")
    p.add_argument("--stress-slips", help="slip ratios whose prescribed-slip stress profiles to show "
                   "(default: all with a stress CSV); towed and self-propelled are always shown")
    p.add_argument("--stress-materials", help="materials whose stress profiles to show (default all)")
    p.add_argument("--stress-side-slips", help="side slips [deg] whose stress profiles to show (default all)")
    p.add_argument("--fit-soil-model", help="soil model whose rows the Bekker/Janosi fit uses (default dem)")
    p.add_argument("--fit-seed", type=int, help="seed of the fit's differential evolution (default 0)")
    p.add_argument("--min-fit-points", type=int, help="fewest rows per material to fit (default 12)")
    p.add_argument("--no-fit", action="store_true", help="skip the Bekker/Janosi fit")
    a = p.parse_args(argv)
    cfg = {}
    if a.config:
        from .grid import load_toml
        cfg = load_toml(a.config)
    rep = cfg.get("report", {})
    table = a.table or cfg.get("output", {}).get("table")
    if not table or not os.path.isfile(table):
        print(f"wheelsoil-report: the results table {table!r} does not exist; remedy: run "
              "wheelsoil-sweep first, or name the table with --table", file=sys.stderr)
        return 2
    out = a.out or rep.get("out") or os.path.splitext(table)[0] + "_report"
    stress = {"slips": rep.get("stress_slips"), "materials": rep.get("stress_materials"),
              "side_slips_deg": rep.get("stress_side_slips_deg")}
    if a.stress_slips:
        stress["slips"] = [float(x) for x in a.stress_slips.split(",")]
    if a.stress_materials:
        stress["materials"] = a.stress_materials.split(",")
    if a.stress_side_slips:
        stress["side_slips_deg"] = [float(x) for x in a.stress_side_slips.split(",")]
    path = build_report(table, out, stress=stress,
                        fit_soil_model=a.fit_soil_model or rep.get("fit_soil_model", "dem"),
                        fit_seed=a.fit_seed if a.fit_seed is not None else rep.get("fit_seed", 0),
                        min_fit_points=a.min_fit_points or rep.get("min_fit_points", 12),
                        fit=not a.no_fit)
    print(f"wheelsoil-report: wrote {path} and its figures", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
