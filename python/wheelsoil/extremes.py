"""Stability at the extremes: drive the packaged FMU over the edges of its input space
and record, per point, whether it finished with finite, sane outputs or with a clear
fmi2Error (one that names the FMU variable and a remedy).

    python -m wheelsoil.extremes [--soil bekker,dem] [--fidelity preview,standard,paper] [--out DIR] [--only NAME,...]

writes ``DIR/extremes.csv`` (one row per point: inputs, outcome, error message, wall
time, summary outputs) and ``DIR/extremes.md`` (the outcome tables). Each point runs in
its own Python subprocess with a timeout, so a crash (a signal, an abort) or a hang of
the FMU is recorded as such and the sweep goes on.

Outcomes:

* ``ok``: every step finished, every output finite, and sane: in ``vertical_mode =
  load`` the mean Fz after the start-up is within [0.5, 2] x ``wheel.load`` (DEM, over at
  least 0.1 s of the dynamic phase) or equal to it (Bekker/Janosi), and no force exceeds
  20 x ``wheel.load``;
* ``error``: a call returned fmi2Error and the FMU's logged message names an FMU
  variable and a remedy (``Remedy:``);
* ``unclear error``: fmi2Error whose message lacks either;
* ``non-finite``: an output was NaN or infinite;
* ``insane``: finite outputs that fail the checks above;
* ``crash``: fmi2Fatal, or the process died (signal, abort) without a result;
* ``hang``: the point ran past its timeout.

Anything but ``ok`` and ``error`` is a bug of the FMU.

The points: Bekker/Janosi (``soil_model = 1``) on the full product of slip
-100 ... 99 %, side slip 0 ... 60 deg, load 0.1 ... 5 kN and rim speed 0.01 ... 3 m/s,
plus towed, self-propelled and position mode with the wheel above and in the soil; the
DEM (``soil_model = 2``) on a tiny bed (:data:`DEM_BED`) one edge at a time from a base
point, the time-step fraction up to 1, the drive modes, a few corners, and a wheel in
position mode lifted clear of the soil and dropped back.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import signal
import subprocess
import sys
import time

__all__ = ["Point", "bekker_points", "dem_points", "run_point", "run_isolated", "sweep",
           "classify_message", "markdown", "main", "DEM_BED", "RADIUS"]

#: Wheel radius of the FMU's default wheel (wheel.diameter / 2) [m].
RADIUS = 0.5349 / 2
#: The tiny DEM bed of the sweep: the default scene's width and particles, shorter and
#: shallower (the shallowest bed the FMU accepts with 1311's calibrated particle at
#: 15 mm is 2 particle lengths = 0.108 m; 0.09 m until 2026-12-17, for the earlier pair).
DEM_BED = {"dem.bed_length": 0.8, "dem.bed_depth": 0.11, "dem.threads": 1}
#: Start-up of the DEM points: settle and ramp [s] (the FMU's defaults are 0.5 and 0.5).
DEM_SETTLE, DEM_RAMP, DEM_RUN = 0.3, 0.2, 0.3
#: The FMU's small default scene (bed 1.2 x 0.48 x 0.12 m, shipped prebuilt in the FMU).
DEFAULT_BED = {"dem.threads": 1}
#: The FMU's step size for every point [s].
STEP = 0.01
#: Outputs summarised per point.
OUTPUTS = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "sinkage",
           "slip_ratio", "omega_wheel", "v_wheel", "gross_traction", "gross_traction_eq16",
           "entry_angle", "exit_angle", "dem.kinetic_energy", "dem.max_overlap_ratio"]
OUTCOMES = ["ok", "error", "unclear error", "non-finite", "insane", "crash", "hang"]
#: Outcomes that are bugs of the FMU.
BUGS = ["unclear error", "non-finite", "insane", "crash", "hang"]


def Point(name, soil_model, *, slip=0.2, beta_deg=0.0, load=980.33, rim_speed=0.3,
          drive_mode=1, vertical_mode=1, params=None, z_schedule=None, stop_time=None,
          settle=None, ramp=None, timeout=None, bed=None):
    """One point as a plain dict (it travels to the subprocess as JSON).

    ``z_schedule``: [(t_from, z), ...] for ``vertical_mode = 2``: the z input from each
    time on. ``settle``/``ramp``: the DEM's ``dem.settle_time``/``dem.ramp_time``.
    ``bed``: the DEM bed's parameters (default :data:`DEM_BED`)."""
    p = {"name": name, "soil_model": int(soil_model), "slip": float(slip),
         "beta_deg": float(beta_deg), "load": float(load), "rim_speed": float(rim_speed),
         "drive_mode": int(drive_mode), "vertical_mode": int(vertical_mode),
         "params": dict(params or {}), "z_schedule": z_schedule}
    if soil_model == 2:
        p["settle"] = DEM_SETTLE if settle is None else settle
        p["ramp"] = DEM_RAMP if ramp is None else ramp
        p["params"] = {**(DEM_BED if bed is None else bed), **p["params"]}
        if stop_time is None:
            # Keep the wheel inside the tiny bed: at most half the travel during the
            # ramp (where it covers v ramp / 2), the rest at full speed.
            v, travel = abs(_speeds(p)[0]), _travel(p["params"].get("dem.bed_length", 1.2))
            run = DEM_RUN
            if v > 0:
                p["ramp"] = min(p["ramp"], travel / v)
                run = min(DEM_RUN, 0.5 * travel / v)
            # Whole steps, rounded down: a step more at 12 m/s is 12 cm of travel.
            stop_time = p["settle"] + STEP * max(1, math.floor((p["ramp"] + run) / STEP + 1e-9))
    p["stop_time"] = STEP * max(1, math.ceil(round((stop_time or STEP) / STEP, 9)))
    p["timeout"] = timeout or (30.0 if soil_model == 1 else 60.0 + 150.0 * p["stop_time"])
    return p


