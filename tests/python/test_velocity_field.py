"""The DEM velocity-field CSV (``dem.velocity_csv``, figures 7 and 9) through the FMU
(fmpy): a short run on a tiny bed writes the header and rows, the velocities are finite,
the soil at the rim of a driven wheel moves (backward under the bottom of a wheel at 20 %
slip) while the soil it has left behind is at rest and the floor layer moves less, a state rollback writes the same records again, and bad settings are refused
before any factory work."""

import math
import pathlib

import numpy as np

from conftest import Slave
from test_first_use import refused_at_init
from wheelsoil import velocity as V

R = 0.5349 / 2
VC = 0.3
OMEGA = VC / R
H = 0.02
HEADER = ["time_s", "x_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "samples", "instants",
          "wheel_vx_mps", "wheel_vz_mps", "wheel_omega_radps"]
DEPTH = 0.15  # deep enough (5 particle lengths) that the floor layer lies 3 particles below the rim


def tiny(unzipdir, md, cache, csv, name="v", **extra):
    p = {"soil_model": 2, "dem.bed_cache": cache, "dem.bed_length": 0.8, "dem.bed_depth": DEPTH,
         "dem.settle_time": 0.3, "dem.ramp_time": 0.2, "dem.velocity_csv": str(csv),
         "dem.velocity_interval": 0.25}
    p.update(extra)
    s = Slave(unzipdir, md, name=name)
    s.init(params=p)
    s.set(v_travel=VC * 0.8, omega=OMEGA)
    return s


def rows_of(path):
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


def test_velocity_csv_holds_a_moving_rim_and_soil_at_rest_below(unzipdir, md, tmp_path):
    csv = tmp_path / "v.csv"
    s = tiny(unzipdir, md, str(tmp_path / "beds"), csv)
    for _ in range(int(round(1.0 / H))):
        s.step(H)
    s.free()
    head, d = rows_of(csv)
    assert head == HEADER
    assert np.isfinite(d).all()
    times = np.unique(d[:, 0])
    # a record at the end of the first step at or past each 0.25 s
    assert np.allclose(times, [0.26, 0.5, 0.76, 1.0]), times
    # one sample per communication step of 0.02 s
    inst = [d[d[:, 0] == t, 7][0] for t in times]
    assert inst == [13, 12, 13, 12], inst
    assert (d[:, 6] >= 1).all()
    # the bins lie on the grid: x within 1.5 r (plus a bin), z below the centre
    assert (np.abs(d[:, 1]) < 1.5 * R + 0.03).all() and (d[:, 2] < 0).all()
    last = d[d[:, 0] == 1.0]
    # the wheel's own columns: v_travel and omega of the inputs after the ramp
    assert math.isclose(last[0, 8], 0.8 * VC, rel_tol=1e-6) and math.isclose(last[0, 10], OMEGA, rel_tol=1e-6)
    fd = V.average_field(str(csv), 0.8)
    assert fd["records"] == 1 and abs(fd["bin"] - 0.03) < 1e-9
    th, slip, nv, n = V.rim_profile(fd, R)
    assert th.size >= 3, "no bins next to the rim"
    rho = np.hypot(fd["x"], fd["z"])
    speed = np.hypot(fd["vx"], fd["vz"])
    ring = (rho <= R + fd["bin"]) & (np.abs(fd["x"]) < 0.6 * R)
    ring_speed = np.average(speed[ring], weights=fd["samples"][ring])
    # the rim's surface moves at VC along the rim and, at 20 % slip, 0.06 m/s backward
    # at the bottom: the soil at the rim follows a good part of it, the soil under the
    # bottom moves backward with it
    assert ring_speed > 0.01, ring_speed
    under = (np.abs(fd["x"]) < fd["bin"]) & (rho <= R + fd["bin"])
    assert under.any()
    under_vx = np.average(fd["vx"][under], weights=fd["samples"][under])
    assert under_vx < -0.01, under_vx
    # the soil the wheel has left behind is at rest, and the motion decays with depth:
    # the lowest bin row (the bed's bottom layer on the floor) moves less than the rim's
    behind = fd["x"] < -1.2 * R
    behind_speed = np.average(speed[behind], weights=fd["samples"][behind])
    assert behind_speed < 0.1 * ring_speed, (behind_speed, ring_speed)
    floor = fd["z"] <= fd["z"].min() + 1e-9
    floor_speed = np.average(speed[floor], weights=fd["samples"][floor])
    assert floor_speed < 0.5 * ring_speed, (floor_speed, ring_speed)


