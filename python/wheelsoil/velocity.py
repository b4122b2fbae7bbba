"""Figures 7 and 9 of the paper from the FMU's velocity-field CSVs (``dem.velocity_csv``).

The CSV (src/soil/velocity_csv.rs) holds, per record, the particle-centre velocities
binned on a square grid in the wheel's vertical mid-plane (particles in the slab
|y| < width/2): ``time_s,x_m,z_m`` (bin centre relative to the wheel centre, x along
the heading, z up), ``vx_mps,vy_mps,vz_mps`` (mean velocity in the ground frame),
``samples`` (particle samples in the bin), ``instants`` (sampling instants of the
record, one per communication step) and the wheel's mean ``wheel_vx_mps``,
``wheel_vz_mps``, ``wheel_omega_radps`` over the same instants. Only bins with samples
are written.

* figure 9 (``fig9_velocities.png``): the field under the wheel, averaged over the
  records of the averaging window, as arrows in the ground frame, with the wheel's
  forward velocity (at the top) and the rim velocity at the rear, front and bottom of
  the rim as black arrows, as the paper draws them;
* figure 7 (``fig7_velocities.png``): the velocity of the particles next to the rim
  relative to the rim surface, against the rim angle (0 at the bottom, positive
  forward, the stress CSV's angle): slip velocity along the rim (rim minus particle,
  along the spin direction, so positive where the rim drags the particle and the shear
  stress resists the spin) and the normal velocity (positive away from the wheel),
  below the stress profiles of the same point where it has a stress CSV. The paper's
  figure 7 also shows the velocity at the contact point; the CSV has particle-centre
  velocities only, so that row is not drawn.
"""

from __future__ import annotations

import csv
import math
import os

import numpy as np

__all__ = ["average_field", "rim_profile", "velocity_figures"]


def average_field(path, t_from):
    """The field of a velocity CSV averaged over its records after ``t_from``, weighted by
    samples: dict with arrays ``x, z, vx, vy, vz, samples``, the wheel's mean ``wheel``
    (vx, vz, omega; weighted by instants), ``bin`` [m] and ``records``; None when no record
    lies after ``t_from``."""
    acc = {}
    wheel = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            t = float(row["time_s"])
            if t <= t_from + 1e-9:
                continue
            n = float(row["samples"])
            a = acc.setdefault((float(row["x_m"]), float(row["z_m"])), [0.0, 0.0, 0.0, 0.0])
            a[0] += n * float(row["vx_mps"])
            a[1] += n * float(row["vy_mps"])
            a[2] += n * float(row["vz_mps"])
            a[3] += n
            wheel[t] = (float(row["instants"]), float(row["wheel_vx_mps"]),
                        float(row["wheel_vz_mps"]), float(row["wheel_omega_radps"]))
    if not acc:
        return None
    keys = sorted(acc)
    x = np.array([k[0] for k in keys])
    z = np.array([k[1] for k in keys])
    s = np.array([acc[k] for k in keys])
    n = s[:, 3]
    w = np.array(list(wheel.values()))
    wm = (w[:, 1:] * w[:, :1]).sum(axis=0) / w[:, 0].sum()
    ux = np.unique(np.round(x, 6))
    uz = np.unique(np.round(z, 6))
    steps = np.concatenate([np.diff(ux), np.diff(uz)])
    steps = steps[steps > 1e-9]
    return {"x": x, "z": z, "vx": s[:, 0] / n, "vy": s[:, 1] / n, "vz": s[:, 2] / n,
            "samples": n, "wheel": wm, "bin": float(steps.min()) if steps.size else float("nan"),
            "records": len(wheel)}


def rim_profile(field, radius):
    """Velocities relative to the rim of the bins next to it (centres at
    ``radius - bin/2 < rho <= radius + bin`` below the centre): (theta_deg, slip
    velocity, normal velocity, samples), sorted by angle. Slip velocity: (rim - particle)
    along the rim's direction of spin; normal: (particle - rim) along the outward
    normal."""
    x, z, b = field["x"], field["z"], field["bin"]
    rho = np.hypot(x, z)
    keep = (rho > radius - 0.5 * b) & (rho <= radius + b) & (z < 0)
    x, z, rho = x[keep], z[keep], rho[keep]
    vx, vz, n = field["vx"][keep], field["vz"][keep], field["samples"][keep]
    wvx, wvz, om = field["wheel"]
    # Rim surface velocity at the bin centre: v_w + omega y x d, with y x (dx, 0, dz) = (dz, 0, -dx).
    rx, rz = wvx + om * z, wvz - om * x
    sgn = 1.0 if om >= 0 else -1.0
    tx, tz = sgn * z / rho, -sgn * x / rho  # unit tangent along the spin
    slip = (rx - vx) * tx + (rz - vz) * tz
    normal = ((vx - rx) * x + (vz - rz) * z) / rho
    th = np.degrees(np.arctan2(x, -z))
    o = np.argsort(th)
    return th[o], slip[o], normal[o], n[o]


def _classes(th, y, w, width=10.0):
    """Sample-weighted means of ``y`` in angle classes of ``width`` degrees."""
    edges = np.arange(-90.0, 90.0 + width, width)
    c, m = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        k = (th >= lo) & (th < hi)
        if k.any():
            c.append(0.5 * (lo + hi))
            m.append(float((y[k] * w[k]).sum() / w[k].sum()))
    return np.array(c), np.array(m)