def _travel(length):
    """Travel the bed leaves the wheel from its automatic start (min(0.5 m, length/3),
    at least r + 5 cm) to 1 cm before the end wall, less 10 % [m]."""
    x0 = max(min(0.5, length / 3), RADIUS + 0.05)
    return 0.9 * (length - x0 - RADIUS - 0.01)


def _speeds(p):
    """(v_travel, omega, slip_angle) of a point: omega = v_c / r and, prescribed,
    v_travel = v_c (1 - i) / cos(beta) (i = 1 - v cos(beta) / (omega r)); towed and
    self-propelled: v_travel = v_c, the input or the free speed's start value."""
    beta = math.radians(p["beta_deg"])
    omega = p["rim_speed"] / RADIUS
    if p["drive_mode"] == 1:
        v = p["rim_speed"] * (1.0 - p["slip"]) / math.cos(beta)
    else:
        v = p["rim_speed"]
    return v, omega, beta


def bekker_points():
    """Bekker/Janosi: the product of the edges (the model depends on slip, side slip and
    load; the rim speed enters only through them), the drive modes at the edges, and
    position mode above, at and below the surface."""
    pts = []
    for slip in (-1.0, -0.5, 0.0, 0.5, 0.99):
        for beta in (0.0, 30.0, 60.0):
            for load in (100.0, 980.33, 5000.0):
                for vc in (0.01, 3.0):
                    pts.append(Point(f"bj slip {slip:g} beta {beta:g} W {load:g} vc {vc:g}", 1,
                                     slip=slip, beta_deg=beta, load=load, rim_speed=vc))
    for drive, dname in ((2, "towed"), (3, "self-propelled")):
        for beta in (0.0, 60.0):
            for load in (100.0, 5000.0):
                pts.append(Point(f"bj {dname} beta {beta:g} W {load:g}", 1, drive_mode=drive,
                                 beta_deg=beta, load=load))
    for z, what in ((RADIUS + 0.05, "lifted 5 cm clear"), (RADIUS - 0.02, "20 mm deep"),
                    (0.02, "centre 2 cm above the surface"), (-0.05, "buried past the centre")):
        pts.append(Point(f"bj position {what}", 1, vertical_mode=2,
                         z_schedule=[(0.0, z)], stop_time=0.05))
    pts.append(Point("bj position slip -1", 1, vertical_mode=2, slip=-1.0,
                     z_schedule=[(0.0, RADIUS - 0.02)], stop_time=0.02))
    pts.append(Point("bj position lifted and dropped", 1, vertical_mode=2, stop_time=0.06,
                     z_schedule=[(0.0, RADIUS - 0.02), (0.02, RADIUS + 0.05), (0.04, RADIUS - 0.02)]))
    return pts


