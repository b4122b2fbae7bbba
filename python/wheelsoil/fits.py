"""Fits of the paper: the tilted-sine stress profile (eqs. 17-18) and the
Bekker/Janosi model (eqs. 19-27, Table 4) fitted to sweep results.

Angles follow the FMU's stress CSV (``dem.stress_csv``, src/scene/stress.rs):
``theta`` is measured on the rim from the bottom-dead-centre, positive forward
(the entry side). The paper's eq. 18 maps ``theta2 <= theta <= theta1`` linearly
onto ``0 <= theta' <= pi``, so the exit angle ``theta2`` is a *signed* angle on the
same axis: negative when the rim leaves the soil behind the bottom-dead-centre.
(The FMU's ``exit_angle`` output is measured backward, so it is ``-theta2``.)

Eq. 17 is ``tau(theta') = ((1/t) atan(t sin(theta' - pi) / (1 - t cos(theta' - pi))))^2``,
a sine squared whose peak is tilted by ``t`` (``|t| < 1``; ``t = 0`` is ``sin^2``).
Its inner function is ``sum_k t^k sin(k x) / k`` with ``x = theta' - pi``, whose
extremum is at ``cos x = t`` with value ``asin(t) / t``, so the peak of the profile
is at ``theta'_m = pi - acos(t)`` and the fitted profile is written here as
``sigma(theta) = sigma_max (f(x) t / asin(t))^2`` between ``theta2`` and ``theta1``
and 0 outside.
"""

import math

import numpy as np
from scipy import optimize

from . import bekker_model as bm

# --------------------------------------------------------------------------------------
# Tilted sine, eqs. 17-18
# --------------------------------------------------------------------------------------

#: Bound on the tilt |t| of eq. 17 (at |t| = 1 the peak reaches an end of the patch).
T_MAX = 0.95


def _tilt_peak(t):
    """(theta'_m, peak of |f|) of eq. 17's inner function for tilt t."""
    if abs(t) < 1e-12:
        return math.pi / 2, 1.0
    return math.pi - math.acos(t), math.asin(t) / t


def tilted_sine(theta, theta1, theta2, t, sigma_max):
    """The tilted-sine profile of eqs. 17-18, scaled so that its peak is ``sigma_max``.

    ``theta`` [rad] on the FMU's rim axis (0 bottom, positive forward); ``theta1`` entry
    and ``theta2`` exit angle (``theta2 < theta1``); ``t`` the tilt (``|t| < 1``; ``t > 0``
    moves the peak toward ``theta1``). Zero outside ``[theta2, theta1]``.
    """
    theta = np.asarray(theta, dtype=float)
    tp = math.pi * (theta - theta2) / (theta1 - theta2)          # eq. 18
    x = tp - math.pi
    if abs(t) < 1e-12:
        f = np.sin(x)
    else:
        # 1 - t cos x > 0 for |t| < 1, so atan2 is eq. 17's atan of the quotient.
        f = np.arctan2(t * np.sin(x), 1.0 - t * np.cos(x)) / t
    _, fmax = _tilt_peak(t)
    inside = (tp >= 0.0) & (tp <= math.pi)
    return np.where(inside, sigma_max * (f / fmax) ** 2, 0.0)


def tilted_sine_peak_angle(theta1, theta2, t):
    """Angle [rad] of the peak of :func:`tilted_sine`."""
    tpm, _ = _tilt_peak(t)
    return theta2 + (theta1 - theta2) * tpm / math.pi


def _initial_profile_guess(th, sg):
    """(theta2, width, t, sigma_max) from the data: the smoothed peak and where the
    smoothed profile falls below a fifth of it on either side."""
    ker = np.array([1.0, 2.0, 1.0]) / 4.0
    sm = np.convolve(np.pad(sg, 1, mode="edge"), ker, mode="valid") if len(sg) >= 3 else sg
    k = int(np.argmax(sm))
    smax = float(sm[k])
    if not smax > 0:
        raise ValueError("tilted-sine fit: the profile has no positive stress to fit")
    thr = 0.2 * smax
    lo = k
    while lo > 0 and sm[lo - 1] >= thr:
        lo -= 1
    hi = k
    while hi < len(sm) - 1 and sm[hi + 1] >= thr:
        hi += 1
    dth = float(np.median(np.diff(th))) if len(th) > 1 else 0.01
    # sin^2 falls to 0.2 at 15 % of the patch from each end: widen the crossings.
    a, b = th[lo] - 0.5 * dth, th[hi] + 0.5 * dth
    w = max((b - a) / 0.7, 2.0 * dth)
    theta2 = a - 0.15 * w
    tpm = math.pi * (th[k] - theta2) / w
    t = float(np.clip(-math.cos(tpm), -0.8, 0.8))
    return theta2, w, t, smax


