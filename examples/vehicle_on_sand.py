#!/usr/bin/env python3
"""A four-wheel vehicle driving, accelerating and turning on sand, with one FMU as its terrain.

    .venv/bin/python examples/vehicle_on_sand.py                          # Bekker/Janosi, seconds
    .venv/bin/python examples/vehicle_on_sand.py --soil dem --time 3      # DEM, preview fidelity

The master is plain Python/NumPy; the terrain is ONE FMU instance with wheels = 4 and
kinematics = wheel_state (README, "Several wheels" and "A vehicle on sand"). Every communication
step the master hands each wheel's state (wheel[k].wheel_state.pos, .rot, .lin_vel, .ang_vel, world
frame, ISO 8855: x forward, y left, z up, z = 0 the undisturbed surface) to the FMU, steps it, and
takes back each wheel's load (wheel[k].wheel_load.force, .moment: the soil on the wheel, at the
wheel centre, world frame), held over the next step (explicit, Gauss-Seidel coupling).

The vehicle: a rigid body (340 kg) on four suspension struts (spring and damper each), each over a
wheel of 15 kg (the paper's wheel, r = 0.267 m, b = 0.170 m): 400 kg in all, about the paper's
980 N on each wheel. Its degrees of freedom: planar motion (x, y, yaw) of the whole vehicle, heave,
pitch and roll of the body (small angles), and the height of each wheel. The wheels stay upright
(no camber from the body's roll). Wheel k: 1 front left, 2 front right, 3 rear left, 4 rear right.

Driving: all four wheels are driven at one commanded spin (a speed-controlled drive with locked
differentials): constant at first, then raised, so that the vehicle accelerates against the soil's
traction. Steering: the front wheels turn by Ackermann angles of a steering command that is
positive to the left; the vehicle then turns left (yaw grows, the path bends towards +y).

Written to --out: vehicle_on_sand.csv (one row per step) and vehicle_on_sand.png (path, wheel
loads, slip ratios, sinkages).
"""

import argparse
import csv
import math
import os
import pathlib
import sys
import time

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from wheelsoil.fmu_log import callbacks as _callbacks

ROOT = pathlib.Path(__file__).resolve().parents[1]
G = 9.81
R = 0.5349 / 2               # wheel radius [m] (the FMU's wheel.diameter / 2)
M_BODY, M_WHEEL = 340.0, 15.0
M = M_BODY + 4 * M_WHEEL     # the whole vehicle [kg]
I_ROLL, I_PITCH, I_YAW = 40.0, 80.0, 100.0   # body inertias about its centre of mass [kg m^2]
WHEELBASE, TRACK = 1.4, 1.0  # [m]
H_CG = 0.25                  # centre of mass above the wheel centres [m]
K_S, C_S = 25e3, 1500.0      # suspension spring [N/m] and damper [N s/m] per corner
#: body-frame (x, y) of the wheel centres: 1 front left, 2 front right, 3 rear left, 4 rear right
CORNERS = np.array([[WHEELBASE / 2, TRACK / 2], [WHEELBASE / 2, -TRACK / 2],
                    [-WHEELBASE / 2, TRACK / 2], [-WHEELBASE / 2, -TRACK / 2]])
SUBSTEPS = 1                 # master integration steps per communication step
#: Communication step [s]. The Bekker/Janosi side force reaches its full value within a side slip
#: of a few Ky/r (bekker.ky = 1.24 mm: 0.005 rad); its slope at zero side slip (eq. 24) is about
#: C = W tan(phi) r / Ky = 1.4e5 N/rad a wheel, and this explicit master's lateral loop is stable
#: for h < 2 M u / (4 C), about 1 ms at 0.7 m/s. At 5 ms the side slip chatters (bounded by the
#: force's saturation).
STEP = 0.0005
V0 = 0.4                     # start speed [m/s]
SLIP0 = 0.15                 # the first commanded spin: V0 at this slip ratio
FIDELITY = {"preview": 2, "standard": 3, "paper": 4}


def spin_command(t, t_end):
    """The wheels' commanded spin [rad/s]: V0 at SLIP0 for the first fifth, then raised by half
    over the next fifth (the vehicle accelerates), then held."""
    w0 = V0 / (R * (1 - SLIP0))
    a, b = 0.2 * t_end, 0.4 * t_end
    return w0 * (1 + 0.5 * min(1.0, max(0.0, (t - a) / (b - a))))