def dem_points():
    """The DEM on the tiny bed: one edge at a time from the base point (slip 20 %, side
    slip 0, 980 N, rim speed 0.3 m/s, dem.dt_fraction 0.2), the time-step fraction up
    to 1, the drive modes, three corners, and the lifted-and-dropped wheel."""
    pts = [Point("dem base", 2)]
    for slip in (-1.0, 0.0, 0.99):
        pts.append(Point(f"dem slip {slip:g}", 2, slip=slip))
    for beta in (30.0, 60.0):
        pts.append(Point(f"dem beta {beta:g}", 2, beta_deg=beta))
    for load in (100.0, 5000.0):
        pts.append(Point(f"dem W {load:g}", 2, load=load))
    for vc in (0.01, 3.0):
        pts.append(Point(f"dem vc {vc:g}", 2, rim_speed=vc))
    for f in (0.3, 0.4, 0.45, 0.5, 0.7, 1.0):
        pts.append(Point(f"dem dt_fraction {f:g}", 2, params={"dem.dt_fraction": f}))
    for drive, dname in ((2, "towed"), (3, "self-propelled")):
        pts.append(Point(f"dem {dname}", 2, drive_mode=drive))
        pts.append(Point(f"dem {dname} beta 60 vc 3", 2, drive_mode=drive, beta_deg=60.0,
                         rim_speed=3.0))
    for slip in (-1.0, 0.99):
        for beta in (0.0, 60.0):
            for load in (100.0, 5000.0):
                for vc in (0.01, 3.0):
                    pts.append(Point(f"dem slip {slip:g} beta {beta:g} W {load:g} vc {vc:g}", 2,
                                     slip=slip, beta_deg=beta, load=load, rim_speed=vc))
    for load, vc in ((100.0, 3.0), (5000.0, 3.0), (5000.0, 0.3)):
        pts.append(Point(f"dem dt_fraction 0.4 W {load:g} vc {vc:g}", 2, load=load, rim_speed=vc,
                         params={"dem.dt_fraction": 0.4}))
    deep, clear = RADIUS - 0.02, RADIUS + 0.05
    t_up = DEM_SETTLE + DEM_RAMP
    pts.append(Point("dem position 20 mm deep", 2, vertical_mode=2, z_schedule=[(0.0, deep)]))
    pts.append(Point("dem position 60 mm deep", 2, vertical_mode=2, z_schedule=[(0.0, RADIUS - 0.06)]))
    pts.append(Point("dem position through the floor", 2, vertical_mode=2, z_schedule=[(0.0, 0.1)]))
    pts.append(Point("dem position lifted and dropped", 2, vertical_mode=2,
                     z_schedule=[(0.0, deep), (t_up, clear), (t_up + 0.1, deep)],
                     stop_time=t_up + 0.3))
    d = DEFAULT_BED
    pts.append(Point("default scene base", 2, bed=d))
    for f in (0.4, 0.45, 0.5):
        pts.append(Point(f"default scene dt_fraction {f:g}", 2, bed=d, params={"dem.dt_fraction": f}))
    pts.append(Point("default scene slip -1 beta 60 vc 3", 2, bed=d, slip=-1.0, beta_deg=60.0, rim_speed=3.0))
    pts.append(Point("default scene slip 0.99 W 5000 vc 3", 2, bed=d, slip=0.99, load=5000.0, rim_speed=3.0))
    pts.append(Point("default scene W 100 vc 3", 2, bed=d, load=100.0, rim_speed=3.0))
    pts.append(Point("default scene towed beta 60 vc 3", 2, bed=d, drive_mode=2, beta_deg=60.0, rim_speed=3.0))
    pts.append(Point("default scene self-propelled beta 60 vc 3", 2, bed=d, drive_mode=3, beta_deg=60.0,
                     rim_speed=3.0))
    pts.append(Point("default scene position lifted and dropped", 2, bed=d, vertical_mode=2,
                     z_schedule=[(0.0, deep), (t_up, clear), (t_up + 0.1, deep)], stop_time=t_up + 0.3))
    return pts