def test_velocity_records_repeat_bitwise_after_a_state_rollback(unzipdir, md, tmp_path):
    csv = tmp_path / "v.csv"
    s = tiny(unzipdir, md, str(tmp_path / "beds"), csv, name="rb")
    for _ in range(30):  # to 0.6 s, between records: the state holds part-filled sums
        s.step(H)
    st = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(st)
    t = s.time
    n0 = len(csv.read_text().splitlines())
    for _ in range(10):  # to 0.8 s: the record at 0.76 s
        s.step(H)
    first = csv.read_text().splitlines()[n0:]
    assert first and all(ln.startswith("0.760000,") for ln in first)
    st2 = s.fmu.deSerializeFMUstate(blob)
    s.fmu.setFMUstate(st2)
    s.time = t
    for _ in range(10):
        s.step(H)
    again = csv.read_text().splitlines()[n0 + len(first):]
    assert again == first
    s.fmu.freeFMUstate(st)
    s.fmu.freeFMUstate(st2)
    s.free()


def test_unwritable_velocity_csv_and_a_too_fine_bin_are_refused_before_the_run(unzipdir, md, tmp_path):
    refused_at_init(unzipdir, md, {"soil_model": 2, "dem.velocity_csv": "/proc/nope/v.csv"},
                    contains=['dem.velocity_csv = "/proc/nope/v.csv"', "Remedy"])
    text, took = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.velocity_csv": str(tmp_path / "v.csv"),
                                                "dem.velocity_bin": 1e-5},
                                 contains=["dem.velocity_bin = 0.00001", "Remedy"])
    assert "making the bed" not in text
    assert math.isfinite(took)


def write_field(path, rows, wheel=(0.0, 0.0, 0.0), instants=1):
    """A velocity CSV by hand: rows of (time, x, z, vx, vz, samples)."""
    with open(path, "w") as f:
        f.write(",".join(HEADER) + "\n")
        for t, x, z, vx, vz, n in rows:
            f.write(f"{t},{x},{z},{vx},0.0,{vz},{n},{instants},{wheel[0]},{wheel[1]},{wheel[2]}\n")


def test_average_field_weights_records_by_samples(tmp_path):
    p = tmp_path / "f.csv"
    write_field(p, [(0.5, 0.0, -0.3, 9.0, 9.0, 5),  # before the window: left out
                    (1.0, 0.0, -0.3, 1.0, -1.0, 1), (1.0, 0.03, -0.3, 2.0, 0.0, 4),
                    (1.5, 0.0, -0.3, 4.0, 2.0, 3)])
    fd = V.average_field(str(p), 0.6)
    assert fd["records"] == 2 and abs(fd["bin"] - 0.03) < 1e-12
    k = int(np.argmin(np.abs(fd["x"])))
    assert fd["samples"][k] == 4
    assert abs(fd["vx"][k] - (1.0 + 3 * 4.0) / 4) < 1e-12 and abs(fd["vz"][k] - (-1.0 + 6.0) / 4) < 1e-12
    assert V.average_field(str(p), 2.0) is None


def test_rim_profile_is_zero_for_soil_moving_with_the_rim_and_omega_rho_for_soil_at_rest(tmp_path):
    om, vw = 0.5, 0.1
    pts = [(R * math.sin(a), -R * math.cos(a)) for a in np.radians(np.arange(-60, 61, 6))]
    pts += [(0.0, -2.0 * R)]  # far below: not next to the rim
    p = tmp_path / "rim.csv"
    # the rim's surface velocity at d = (x, z): v_w + omega y x d = (vw + om z, -om x)
    write_field(p, [(1.0, x, z, vw + om * z, -om * x, 2) for x, z in pts], wheel=(vw, 0.0, om))
    th, slip, nv, n = V.rim_profile(V.average_field(str(p), 0.0), R)
    assert th.size == len(pts) - 1
    assert np.allclose(slip, 0.0, atol=1e-12) and np.allclose(nv, 0.0, atol=1e-12)
    assert np.allclose(th, np.arange(-60, 61, 6))
    write_field(p, [(1.0, x, z, 0.0, 0.0, 2) for x, z in pts], wheel=(0.0, 0.0, om))
    th, slip, nv, n = V.rim_profile(V.average_field(str(p), 0.0), R)
    assert np.allclose(slip, om * R) and np.allclose(nv, 0.0, atol=1e-12)


def test_report_draws_figures_7_and_9_from_the_committed_velocity_table(tmp_path):
    import matplotlib.image as mpimg

    from wheelsoil import report

    table = pathlib.Path(__file__).resolve().parent / "data" / "report_velocity.csv"
    assert report.main(["--table", str(table), "--out", str(tmp_path), "--no-fit"]) == 0
    text = (tmp_path / "report.md").read_text()
    for n in ("fig7_velocities.png", "fig9_velocities.png"):
        img = mpimg.imread(tmp_path / n)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 500, n
        assert img[..., :3].std() > 0.05, f"{n} is blank"
        assert f"]({n})" in text
    lines = [ln for ln in text.splitlines() if ln.startswith("| 1111 0° slip")]
    cases = {ln.split("|")[1].strip() for ln in lines}
    assert {"1111 0° slip -40.0 %", "1111 0° slip 21.6 %"} <= cases, cases
    # the table's rim speed: rim_speed 0.3 m/s of the config
    vel = [ln for ln in lines if ln.rstrip().endswith("| 300.0 |")]
    assert len(vel) == 2, lines