def fit_tilted_sine(theta_rad, sigma, sigma_err=None):
    """Fit the tilted sine of eqs. 17-18 to one normal-stress profile.

    ``theta_rad``: bin angles [rad] on the FMU's rim axis (0 bottom, positive forward;
    the stress CSV gives degrees, ``theta_deg``); ``sigma``: stresses [Pa] (bins outside
    the contact patch, at 0, belong in the data: they pin the ends); ``sigma_err``:
    optional standard errors per bin (weights; then the parameter errors are absolute).

    Returns a dict: ``theta1`` entry angle, ``theta2`` exit angle (signed, negative
    behind the bottom: eq. 18's convention), ``theta_m`` angle of the peak, ``sigma_max``
    peak stress, ``t`` tilt, each with a standard error ``*_se`` from the Jacobian;
    ``r2`` and ``rmse`` [Pa] of the fit, ``n`` bins used, ``success``, ``message``.
    Raises ValueError when fewer than 5 finite bins or no positive stress are given.
    """
    th = np.asarray(theta_rad, dtype=float).ravel()
    sg = np.asarray(sigma, dtype=float).ravel()
    if th.shape != sg.shape:
        raise ValueError(f"tilted-sine fit: {th.size} angles but {sg.size} stresses")
    if sigma_err is None:
        er = np.ones_like(sg)
    else:
        er = np.broadcast_to(np.asarray(sigma_err, dtype=float), sg.shape).copy()
    keep = np.isfinite(th) & np.isfinite(sg) & np.isfinite(er) & (er > 0)
    th, sg, er = th[keep], sg[keep], er[keep]
    if th.size < 5:
        raise ValueError(f"tilted-sine fit: {th.size} usable bins, need at least 5")
    order = np.argsort(th)
    th, sg, er = th[order], sg[order], er[order]

    theta2_0, w0, t0, s0 = _initial_profile_guess(th, sg)
    smax_hi = 10.0 * float(np.max(np.abs(sg))) + 1e-300
    lower = np.array([-2.0 * math.pi, 1e-6, -T_MAX, 0.0])
    upper = np.array([2.0 * math.pi, 4.0 * math.pi, T_MAX, smax_hi])

    def resid(q):
        return (tilted_sine(th, q[0] + q[1], q[0], q[2], q[3]) - sg) / er

    best = None
    for t_start in dict.fromkeys([t0, 0.0, 0.5 * t0]):
        x0 = np.clip([theta2_0, w0, t_start, s0], lower + 1e-9 * (upper - lower),
                     upper - 1e-9 * (upper - lower))
        r = optimize.least_squares(resid, x0, bounds=(lower, upper),
                                   x_scale=[w0, w0, 0.5, s0], xtol=1e-12, ftol=1e-12, gtol=1e-12)
        if best is None or r.cost < best.cost:
            best = r
    q = best.x
    theta2, w, t, smax = (float(v) for v in q)
    theta1 = theta2 + w

    n, npar = th.size, 4
    jtj = best.jac.T @ best.jac
    cov = np.linalg.pinv(jtj)
    if sigma_err is None:
        cov = cov * (2.0 * best.cost / max(n - npar, 1))
    tpm, _ = _tilt_peak(t)
    g_t = 1.0 / (math.pi * math.sqrt(max(1.0 - t * t, 1e-300)))
    grads = {
        "theta2": np.array([1.0, 0.0, 0.0, 0.0]),
        "theta1": np.array([1.0, 1.0, 0.0, 0.0]),
        "theta_m": np.array([1.0, tpm / math.pi, w * g_t, 0.0]),
        "sigma_max": np.array([0.0, 0.0, 0.0, 1.0]),
        "t": np.array([0.0, 0.0, 1.0, 0.0]),
    }
    model = tilted_sine(th, theta1, theta2, t, smax)
    res = model - sg
    sst = float(np.sum((sg - sg.mean()) ** 2))
    out = {
        "theta1": theta1,
        "theta2": theta2,
        "theta_m": tilted_sine_peak_angle(theta1, theta2, t),
        "sigma_max": smax,
        "t": t,
        "r2": 1.0 - float(np.sum(res ** 2)) / sst if sst > 0 else float("nan"),
        "rmse": float(np.sqrt(np.mean(res ** 2))),
        "n": int(n),
        "success": bool(best.success),
        "message": str(best.message),
    }
    for k, gv in grads.items():
        out[k + "_se"] = float(math.sqrt(max(gv @ cov @ gv, 0.0)))
    return out