def steer_command(t, t_end, steer_deg):
    """Steering command [rad], positive left: 0, then ramped to steer_deg from 45 % to 60 % of the run."""
    a, b = 0.45 * t_end, 0.6 * t_end
    return math.radians(steer_deg) * min(1.0, max(0.0, (t - a) / (b - a)))


def ackermann(delta):
    """Front-left and front-right wheel angles of the steering command delta (the centre of the
    turn on the rear axle's line)."""
    if abs(delta) < 1e-12:
        return 0.0, 0.0
    rt = WHEELBASE / math.tan(delta)   # turn radius of the rear axle's centre, signed (+ left)
    return math.atan(WHEELBASE / (rt - TRACK / 2)), math.atan(WHEELBASE / (rt + TRACK / 2))


class Vehicle:
    """The master's state: planar pose and velocity, body heave/pitch/roll, wheel heights."""

    def __init__(self, x0, y0, z_wheel):
        self.x, self.y, self.psi = x0, y0, 0.0
        self.u, self.v, self.r = V0, 0.0, 0.0           # body-frame velocity [m/s], yaw rate [rad/s]
        self.z, self.zd = z_wheel, 0.0                 # body height at the wheel centres' plane
        self.phi, self.phid, self.th, self.thd = 0.0, 0.0, 0.0, 0.0
        self.zw, self.zwd = np.full(4, z_wheel), np.zeros(4)
        self.pre = M_BODY * G / 4                      # strut preload: the body level at zw = z

    def corner_heights(self):
        return self.z - CORNERS[:, 0] * self.th + CORNERS[:, 1] * self.phi

    def corner_rates(self):
        return self.zd - CORNERS[:, 0] * self.thd + CORNERS[:, 1] * self.phid

    def strut_forces(self):
        """Each strut's force on the body, up [N]."""
        return self.pre + K_S * (self.zw - self.corner_heights()) + C_S * (self.zwd - self.corner_rates())

    def wheel_states(self, delta, omega):
        """(pos, quaternion, lin_vel, ang_vel) of each wheel, world frame."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        d = ackermann(delta) + (0.0, 0.0)
        out = []
        for k, (a, b) in enumerate(CORNERS):
            pos = [self.x + c * a - s * b, self.y + s * a + c * b, self.zw[k]]
            vb = (self.u - self.r * b, self.v + self.r * a)        # the wheel centre, body frame
            vel = [c * vb[0] - s * vb[1], s * vb[0] + c * vb[1], self.zwd[k]]
            h = self.psi + d[k]
            q = (math.cos(h / 2), 0.0, 0.0, math.sin(h / 2))
            w = [-math.sin(h) * omega, math.cos(h) * omega, self.r]
            out.append((pos, q, vel, w))
        return out

    def advance(self, dt, forces, moments):
        """Integrate dt (semi-implicit Euler) with the wheel loads held."""
        c, s = math.cos(self.psi), math.sin(self.psi)
        fb = np.array([[c * f[0] + s * f[1], -s * f[0] + c * f[1]] for f in forces])    # body frame
        mb = np.array([[c * m[0] + s * m[1], -s * m[0] + c * m[1], m[2]] for m in moments])
        fs = self.strut_forces()
        fx, fy = fb[:, 0].sum(), fb[:, 1].sum()
        ud = fx / M + self.r * self.v
        vd = fy / M - self.r * self.u
        rd = (np.sum(CORNERS[:, 0] * fb[:, 1] - CORNERS[:, 1] * fb[:, 0]) + mb[:, 2].sum()) / I_YAW
        zdd = (fs.sum() - M_BODY * G) / M_BODY
        # the wheel loads' horizontal parts act at the wheel centres, H_CG below the centre of mass
        phidd = (np.sum(CORNERS[:, 1] * fs) + H_CG * fy + mb[:, 0].sum()) / I_ROLL
        thdd = (np.sum(-CORNERS[:, 0] * fs) - H_CG * fx + mb[:, 1].sum()) / I_PITCH
        zwdd = (np.array([f[2] for f in forces]) - fs - M_WHEEL * G) / M_WHEEL
        self.u += ud * dt
        self.v += vd * dt
        self.r += rd * dt
        self.zd += zdd * dt
        self.phid += phidd * dt
        self.thd += thdd * dt
        self.zwd += zwdd * dt
        self.psi += self.r * dt
        c, s = math.cos(self.psi), math.sin(self.psi)
        self.x += (c * self.u - s * self.v) * dt
        self.y += (s * self.u + c * self.v) * dt
        self.z += self.zd * dt
        self.phi += self.phid * dt
        self.th += self.thd * dt
        self.zw += self.zwd * dt


def names(k):
    p = f"wheel[{k + 1}]."
    ins = ([p + f"wheel_state.pos.{c}" for c in "xyz"] + [p + f"wheel_state.rot.e{j}" for j in range(4)]
           + [p + f"wheel_state.lin_vel.{c}" for c in "xyz"] + [p + f"wheel_state.ang_vel.{c}" for c in "xyz"])
    outs = ([p + f"wheel_load.force.{c}" for c in "xyz"] + [p + f"wheel_load.moment.{c}" for c in "xyz"]
            + [p + n for n in ("slip_ratio", "slip_angle", "sinkage")])
    return ins, outs


def run(fmu, soil="bekker", fidelity="preview", t_end=6.0, h=STEP, steer_deg=15.0, log=print):
    """Drive the vehicle for t_end seconds at communication step h; returns the rows."""
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(fmu)
    records = []
    fmu2 = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                     instanceName="vehicle_terrain")
    fmu2.instantiate(callbacks=_callbacks(records), loggingOn=False)
    dem = soil == "dem"
    settle = 0.2 if dem else 0.0   # DEM: the wheels settle to their heights at rest first
    z0 = R - (0.02 if dem else 0.028)
    veh = Vehicle(1.0, 0.0, z0)
    ins = [names(k)[0] for k in range(4)]
    outs = [names(k)[1] for k in range(4)]
    in_vr = [vr[n] for k in range(4) for n in ins[k]]
    out_vr = [vr[n] for k in range(4) for n in outs[k]]

    def inputs(t):
        moving = t >= settle - 1e-12
        omega = spin_command(t - settle, t_end - settle) if moving else 0.0
        vals = []
        for pos, q, vel, w in veh.wheel_states(steer_command(t - settle, t_end - settle, steer_deg), omega):
            if not moving:
                vel, w = [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            vals += list(pos) + list(q) + list(vel) + list(w)
        return vals

    fmu2.setupExperiment(startTime=0.0)
    fmu2.enterInitializationMode()
    params = {"soil_model": 2 if dem else 1, "vertical_mode": 2, "kinematics": 2}
    if dem:
        # The moving patch (dem.patch = 2): soil laid around the wheels as they go, no bin.
        params.update({"dem.fidelity": FIDELITY[fidelity], "dem.patch": 2, "dem.settle_time": settle,
                       "dem.ramp_time": 0.0})
    for n, x in params.items():
        fmu2.setInteger([vr[n]], [int(x)]) if isinstance(x, int) else fmu2.setReal([vr[n]], [float(x)])
    fmu2.setInteger([vr["wheels"]], [4])
    fmu2.setReal(in_vr, inputs(0.0))
    wall = time.time()
    try:
        fmu2.exitInitializationMode()
    except Exception:
        raise SystemExit("vehicle_on_sand: the FMU refused to start:\n" + "\n".join(m for s, m in records if s >= 3))
    rows, t = [], 0.0
    n = int(round(t_end / h))
    for step in range(n):
        fmu2.setReal(in_vr, inputs(t))
        try:
            fmu2.doStep(t, h)
        except Exception:
            raise SystemExit(f"vehicle_on_sand: fmi2DoStep failed at t = {t:.3f} s:\n"
                             + "\n".join(m for s, m in records if s >= 3))
        o = np.array(fmu2.getReal(out_vr)).reshape(4, 9)
        forces, moments = o[:, 0:3], o[:, 3:6]
        if t + h > settle + 1e-12:
            for _ in range(SUBSTEPS):
                veh.advance(h / SUBSTEPS, forces, moments)
        t += h
        rows.append({"t": t, "x": veh.x, "y": veh.y, "yaw": veh.psi, "u": veh.u, "v": veh.v,
                     "steer": steer_command(t - settle, t_end - settle, steer_deg),
                     "omega": spin_command(t - settle, t_end - settle),
                     **{f"{q}{k + 1}": o[k, j] for k in range(4)
                        for j, q in ((0, "fx"), (1, "fy"), (2, "fz"), (6, "slip"), (7, "beta"), (8, "sinkage"))}})
        if step % max(1, n // 10) == 0:
            log(f"  t = {t:6.3f} s  x = {veh.x:6.3f} m  y = {veh.y:6.3f} m  yaw = {math.degrees(veh.psi):6.2f} deg  "
                f"u = {veh.u:5.3f} m/s  sum Fz = {o[:, 2].sum():7.1f} N  ({time.time() - wall:.1f} s wall)")
    fmu2.terminate()
    fmu2.freeInstance()
    warnings = [m for s, m in records if s == 1]
    if warnings:
        log(f"  {len(warnings)} FMU warning(s), the first: {warnings[0]}")
    return rows


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = np.array([r["t"] for r in rows])
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    ax[0, 0].plot([r["x"] for r in rows], [r["y"] for r in rows])
    ax[0, 0].set(xlabel="x [m]", ylabel="y [m]", title="path of the centre of mass (world frame)")
    ax[0, 0].axis("equal")
    label = ["front left", "front right", "rear left", "rear right"]
    for k in range(4):
        ax[0, 1].plot(t, [r[f"fz{k + 1}"] for r in rows], label=label[k])
        ax[1, 0].plot(t, [r[f"slip{k + 1}"] for r in rows], label=label[k])
        ax[1, 1].plot(t, [1e3 * r[f"sinkage{k + 1}"] for r in rows], label=label[k])
    ax[0, 1].plot(t, [sum(r[f"fz{k + 1}"] for k in range(4)) / 4 for r in rows], "k--", label="mean")
    ax[0, 1].axhline(M * G / 4, color="grey", lw=0.8)
    ax[0, 1].set(xlabel="t [s]", ylabel="wheel_load.force.z [N]", title="wheel loads (grey: m g / 4)")
    ax[1, 0].set(xlabel="t [s]", ylabel="slip ratio", title="slip ratios")
    ax[1, 1].set(xlabel="t [s]", ylabel="sinkage [mm]", title="sinkages")
    for a in (ax[0, 1], ax[1, 0], ax[1, 1]):
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fmu", default=os.environ.get("WHEELSOIL_FMU", str(ROOT / "target/fmu/WheelSoil.fmu")))
    ap.add_argument("--soil", choices=["bekker", "dem"], default="bekker")
    ap.add_argument("--fidelity", choices=list(FIDELITY), default="preview", help="DEM fidelity preset")
    ap.add_argument("--time", type=float, default=None, help="simulated seconds (default 6 on bekker, 2 on dem)")
    ap.add_argument("--step", type=float, default=STEP, help="communication step [s]")
    ap.add_argument("--steer", type=float, default=15.0, help="steering command [deg], positive left")
    ap.add_argument("--out", default=str(ROOT / "out"))
    a = ap.parse_args(argv)
    t_end = a.time if a.time is not None else (2.0 if a.soil == "dem" else 6.0)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"vehicle_on_sand: {a.soil}" + (f" ({a.fidelity})" if a.soil == "dem" else "")
          + f", {t_end} s at h = {a.step} s, steering {a.steer} deg")
    wall = time.time()
    rows = run(a.fmu, a.soil, a.fidelity, t_end, a.step, a.steer)
    with open(out / "vehicle_on_sand.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    plot(rows, out / "vehicle_on_sand.png")
    last = rows[-1]
    print(f"done in {time.time() - wall:.1f} s wall: at t = {last['t']:.2f} s the vehicle is at "
          f"({last['x']:.3f}, {last['y']:.3f}) m, yaw {math.degrees(last['yaw']):.1f} deg, speed {last['u']:.3f} m/s; "
          f"wrote {out / 'vehicle_on_sand.csv'} and {out / 'vehicle_on_sand.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
