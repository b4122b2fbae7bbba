"""The Bekker/Janosi model of the paper's eqs. 19-27, vectorised with numpy.

This is the package's own implementation of the reading that
``src/soil/bekker/mod.rs`` documents (the FMU's ``soil_model = bekker_janosi``
in ``vertical_mode = load``), written for fitting: every quantity broadcasts,
so one call evaluates many operating points (rows) for many parameter sets
(a differential-evolution population) at once, and a point outside the model
gives NaN instead of an exception.

Reading of the equations (SI units, angles in radians, slip ratio ``i`` as in
docs/conventions.md, side slip ``beta`` positive to the left):

* ``sigma(z) = (kc / b + kphi) |z|^n``                              (eq. 19)
* ``A(z) = sqrt(2 r z - z^2) b cos(beta) (1 - i)^alpha``           (eq. 21)
* ``Q = d i exp(-e i) W``                                           (eq. 22)
* sinkage: ``W + Q = sigma(z) A(z)`` on ``0 <= z <= r``             (eq. 20),
  bisected to adjacent floats like the FMU (``sigma A`` rises monotonically);
  no root on ``[0, r]`` or ``W + Q <= 0`` is outside the model (NaN);
* ``tau_x = (c + sigma tan phi)(1 - exp(-r i / kx))``               (eq. 23)
* ``tau_y = (c + sigma tan phi)(1 - exp(-|r tan beta| / ky))``      (eq. 24)
* ``DBP = A (tau_x cos|beta| - tau_y sin|beta|)``                   (eq. 25)
* ``S = sign(beta) A (tau_x sin|beta| + tau_y cos|beta|)`` (ground y, left)
* ``RR = mu_rr W``, ``GTE = DBP + RR``                              (eqs. 26, 27)
* wheel frame ``Fx = DBP cos(beta) + S sin(beta)``,
  ``Fy = -DBP sin(beta) + S cos(beta)``, ``Fz = W``, ``My = -GTE r``;
  entry angle ``acos(1 - z / r)``.

Parameters are dicts keyed by the short names of :data:`PARAM_NAMES` (the
FMU's ``bekker.*`` variables without the prefix; ``kphi`` in N/m^(n+2), not
the kN of the paper's Table 4; ``phi`` in radians).
"""

import math

import numpy as np

#: The model's parameters, in the order of the FMU's ``bekker.*`` variables.
PARAM_NAMES = ("kc", "kphi", "n", "c", "phi", "kx", "ky", "d", "e", "mu_rr", "alpha")

#: Cohesion [Pa] and friction angle [rad] the FMU assumes when a material omits them.
DEFAULT_C = 0.0
DEFAULT_PHI = 34.0 * math.pi / 180.0

#: The paper's Table 4 in SI units (kphi from kN/m^(n+2) to N/m^(n+2)); the FMU's
#: built-in presets. c and phi are not in the paper: the FMU's defaults.
PRESETS = {
    "1311": dict(kc=1.40, kphi=9920.0e3, n=1.48, c=DEFAULT_C, phi=DEFAULT_PHI,
                 kx=0.164, ky=0.00124, d=0.703, e=1.00, mu_rr=0.207, alpha=0.684),
    "1111": dict(kc=1.20, kphi=31500.0e3, n=2.00, c=DEFAULT_C, phi=DEFAULT_PHI,
                 kx=0.206, ky=0.00147, d=0.240, e=1.00, mu_rr=0.255, alpha=0.869),
}

#: The paper's wheel (Table 1) and load: the FMU's start values.
WHEEL_DIAMETER = 0.5349
WHEEL_WIDTH = 0.1699
WHEEL_LOAD = 980.33

#: Output fields of :func:`evaluate_load`, the names of the FMU's Rust ``BekkerOutput``.
FIELDS = ("slip", "sinkage", "sigma", "area", "bulldozing", "tau_x", "tau_y",
          "drawbar_pull", "side_force", "rolling_resistance", "gross_traction",
          "fx", "fy", "fz", "my", "entry_angle")