def fit_stress_csv(path, column="normal_stress_pa"):
    """Fit :func:`fit_tilted_sine` to every profile of an FMU stress CSV (``dem.stress_csv``:
    ``time_s,theta_deg,normal_stress_pa,shear_stress_pa,steps``). Returns one dict per
    output time, in time order, with ``time_s`` added; a profile that cannot be fitted
    gives ``{"time_s": ..., "error": message}``.
    """
    import csv

    groups = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            groups.setdefault(float(row["time_s"]), []).append(
                (float(row["theta_deg"]), float(row[column])))
    fits = []
    for time_s in sorted(groups):
        a = np.array(groups[time_s])
        try:
            r = fit_tilted_sine(np.radians(a[:, 0]), a[:, 1])
        except ValueError as e:
            r = {"error": str(e)}
        fits.append({"time_s": time_s, **r})
    return fits


# --------------------------------------------------------------------------------------
# Bekker/Janosi, eqs. 19-27
# --------------------------------------------------------------------------------------

#: Outputs the Bekker/Janosi fit compares (those present in the rows are used).
FIT_OUTPUTS = ("drawbar_pull", "gross_traction", "sinkage", "side_force")

#: Search bounds in the FMU's units (kphi N/m^(n+2), phi rad); log-scaled ones are searched
#: in log10.
BOUNDS = {
    "kc": (0.0, 1e4), "kphi": (1e3, 1e10), "n": (0.2, 3.0), "c": (0.0, 1e5),
    "phi": (0.0, 1.4), "kx": (1e-4, 3.0), "ky": (1e-6, 1.0), "d": (-1.0, 5.0),
    "e": (-2.0, 10.0), "mu_rr": (0.0, 1.0), "alpha": (0.0, 3.0),
}
LOG_PARAMS = ("kphi", "kx", "ky")

#: Held fixed unless ``fixed`` frees them (value None): not in Table 4 (c, phi), or not
#: separable from kphi (kc enters only through kc/b + kphi, and kc/b is ~1e-6 of kphi).
DEFAULT_FIXED = ("kc", "c", "phi")

#: Scaled residual given to an output the model cannot produce at a trial parameter set.
_PENALTY = 10.0

_ALIASES = {
    "slip": ("slip", "slip_ratio"),
    "load": ("wheel_load", "wheel.load", "load"),
    "diameter": ("wheel_diameter", "wheel.diameter"),
    "width": ("wheel_width", "wheel.width"),
}


def _records(rows):
    if hasattr(rows, "to_dict"):                      # a pandas DataFrame, without needing pandas
        rows = rows.to_dict("records")
    if isinstance(rows, dict):                        # columns
        keys = list(rows)
        m = len(rows[keys[0]]) if keys else 0
        rows = [{k: rows[k][j] for k in keys} for j in range(m)]
    return list(rows)


def _num(row, names, default=float("nan")):
    for k in names:
        if k in row and row[k] is not None and row[k] != "":
            try:
                return float(row[k])
            except (TypeError, ValueError):
                return float("nan")
    return default


def _table(rows):
    """Column arrays of the usable rows: slip, beta [rad], load, diameter, width, outputs."""
    recs = _records(rows)
    cols = {k: [] for k in ("slip", "beta", "load", "diameter", "width") + FIT_OUTPUTS}
    for row in recs:
        slip = _num(row, _ALIASES["slip"])
        beta_deg = _num(row, ("slip_angle_deg",))
        beta = math.radians(beta_deg) if math.isfinite(beta_deg) else _num(row, ("slip_angle",))
        load = _num(row, _ALIASES["load"])
        diam = _num(row, _ALIASES["diameter"], bm.WHEEL_DIAMETER)
        width = _num(row, _ALIASES["width"], bm.WHEEL_WIDTH)
        if not all(math.isfinite(v) for v in (slip, beta, load, diam, width)):
            continue
        cols["slip"].append(slip)
        cols["beta"].append(beta)
        cols["load"].append(load)
        cols["diameter"].append(diam)
        cols["width"].append(width)
        for k in FIT_OUTPUTS:
            cols[k].append(_num(row, (k,)))
    return {k: np.array(v, dtype=float) for k, v in cols.items()}


