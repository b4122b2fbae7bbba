#!/usr/bin/env python3
"""A quarter-car on DEM sand through the FMU: how long a communication step the coupling takes.

    .venv/bin/python examples/quarter_car.py                   # custom and preview, 1-2 minutes
    .venv/bin/python examples/quarter_car.py --fidelities 3    # standard, about 10x costlier

The master is plain Python/NumPy: a body (sprung mass m_s) on a suspension spring k and damper c
over the wheel (unsprung mass m_u); (m_s + m_u) g = wheel.load, so the soil carries the same load
as in the FMU's load mode. The FMU runs the DEM soil in vertical_mode = position: it takes the
wheel centre height z (above the undisturbed surface) and returns the soil force Fz (up). The
coupling is explicit, Gauss-Seidel by default: each communication step from t_k by h the FMU gets
z(t_k) and steps, then the master integrates [t_k, t_k + h] with that step's Fz held (zero-order
hold). Jacobi (--scheme jacobi) integrates with the Fz of the step before instead.

The run: the master holds the wheel at z0 for dem.settle_time (the FMU lowers it there), then
releases it: the soil, relaxed under the held wheel, carries less than the load, and the wheel
sinks to its equilibrium while v_travel and omega ramp up and the wheel rolls at 21.6 % slip.
Stable: the FMU never failed, Fz and z stayed finite, and over the last rolling window the fast
part of the wheel height (z less its centred 0.1 s moving mean, so that the slow sinkage under
slip does not count) swings by less than STABLE_PP and the mean Fz is within 30 % of the load.
This verdict is the master's own; the FMU's warnings are reported beside it, not used.

For each fidelity and each step of the ladder the script runs without and with the FMU's force
filter (output.filter_window = two communication steps), prints a table with the largest stable
step, writes the table as JSON and plots z(t) and Fz(t) of a stable and an unstable step to
out/quarter_car.png.
"""

import argparse
import json
import math
import os
import re
import pathlib
import shutil
import sys
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from wheelsoil.fmu_log import callbacks as _callbacks

ROOT = pathlib.Path(__file__).resolve().parents[1]
G = 9.81
LOAD = 980.33            # wheel.load [N]
R = 0.5349 / 2           # wheel radius [m]
M_U = 15.0               # unsprung (wheel) mass [kg]
F_SUSP = 1.5             # body bounce frequency on the suspension [Hz]
ZETA = 0.3               # suspension damping ratio
V_C, SLIP = 0.3, 0.216   # rim speed [m/s], slip ratio
Z0 = R - 0.040           # where the master holds the wheel during settle: 40 mm deep [m]
STABLE_PP = 0.005        # largest peak-to-peak of z's fast part over the last window of a stable run [m]
FAST = 0.1               # z's fast part: z less its centred moving mean over this [s]
DIVERGED = 0.10          # |z - Z0| beyond this ends a run as diverged [m]
LADDER = (0.001, 0.002, 0.003, 0.005, 0.007, 0.01, 0.02, 0.05)  # communication steps [s]

def fidelity_params(fidelity):
    """FMU parameters of a fidelity level: 1 custom (the default scene), 2 preview, 3 standard."""
    return {"dem.fidelity": int(fidelity)}


