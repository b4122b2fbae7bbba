"""The fits of wheelsoil.fits: the tilted-sine stress profile (paper eqs. 17-18) and
the Bekker/Janosi model (eqs. 19-27) fitted to data the FMU itself generated.

The tilted-sine tests derive their tolerances from the noise they add: the
standard errors of the fitted angles follow from the model's Jacobian at the true
parameters and the known noise level (computed here by finite differences, not by
the fit), and every estimate must lie within 4 of them. The Bekker/Janosi tests
compare the package's numpy model with the FMU's Rust model output by output, and
fit FMU-generated sweeps.
"""

import math
import pathlib
import sys

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
if str(ROOT / "python") not in sys.path:   # the package without installing it
    sys.path.insert(0, str(ROOT / "python"))

from wheelsoil import bekker_model as bm  # noqa: E402
from wheelsoil import fits  # noqa: E402

import bekker_ref as ref  # noqa: E402
from conftest import Slave  # noqa: E402

DEG = math.pi / 180.0

# --------------------------------------------------------------------------------------
# Tilted sine
# --------------------------------------------------------------------------------------

#: Bin centres of the FMU's stress profile (src/scene/stress.rs): 90 bins over [-90, 90] deg.
BINS = -math.pi / 2 + (np.arange(90) + 0.5) * math.pi / 90
TRUE = dict(theta1=35.0 * DEG, theta2=-8.0 * DEG, t=0.3, sigma_max=50e3)
NOISE = 2e3        # Pa, 4 % of the peak


def eq17(theta, theta1, theta2, t):
    """The paper's eqs. 17-18 as printed (unnormalised, no clipping to the patch)."""
    tp = math.pi * (theta - theta2) / (theta1 - theta2)
    return ((1.0 / t) * np.arctan(t * np.sin(tp - math.pi) / (1.0 - t * np.cos(tp - math.pi)))) ** 2


def peak_angle(theta1, theta2, t):
    """Peak of eq. 17: d/dx of atan(t sin x / (1 - t cos x)) vanishes at cos x = t."""
    return theta2 + (theta1 - theta2) * (math.pi - math.acos(t)) / math.pi


def predicted_se(p, noise, theta=BINS):
    """Standard errors of (theta1, theta2, theta_m, sigma_max) for white noise of sd `noise`,
    from the model's Jacobian at p by central differences (Gauss-Newton covariance)."""
    keys = ("theta1", "theta2", "t", "sigma_max")
    x = np.array([p[k] for k in keys])
    steps = np.array([1e-6, 1e-6, 1e-6, 1e-3])
    jac = np.empty((theta.size, 4))
    for j in range(4):
        hi, lo = x.copy(), x.copy()
        hi[j] += steps[j]
        lo[j] -= steps[j]
        jac[:, j] = (fits.tilted_sine(theta, *hi) - fits.tilted_sine(theta, *lo)) / (2 * steps[j])
    cov = noise ** 2 * np.linalg.inv(jac.T @ jac)
    th1, th2, t = x[0], x[1], x[2]
    g = (math.pi - math.acos(t)) / math.pi
    grad_m = np.array([g, 1.0 - g, (th1 - th2) / (math.pi * math.sqrt(1 - t * t)), 0.0])
    return {"theta1": math.sqrt(cov[0, 0]), "theta2": math.sqrt(cov[1, 1]),
            "theta_m": math.sqrt(grad_m @ cov @ grad_m), "sigma_max": math.sqrt(cov[3, 3])}


@pytest.mark.parametrize("t", [-0.6, -0.2, 0.3, 0.8])
def test_tilted_sine_is_eq17_scaled_to_its_peak(t):
    th1, th2 = 30.0 * DEG, -10.0 * DEG
    fine = np.linspace(th2, th1, 200001)
    y = fits.tilted_sine(fine, th1, th2, t, 7.0)
    raw = eq17(fine, th1, th2, t)
    # the same shape as the paper's formula, scaled so that its maximum is sigma_max
    np.testing.assert_allclose(y, 7.0 * raw / raw.max(), rtol=1e-9, atol=1e-12)
    assert abs(y.max() - 7.0) < 1e-9
    assert abs(fine[np.argmax(y)] - peak_angle(th1, th2, t)) < 2 * (th1 - th2) / 200000
    assert abs(fits.tilted_sine_peak_angle(th1, th2, t) - peak_angle(th1, th2, t)) < 1e-15
    # zero at the entry and exit angles and outside the patch
    out = fits.tilted_sine(np.array([th2 - 0.1, th2, th1, th1 + 0.1]), th1, th2, t, 7.0)
    np.testing.assert_allclose(out, 0.0, atol=1e-20)
    # t > 0 moves the peak toward the entry angle
    assert (peak_angle(th1, th2, t) > 0.5 * (th1 + th2)) == (t > 0)