#: The fidelity presets of ``dem.fidelity`` (src/soil/fidelity.rs) and the cost of a
#: simulated second at each on one core, for the points' timeouts [s].
FIDELITY = {"preview": (2, 30.0), "standard": (3, 400.0), "paper": (4, 1500.0)}


#: dem.dt_fraction of each dem.fidelity value (1 = custom: the FMU's default).
PRESET_DT = {1: 0.2, 2: 0.3, 3: 0.2, 4: 0.2}


def _default_dt(p):
    """The step fraction a DEM point runs at when it does not set one."""
    if p["soil_model"] != 2:
        return ""
    return PRESET_DT[int(p["params"].get("dem.fidelity", 1))]


def fidelity_points(levels=("preview", "standard")):
    """The edges at each fidelity preset: its base point, the corners of slip, side
    slip, load and rim speed, a step above the preset's (a knob set as well wins over
    the preset), and the wheel lifted clear and dropped back; the same edges at every
    level, ``paper`` included (its points cost minutes each)."""
    pts = []
    deep, clear = RADIUS - 0.02, RADIUS + 0.05
    t_up = DEM_SETTLE + DEM_RAMP
    for level in levels:
        code, cost = FIDELITY[level]
        bed = {"dem.fidelity": code, "dem.threads": 1}

        def pt(name, **kw):
            p = Point(f"{level} {name}", 2, bed=bed, **kw)
            p["timeout"] = 120.0 + cost * p["stop_time"]
            pts.append(p)

        pt("base")
        pt("slip -1 beta 60 vc 3", slip=-1.0, beta_deg=60.0, rim_speed=3.0)
        pt("slip 0.99 W 5000 vc 3", slip=0.99, load=5000.0, rim_speed=3.0)
        pt("W 100 vc 3", load=100.0, rim_speed=3.0)
        for f in (0.4, 0.45, 0.5):
            pt(f"dt_fraction {f:g}", params={"dem.dt_fraction": f})
        pt("position lifted and dropped", vertical_mode=2,
           z_schedule=[(0.0, deep), (t_up, clear), (t_up + 0.1, deep)], stop_time=t_up + 0.3)
    return pts


# --- one point, in this process -------------------------------------------------------

#: FMU variable names that may appear in an error message, from the model description.
_NAMES = None


def classify_message(message, names):
    """Whether an FMU error message is clear: it names one of the FMU's variables
    (``names``) and says ``Remedy``. Returns (clear, why-not)."""
    named = [n for n in names if len(n) > 2 and re.search(r"(?<![\w.])" + re.escape(n) + r"(?![\w])", message)]
    missing = []
    if not named:
        missing.append("names no FMU variable")
    if "remedy" not in message.lower():
        missing.append("gives no remedy")
    return not missing, "; ".join(missing)


def _z_at(schedule, t):
    z = schedule[0][1]
    for t0, zz in schedule:
        if t + 1e-12 >= t0:
            z = zz
    return z


def _mean(xs):
    return sum(xs) / len(xs) if xs else float("nan")


