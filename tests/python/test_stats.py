"""wheelsoil.stats: standard errors of the mean of autocorrelated series, checked
against the analytic variance of the mean of an AR(1) process.

x_t = phi x_(t-1) + e_t with stationary variance g0 = s_e^2 / (1 - phi^2) has
rho(k) = phi^k, integrated autocorrelation time tau = (1 + phi) / (1 - phi) and

    Var(mean of n) = g0 / n * (1 + 2 sum_(k=1..n-1) (1 - k/n) phi^k).

At phi = 0.8 that is about 9 times sigma^2 / n: a naive sigma / sqrt(n) is 3 times
too small, which the tests below would catch."""

import math

import numpy as np
import pytest
from scipy.signal import lfilter

from wheelsoil import stats

PHI, N, SERIES = 0.8, 4000, 300


def ar1(rng, phi, n, m, sigma_e=1.0):
    """m independent stationary AR(1) series of length n (rows)."""
    e = rng.normal(0.0, sigma_e, size=(m, n))
    e[:, 0] *= 1.0 / math.sqrt(1.0 - phi * phi)  # stationary start
    return lfilter([1.0], [1.0, -phi], e, axis=1)


def var_of_mean(phi, n, sigma_e=1.0):
    g0 = sigma_e ** 2 / (1.0 - phi * phi)
    k = np.arange(1, n)
    return g0 / n * (1.0 + 2.0 * np.sum((1.0 - k / n) * phi ** k))


@pytest.fixture(scope="module")
def series():
    return ar1(np.random.default_rng(20261216), PHI, N, SERIES)


def test_generator_matches_the_analytic_variance_of_the_mean(series):
    # The reference itself: the scatter of the 300 series' means.
    emp = np.var(series.mean(axis=1), ddof=1)
    assert emp == pytest.approx(var_of_mean(PHI, N), rel=0.2)


def test_iat_sem_matches_the_analytic_variance_of_the_mean_of_ar1(series):
    want = var_of_mean(PHI, N)
    est = np.array([stats.iat_sem(x) ** 2 for x in series])
    assert est.mean() == pytest.approx(want, rel=0.10), (est.mean(), want)
    naive = np.array([np.var(x) / N for x in series])
    assert naive.mean() < 0.3 * want  # the correction matters here


def test_batch_means_sem_matches_the_analytic_variance_of_the_mean_of_ar1(series):
    want = var_of_mean(PHI, N)
    est = np.array([stats.batch_means_sem(x, batches=20) ** 2 for x in series])
    assert est.mean() == pytest.approx(want, rel=0.10), (est.mean(), want)


def test_integrated_autocorrelation_time_of_ar1():
    x = ar1(np.random.default_rng(7), 0.6, 200_000, 1)[0]
    tau, window = stats.integrated_autocorrelation_time(x)
    assert tau == pytest.approx((1 + 0.6) / (1 - 0.6), rel=0.05)
    assert window >= 5 * tau - 2


def test_white_noise_sem_is_sigma_over_sqrt_n():
    x = np.random.default_rng(3).normal(2.0, 3.0, size=(200, 1000))
    est = np.array([stats.iat_sem(r) ** 2 for r in x])
    assert est.mean() == pytest.approx(9.0 / 1000, rel=0.1)
    m, s = stats.mean_sem(x[0])
    assert m == pytest.approx(x[0].mean()) and s == pytest.approx(stats.iat_sem(x[0]))


def test_degenerate_series():
    assert stats.iat_sem(np.full(50, 3.0)) == 0.0
    assert math.isnan(stats.iat_sem([]))
    assert stats.integrated_autocorrelation_time([1.0]) == (1.0, 0)
    assert math.isnan(stats.batch_means_sem(np.arange(5.0), batches=20))
    m, s = stats.mean_sem([])
    assert math.isnan(m) and math.isnan(s)