class _Problem:
    """The residual function of a Bekker/Janosi fit over a subset of rows and outputs."""

    def __init__(self, tab, base, free, outputs, mask=None):
        self.tab, self.base, self.free = tab, base, list(free)
        m = np.ones(tab["slip"].size, bool) if mask is None else mask
        self.outputs = []
        for k in outputs:
            ok = m & np.isfinite(tab[k])
            if ok.any():
                y = tab[k][ok]
                scale = float(np.sqrt(np.mean(y ** 2)))
                self.outputs.append((k, ok, y, scale if scale > 0 else 1.0))
        self.lo = np.array([self._to(k, BOUNDS[k][0]) for k in self.free])
        self.hi = np.array([self._to(k, BOUNDS[k][1]) for k in self.free])

    @staticmethod
    def _to(k, v):
        return math.log10(v) if k in LOG_PARAMS else v

    @staticmethod
    def _from(k, u):
        # fsolve may step far out; 10 ** 400 raises OverflowError on a float,
        # so the exponent is held where the power stays finite (the residual is
        # then huge and the solver steps back) (a 1111 DEM sweep hit this).
        return 10.0 ** np.clip(u, -300.0, 300.0) if k in LOG_PARAMS else u

    def params(self, u):
        """Parameter dict of a point (or, with u of shape (n_free, S), a population)."""
        p = dict(self.base)
        u = np.asarray(u, dtype=float)
        for j, k in enumerate(self.free):
            p[k] = self._from(k, u[j][:, None] if u.ndim == 2 else float(u[j]))
        return p

    def x_of(self, p):
        return np.array([self._to(k, p[k]) for k in self.free])

    def clip(self, u):
        span = self.hi - self.lo
        return np.clip(u, self.lo + 1e-9 * span, self.hi - 1e-9 * span)

    def residuals(self, u):
        """Scaled residuals (model - data) / rms(data), one block per output; works on a
        population too (then shape (S, m))."""
        p = self.params(u)
        t = self.tab
        out = bm.evaluate_load(p, t["slip"], t["beta"], t["load"], t["diameter"], t["width"])
        blocks = []
        for k, ok, y, scale in self.outputs:
            r = (out[k][..., ok] - y) / scale
            # Outside the model (NaN) or absurd: a bounded penalty keeps the cost finite.
            blocks.append(np.clip(np.where(np.isfinite(r), r, _PENALTY), -1e6, 1e6))
        return np.concatenate(blocks, axis=-1)

    def cost(self, u):
        r = self.residuals(u)
        return 0.5 * np.sum(r * r, axis=-1)

    def n_residuals(self):
        return sum(int(ok.sum()) for _, ok, _, _ in self.outputs)


def _spread(idx, values, k):
    """k indices of idx whose values are spread from the smallest to the largest."""
    idx = idx[np.argsort(values[idx], kind="stable")]
    if idx.size < k:
        return None
    return idx[np.unique(np.round(np.linspace(0, idx.size - 1, k)).astype(int))]


def _fsolve_start(tab, base, free, output, rows):
    """Stage 1: an exact fit of ``free`` through len(free) chosen rows of one output by
    fsolve (a square system), clipped into the bounds; None when it does not converge."""
    if rows is None or len(rows) != len(free) or not free:
        return None
    mask = np.zeros(tab["slip"].size, bool)
    mask[rows] = True
    prob = _Problem(tab, base, free, (output,), mask)
    if prob.n_residuals() != len(free):
        return None
    x0 = prob.clip(prob.x_of(base))
    try:
        x, _, ier, _ = optimize.fsolve(prob.residuals, x0, full_output=True, xtol=1e-12)
    except (ValueError, np.linalg.LinAlgError):
        return None
    if ier != 1 or not np.all(np.isfinite(x)):
        return None
    return prob.params(prob.clip(x))


def _least_squares(prob, x0):
    return optimize.least_squares(prob.residuals, prob.clip(x0), bounds=(prob.lo, prob.hi),
                                  x_scale="jac", xtol=1e-14, ftol=1e-14, gtol=1e-14,
                                  max_nfev=400)


