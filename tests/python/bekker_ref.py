"""Independent numpy/scipy reference of the Bekker/Janosi model with side slip.

This module mirrors the reading of the paper's eqs. 19-27 that
``src/soil/bekker.rs`` documents, but is written separately from it: the
sinkage is found with ``scipy.optimize.brentq`` on the residual
``W + Q - sigma(z) * A(z)``, the towed and self-propelled slips with
``brentq`` on a bracket found by a grid scan. It is a plain module (no tests
inside); the pytest suite imports it to check the FMU's outputs.

Reading of the equations (SI units, angles in radians):

* ``sigma(z) = (kc / b + kphi) * |z|**n``                       (eq. 19)
* ``A(z) = sqrt(2 r z - z**2) * b * cos(beta) * (1 - i)**alpha`` (eq. 21)
* ``Q = d * i * exp(-e * i) * W``                               (eq. 22)
* sinkage: ``W + Q = sigma(z) * A(z)`` for z in [0, r]          (eq. 20);
  no root in [0, r] (wheel buried past its centre) or ``W + Q <= 0`` is an
  error (``ValueError``).
* ``tau_x = (c + sigma tan(phi)) (1 - exp(-r i / kx))``         (eq. 23)
* ``tau_y = (c + sigma tan(phi)) (1 - exp(-|r tan(beta)| / ky))`` (eq. 24)
* ``DBP = A (tau_x cos|beta| - tau_y sin|beta|)``               (eq. 25)
* ``S = sign(beta) A (tau_x sin|beta| + tau_y cos|beta|)`` (travel frame, +y left)
* ``RR = mu_rr W``, ``GTE = DBP + RR``                           (eqs. 26, 27)
* wheel frame: ``Fx = DBP cos(beta) + S sin(beta)``,
  ``Fy = -DBP sin(beta) + S cos(beta)``, ``Fz = W``, ``My = -GTE r``.
* entry angle ``acos(1 - z / r)``.
* position mode: ``Fz = sigma(z) A(z) / (1 + d i exp(-e i))``.

Slip i in [-1, 1), |beta| < pi/2.

Functions return plain dicts with the field names of the Rust
``BekkerOutput``: slip, sinkage, sigma, area, bulldozing, tau_x, tau_y,
drawbar_pull, side_force, rolling_resistance, gross_traction, fx, fy, fz, my,
entry_angle.
"""

import math

import numpy as np
from scipy.optimize import brentq

DEG = math.pi / 180.0

#: Table 4 of the paper (kphi converted from kN/m^(n+2) to N/m^(n+2));
#: c and phi are not in the paper: dry, cohesionless sand, phi = 34 deg.
PRESETS = {
    "1311": dict(kc=1.40, kphi=9920.0e3, n=1.48, c=0.0, phi=34.0 * DEG,
                 kx=0.164, ky=0.00124, d=0.703, e=1.00, mu_rr=0.207, alpha=0.684),
    "1111": dict(kc=1.20, kphi=31500.0e3, n=2.00, c=0.0, phi=34.0 * DEG,
                 kx=0.206, ky=0.00147, d=0.240, e=1.00, mu_rr=0.255, alpha=0.869),
}

#: The paper's wheel: D = 0.5349 m, b = 0.1699 m; load 980.33 N.
WHEEL_RADIUS = 0.5349 / 2.0
WHEEL_WIDTH = 0.1699
WHEEL_LOAD = 980.33

FIELDS = ("slip", "sinkage", "sigma", "area", "bulldozing", "tau_x", "tau_y",
          "drawbar_pull", "side_force", "rolling_resistance", "gross_traction",
          "fx", "fy", "fz", "my", "entry_angle")


def _check_inputs(slip, beta):
    if not (np.isfinite(slip) and np.isfinite(beta)):
        raise ValueError("non-finite slip or side slip")
    if not (-1.0 <= slip < 1.0):
        raise ValueError(f"slip {slip} outside [-1, 1)")
    if not abs(beta) < math.pi / 2:
        raise ValueError(f"side slip {beta} not within (-pi/2, pi/2)")


def stress(p, b, z):
    """Bekker normal stress, eq. 19."""
    return (p["kc"] / b + p["kphi"]) * abs(z) ** p["n"]


def area(r, b, z, slip, beta, alpha):
    """Modified contact area, eq. 21, for 0 <= z <= r."""
    chord = math.sqrt(max(2.0 * r * z - z * z, 0.0))
    return chord * b * math.cos(beta) * (1.0 - slip) ** alpha


def bulldozing_factor(p, slip):
    """Q / W, eq. 22."""
    return p["d"] * slip * math.exp(-p["e"] * slip)