# Bisection steps: enough to reach adjacent floats from [0, r] for any r (the FMU allows 2200).
_MAX_BISECT = 2200


def fmu_name(key):
    """The FMU variable of a parameter: ``"kphi"`` -> ``"bekker.kphi"``."""
    return key if key.startswith("bekker.") else "bekker." + key


def short_name(key):
    """The parameter of an FMU variable: ``"bekker.kphi"`` -> ``"kphi"``; checks the name."""
    k = key[len("bekker."):] if key.startswith("bekker.") else key
    if k not in PARAM_NAMES:
        raise KeyError(f"unknown Bekker/Janosi parameter {fmu_name(k)} (have: "
                       + ", ".join(fmu_name(p) for p in PARAM_NAMES) + ")")
    return k


def params_of(source):
    """A complete parameter dict (short names) from a preset name ("1311", "1111") or a dict.

    A dict may use short or ``bekker.*`` names; ``c`` and ``phi`` default to
    :data:`DEFAULT_C` and :data:`DEFAULT_PHI` like the FMU, every other parameter is required.
    """
    if source is None:
        source = "1311"
    if isinstance(source, str):
        if source not in PRESETS:
            raise KeyError(f"no Bekker/Janosi preset {source!r} (have: {', '.join(PRESETS)})")
        return dict(PRESETS[source])
    p = {"c": DEFAULT_C, "phi": DEFAULT_PHI}
    for k, v in source.items():
        p[short_name(k)] = float(v)
    missing = [fmu_name(k) for k in PARAM_NAMES if k not in p]
    if missing:
        raise KeyError("Bekker/Janosi parameters missing: " + ", ".join(missing))
    return p


def validate(p):
    """Raise ValueError, naming the FMU variable, its value and the limit, for a parameter
    set the FMU would refuse (the checks of ``BekkerParams::validate``)."""
    for k in PARAM_NAMES:
        v = p[k]
        if not math.isfinite(v):
            raise ValueError(f"bekker.{k} = {v} is not finite")
    if p["kphi"] < 0:
        raise ValueError(f"bekker.kphi = {p['kphi']} must be >= 0")
    if not (p["kphi"] > 0 or p["kc"] > 0):
        raise ValueError(f"bekker.kc = {p['kc']} and bekker.kphi = {p['kphi']}: one must be > 0")
    for k in ("n", "kx", "ky"):
        if p[k] <= 0:
            raise ValueError(f"bekker.{k} = {p[k]} must be > 0")
    for k in ("c", "mu_rr", "alpha"):
        if p[k] < 0:
            raise ValueError(f"bekker.{k} = {p[k]} must be >= 0")
    if not 0 <= p["phi"] < math.pi / 2:
        raise ValueError(f"bekker.phi = {p['phi']} rad must be in [0, pi/2)")


def _support(k, n, r, a0, z):
    """``sigma(z) A(z)`` for ``0 <= z <= r``, in the FMU's order of operations."""
    return k * z ** n * np.sqrt(np.maximum(z * (2.0 * r - z), 0.0)) * a0


def sinkage(p, slip, beta, load, radius, width):
    """Sinkage z [m] solving ``W + Q = sigma(z) A(z)`` on ``[0, r]`` (eq. 20), broadcast
    over every argument (parameter values may be arrays too); NaN where there is none."""
    slip, beta, load, r, b = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in
                                                   (slip, beta, load, radius, width)))
    k = p["kc"] / b + p["kphi"]
    n, alpha = p["n"], p["alpha"]
    with np.errstate(all="ignore"):
        target = load * (1.0 + p["d"] * slip * np.exp(-p["e"] * slip))
        a0 = b * np.cos(np.abs(beta)) * (1.0 - slip) ** alpha
        shape = np.broadcast(target, a0, k, n, r).shape
        target, a0, k, n, r = (np.broadcast_to(x, shape) for x in (target, a0, k, n, r))
        top = _support(k, n, r, a0, r)
        ok = np.isfinite(target) & (target > 0) & ~np.isnan(top) & (top >= target)
        lo = np.zeros(shape)
        hi = np.where(ok, r, 0.0)
        for _ in range(_MAX_BISECT):
            mid = 0.5 * (lo + hi)
            act = (mid > lo) & (mid < hi)
            if not act.any():
                break
            below = _support(k, n, r, a0, mid) < target
            lo = np.where(act & below, mid, lo)
            hi = np.where(act & ~below, mid, hi)
        z = np.where(target - _support(k, n, r, a0, lo) <= _support(k, n, r, a0, hi) - target,
                     lo, hi)
    return np.where(ok, z, np.nan)