def run_point(fmu_path, p):
    """Run one point in this process; returns the result row (never raises for a
    failure of the FMU)."""
    from fmpy.fmi2 import FMU2Slave

    from . import runner

    t0 = time.perf_counter()
    res = {"outcome": "", "t_fail": "", "message": "", "n_steps": 0}
    runner._LOG.clear()
    md, unzipdir = runner._extracted(fmu_path)
    mv = {v.name: v for v in md.modelVariables}
    names = [v.name for v in md.modelVariables if v.causality in ("parameter", "input")]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="extremes")
    stage, t = "fmi2Instantiate", 0.0
    rows, times = [], []
    vrs = [mv[n].valueReference for n in OUTPUTS]
    try:
        fmu.instantiate(callbacks=runner._callbacks(), loggingOn=False)
        fmu.setupExperiment(startTime=0.0, stopTime=p["stop_time"])
        fmu.enterInitializationMode()
        v, omega, beta = _speeds(p)
        ints = {"soil_model": p["soil_model"], "drive_mode": p["drive_mode"],
                "vertical_mode": p["vertical_mode"]}
        reals = {"wheel.load": p["load"], "v_travel": v, "omega": omega, "slip_angle": beta}
        if p["soil_model"] == 2:
            reals["dem.settle_time"], reals["dem.ramp_time"] = p["settle"], p["ramp"]
        if p["z_schedule"]:
            reals["z"] = _z_at(p["z_schedule"], 0.0)
        for k, x in p["params"].items():
            (ints if mv[k].type in ("Integer", "Enumeration") else reals)[k] = x
        for k, x in ints.items():
            stage = f"setting {k} = {x}"
            fmu.setInteger([mv[k].valueReference], [int(x)])
        for k, x in reals.items():
            stage = f"setting {k} = {x}"
            fmu.setReal([mv[k].valueReference], [float(x)])
        stage = "fmi2ExitInitializationMode"
        fmu.exitInitializationMode()
        n = int(round(p["stop_time"] / STEP))
        for k in range(n):
            t = k * STEP
            if p["z_schedule"]:
                fmu.setReal([mv["z"].valueReference], [_z_at(p["z_schedule"], t)])
            stage = "fmi2DoStep"
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            rows.append(fmu.getReal(vrs))
            times.append(t + STEP)
        res["n_steps"] = n
        fmu.terminate()
    except Exception as e:  # an fmi2Error or fmi2Fatal: the row records it
        status = 4 if "fatal" in str(e).lower() else 3
        errs = [m for s, m in runner._LOG if s >= 3]
        msg = " | ".join(" ".join(m.split()) for m in errs[-3:]) or str(e)
        res["message"] = msg
        res["t_fail"] = round(t, 6) if stage == "fmi2DoStep" else stage
        res["n_steps"] = len(rows)
        if status == 4 or "panic" in msg.lower():
            res["outcome"] = "crash"
        else:
            clear, why = classify_message(msg, names)
            res["outcome"] = "error" if clear else "unclear error"
            if not clear:
                res["message"] = f"{msg} [{why}]"
    finally:
        try:
            fmu.freeInstance()
        except Exception:
            pass
    res.update(_summary(p, rows, times))
    if not res["outcome"]:
        res["outcome"], why = _judge(p, rows, times)
        res["message"] = why
    elif any(not math.isfinite(x) for r in rows for x in r):
        res["outcome"], res["message"] = "non-finite", res["message"] + " (after non-finite outputs)"
    res["wall_s"] = round(time.perf_counter() - t0, 3)
    return res


def _window(p, rows, times):
    """Rows of the dynamic phase: after the DEM's settle time (Bekker: all)."""
    t_from = p.get("settle", 0.0) if p["soil_model"] == 2 else 0.0
    return [r for r, t in zip(rows, times) if t > t_from + 1e-9]


def _summary(p, rows, times):
    out = {"fz_mean_over_load": "", "fz_max_over_load": "", "sinkage_mm": "",
           "drawbar_pull_N": "", "side_force_N": "", "v_wheel": "", "omega_wheel": ""}
    if not rows:
        return out
    j = {n: OUTPUTS.index(n) for n in OUTPUTS}
    w = _window(p, rows, times) or rows
    out["fz_mean_over_load"] = round(_mean([r[j["Fz"]] for r in w]) / p["load"], 4)
    out["fz_max_over_load"] = round(max(abs(r[j["Fz"]]) for r in rows) / p["load"], 4)
    out["sinkage_mm"] = round(1e3 * _mean([r[j["sinkage"]] for r in w]), 2)
    out["drawbar_pull_N"] = round(_mean([r[j["drawbar_pull"]] for r in w]), 2)
    out["side_force_N"] = round(_mean([r[j["side_force"]] for r in w]), 2)
    out["v_wheel"] = round(rows[-1][j["v_wheel"]], 4)
    out["omega_wheel"] = round(rows[-1][j["omega_wheel"]], 4)
    return out