def test_tilted_sine_without_tilt_is_sine_squared():
    th = np.linspace(-0.1, 0.5, 101)
    want = 3.0 * np.sin(math.pi * (th + 0.1) / 0.6) ** 2
    np.testing.assert_allclose(fits.tilted_sine(th, 0.5, -0.1, 0.0, 3.0), want, atol=1e-12)
    np.testing.assert_allclose(fits.tilted_sine(th, 0.5, -0.1, 1e-9, 3.0), want, atol=1e-8)


def test_tilted_sine_fit_of_a_clean_profile_is_exact():
    p = dict(theta1=42.0 * DEG, theta2=-3.0 * DEG, t=-0.4, sigma_max=80e3)
    r = fits.fit_tilted_sine(BINS, fits.tilted_sine(BINS, **p))
    for k in ("theta1", "theta2"):
        assert abs(r[k] - p[k]) < 1e-7, (k, r[k], p[k])
    assert abs(r["t"] - p["t"]) < 1e-6
    assert abs(r["sigma_max"] / p["sigma_max"] - 1) < 1e-8
    assert abs(r["theta_m"] - peak_angle(p["theta1"], p["theta2"], p["t"])) < 1e-7
    assert r["r2"] > 1 - 1e-12 and r["n"] == BINS.size and r["success"]


@pytest.mark.parametrize("seed", range(6))
def test_tilted_sine_fit_recovers_angles_and_peak_within_noise(seed):
    rng = np.random.default_rng(seed)
    data = fits.tilted_sine(BINS, **TRUE) + rng.normal(0.0, NOISE, BINS.size)
    r = fits.fit_tilted_sine(BINS, data)
    se = predicted_se(TRUE, NOISE)
    # the tolerance is meaningful: well under a degree at 4 % noise
    assert se["theta1"] < 1.0 * DEG and se["theta2"] < 1.0 * DEG
    want = dict(TRUE, theta_m=peak_angle(TRUE["theta1"], TRUE["theta2"], TRUE["t"]))
    for k in ("theta1", "theta2", "theta_m", "sigma_max"):
        assert abs(r[k] - want[k]) < 4 * se[k], (k, r[k], want[k], se[k])
        # the fit's own error estimate (from its residuals) agrees with the noise
        assert 0.6 < r[k + "_se"] / se[k] < 1.6, (k, r[k + "_se"], se[k])
    assert abs(r["rmse"] / NOISE - 1) < 0.25
    assert r["r2"] > 0.95


def test_tilted_sine_fit_tells_other_angles_apart():
    """Data from another patch: the fit must find that patch, not the one of TRUE."""
    other = dict(theta1=45.0 * DEG, theta2=-2.0 * DEG, t=-0.2, sigma_max=50e3)
    rng = np.random.default_rng(11)
    r = fits.fit_tilted_sine(BINS, fits.tilted_sine(BINS, **other) + rng.normal(0, NOISE, BINS.size))
    se = predicted_se(other, NOISE)
    for k in ("theta1", "theta2"):
        assert abs(r[k] - other[k]) < 4 * se[k], (k, r[k], other[k])
        # TRUE's angles lie outside the acceptance band of 4 standard errors
        assert abs(r[k] - TRUE[k]) > 5 * se[k], (k, r[k], TRUE[k], se[k])


def test_tilted_sine_fit_weights_and_refusals():
    rng = np.random.default_rng(3)
    err = np.full(BINS.size, NOISE)
    r = fits.fit_tilted_sine(BINS, fits.tilted_sine(BINS, **TRUE) + rng.normal(0, NOISE, BINS.size), err)
    se = predicted_se(TRUE, NOISE)
    # with sigma_err the errors are absolute: the Jacobian at the fit times the given noise
    for k in ("theta1", "theta2", "theta_m", "sigma_max"):
        assert 0.85 < r[k + "_se"] / se[k] < 1.15, (k, r[k + "_se"], se[k])
    # ten times the stated noise: ten times the errors, the same parameters
    r10 = fits.fit_tilted_sine(BINS, fits.tilted_sine(BINS, **TRUE) + rng.normal(0, NOISE, BINS.size),
                               10 * err)
    assert 8.5 < r10["theta1_se"] / se["theta1"] < 11.5
    with pytest.raises(ValueError, match="no positive stress"):
        fits.fit_tilted_sine(BINS, np.zeros(BINS.size))
    with pytest.raises(ValueError, match="need at least 5"):
        fits.fit_tilted_sine(BINS[:4], np.ones(4))


