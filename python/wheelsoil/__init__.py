"""Sweeps of the WheelSoil FMU on Dask (``wheelsoil-sweep``), the paper's figures and
report from a results table (``wheelsoil-report``), and the statistics and fits they use.

Modules: ``grid`` (sweep configuration and points), ``runner`` (one FMU run through
fmpy), ``table`` (the resumable CSV results table), ``stats`` (autocorrelation-corrected
standard errors), ``sweep`` and ``report`` (the two commands), ``fits`` (tilted-sine and
Bekker/Janosi fits).
"""

__version__ = "0.1.0"