def _judge(p, rows, times):
    """(outcome, why) of a run that finished every step."""
    bad = sorted({OUTPUTS[k] for r in rows for k, x in enumerate(r) if not math.isfinite(x)})
    if bad:
        return "non-finite", "non-finite " + ", ".join(bad)
    if p["vertical_mode"] != 1:
        return _judge_position(p, rows, times)
    w = p["load"]
    forces = [OUTPUTS.index(n) for n in ("Fx", "Fy", "Fz", "drawbar_pull", "side_force")]
    peak = max(abs(r[k]) for r in rows for k in forces)
    if peak > 20 * w:
        return "insane", f"a force of {peak:.0f} N, over 20 x wheel.load"
    fz = [r[OUTPUTS.index("Fz")] for r in _window(p, rows, times)]
    if p["soil_model"] == 1:
        if any(abs(f - w) > 1e-6 * w for f in fz):
            return "insane", "Fz differs from wheel.load in vertical_mode = load"
        return "ok", ""
    if len(fz) * STEP >= 0.1 - 1e-9 and not 0.5 <= _mean(fz) / w <= 2.0:
        return "insane", f"mean Fz {_mean(fz):.0f} N after the settle time, not within 0.5-2 x wheel.load"
    return "ok", ""


def _judge_position(p, rows, times):
    """Position mode: at the end of each phase of the z schedule (after the DEM's
    settle time) the wheel is where z puts it (sinkage r - z within 2 mm; Bekker
    reports no negative sinkage), and a wheel lifted clear carries no force."""
    if not p["z_schedule"]:
        return "ok", ""
    ks, iz = OUTPUTS.index("sinkage"), [OUTPUTS.index(n) for n in ("Fx", "Fy", "Fz")]
    bounds = [t for t, _ in p["z_schedule"][1:]] + [p["stop_time"]]
    for (t0, z), t1 in zip(p["z_schedule"], bounds):
        if p["soil_model"] == 2 and t1 <= p["settle"] + 1e-9:
            continue
        last = [r for r, t in zip(rows, times) if t <= t1 + 1e-9][-1]
        want = RADIUS - z if p["soil_model"] == 2 else max(0.0, RADIUS - z)
        if abs(last[ks] - want) > 2e-3:
            return "insane", f"sinkage {1e3 * last[ks]:.1f} mm at t = {t1:.2f} s, z = {z} m puts it at {1e3 * want:.1f} mm"
        f = max(abs(last[k]) for k in iz)
        if z - RADIUS > 0.01 and f > 1e-6 * p["load"]:
            return "insane", f"a force of {f:.3g} N at t = {t1:.2f} s on a wheel lifted {1e3 * (z - RADIUS):.0f} mm clear"
    return "ok", ""


# --- isolation and the sweep ----------------------------------------------------------

_TAG = "EXTREMES-RESULT "


def run_isolated(fmu_path, p):
    """Run one point in a fresh Python subprocess with the point's timeout; a crash or a
    hang of the FMU becomes the row's outcome."""
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "wheelsoil.extremes", "--child", fmu_path, json.dumps(p)]
    env = dict(os.environ)
    pkg_root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env["PYTHONPATH"] = pkg_root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=p["timeout"])
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return {"outcome": "hang", "message": f"no result after the timeout of {p['timeout']:.0f} s",
                "wall_s": round(time.perf_counter() - t0, 3)}
    for line in reversed(out.splitlines()):
        if line.startswith(_TAG):
            res = json.loads(line[len(_TAG):])
            res["wall_s"] = round(time.perf_counter() - t0, 3)
            return res
    rc = proc.returncode
    why = f"killed by {signal.Signals(-rc).name}" if rc < 0 else f"exit status {rc}"
    tail = " ".join(err.strip().splitlines()[-3:])
    return {"outcome": "crash", "message": f"the process died ({why}) without a result: {tail}",
            "wall_s": round(time.perf_counter() - t0, 3)}


#: Columns of the CSV table.
COLUMNS = ["name", "soil_model", "bed_m", "drive_mode", "vertical_mode", "slip", "beta_deg", "load_N",
           "rim_speed", "dt_fraction", "z_schedule", "stop_time", "outcome", "t_fail", "message",
           "wall_s", "n_steps", "fz_mean_over_load", "fz_max_over_load", "sinkage_mm",
           "drawbar_pull_N", "side_force_N", "v_wheel", "omega_wheel"]