def _forces(p, r, b, load, z, slip, beta):
    sig = stress(p, b, z)
    a = area(r, b, z, slip, beta, p["alpha"])
    q = bulldozing_factor(p, slip) * load
    shear = p["c"] + sig * math.tan(p["phi"])
    tau_x = shear * (1.0 - math.exp(-r * slip / p["kx"]))
    tau_y = shear * (1.0 - math.exp(-abs(r * math.tan(beta)) / p["ky"]))
    ab = abs(beta)
    dbp = a * (tau_x * math.cos(ab) - tau_y * math.sin(ab))
    side = math.copysign(1.0, beta) * a * (tau_x * math.sin(ab) + tau_y * math.cos(ab))
    rr = p["mu_rr"] * load
    gte = dbp + rr
    out = dict(
        slip=slip, sinkage=z, sigma=sig, area=a, bulldozing=q, tau_x=tau_x, tau_y=tau_y,
        drawbar_pull=dbp, side_force=side, rolling_resistance=rr, gross_traction=gte,
        fx=dbp * math.cos(beta) + side * math.sin(beta),
        fy=-dbp * math.sin(beta) + side * math.cos(beta),
        fz=load, my=-gte * r, entry_angle=math.acos(1.0 - z / r),
    )
    for k, v in out.items():
        if not np.isfinite(v):
            raise ValueError(f"{k} is not finite")
    return out


def sinkage(p, r, b, load, slip, beta):
    """Sinkage z in [0, r] with W + Q = sigma(z) A(z), by brentq."""
    _check_inputs(slip, beta)
    if not load > 0:
        raise ValueError(f"load {load} must be positive")
    target = load * (1.0 + bulldozing_factor(p, slip))
    if not target > 0:
        raise ValueError(f"W + Q = {target} <= 0: bulldozing load cancels the wheel load")

    def residual(z):
        return target - stress(p, b, z) * area(r, b, z, slip, beta, p["alpha"])

    if residual(r) > 0:
        raise ValueError("no sinkage in [0, r]: the wheel would sink past its centre")
    return brentq(residual, 0.0, r, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)


def evaluate_load(p, r, b, load, slip, beta):
    """Load mode: the wheel carries ``load`` [N]; returns the output dict."""
    z = sinkage(p, r, b, load, slip, beta)
    return _forces(p, r, b, load, z, slip, beta)


def evaluate_sinkage(p, r, b, z, slip, beta):
    """Position mode: sinkage z given; Fz = sigma A / (1 + d i exp(-e i)).

    z <= 0 is out of contact (all forces zero); z > r is an error.
    """
    _check_inputs(slip, beta)
    if z > r:
        raise ValueError(f"sinkage {z} beyond the wheel radius {r}")
    if z <= 0:
        return {k: (slip if k == "slip" else (z if k == "sinkage" else 0.0)) for k in FIELDS}
    denom = 1.0 + bulldozing_factor(p, slip)
    if not denom > 0:
        raise ValueError(f"1 + d i exp(-e i) = {denom} <= 0")
    fz = stress(p, b, z) * area(r, b, z, slip, beta, p["alpha"]) / denom
    return _forces(p, r, b, fz, z, slip, beta)


def _solve_slip(p, r, b, load, beta, key, target_of):
    """Largest-slip sign change of key(i) - target on a grid over [-1, 0.999]."""
    grid = np.linspace(-1.0, 0.999, 2001)

    def f(i):
        o = evaluate_load(p, r, b, load, float(i), beta)
        return o[key] - target_of(o)

    vals = []
    for i in grid:
        try:
            vals.append(f(i))
        except ValueError:
            vals.append(None)
    for k in range(len(grid) - 1, 0, -1):
        hi, lo = vals[k], vals[k - 1]
        if hi is None or lo is None:
            continue
        if hi == 0.0:
            return evaluate_load(p, r, b, load, float(grid[k]), beta)
        if (lo < 0) != (hi < 0):
            i = brentq(f, grid[k - 1], grid[k], xtol=1e-15, rtol=1e-15, maxiter=500)
            return evaluate_load(p, r, b, load, i, beta)
    raise ValueError(f"{key} has no sign change over slip [-1, 0.999]")


def solve_towed(p, r, b, load, beta):
    """Towed wheel: slip with GTE = 0 (so DBP = -RR)."""
    return _solve_slip(p, r, b, load, beta, "gross_traction", lambda o: 0.0)


def solve_self_propelled(p, r, b, load, beta):
    """Self-propelled wheel: slip with DBP = 0."""
    return _solve_slip(p, r, b, load, beta, "drawbar_pull", lambda o: 0.0)