def forces(p, z, slip, beta, load, radius, width):
    """Everything downstream of the sinkage ``z`` (broadcast); a dict of :data:`FIELDS`."""
    slip, beta, load, r, b = (np.asarray(x, dtype=float) for x in (slip, beta, load, radius, width))
    with np.errstate(all="ignore"):
        ab = np.abs(beta)
        sgn = np.where(beta < 0, -1.0, 1.0)
        k = p["kc"] / b + p["kphi"]
        sigma = k * z ** p["n"]
        area = np.sqrt(np.maximum(z * (2.0 * r - z), 0.0)) * b * np.cos(ab) * (1.0 - slip) ** p["alpha"]
        shear = p["c"] + sigma * np.tan(p["phi"])
        tau_x = shear * (1.0 - np.exp(-r * slip / p["kx"]))
        tau_y = shear * (1.0 - np.exp(-np.abs(r * np.tan(ab)) / p["ky"]))
        sb, cb = np.sin(ab), np.cos(ab)
        dbp = area * (tau_x * cb - tau_y * sb)
        side = sgn * area * (tau_x * sb + tau_y * cb)
        rr = p["mu_rr"] * load
        gte = dbp + rr
        s, c = np.sin(beta), np.cos(beta)
        out = dict(
            slip=slip + 0.0 * z, sinkage=z, sigma=sigma, area=area,
            bulldozing=p["d"] * slip * np.exp(-p["e"] * slip) * load,
            tau_x=tau_x, tau_y=tau_y, drawbar_pull=dbp, side_force=side,
            rolling_resistance=rr + 0.0 * z, gross_traction=gte,
            fx=dbp * c + side * s, fy=-dbp * s + side * c, fz=load + 0.0 * z,
            my=-gte * r, entry_angle=np.arccos(np.clip(1.0 - z / r, -1.0, 1.0)),
        )
    bad = ~np.all([np.isfinite(v) for v in np.broadcast_arrays(*out.values())], axis=0)
    return {kk: np.where(bad, np.nan, v) for kk, v in out.items()}


def evaluate_load(p, slip, beta, load=WHEEL_LOAD, diameter=WHEEL_DIAMETER, width=WHEEL_WIDTH,
                  strict=False):
    """Load mode of the FMU: the wheel carries ``load`` [N] at slip ratio ``slip`` and side
    slip ``beta`` [rad]. Broadcasts over the operating point and over parameter arrays.

    Returns a dict of :data:`FIELDS` (numpy arrays; NaN where the point is outside the
    model). With ``strict=True`` the parameters are validated and a point outside the model
    raises ValueError instead.
    """
    p = params_of(p) if isinstance(p, str) else p
    if strict:
        validate(p)
        s, bt, w = (np.asarray(x, dtype=float) for x in (slip, beta, load))
        if not (np.all(np.isfinite(s)) and np.all((s >= -1) & (s < 1))):
            raise ValueError(f"slip {slip} outside [-1, 1)")
        if not np.all(np.abs(bt) < math.pi / 2):
            raise ValueError(f"side slip {beta} rad: |beta| must be < pi/2")
        if not np.all(w > 0):
            raise ValueError(f"wheel load {load} N must be > 0")
    r = np.asarray(diameter, dtype=float) / 2.0
    z = sinkage(p, slip, beta, load, r, width)
    out = forces(p, z, slip, beta, load, r, width)
    if strict and np.any(np.isnan(out["sinkage"])):
        raise ValueError("no sinkage in [0, r] (W + Q <= 0, or the wheel would sink past its "
                         "centre): outside the Bekker/Janosi model")
    return out
