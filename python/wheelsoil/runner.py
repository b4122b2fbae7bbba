"""One sweep point: one FMU run through fmpy's FMU2Slave, in the calling process
(a Dask worker process in a sweep).

The run follows the README's quick start: parameters and inputs set in
initialization mode (enumerations as their numbers), communication steps of
``protocol["step"]`` up to ``protocol["stop_time"]``, the outputs read after every
step, and means with autocorrelation-corrected standard errors over the last
``protocol["average_window"]`` seconds. A failing run returns a row whose ``error``
names the failing call and the FMU's logged error messages.

Logger: the FMU always logs through the format ``"%s"``; the callback below is
declared with the message as a sixth ``char *`` argument (the first variadic one,
which travels in the same register as a sixth fixed argument on x86-64 and AArch64
Linux), so no fmpy logger proxy is used: fmpy's proxy keeps one global pointer to
its last Python callback, and a later load in the same process crashes once that
callback is collected. The one callback of this process is created once and never
freed.
"""

from __future__ import annotations

import atexit
import math
import os
import shutil
import socket
import tempfile
import time

import numpy as np

from .stats import mean_sem

__all__ = ["OUTPUTS", "run_point", "kinematics"]

#: Outputs whose mean and standard error every row records.
OUTPUTS = ["drawbar_pull", "gross_traction", "sinkage", "side_force", "Fx", "Fy", "Fz",
           "Mx", "My", "Mz", "slip_ratio", "omega_wheel", "v_wheel", "entry_angle",
           "exit_angle"]

_KEEP = []          # the process's callback objects, alive until exit
_LOG = []           # (status, message) of the current run
_EXTRACTED = {}     # (path, size, mtime_ns) -> (model description, unzip dir)


def _callbacks():
    if not _KEEP:
        from .fmu_log import callbacks

        _KEEP.append(callbacks(_LOG))
    return _KEEP[-1]


def _cleanup():
    for _, d in _EXTRACTED.values():
        shutil.rmtree(d, ignore_errors=True)


atexit.register(_cleanup)


def _extracted(fmu_path):
    """The model description and unzip directory of the FMU, extracted once per process
    (again if the file changed)."""
    import fmpy

    st = os.stat(fmu_path)
    key = (os.path.abspath(fmu_path), st.st_size, st.st_mtime_ns)
    if key not in _EXTRACTED:
        md = fmpy.read_model_description(fmu_path)
        d = tempfile.mkdtemp(prefix="wheelsoil-fmu-")
        fmpy.extract(fmu_path, unzipdir=d)
        _EXTRACTED[key] = (md, d)
    return _EXTRACTED[key]


def _start(var):
    s = var.start
    if s is None:
        return None
    try:
        return float(s)
    except (TypeError, ValueError):
        return s


def kinematics(point, protocol, radius):
    """(v_travel, omega, slip_angle) of a point: omega = v_c / r; prescribed:
    v_travel = v_c (1 - i) / cos(beta) (so i = 1 - v cos(beta) / (omega r)); towed:
    v_travel = v_c (the paper's towed case forces v_x = v_c; omega is free);
    self_propelled: v_travel = v_c as the start value of the free speed."""
    v_c = float(protocol["rim_speed"])
    beta = math.radians(point["side_slip_deg"])
    omega = v_c / radius
    if point["drive_mode"] == "prescribed":
        v = v_c * (1.0 - point["slip"]) / math.cos(beta)
    else:
        v = v_c
    return v, omega, beta


def _set(fmu, var, value, enum_items):
    vr = [var.valueReference]
    if var.type == "Real":
        fmu.setReal(vr, [float(value)])
    elif var.type == "Integer":
        fmu.setInteger(vr, [int(value)])
    elif var.type == "Enumeration":
        fmu.setInteger(vr, [enum_items(var)[value] if isinstance(value, str) else int(value)])
    elif var.type == "Boolean":
        fmu.setBoolean(vr, [bool(value)])
    else:
        fmu.setString(vr, [str(value)])