def velocity_figures(plt, vrows, outdir, radius_of, label_of, stress_of=None):
    """fig7 and fig9 for ``vrows``: (row, field) pairs. ``radius_of(row)``: wheel radius
    [m]; ``label_of(row)``: subplot title; ``stress_of(row)``: (theta_deg, normal_pa,
    shear_pa) or None. Returns the Markdown table rows (case, records, mean |v| of the
    bins in contact, wheel vx, rim speed)."""
    n = len(vrows)
    # figure 9, one arrow scale for all: the largest rim speed drawn 0.6 r long
    scale = max(max(abs(fd["wheel"][2]) * 1.0, abs(fd["wheel"][0]) / radius_of(r)) for r, fd in vrows) / 0.6
    scale = scale if math.isfinite(scale) and scale > 0 else 1.0
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 4.2), squeeze=False)
    md = []
    for j, (r, fd) in enumerate(vrows):
        ax = axes[0][j]
        rad = radius_of(r)
        wvx, wvz, om = fd["wheel"]
        q = ax.quiver(fd["x"], fd["z"], fd["vx"], fd["vz"], angles="xy", scale_units="xy",
                      scale=scale, width=0.004, color="tab:blue")
        t = np.linspace(0, 2 * np.pi, 200)
        ax.plot(rad * np.cos(t), rad * np.sin(t), "-", color="0.3", lw=1.0)
        big = dict(angles="xy", scale_units="xy", scale=scale, width=0.012, color="k")
        # forward velocity at the top; rim velocity at the rear, the front and the bottom
        ax.quiver([0.0], [0.4 * rad], [wvx], [wvz], **big)
        ax.quiver([-rad, rad, 0.0], [0.0, 0.0, -0.85 * rad],
                  [wvx, wvx, wvx - om * rad], [wvz + om * rad, wvz - om * rad, wvz], **big)
        ax.set_aspect("equal")
        ax.set_xlim(-1.6 * rad, 1.6 * rad)
        ax.set_ylim(-2.6 * rad, 0.8 * rad)
        ax.set_title(label_of(r), fontsize=8)
        ax.set_xlabel("x from wheel centre, forward [m]")
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("z from wheel centre [m]")
            ax.quiverkey(q, 0.2, 0.06, 0.05, "0.05 m/s", labelpos="E", fontproperties={"size": 7})
        th, slip, nv, ns = rim_profile(fd, rad)
        vmag = float(np.sqrt((fd["vx"] ** 2 + fd["vz"] ** 2)[np.hypot(fd["x"], fd["z"]) <= rad + fd["bin"]]).mean()) \
            if th.size else float("nan")
        md.append((label_of(r), fd["records"], vmag, wvx, om * rad, int(fd["samples"].sum())))
    fig.suptitle("figure 9: mean particle-centre velocities, ground frame\n"
                 "(black: the wheel's forward and rim velocities)", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig9_velocities.png"), dpi=110)
    plt.close(fig)

    # figure 7
    fig, axes = plt.subplots(2, n, figsize=(3.3 * n, 5.2), squeeze=False, sharex=True)
    for j, (r, fd) in enumerate(vrows):
        st = stress_of(r) if stress_of else None
        ax = axes[0][j]
        if st is not None:
            ax.plot(st[0], st[1] / 1e3, "o-", ms=2.5, lw=0.8, color="tab:blue", label="normal")
            ax.plot(st[0], st[2] / 1e3, "s-", ms=2.5, lw=0.8, color="tab:green", label="shear")
            ax.legend(fontsize=6)
        else:
            ax.text(0.5, 0.5, "no stress CSV", ha="center", va="center", transform=ax.transAxes, fontsize=7)
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_title(label_of(r), fontsize=8)
        ax.grid(alpha=0.3)
        ax = axes[1][j]
        th, slip, nv, ns = rim_profile(fd, radius_of(r))
        if th.size:
            ax.plot(th, 1e3 * slip, ".", ms=3, color="tab:red", alpha=0.5)
            ax.plot(th, 1e3 * nv, ".", ms=3, color="tab:purple", alpha=0.5)
            c, m = _classes(th, slip, ns)
            ax.plot(c, 1e3 * m, "-", color="tab:red", lw=1.2, label="slip (rim - particle)")
            c, m = _classes(th, nv, ns)
            ax.plot(c, 1e3 * m, "-", color="tab:purple", lw=1.2, label="normal (outward)")
            ax.legend(fontsize=6)
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_xlabel("angle from bottom, forward [deg]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("stress [kPa]")
    axes[1][0].set_ylabel("velocity relative to rim [mm/s]")
    fig.suptitle("figure 7: stress and particle-centre velocity relative to the rim, along the contact patch",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig7_velocities.png"), dpi=110)
    plt.close(fig)
    return md


def is_finite_field(fd):
    """Whether every velocity of a field is finite."""
    return all(np.isfinite(fd[k]).all() for k in ("vx", "vy", "vz")) and all(math.isfinite(v) for v in fd["wheel"])