def fit_bekker_janosi(rows, material=None, seed=0, fixed=None, *, de_maxiter=30,
                      de_popsize=8):
    """Fit the Bekker/Janosi model (eqs. 19-27) to sweep results; our Table 4.

    ``rows``: a list of dicts (or a dict of columns, or a DataFrame), one per operating
    point, with ``slip`` (ratio), ``slip_angle_deg`` (or ``slip_angle`` in rad),
    ``wheel_load`` [N], optionally ``wheel_diameter`` and ``wheel_width`` [m] (the
    paper's wheel when absent), and the measured ``drawbar_pull``, ``gross_traction`` [N],
    ``sinkage`` [m] and optionally ``side_force`` [N] (a missing or NaN output is not
    fitted at that row). Rows without a finite slip, side slip or load are skipped.

    ``material``: start values and the values of held parameters: a built-in preset
    (``"1311"``, the default, or ``"1111"``) or a dict of ``bekker.*`` values.
    ``fixed``: ``{name: value}`` of parameters to hold (short or ``bekker.*`` names), merged
    over the default holds :data:`DEFAULT_FIXED` (kc, c, phi at the material's values);
    a value of None frees a parameter held by default.

    Staged, as the paper describes (section 5): (1) ``fsolve``: mu_rr from
    ``GTE - DBP = mu_rr W`` (a linear equation, solved in closed form); Kx, D, E exactly
    through three straight-running rows' drawbar pull, Ky through the most side-slipped
    row, and kphi, n, alpha through three rows' sinkage; (2) ``least_squares`` from there,
    per group and then jointly over all outputs; (3) ``differential_evolution`` over the
    bounds :data:`BOUNDS` (seeded with ``seed``; its population includes stage 2's
    result), polished by ``least_squares``; the lowest cost wins. Residuals are scaled by
    each output's RMS, so the outputs weigh alike. Deterministic for a given seed.

    Returns a dict: ``params`` (every ``bekker.*`` value, FMU units: load them with
    ``bekker.source = 2``), ``start_values`` (the same plus ``soil_model`` and
    ``bekker.source``), ``free``, ``fixed``, ``r2`` and ``rmse`` per output, ``cost``
    (half the sum of squared scaled residuals), ``se`` per free parameter (from the
    Jacobian and the residual variance; large values flag poorly determined
    parameters), ``stages`` (cost after each stage), ``n_rows``, ``seed``.

    Identifiability (c = 0): the forces are ``(W + Q) tan(phi)`` times the shear factors,
    so they fix mu_rr, Kx, Ky, D, E (and phi, if freed) whatever the sinkage; the sinkage
    then fixes ``kc/b + kphi``, n and alpha. kc and kphi are not separable (kc/b is
    about 1e-6 of kphi, and with one wheel width not at all): kc is held and kphi absorbs
    any difference. At a single load, as in the paper's sweeps, the sinkage varies only
    through slip, bulldozing and cos(beta), and n, kphi and alpha trade off: their ``se``
    says so; sweeps over two or more loads pin them.
    """
    tab = _table(rows)
    nrows = tab["slip"].size
    if nrows == 0:
        raise ValueError("Bekker/Janosi fit: no rows with a finite slip, side slip and load")
    outputs = [k for k in FIT_OUTPUTS if np.isfinite(tab[k]).any()]
    if not outputs:
        raise ValueError("Bekker/Janosi fit: no measured outputs (need some of "
                         + ", ".join(FIT_OUTPUTS) + ")")
    base = bm.params_of(material)
    held = {k: base[k] for k in DEFAULT_FIXED}
    for k, v in (fixed or {}).items():
        k = bm.short_name(k)
        if v is None:
            held.pop(k, None)
        else:
            held[k] = float(v)
    base.update(held)
    free = [k for k in bm.PARAM_NAMES if k not in held]
    if not free:
        raise ValueError("Bekker/Janosi fit: every parameter is held fixed")
    for k in free:
        lo, hi = BOUNDS[k]
        base[k] = min(max(base[k], lo), hi)
    stages = []

    # Stage 1: start values (closed form and fsolve on square subsystems).
    p = dict(base)
    w = tab["load"]
    ok = np.isfinite(tab["gross_traction"]) & np.isfinite(tab["drawbar_pull"])
    if "mu_rr" in free and ok.any():
        mu = float(np.sum(w[ok] * (tab["gross_traction"][ok] - tab["drawbar_pull"][ok]))
                   / np.sum(w[ok] ** 2))
        p["mu_rr"] = min(max(mu, BOUNDS["mu_rr"][0]), BOUNDS["mu_rr"][1])
    straight = np.abs(tab["beta"]) < 1e-9
    idx = np.flatnonzero(straight & np.isfinite(tab["drawbar_pull"]))
    g_tr = [k for k in ("kx", "d", "e") if k in free]
    s = _fsolve_start(tab, p, g_tr, "drawbar_pull", _spread(idx, tab["slip"], len(g_tr)))
    if s is not None:
        p = s
    side_out = "side_force" if "side_force" in outputs else "drawbar_pull"
    idx = np.flatnonzero(~straight & np.isfinite(tab[side_out]))
    if "ky" in free and idx.size:
        row = idx[np.argsort(-np.abs(tab["beta"][idx]), kind="stable")][:1]
        s = _fsolve_start(tab, p, ["ky"], side_out, row)
        if s is not None:
            p = s
    g_sk = [k for k in ("kphi", "n", "alpha") if k in free]
    idx = np.flatnonzero(np.isfinite(tab["sinkage"]))
    key = tab["load"] * 10.0 + tab["slip"]          # spread over loads first, then slips
    s = _fsolve_start(tab, p, g_sk, "sinkage", _spread(idx, key, len(g_sk)))
    if s is not None:
        p = s
    full = _Problem(tab, base, free, outputs)
    stages.append({"stage": "fsolve", "cost": float(full.cost(full.clip(full.x_of(p))))})

    # Stage 2: least_squares, per group on its own outputs, then jointly.
    groups = [
        (g_tr + [k for k in ("mu_rr",) if k in free], ("drawbar_pull", "gross_traction"), straight),
        ([k for k in ("ky",) if k in free], ("drawbar_pull", "side_force"), ~straight),
        (g_sk, ("sinkage",), None),
    ]
    for g, outs, mask in groups:
        outs = [k for k in outs if k in outputs]
        if not g or not outs or (mask is not None and not mask.any()):
            continue
        prob = _Problem(tab, p, g, outs, mask)
        if prob.n_residuals() < len(g):
            continue
        r = _least_squares(prob, prob.x_of(p))
        p = prob.params(r.x)
    r_ls = _least_squares(full, full.x_of(p))
    stages.append({"stage": "least_squares", "cost": float(r_ls.cost)})

    # Stage 3: differential evolution over the bounds, seeded, then polished.
    de = optimize.differential_evolution(
        lambda u: full.cost(u), list(zip(full.lo, full.hi)), seed=seed, maxiter=de_maxiter,
        popsize=de_popsize, tol=1e-12, polish=False, init="latinhypercube", x0=r_ls.x,
        vectorized=True, updating="deferred")
    r_de = _least_squares(full, de.x)
    stages.append({"stage": "differential_evolution", "cost": float(de.fun),
                   "polished_cost": float(r_de.cost)})
    best = r_de if r_de.cost < r_ls.cost else r_ls
    p = full.params(best.x)

    # Fit quality and standard errors.
    t = tab
    out = bm.evaluate_load(p, t["slip"], t["beta"], t["load"], t["diameter"], t["width"])
    r2, rmse = {}, {}
    for k in outputs:
        okk = np.isfinite(t[k])
        y, m = t[k][okk], out[k][okk]
        res = m - y
        sst = float(np.sum((y - y.mean()) ** 2))
        r2[k] = 1.0 - float(np.sum(res ** 2)) / sst if sst > 0 else float("nan")
        rmse[k] = float(np.sqrt(np.mean(res ** 2)))
    m_res, n_free = full.n_residuals(), len(free)
    cov = np.linalg.pinv(best.jac.T @ best.jac) * (2.0 * best.cost / max(m_res - n_free, 1))
    se = {}
    for j, k in enumerate(free):
        s_u = math.sqrt(max(cov[j, j], 0.0))
        se[bm.fmu_name(k)] = s_u * math.log(10.0) * p[k] if k in LOG_PARAMS else s_u
    params = {bm.fmu_name(k): float(p[k]) for k in bm.PARAM_NAMES}
    return {
        "params": params,
        "start_values": {"soil_model": 1, "bekker.source": 2, **params},
        "free": [bm.fmu_name(k) for k in free],
        "fixed": {bm.fmu_name(k): v for k, v in held.items()},
        "r2": r2,
        "rmse": rmse,
        "cost": float(best.cost),
        "se": se,
        "stages": stages,
        "n_rows": int(nrows),
        "seed": seed,
    }