def _log_text(limit=4):
    errs = [m for s, m in _LOG if s >= 3]
    warns = [m for s, m in _LOG if s in (1, 2)]
    msgs = errs[-limit:] or warns[-limit:]
    return " | ".join(" ".join(m.split()) for m in msgs)


def run_point(fmu_path, point, protocol, stress_csv=None, velocity_csv=None):
    """Run one point; returns {output_mean, output_sem, n_samples, wall_s, wall_per_sim,
    worker, error}. Never raises for a failure of the FMU: the row's ``error`` says what
    failed (the call, the time, the FMU's logged message)."""
    from fmpy.fmi2 import FMU2Slave

    from .grid import enum_items

    t0 = time.perf_counter()
    row = {"worker": f"{socket.gethostname()}:{os.getpid()}", "error": ""}
    _LOG.clear()
    fmu = None
    stage = "load"
    t = 0.0
    try:
        md, unzipdir = _extracted(fmu_path)
        mv = {v.name: v for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName="sweep")
        stage = "fmi2Instantiate"
        fmu.instantiate(callbacks=_callbacks(), loggingOn=False)
        stop, h = float(protocol["stop_time"]), float(protocol["step"])
        stage = "fmi2SetupExperiment"
        fmu.setupExperiment(startTime=0.0, stopTime=stop)
        stage = "fmi2EnterInitializationMode"
        fmu.enterInitializationMode()

        params = {}
        for k, v in point.items():
            if k in ("slip", "side_slip_deg"):
                continue
            params[{"seed": "dem.seed", "fidelity": "dem.fidelity"}.get(k, k)] = v
        dem = point["soil_model"] == "dem"
        if dem and "dem.threads" in mv and "dem.threads" not in params:
            params["dem.threads"] = int(protocol.get("dem_threads", 1))
        if dem and stress_csv:
            params["dem.stress_csv"] = stress_csv
            params["dem.stress_interval"] = float(protocol["stress_interval"])
        if dem and velocity_csv:
            params["dem.velocity_csv"] = velocity_csv
            params["dem.velocity_interval"] = float(protocol["velocity_interval"])
        radius = float(params.get("wheel.diameter", _start(mv["wheel.diameter"]))) / 2.0
        v, omega, beta = kinematics(point, protocol, radius)
        params.update({"v_travel": v, "omega": omega, "slip_angle": beta})
        for name, value in params.items():
            stage = f"setting {name} = {value!r}"
            _set(fmu, mv[name], value, enum_items)
        stage = "fmi2ExitInitializationMode"
        fmu.exitInitializationMode()

        vrs = [mv[n].valueReference for n in OUTPUTS]
        n = max(1, int(round(stop / h)))
        keep_from = stop - float(protocol["average_window"])
        samples = []
        for k in range(n):
            t = k * h
            stage = f"fmi2DoStep at t = {t:.6g} s"
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if (k + 1) * h > keep_from + 1e-9 * h:
                samples.append(fmu.getReal(vrs))
        stage = "fmi2Terminate"
        fmu.terminate()
        a = np.asarray(samples, dtype=float)
        for j, name in enumerate(OUTPUTS):
            m, s = mean_sem(a[:, j])
            row[f"{name}_mean"] = m
            row[f"{name}_sem"] = s
        row["n_samples"] = len(samples)
    except Exception as e:  # the row records it; the sweep goes on
        log = _log_text()
        row["error"] = f"{stage} failed: {e}" + (f"; FMU log: {log}" if log else "")
    finally:
        if fmu is not None:
            try:
                fmu.freeInstance()
            except Exception:
                pass
    wall = time.perf_counter() - t0
    row["wall_s"] = wall
    row["wall_per_sim"] = wall / float(protocol["stop_time"]) if not row["error"] else float("nan")
    return row