def run(fmu, h, params=None, settle=0.3, ramp=0.2, roll=0.3, window=0.15, filter_window=0.0,
        scheme="gauss_seidel", predict=False, m_u=M_U, unzipdir=None):
    """One quarter-car run at communication step h. Returns a dict with the traces (t, z, Fz, body
    height), the FMU's warnings and error, wall time and the verdict. `predict`: hand the FMU the
    wheel height predicted for the end of the step (z + v h) instead of the present one. `m_u`:
    the unsprung mass (the body keeps the rest of the load)."""
    m_s = LOAD / G - m_u
    k_s = m_s * (2 * math.pi * F_SUSP) ** 2
    c_s = 2 * ZETA * math.sqrt(k_s * m_s)
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    own = unzipdir is None
    d = extract(fmu) if own else unzipdir
    records = []
    slave = FMU2Slave(guid=md.guid, unzipDirectory=d,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="quarter_car")
    slave.instantiate(callbacks=_callbacks(records), loggingOn=True)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    p = {"soil_model": 2, "drive_mode": 1, "vertical_mode": 2, "dem.settle_time": settle,
         "dem.ramp_time": ramp, "output.filter_window": filter_window}
    p.update(params or {})
    types = {v.name: v.type for v in md.modelVariables}
    for name, val in p.items():
        if types[name] == "Real":
            slave.setReal([vr[name]], [float(val)])
        else:
            slave.setInteger([vr[name]], [int(val)])
    slave.setReal([vr["omega"], vr["v_travel"], vr["z"]], [V_C / R, V_C * (1 - SLIP), Z0])
    slave.exitInitializationMode()

    # Master state: wheel height and speed, body height and speed; the spring carries the body's
    # weight at the start (its unstretched length is where that holds).
    zu, vu = Z0, 0.0
    zs, vs = Z0 + 0.3, 0.0
    l0 = (zs - zu) + m_s * G / k_s
    t_end = settle + ramp + roll
    n = int(round(t_end / h))
    sub = max(1, int(math.ceil(h / 2e-4)))  # the master's own step, well inside its dynamics
    dt = h / sub
    ts, zus, fzs, zss, status = [], [], [], [], []
    fz_prev = 0.0
    error = None
    verdict = None
    wall = time.perf_counter()
    t = 0.0
    for k in range(n):
        t = k * h
        coupled = t >= settle - 1e-12
        slave.setReal([vr["z"]], [zu + vu * h if predict and coupled else zu])
        try:
            st = slave.fmi2DoStep(slave.component, t, h, 0)
        except FMICallException as e:
            error = [m for s, m in records if s >= 3] or [str(e)]
            error = error[-1]
            verdict = "fmu_error"
            break
        status.append(st)
        fz = slave.getReal([vr["Fz"]])[0]
        if not math.isfinite(fz):
            verdict = "non_finite"
            break
        f_hold = fz if scheme == "gauss_seidel" else fz_prev
        fz_prev = fz
        if coupled:
            for _ in range(sub):
                fs = -k_s * (zs - zu - l0) - c_s * (vs - vu)  # suspension force on the body (up)
                vu += dt * (f_hold - fs - m_u * G) / m_u
                vs += dt * (fs - m_s * G) / m_s
                zu += dt * vu
                zs += dt * vs
        ts.append(t + h)
        zus.append(zu)
        fzs.append(fz)
        zss.append(zs)
        if not (math.isfinite(zu) and abs(zu - Z0) < DIVERGED):
            verdict = "diverged"
            break
    wall = time.perf_counter() - wall
    slave.terminate() if verdict != "fmu_error" else None
    slave.freeInstance()
    if own:
        shutil.rmtree(d, ignore_errors=True)
    t, z, f = np.array(ts), np.array(zus), np.array(fzs)
    last = t > t_end - window
    pp = fast_pp(t, z, t_end - window) if verdict is None else float("nan")
    fmean = float(np.mean(f[last])) if last.sum() >= 1 and verdict is None else float("nan")
    if verdict is None:
        verdict = "stable" if pp < STABLE_PP and abs(fmean - LOAD) < 0.3 * LOAD else "oscillating"
    warnings = [m for s, m in records if s == 1 and "coupling" in m]
    return {"h": h, "filter_window": filter_window, "scheme": scheme, "predict": predict, "m_u": m_u,
            "verdict": verdict,
            "stable": verdict == "stable", "z_pp_mm": 1e3 * pp, "fz_mean": fmean,
            "fz_sem": block_sem(f[last]) if verdict == "stable" else float("nan"),
            "z_end": float(z[-1]) if len(z) else float("nan"),
            "warnings": warnings, "warned_status": any(s == 1 for s in status),
            "first_warning_t": _first_warning_time(warnings), "error": error, "wall_s": wall,
            "t": t, "z": z, "fz": f, "zs": np.array(zss)}