def test_fit_stress_csv_reads_the_fmu_layout(tmp_path):
    path = tmp_path / "stress.csv"
    lines = ["time_s,theta_deg,normal_stress_pa,shear_stress_pa,steps"]
    # later time first: the fits come back in time order; the second profile has no steps
    for time_s, p in ((2.0, TRUE), (1.0, dict(TRUE, theta1=25.0 * DEG))):
        for th, s in zip(BINS, fits.tilted_sine(BINS, **p)):
            lines.append(f"{time_s:.6f},{math.degrees(th):.3f},{s:.6e},{0.0:.6e},100")
    for th in BINS:
        lines.append(f"3.000000,{math.degrees(th):.3f},0,0,0")
    path.write_text("\n".join(lines) + "\n")
    res = fits.fit_stress_csv(path)
    assert [r["time_s"] for r in res] == [1.0, 2.0, 3.0]
    # the CSV rounds angles to 1e-3 deg and stresses to 7 digits
    assert abs(res[0]["theta1"] - 25.0 * DEG) < 1e-4 and abs(res[1]["theta1"] - 35.0 * DEG) < 1e-4
    assert abs(res[1]["theta2"] - TRUE["theta2"]) < 1e-4
    assert "error" in res[2] and "no positive stress" in res[2]["error"]


# --------------------------------------------------------------------------------------
# Bekker/Janosi
# --------------------------------------------------------------------------------------

#: Known parameters, none of them a Table 4 value, in the FMU's units.
KNOWN = dict(kc=2.0, kphi=5.0e6, n=1.3, c=0.0, phi=bm.DEFAULT_PHI, kx=0.10, ky=0.003,
             d=0.5, e=1.5, mu_rr=0.15, alpha=0.8)
LOADS = (600.0, 980.33, 1500.0)
BETAS_DEG = (0.0, 3.0, 6.0, 12.0)
SLIPS = np.linspace(-0.059, 0.548, 9)       # the paper's range of forward slip
OUTS = ("drawbar_pull", "side_force", "gross_traction", "sinkage", "slip_ratio", "Fx", "Fy",
        "Fz", "My", "entry_angle")
OMEGA = 0.0976 / (bm.WHEEL_DIAMETER / 2)


def fmu_sweep(unzipdir, md, params, loads=LOADS, betas_deg=BETAS_DEG, slips=SLIPS,
              diameter=bm.WHEEL_DIAMETER, width=bm.WHEEL_WIDTH):
    """One FMU instance per load (soil_model = bekker_janosi, bekker.source = parameters),
    stepped through every side slip and slip; one row per step, with the FMU's outputs."""
    rows = []
    r = diameter / 2
    for load in loads:
        s = Slave(unzipdir, md, name=f"fit{load:g}")
        start = {"soil_model": 1, "bekker.source": 2, "wheel.load": load,
                 "wheel.diameter": diameter, "wheel.width": width}
        start.update({bm.fmu_name(k): v for k, v in params.items()})
        s.init(params=start)
        try:
            for bdeg in betas_deg:
                beta = bdeg * DEG
                for i in slips:
                    s.set(v_travel=(1 - i) * OMEGA * r / math.cos(beta), omega=OMEGA, slip_angle=beta)
                    s.step(1e-3)
                    got = s.getd(OUTS)
                    rows.append(dict(got, slip=got["slip_ratio"], slip_angle_deg=bdeg, beta=beta,
                                     wheel_load=load, wheel_diameter=diameter, wheel_width=width))
        finally:
            s.fmu.terminate()
            s.free()
    return rows


@pytest.fixture(scope="module")
def fmu_rows(unzipdir, md):
    return fmu_sweep(unzipdir, md, KNOWN)


def rel_err(got, want, floor):
    return abs(got - want) / max(abs(want), floor)


#: Magnitudes below which a comparison is absolute (forces in N, stresses in Pa: 1).
FLOORS = {"slip": 1e-3, "sinkage": 1e-3, "area": 1e-4, "entry_angle": 1e-3}


