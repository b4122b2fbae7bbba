"""Means and standard errors of correlated time series.

DEM force signals are strongly autocorrelated from one communication step to the
next, so sigma/sqrt(n) understates the error of their mean several times over.
Two estimators correct for it:

* :func:`iat_sem`: the integrated autocorrelation time tau_int = 1 + 2 sum rho(k),
  summed up to Sokal's self-consistent window (the first M with M >= c tau_int(M)),
  and SEM = sqrt(var * tau_int / n).
* :func:`batch_means_sem`: the series cut into batches much longer than its
  correlation time; the batch means are nearly independent, so their scatter
  gives the SEM.

:func:`mean_sem` is what the sweep records: the IAT estimate, which uses every
sample and needs no batch size; :func:`batch_means_sem` is kept as an
independent check (both are tested against the analytic variance of the mean of
an AR(1) series).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["autocorrelation", "integrated_autocorrelation_time", "iat_sem",
           "batch_means_sem", "mean_sem"]


def autocorrelation(x):
    """Normalised autocorrelation rho(k), k = 0 .. n-1, of a 1-D series (FFT, biased
    estimator: sum over n-k products divided by n, which keeps it positive definite).
    A constant series gives rho = [1, 0, 0, ...]."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n == 0:
        return np.zeros(0)
    d = x - x.mean()
    var = float(np.dot(d, d)) / n
    if var == 0.0 or not math.isfinite(var):
        r = np.zeros(n)
        r[0] = 1.0
        return r
    m = 1 << (2 * n - 1).bit_length()
    f = np.fft.rfft(d, m)
    acov = np.fft.irfft(f * np.conjugate(f), m)[:n] / n
    return acov / acov[0]


def integrated_autocorrelation_time(x, c=5.0):
    """tau_int = 1 + 2 sum_{k=1..M} rho(k) with Sokal's window: the smallest M with
    M >= c * tau_int(M). Returns (tau_int, M). tau_int is at least 1 (a window that
    sums to less is clipped: anticorrelated noise does not make a mean more certain
    than independent samples would in this use). Fewer than 2 samples: (1.0, 0)."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 2:
        return 1.0, 0
    rho = autocorrelation(x)
    tau = 1.0
    for m in range(1, n):
        tau += 2.0 * rho[m]
        if m >= c * tau:
            return max(tau, 1.0), m
    return max(tau, 1.0), n - 1


def iat_sem(x, c=5.0):
    """Standard error of the mean of x corrected by its integrated autocorrelation time:
    sqrt(var(x) * tau_int / n), var with divisor n. NaN for an empty series, 0 for a
    constant one."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if n == 0:
        return float("nan")
    var = float(np.var(x))
    if var == 0.0:
        return 0.0
    tau, _ = integrated_autocorrelation_time(x, c)
    return math.sqrt(var * tau / n)


def batch_means_sem(x, batches=20):
    """Standard error of the mean from the scatter of ``batches`` contiguous batch
    means (the leftover n mod batches samples at the start are dropped, so the batches
    are of equal length). Needs batches >= 2 and at least one sample a batch; NaN
    otherwise. Right when each batch is many correlation times long."""
    x = np.asarray(x, dtype=float)
    n = x.size
    if batches < 2 or n < batches:
        return float("nan")
    b = n // batches
    means = x[n - b * batches:].reshape(batches, b).mean(axis=1)
    return float(np.std(means, ddof=1) / math.sqrt(batches))


def mean_sem(x):
    """(mean, standard error) of a series as the sweep records them (IAT-corrected)."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return float("nan"), float("nan")
    return float(x.mean()), iat_sem(x)


def seed_mean(means, sems):
    """(mean, standard error) over seeds of per-run means with their standard errors: the
    larger of the combined within-run error sqrt(sum sem^2)/n and the scatter between
    the runs std/sqrt(n) (the sweep report's rule; one run: its own error)."""
    m = np.asarray(means, dtype=float)
    s = np.asarray(sems, dtype=float)
    within = float(math.sqrt(np.nansum(s ** 2)) / m.size)
    between = float(np.std(m, ddof=1) / math.sqrt(m.size)) if m.size > 1 else 0.0
    return float(m.mean()), max(within, between)