def block_sem(x, blocks=5):
    """Standard error of the mean of x from the means of `blocks` consecutive blocks (single steps'
    forces are correlated, so their own spread would understate it)."""
    if len(x) < blocks:
        return float("nan")
    m = [b.mean() for b in np.array_split(np.asarray(x), blocks)]
    return float(np.std(m, ddof=1) / math.sqrt(blocks))


def fast_pp(t, z, t_from):
    """Peak-to-peak from t_from on of z less its centred moving mean over FAST (where the mean's
    window lies inside the run): an oscillation of the wheel, without the slow sinkage."""
    if len(t) < 2:
        return float("nan")
    n = max(1, int(round(FAST / (t[1] - t[0])))) | 1
    mean = np.convolve(z, np.ones(n) / n, mode="same")
    i = np.arange(len(z))
    ok = (i >= n // 2) & (i < len(z) - n // 2) & (t > t_from - FAST / 2)
    return float(np.ptp((z - mean)[ok])) if ok.sum() >= 2 else float("nan")


def _first_warning_time(warnings):
    for w in warnings:
        m = re.search(r"up to t = ([0-9.eE+-]+) s", w)
        if m:
            return float(m.group(1))
    return None


def ladder(fmu, fidelity, steps, filters, unzipdir, log=print, **kw):
    """Run the ladder of steps for each filter setting; stop climbing at the second unstable step
    (a longer step is not more stable). Returns the runs."""
    runs = []
    for filt in filters:
        bad = 0
        for h in steps:
            fw = 2 * h if filt else 0.0
            r = run(fmu, h, fidelity_params(fidelity), filter_window=fw, unzipdir=unzipdir, **kw)
            r["fidelity"] = fidelity
            r["filter"] = filt
            runs.append(r)
            log(f"  fidelity {fidelity} h {h * 1e3:5.1f} ms filter {'2h' if filt else 'off':3s}: {r['verdict']:11s}"
                f" z p-p {r['z_pp_mm']:6.2f} mm  Fz {r['fz_mean']:7.1f} N  warned {bool(r['warnings'])!s:5s}"
                f" (first at {r['first_warning_t']})  wall {r['wall_s']:.0f} s"
                + (f"  error: {r['error'][:160]}" if r["error"] else ""))
            if not r["stable"]:
                bad += 1
                if bad >= 2:
                    break
    return runs


def largest_stable(runs, fidelity, filt):
    """The largest step below which every tried step was stable."""
    best = None
    for r in sorted((r for r in runs if r["fidelity"] == fidelity and r["filter"] == filt), key=lambda r: r["h"]):
        if not r["stable"]:
            break
        best = r["h"]
    return best


def plot(runs, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    stable = [r for r in runs if r["stable"]]
    unstable = [r for r in runs if not r["stable"] and len(r["t"]) > 0]
    pick = []
    if stable:
        pick.append(max(stable, key=lambda r: (r["fidelity"] == 1, not r["filter"], r["h"])))
    if unstable:
        pick.append(min(unstable, key=lambda r: (r["fidelity"] != 1, r["filter"], r["h"])))
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for r in pick:
        lab = (f"h = {r['h'] * 1e3:g} ms, fidelity {r['fidelity']}, filter {'2h' if r['filter'] else 'off'}: "
               f"{r['verdict']}")
        ax[0].plot(r["t"], 1e3 * (R - r["z"]), ".-", ms=3, label=lab)
        ax[1].plot(r["t"], r["fz"], ".-", ms=3, label=lab)
        if r["first_warning_t"] is not None:
            for a in ax:
                a.axvline(r["first_warning_t"], color="r", ls=":", lw=1)
    ax[0].set_ylabel("wheel depth r - z [mm]")
    ax[1].set_ylabel("Fz [N]")
    ax[1].axhline(LOAD, color="k", lw=0.5)
    ax[1].set_xlabel("t [s]")
    ax[0].legend(fontsize=7)
    ax[0].set_title("quarter-car on DEM sand, explicit coupling (red: the FMU's warning)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=os.environ.get("WHEELSOIL_FMU", str(ROOT / "target/fmu/WheelSoil.fmu")))
    ap.add_argument("--fidelities", default="1,2", help="1 custom, 2 preview, 3 standard (about 10x costlier)")
    ap.add_argument("--steps", default=",".join(f"{h * 1e3:g}" for h in LADDER), help="steps in ms")
    ap.add_argument("--filters", default="off,on")
    ap.add_argument("--scheme", default="gauss_seidel", choices=["gauss_seidel", "jacobi"])
    ap.add_argument("--predict", action="store_true", help="hand the FMU z + v h, the height predicted for the step's end")
    ap.add_argument("--m-u", type=float, default=M_U, help="unsprung mass [kg]")
    ap.add_argument("--roll", type=float, default=0.3, help="seconds of rolling after the ramp")
    ap.add_argument("--out", default=str(ROOT / "out"))
    a = ap.parse_args(argv)
    steps = [float(s) / 1e3 for s in a.steps.split(",")]
    filters = [f == "on" for f in a.filters.split(",")]
    fids = [int(x) for x in a.fidelities.split(",")]
    m_s = LOAD / G - a.m_u
    k_s = m_s * (2 * math.pi * F_SUSP) ** 2
    print(f"quarter car: m_s {m_s:.1f} kg, m_u {a.m_u:.1f} kg, k {k_s:.0f} N/m, c {2 * ZETA * math.sqrt(k_s * m_s):.0f} N s/m,"
          f" load {LOAD} N; {a.scheme}{', predicted z' if a.predict else ''}; settle 0.3 s, ramp 0.2 s, roll {a.roll} s at rim speed {V_C} m/s, slip {SLIP}")
    d = extract(a.fmu)
    runs = []
    try:
        for fid in fids:
            runs += ladder(a.fmu, fid, steps, filters, d, scheme=a.scheme, roll=a.roll, predict=a.predict,
                           m_u=a.m_u)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print()
    print("| fidelity | filter | " + " | ".join(f"{h * 1e3:g} ms" for h in steps) + " | largest stable step |")
    print("| --- | --- | " + " | ".join("---" for _ in steps) + " | --- |")
    for fid in fids:
        for filt in filters:
            cells = []
            for h in steps:
                r = next((r for r in runs if r["fidelity"] == fid and r["filter"] == filt and r["h"] == h), None)
                if r is None:
                    cells.append("–")
                else:
                    w = " (warned)" if r["warnings"] else ""
                    cells.append((f"stable, p-p {r['z_pp_mm']:.1f} mm" if r["stable"] else r["verdict"]) + w)
            best = largest_stable(runs, fid, filt)
            print(f"| {fid} | {'2h' if filt else 'off'} | " + " | ".join(cells)
                  + f" | {'none' if best is None else f'{best * 1e3:g} ms'} |")
    keep = ["fidelity", "filter", "h", "filter_window", "scheme", "predict", "m_u", "verdict", "z_pp_mm", "fz_mean", "fz_sem",
            "warnings", "first_warning_t", "error", "wall_s"]
    (out / "quarter_car.json").write_text(json.dumps([{k: r[k] for k in keep} for r in runs], indent=1))
    np.savez(out / "quarter_car_traces.npz", **{f"f{r['fidelity']}_{'on' if r['filter'] else 'off'}_{r['h']}_{k}": r[k]
                                               for r in runs for k in ("t", "z", "fz")})
    plot(runs, out / "quarter_car.png")
    print(f"\nwrote {out / 'quarter_car.png'} and {out / 'quarter_car.json'}")


if __name__ == "__main__":
    sys.exit(main())