def _row(p, res):
    bed = ""
    if p["soil_model"] == 2:
        q = p["params"]
        bed = f"{q.get('dem.bed_length', 1.2):g} x {q.get('dem.bed_width', 0.48):g} x {q.get('dem.bed_depth', 0.12):g}"
    row = {"name": p["name"], "soil_model": p["soil_model"], "bed_m": bed, "drive_mode": p["drive_mode"],
           "vertical_mode": p["vertical_mode"], "slip": p["slip"] if p["drive_mode"] == 1 else "",
           "beta_deg": p["beta_deg"], "load_N": p["load"], "rim_speed": p["rim_speed"],
           "dt_fraction": p["params"].get("dem.dt_fraction", _default_dt(p)),
           "z_schedule": json.dumps(p["z_schedule"]) if p["z_schedule"] else "",
           "stop_time": round(p["stop_time"], 6)}
    row.update({k: res.get(k, "") for k in COLUMNS if k not in row})
    return row


def sweep(fmu_path, points, progress=None):
    """Run every point isolated, in order; returns the rows."""
    rows = []
    for k, p in enumerate(points):
        res = run_isolated(fmu_path, p)
        rows.append(_row(p, res))
        if progress:
            progress(k, len(points), rows[-1])
    return rows


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)


def _fmt(x, nd=2):
    return f"{x:.{nd}f}" if isinstance(x, float) else str(x)


def _norm(r):
    """A row with its numbers as numbers (rows read back from the CSV are strings)."""
    q = dict(r)
    for k in ("soil_model", "drive_mode", "vertical_mode"):
        q[k] = int(q[k])
    for k in ("slip", "beta_deg", "load_N", "rim_speed", "dt_fraction", "stop_time", "wall_s",
              "fz_mean_over_load", "sinkage_mm", "t_fail"):
        try:
            q[k] = float(q[k])
        except (TypeError, ValueError):
            pass
    return q


_LABELS = {1: "bekker_janosi", 2: "dem"}


def _cause(r):
    """A row's message with its numbers blanked: rows that failed for the same reason
    share it."""
    return re.sub(r"-?\d+(\.\d+)?(e-?\d+)?", "#", str(r["message"]))


def _range(xs, nd):
    xs = [x for x in xs if isinstance(x, float) and math.isfinite(x)]
    if not xs:
        return ""
    lo, hi = min(xs), max(xs)
    return _fmt(lo, nd) if lo == hi else f"{_fmt(lo, nd)} - {_fmt(hi, nd)}"