def test_python_model_equals_the_reference_for_the_presets():
    """The package's vectorised model against tests/python/bekker_ref.py (scalar, brentq)."""
    r = bm.WHEEL_DIAMETER / 2
    for name in ("1311", "1111"):
        for beta in (-12 * DEG, 0.0, 6 * DEG):
            slips = np.array([-0.3, -0.059, 0.0, 0.216, 0.548, 0.9])
            got = bm.evaluate_load(name, slips, beta, bm.WHEEL_LOAD)
            for j, i in enumerate(slips):
                want = ref.evaluate_load(ref.PRESETS[name], r, bm.WHEEL_WIDTH, bm.WHEEL_LOAD, i, beta)
                for k in bm.FIELDS:
                    e = rel_err(got[k][j], want[k], FLOORS.get(k, 1.0))
                    assert e < 1e-9, (name, beta, i, k, got[k][j], want[k])


def test_python_model_marks_points_outside_the_model():
    p = dict(KNOWN, d=3.0, e=0.0)     # W + Q = W (1 + 3 i) <= 0 for i <= -1/3
    out = bm.evaluate_load(p, np.array([-0.5, 0.2]), 0.0)
    assert math.isnan(out["sinkage"][0]) and math.isnan(out["drawbar_pull"][0])
    assert np.isfinite(out["sinkage"][1])
    with pytest.raises(ValueError, match="outside the Bekker/Janosi model"):
        bm.evaluate_load(p, -0.5, 0.0, strict=True)
    with pytest.raises(ValueError, match="bekker.kx = -1"):
        bm.evaluate_load(dict(KNOWN, kx=-1.0), 0.1, 0.0, strict=True)


def test_python_model_equals_the_fmu(fmu_rows, unzipdir, md):
    """Same parameters, same operating points: the FMU's Rust model and the package's numpy
    model agree to 1e-9 (relative), on the paper's wheel and on another one."""
    other = fmu_sweep(unzipdir, md, KNOWN, loads=(400.0,), betas_deg=(-6.0, 9.0),
                      slips=np.array([-0.4, 0.05, 0.7]), diameter=0.4, width=0.12)
    pairs = {"drawbar_pull": "drawbar_pull", "side_force": "side_force",
             "gross_traction": "gross_traction", "sinkage": "sinkage", "Fx": "fx", "Fy": "fy",
             "Fz": "fz", "My": "my", "entry_angle": "entry_angle"}
    worst = 0.0
    for row in fmu_rows + other:
        want = bm.evaluate_load(KNOWN, row["slip"], row["beta"], row["wheel_load"],
                                row["wheel_diameter"], row["wheel_width"], strict=True)
        for fmu_key, key in pairs.items():
            e = rel_err(row[fmu_key], float(want[key]), 1e-9)
            assert e < 1e-9, (row, fmu_key, row[fmu_key], float(want[key]))
            worst = max(worst, e)
    assert worst < 1e-9


def test_bekker_fit_recovers_the_parameters_the_fmu_was_run_with(fmu_rows, unzipdir, md):
    """Start from the other material's Table 4; kc held at its known value (it cannot be
    told from kphi, see the next test). Every other parameter comes back."""
    res = fits.fit_bekker_janosi(fmu_rows, material="1111", seed=0, fixed={"kc": KNOWN["kc"]})
    assert set(res["free"]) == {bm.fmu_name(k) for k in
                                ("kphi", "n", "kx", "ky", "d", "e", "mu_rr", "alpha")}
    for name in res["free"]:
        want = KNOWN[bm.short_name(name)]
        assert rel_err(res["params"][name], want, 1e-12) < 1e-6, (name, res["params"][name], want)
    for k in ("drawbar_pull", "gross_traction", "sinkage", "side_force"):
        assert res["r2"][k] > 1 - 1e-10, (k, res["r2"][k])
    assert res["cost"] < 1e-12
    # the result loads straight into the FMU and reproduces the data
    again = fmu_sweep(unzipdir, md, {bm.short_name(k): v for k, v in res["params"].items()},
                      loads=(980.33,), betas_deg=(6.0,), slips=np.array([0.1, 0.4]))
    for row in again:
        model = bm.evaluate_load(KNOWN, row["slip"], row["beta"], row["wheel_load"])
        for k in ("drawbar_pull", "side_force", "sinkage"):
            assert rel_err(row[k], float(model[k]), 1e-9) < 1e-6, (k, row[k], float(model[k]))
    assert set(res["start_values"]) == {"soil_model", "bekker.source"} | set(res["params"])


def test_bekker_fit_kc_is_not_separable_from_kphi(fmu_rows):
    """kc enters only through kc/b + kphi: held at the start material's 1.20 instead of 2.0,
    kphi takes up the difference exactly, (2.0 - 1.2)/b, and the fit is as perfect."""
    res = fits.fit_bekker_janosi(fmu_rows, material="1111", seed=0)
    assert res["params"]["bekker.kc"] == bm.PRESETS["1111"]["kc"]
    assert res["fixed"] == {"bekker.kc": 1.2, "bekker.c": 0.0, "bekker.phi": bm.DEFAULT_PHI}
    shift = (KNOWN["kc"] - 1.2) / bm.WHEEL_WIDTH
    assert abs(res["params"]["bekker.kphi"] - (KNOWN["kphi"] + shift)) < 1e-3 * shift
    assert res["r2"]["sinkage"] > 1 - 1e-10


