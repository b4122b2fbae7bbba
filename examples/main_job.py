"""The main job: drive the default scene through the FMU with fmpy.

1. Bekker/Janosi soil, material 1311, slip -5.9 ... 54.8 % at side slip 0, 3,
   6 and 12 degrees, the paper's circumferential speed v_c = 0.0976 m/s.
2. DEM soil, the default (small) scene: slip 0, 21.6 and 54.8 % at side slip
   0 and 12 degrees, rim speed 0.3 m/s (so that 1.5 s of simulated time reach a
   steady state), outputs averaged over the last 0.8 s.

Prints both tables and writes a PNG of drawbar pull, gross traction and
sinkage against slip (lines: Bekker/Janosi, markers: DEM).
"""

import argparse
import math
import os
import sys

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu

V_C = 0.0976
SLIPS = [-0.059, 0.0, 0.05, 0.10, 0.155, 0.216, 0.30, 0.40, 0.548]
SIDE_SLIPS_DEG = [0.0, 3.0, 6.0, 12.0]


DEM_VC, DEM_T_END, DEM_WINDOW, DEM_H = 0.3, 1.5, 0.8, 0.02
DEM_NAMES = ["drawbar_pull", "gross_traction", "sinkage", "side_force", "Fz", "slip_ratio",
             "Mx", "Mz", "dem.wall_per_sim"]


def dem_point(unzipdir, md, material, beta_deg, i):
    """One DEM row of the main job: the means over the last DEM_WINDOW seconds."""
    r = float({v.name: v.start for v in md.modelVariables}["wheel.diameter"]) / 2.0
    beta = math.radians(beta_deg)
    res = simulate_fmu(
        unzipdir, model_description=md,
        start_values={"soil_model": 2, "material": material,
                      "slip_angle": beta, "v_travel": DEM_VC * (1 - i) / math.cos(beta),
                      "omega": DEM_VC / r, "dem.settle_time": 0.3, "dem.ramp_time": 0.2},
        stop_time=DEM_T_END, step_size=DEM_H, output_interval=DEM_H, output=DEM_NAMES)
    w = res[res["time"] > DEM_T_END - DEM_WINDOW + 1e-9]
    return {n: float(np.mean(w[n])) for n in DEM_NAMES}


def dem_row_text(beta_deg, m):
    """The printed row: the README's DEM table is these numbers."""
    return (f"{beta_deg:9.1f} {100 * m['slip_ratio']:8.1f} {m['drawbar_pull']:9.2f} "
            f"{m['gross_traction']:9.2f} {1000 * m['sinkage']:9.2f} {m['side_force']:9.2f} "
            f"{m['Fz']:8.2f} {m['Mx']:8.2f} {m['Mz']:8.2f} {m['dem.wall_per_sim']:9.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--fmu", required=True)
    ap.add_argument("--out", default="out/main_job.png")
    ap.add_argument("--material", default="1311")
    ap.add_argument("--no-dem", action="store_true", help="skip the DEM runs")
    args = ap.parse_args()

    md = read_model_description(args.fmu)
    unzipdir = extract(args.fmu)
    start = {v.name: v.start for v in md.modelVariables}
    r = float(start["wheel.diameter"]) / 2.0
    omega = V_C / r

    rows = []
    for beta_deg in SIDE_SLIPS_DEG:
        beta = math.radians(beta_deg)
        for i in SLIPS:
            v = V_C * (1.0 - i) / math.cos(beta)
            res = simulate_fmu(
                unzipdir,
                model_description=md,
                start_values={"material": args.material, "slip_angle": beta,
                              "v_travel": v, "omega": omega},
                stop_time=0.02,
                step_size=0.01,
                output=["drawbar_pull", "gross_traction", "sinkage", "side_force",
                        "Fz", "slip_ratio", "My"],
            )
            last = res[-1]
            rows.append((beta_deg, 100 * last["slip_ratio"], last["drawbar_pull"],
                         last["gross_traction"], 1000 * last["sinkage"],
                         last["side_force"], last["Fz"]))

    print(f"Wheel D = {2 * r:.4f} m, material {args.material}, soil model bekker_janosi, "
          f"v_c = {V_C} m/s")
    print(f"{'beta[deg]':>9} {'slip[%]':>8} {'DBP[N]':>9} {'GTE[N]':>9} "
          f"{'sink[mm]':>9} {'Fside[N]':>9} {'Fz[N]':>8}")
    for b, s, dbp, gte, z, fs, fz in rows:
        print(f"{b:9.1f} {s:8.1f} {dbp:9.2f} {gte:9.2f} {z:9.2f} {fs:9.2f} {fz:8.2f}")

    dem_rows = []
    if not args.no_dem:
        print()
        m = args.material
        particle = ("two equal 15 mm spheres 0.7 r apart" if m.endswith("-lit")
                    else "calibrated pair: 15 and 11.1 mm spheres 1.61 r apart" if m in ("1311", "1111")
                    else "the preset's particle")
        print(f"DEM soil, default scene (bed 1.2 x 0.48 x 0.12 m, material {m}, {particle}), "
              f"rim speed {DEM_VC} m/s, mean over the last {DEM_WINDOW} s of {DEM_T_END} s")
        print(f"{'beta[deg]':>9} {'slip[%]':>8} {'DBP[N]':>9} {'GTE[N]':>9} {'sink[mm]':>9} "
              f"{'Fside[N]':>9} {'Fz[N]':>8} {'Mx[Nm]':>8} {'Mz[Nm]':>8} {'wall/sim':>9}")
        for beta_deg in [0.0, 12.0]:
            for i in [0.0, 0.216, 0.548]:
                m = dem_point(unzipdir, md, args.material, beta_deg, i)
                dem_rows.append((beta_deg, 100 * m["slip_ratio"], m["drawbar_pull"],
                                 m["gross_traction"], 1000 * m["sinkage"], m["side_force"], m["Fz"]))
                print(dem_row_text(beta_deg, m))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = np.array(rows)
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
    for b in SIDE_SLIPS_DEG:
        d = data[data[:, 0] == b]
        ax[0].plot(d[:, 1], d[:, 2], "o-", label=f"beta = {b:g} deg")
        ax[1].plot(d[:, 1], d[:, 3], "o-", label=f"beta = {b:g} deg")
        ax[2].plot(d[:, 1], d[:, 4], "o-", label=f"beta = {b:g} deg")
    if dem_rows:
        dd = np.array(dem_rows)
        for b, c in [(0.0, "C0"), (12.0, "C3")]:
            d = dd[dd[:, 0] == b]
            for k, col in enumerate([2, 3, 4]):
                ax[k].plot(d[:, 1], d[:, col], "s", color=c, markersize=8, markerfacecolor="none",
                           label=f"DEM, beta = {b:g} deg")
    for a, t in zip(ax, ["Drawbar pull [N]", "Gross traction -My/r [N]", "Sinkage [mm]"]):
        a.set_xlabel("Slip [%]")
        a.set_ylabel(t)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle(f"WheelSoil FMU via fmpy: material {args.material}, Bekker/Janosi (lines), DEM default scene (squares), "
                 f"W = {float(start['wheel.load']):.0f} N")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