def markdown(rows, full=True):
    """The outcome tables: a count per outcome and soil model; the points grouped by
    outcome and cause; and (``full``) every point."""
    rows = [_norm(r) for r in rows]
    out = ["| soil model | points | " + " | ".join(OUTCOMES) + " | wall [s] |",
           "| --- | --- | " + " | ".join("---" for _ in OUTCOMES) + " | --- |"]
    for sm in (1, 2):
        rs = [r for r in rows if r["soil_model"] == sm]
        if rs:
            counts = [str(sum(r["outcome"] == o for r in rs)) for o in OUTCOMES]
            wall = sum(float(r["wall_s"]) for r in rs)
            out.append(f"| {_LABELS[sm]} | {len(rs)} | " + " | ".join(counts) + f" | {wall:.0f} |")
    groups = {}
    for r in rows:
        groups.setdefault((r["soil_model"], r["vertical_mode"], r["outcome"], _cause(r)), []).append(r)
    out += ["", "| soil model | vertical | outcome | n | points | Fz/W after start-up | sinkage [mm] | wall per point [s] | message (of the first point) |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (sm, vm, outcome, _), rs in groups.items():
        names = [r["name"] for r in rs]
        which = ", ".join(names) if len(names) <= 8 else ", ".join(names[:3]) + f", ... ({len(names) - 3} more)"
        msg = str(rs[0]["message"]).replace("|", "/")
        out.append(f"| {_LABELS[sm]} | {'load' if vm == 1 else 'position'} | {f'**{outcome}**' if outcome in BUGS else outcome} | {len(rs)} | {which} | "
                   f"{_range([r['fz_mean_over_load'] for r in rs], 2)} | {_range([r['sinkage_mm'] for r in rs], 1)} | "
                   f"{_range([r['wall_s'] for r in rs], 1)} | {msg} |")
    if not full:
        return "\n".join(out) + "\n"
    out += ["", "| point | drive | vertical | slip | beta [deg] | W [N] | v_c [m/s] | dt_fraction | "
            "t_end [s] | outcome | Fz/W | sinkage [mm] | wall [s] | message |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    drives = {1: "prescribed", 2: "towed", 3: "self_propelled"}
    for r in rows:
        msg = str(r["message"]).replace("|", "/")
        out.append(" | ".join([
            f"| {r['name']}", drives[r["drive_mode"]], "load" if r["vertical_mode"] == 1 else "position",
            _fmt(r["slip"]), _fmt(r["beta_deg"], 0), _fmt(r["load_N"], 0), _fmt(r["rim_speed"]),
            _fmt(r["dt_fraction"], 2), _fmt(r["stop_time"]), f"**{r['outcome']}**" if r["outcome"] in BUGS
            else r["outcome"], _fmt(r["fz_mean_over_load"]), _fmt(r["sinkage_mm"], 1),
            _fmt(r["wall_s"], 1), msg]) + " |")
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m wheelsoil.extremes", description=__doc__.split("\n\n")[0])
    ap.add_argument("--child", nargs=2, metavar=("FMU", "POINT"), help=argparse.SUPPRESS)
    ap.add_argument("--fmu", default=os.environ.get("WHEELSOIL_FMU", "target/fmu/WheelSoil.fmu"),
                    help="the FMU (default $WHEELSOIL_FMU or target/fmu/WheelSoil.fmu)")
    ap.add_argument("--soil", default="bekker,dem", help="bekker, dem or both (default)")
    ap.add_argument("--fidelity", default="",
                    help="also the edges at these dem.fidelity presets (comma-separated: preview, standard, paper)")
    ap.add_argument("--only", default="", help="comma-separated point names to run (default all)")
    ap.add_argument("--out", default="out/extremes", help="folder of extremes.csv and extremes.md")
    ap.add_argument("--list", action="store_true", help="list the points and exit")
    ap.add_argument("--report", metavar="CSV", help="only print the grouped outcome tables of CSV")
    a = ap.parse_args(argv)
    if a.report:
        with open(a.report, newline="") as f:
            print(markdown(list(csv.DictReader(f)), full=False), end="")
        return 0
    if a.child:
        res = run_point(a.child[0], json.loads(a.child[1]))
        print(_TAG + json.dumps(res), flush=True)
        return 0
    soils = {s.strip() for s in a.soil.split(",") if s.strip()}
    unknown = soils - {"bekker", "dem"}
    if unknown:
        ap.error(f"--soil {a.soil}: {', '.join(sorted(unknown))} is not a soil; use bekker, dem or both")
    points = (bekker_points() if "bekker" in soils else []) + (dem_points() if "dem" in soils else [])
    levels = [x.strip() for x in a.fidelity.split(",") if x.strip()]
    bad = [x for x in levels if x not in FIDELITY]
    if bad:
        ap.error(f"--fidelity {a.fidelity}: {bad[0]!r} is not a preset; use {', '.join(FIDELITY)}")
    points += fidelity_points(levels)
    if a.only:
        want = [s.strip() for s in a.only.split(",")]
        missing = [w for w in want if w not in {p["name"] for p in points}]
        if missing:
            ap.error(f"--only: no point named {missing[0]!r} (see --list)")
        points = [p for p in points if p["name"] in want]
    if a.list:
        for p in points:
            print(p["name"])
        return 0
    if not os.path.exists(a.fmu):
        ap.error(f"--fmu {a.fmu}: no such file. Build it with `cargo run --release --bin package-fmu`")
    os.makedirs(a.out, exist_ok=True)
    t0 = time.perf_counter()

    def progress(k, n, row):
        print(f"[{k + 1}/{n}] {row['name']}: {row['outcome']} ({float(row['wall_s']):.1f} s)"
              + (f" {row['message'][:160]}" if row["message"] else ""), flush=True)

    rows = sweep(os.path.abspath(a.fmu), points, progress)
    csv_path, md_path = os.path.join(a.out, "extremes.csv"), os.path.join(a.out, "extremes.md")
    write_csv(rows, csv_path)
    with open(md_path, "w") as f:
        f.write(markdown(rows))
    bugs = [r for r in rows if r["outcome"] in BUGS]
    print(f"{len(rows)} points in {time.perf_counter() - t0:.0f} s: "
          + ", ".join(f"{o} {sum(r['outcome'] == o for r in rows)}" for o in OUTCOMES)
          + f"; wrote {csv_path} and {md_path}")
    return 1 if bugs else 0


if __name__ == "__main__":
    sys.exit(main())