def test_bekker_fit_holds_what_it_is_told_and_is_reproducible(fmu_rows):
    """E held at 1 (as in the paper's Table 4): not fitted, and the fit is then imperfect;
    the same seed gives the same numbers."""
    a = fits.fit_bekker_janosi(fmu_rows, seed=5, fixed={"bekker.e": 1.0}, de_maxiter=5)
    b = fits.fit_bekker_janosi(fmu_rows, seed=5, fixed={"bekker.e": 1.0}, de_maxiter=5)
    assert a["params"]["bekker.e"] == 1.0 and "bekker.e" not in a["free"]
    assert a["params"] == b["params"] and a["cost"] == b["cost"]
    assert a["cost"] > 1e-8      # E = 1.5 in the data: E = 1 cannot fit it exactly
    with pytest.raises(KeyError, match="bekker.zeta"):
        fits.fit_bekker_janosi(fmu_rows, fixed={"zeta": 1.0})


def test_bekker_fit_single_load_leaves_n_and_kphi_undetermined():
    """At one load (the paper's sweeps) the sinkage varies only through slip and cos(beta),
    so with 2 % noise n and kphi trade off; three loads pin them."""
    rng = np.random.default_rng(1)

    def rows(loads):
        out = []
        for load in loads:
            for bdeg in BETAS_DEG:
                o = bm.evaluate_load(KNOWN, SLIPS, bdeg * DEG, load)
                for j, i in enumerate(SLIPS):
                    out.append(dict(slip=i, slip_angle_deg=bdeg, wheel_load=load,
                                    **{k: float(o[k][j]) * (1 + 0.02 * rng.normal())
                                       for k in fits.FIT_OUTPUTS}))
        return out

    one = fits.fit_bekker_janosi(rows((980.33,)), seed=0, de_maxiter=5, fixed={"kc": KNOWN["kc"]})
    three = fits.fit_bekker_janosi(rows(LOADS), seed=0, de_maxiter=5, fixed={"kc": KNOWN["kc"]})
    assert one["se"]["bekker.n"] > 0.3 and three["se"]["bekker.n"] < 0.05
    assert abs(three["params"]["bekker.n"] - KNOWN["n"]) < 4 * three["se"]["bekker.n"]
    for k in ("bekker.kx", "bekker.mu_rr"):      # traction parameters are fine either way
        assert abs(one["params"][k] / KNOWN[bm.short_name(k)] - 1) < 0.02


def test_bekker_fit_frees_phi_on_request_and_recovers_it(fmu_rows):
    """phi is held by default (not in Table 4) but identifiable: with c = 0 the forces are
    (W + Q) tan(phi) times the shear factors, and W + Q = W (1 + D i exp(-E i)) fixes the
    scale of tan(phi) through its constant 1."""
    res = fits.fit_bekker_janosi(fmu_rows, seed=0, fixed={"kc": KNOWN["kc"], "phi": None},
                                 de_maxiter=5)
    assert "bekker.phi" in res["free"] and "bekker.phi" not in res["fixed"]
    for name in ("bekker.phi", "bekker.d", "bekker.kx"):
        assert rel_err(res["params"][name], KNOWN[bm.short_name(name)], 1e-12) < 1e-6, name


def test_fit_of_dem_rows_does_not_overflow_when_fsolve_steps_far():
    # The 1111 rows of a DEM sweep of the default scene (paper_fig4.toml, 2026-12-16):
    # fsolve stepped a log-scaled parameter to 10 ** (>308), a Python float overflow,
    # and the report said "the fit failed: (34, 'Numerical result out of range')".
    import math
    import pathlib

    from wheelsoil.report import _fit_rows_for
    from wheelsoil.table import read_rows

    rows = list(read_rows(str(pathlib.Path(__file__).parent / "data" / "fit_dem_1111.csv")))
    res = fits.fit_bekker_janosi(_fit_rows_for(rows, "1111"), material="1111", seed=0, de_maxiter=5, de_popsize=5)
    assert all(math.isfinite(v) for v in res["params"].values())
    assert math.isfinite(res["cost"])
    assert all(math.isfinite(v) for v in res["r2"].values())
