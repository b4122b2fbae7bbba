"""The DEM soil through the FMU (fmpy, small default bed).

Each test drives the default scene (bed 1.2 x 0.48 x 0.12 m of 15 mm two-sphere
clumps, the paper's wheel and load) at a circumferential speed of 0.3 m/s so
that a steady state is reached within about a second of simulated time. The
bed is made once per session into a temporary cache.
"""

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from conftest import Slave

ROOT = Path(__file__).resolve().parents[2]

R = 0.5349 / 2
W = 980.33
VC = 0.3
OMEGA = VC / R
H = 0.02
SETTLE, RAMP = 0.3, 0.2
FORCES = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "sinkage",
          "slip_ratio", "omega_wheel", "v_wheel", "gross_traction", "gross_traction_eq16",
          "entry_angle", "exit_angle", "dem.kinetic_energy", "dem.max_overlap_ratio"]
INTS = ["dem.contacts", "dem.active_particles"]


@pytest.fixture(scope="session")
def bed_cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("beds"))


def v_for(i, beta=0.0):
    return VC * (1.0 - i) / math.cos(beta)


class Run:
    """One DEM instance driven step by step."""

    def __init__(self, unzipdir, md, bed_cache, name="dem", **params):
        p = {"soil_model": 2, "dem.bed_cache": bed_cache, "dem.settle_time": SETTLE,
             "dem.ramp_time": RAMP}
        p.update({k.replace("__", "."): v for k, v in params.items()})
        self.s = Slave(unzipdir, md, name=name)
        self.s.init(params=p)
        self.rows = []

    def step(self, n, h=H, no_prior=False, **inputs):
        if inputs:
            self.s.set(**inputs)
        for _ in range(n):
            self.s.step(h, no_prior=no_prior)
            row = dict(zip(FORCES, self.s.get(*FORCES)))
            row.update(zip(INTS, self.s.fmu.getInteger([self.s.vr[k] for k in INTS])))
            row["time"] = self.s.time
            self.rows.append(row)
        return self

    def col(self, name, t_from=0.0):
        return np.array([r[name] for r in self.rows if r["time"] > t_from + 1e-9])

    def free(self):
        self.s.free()


def steady(unzipdir, md, bed_cache, t_end=1.3, window=0.6, inputs=None, **params):
    run = Run(unzipdir, md, bed_cache, **params)
    run.step(int(round(t_end / H)), **(inputs or {}))
    run.free()
    t0 = t_end - window
    return {k: run.col(k, t0).mean() for k in FORCES}, run


def test_load_mode_carries_the_load(unzipdir, md, bed_cache):
    m, run = steady(unzipdir, md, bed_cache, inputs={"v_travel": v_for(0.2), "omega": OMEGA})
    assert abs(m["Fz"] - W) < 0.03 * W, m["Fz"]
    assert 0.0 < m["sinkage"] < R
    for r in run.rows:
        assert all(np.isfinite(r[k]) for k in FORCES)
    # The soil drives a slipping wheel: positive gross traction both ways.
    assert m["gross_traction"] > 0 and m["gross_traction_eq16"] > 0
    assert abs(m["gross_traction"] - m["gross_traction_eq16"]) < 0.25 * m["gross_traction"]


def test_lifted_wheel_in_position_mode_feels_nothing(unzipdir, md, bed_cache):
    run = Run(unzipdir, md, bed_cache, vertical_mode=2)
    run.step(25, v_travel=v_for(0.2), omega=OMEGA, z=R + 0.05)
    run.free()
    for k in ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force"]:
        assert np.all(run.col(k) == 0.0), k
    assert np.all(run.col("dem.contacts") == 0)


def test_drawbar_pull_rises_with_slip(unzipdir, md, bed_cache):
    a, _ = steady(unzipdir, md, bed_cache, inputs={"v_travel": v_for(0.0), "omega": OMEGA})
    b, _ = steady(unzipdir, md, bed_cache, inputs={"v_travel": v_for(0.5), "omega": OMEGA})
    assert b["drawbar_pull"] > a["drawbar_pull"] + 0.05 * W, (a["drawbar_pull"], b["drawbar_pull"])
    assert b["gross_traction"] > a["gross_traction"]
    assert abs(a["slip_ratio"]) < 1e-9 and abs(b["slip_ratio"] - 0.5) < 1e-9


def test_towed_wheel_has_no_driving_moment_and_is_pulled(unzipdir, md, bed_cache):
    m, run = steady(unzipdir, md, bed_cache, drive_mode=2, inputs={"v_travel": VC, "omega": 0.0})
    assert abs(m["My"]) < 0.02 * W * R, m["My"]
    assert m["drawbar_pull"] < 0, m["drawbar_pull"]
    # omega is free: the wheel spins up from rest and rolls forward on average, slower than
    # its travel speed (a towed wheel skids: negative slip). In this soil it chatters
    # (stick-slip of +-0.5 rad/s about the mean), so only the window mean is asserted.
    assert m["omega_wheel"] > 0.1 * OMEGA
    assert 1.0 - VC / (m["omega_wheel"] * R) < 0.0


def test_self_propelled_wheel_has_no_drawbar_pull(unzipdir, md, bed_cache):
    m, run = steady(unzipdir, md, bed_cache, t_end=1.5, window=0.8, drive_mode=3,
                    inputs={"v_travel": 0.0, "omega": OMEGA})
    assert abs(m["drawbar_pull"]) < 0.03 * W, m["drawbar_pull"]
    # v_travel is free: the wheel moves, slower than its rim.
    assert 0.3 * VC < m["v_wheel"] < VC


def test_side_slip_gives_lateral_force_and_costs_drawbar_pull(unzipdir, md, bed_cache):
    """12 degrees of side slip at 20 % slip, paired with beta = 0 on the same soil.

    In this small bed of 15 mm clumps the drawbar pull of one run depends on the
    patch of soil the wheel crosses: moving the start by 2 cm changes it by
    about 55 N (standard deviation of the paired differences, measured over nine
    start positions), against a mean cost of side slip of about 40 N; the
    lateral force at 12 degrees ranges over 45-150 N, and at 0 degrees over
    +-35 N. One pair of runs therefore says little (rounding-level changes of
    the engine flipped both of its assertions), so both claims are tested on
    means over six start positions.
    """
    beta = math.radians(12.0)
    costs, fy0, fy12 = [], [], []
    for x0 in [0.40, 0.42, 0.44, 0.46, 0.48, 0.50]:
        a, _ = steady(unzipdir, md, bed_cache, dem__wheel_x0=x0,
                      inputs={"v_travel": v_for(0.2), "omega": OMEGA})
        b, _ = steady(unzipdir, md, bed_cache, dem__wheel_x0=x0,
                      inputs={"v_travel": v_for(0.2, beta), "omega": OMEGA, "slip_angle": beta})
        costs.append(a["drawbar_pull"] - b["drawbar_pull"])
        fy0.append(abs(a["Fy"]))
        fy12.append(b["Fy"])
    # Yawed to the left, the wheel is pushed to the left (+y in the wheel frame).
    assert np.mean(fy12) > np.mean(fy0) + 0.03 * W, (fy0, fy12)
    assert np.mean(costs) > 0, costs


def bits(rows):
    return [tuple(np.float64(r[k]).tobytes() for k in FORCES + INTS) for r in rows]


def test_state_rollback_continues_bitwise(unzipdir, md, bed_cache):
    run = Run(unzipdir, md, bed_cache)
    run.step(30, v_travel=v_for(0.2), omega=OMEGA)
    st = run.s.fmu.getFMUstate()
    t = run.s.time
    run.step(100, h=0.005)
    first = bits(run.rows[-100:])
    run.s.fmu.setFMUstate(st)
    run.s.time = t
    run.step(100, h=0.005)
    assert bits(run.rows[-100:]) == first
    run.s.fmu.freeFMUstate(st)
    run.free()


def test_serialized_state_restores_bitwise_in_a_fresh_instance(unzipdir, md, bed_cache):
    a = Run(unzipdir, md, bed_cache, name="a")
    a.step(30, v_travel=v_for(0.2), omega=OMEGA)
    st = a.s.fmu.getFMUstate()
    blob = a.s.fmu.serializeFMUstate(st)
    a.s.fmu.freeFMUstate(st)
    t = a.s.time
    a.step(40)
    b = Run(unzipdir, md, bed_cache, name="b")
    st2 = b.s.fmu.deSerializeFMUstate(blob)
    b.s.fmu.setFMUstate(st2)
    b.s.time = t
    b.step(40)
    assert bits(b.rows) == bits(a.rows[-40:])
    b.s.fmu.freeFMUstate(st2)
    a.free()
    b.free()


def test_one_and_two_threads_give_identical_outputs(unzipdir, md, bed_cache):
    runs = []
    for n in (1, 2):
        r = Run(unzipdir, md, bed_cache, name=f"t{n}", dem__threads=n)
        r.step(30, v_travel=v_for(0.2), omega=OMEGA)
        r.free()
        runs.append(bits(r.rows))
    assert runs[0] == runs[1]


def test_nan_input_is_refused_and_the_next_step_works(unzipdir, md, bed_cache):
    from fmpy.fmi1 import FMICallException
    run = Run(unzipdir, md, bed_cache)
    run.step(5, v_travel=v_for(0.2), omega=OMEGA)
    with pytest.raises(FMICallException) as e:
        run.s.set(omega=float("nan"))
    assert e.value.status == 3
    assert "not finite" in run.s.log.text()
    run.step(5)
    assert all(np.isfinite(run.rows[-1][k]) for k in FORCES)
    run.free()


def test_active_zone_freezes_far_soil_and_stress_csv_is_written(unzipdir, md, bed_cache, tmp_path):
    csv = tmp_path / "stress.csv"
    m, run = steady(unzipdir, md, bed_cache, t_end=1.0, window=0.3, dem__active_zone=1.0,
                    dem__stress_csv=str(csv), dem__stress_interval=0.25,
                    inputs={"v_travel": v_for(0.2), "omega": OMEGA})
    act = run.col("dem.active_particles")
    m_all, run_all = steady(unzipdir, md, bed_cache, t_end=0.1, window=0.1, dem__active_zone=0.0)
    total = run_all.col("dem.active_particles")[-1]
    assert 0 < act.max() < total
    # The same zone cut to a quarter radius behind the wheel: once the wheel has moved on, the
    # soil it passed is frozen (the zone spans 1.25 r along x instead of 2 r).
    _, run_b = steady(unzipdir, md, bed_cache, t_end=1.0, window=0.3, dem__active_zone=1.0,
                      dem__active_behind=0.25, inputs={"v_travel": v_for(0.2), "omega": OMEGA})
    act_b = run_b.col("dem.active_particles")
    assert 0 < act_b[-1] < 0.8 * act[-1], (act_b[-1], act[-1])
    rows = [l.split(",") for l in csv.read_text().splitlines()]
    assert rows[0] == ["time_s", "theta_deg", "normal_stress_pa", "shear_stress_pa", "steps"]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    assert len(np.unique(data[:, 0])) == 4
    last = data[data[:, 0] == data[:, 0].max()]
    # Load carried over the contact patch: the normal stress integrates to about Fz.
    dtheta = math.radians(180.0 / len(last))
    fz = np.sum(last[:, 2] * np.cos(np.radians(last[:, 1]))) * R * dtheta * 0.1699
    assert 0.5 * W < fz < 1.5 * W, fz


def test_unstable_step_is_an_error_with_the_remedy_and_outputs_stay_finite(unzipdir, md, bed_cache):
    """dem.dt_fraction = 0.7 is past the stable bound of two-sphere clumps (0.4 ran, 0.5 did
    not): the guard must stop the step, name the remedy, and leave no NaN in the outputs."""
    from fmpy.fmi1 import FMICallException
    run = Run(unzipdir, md, bed_cache, dem__dt_fraction=0.7)
    with pytest.raises(FMICallException) as e:
        run.step(50, v_travel=v_for(0.2), omega=OMEGA)
    assert e.value.status == 3
    text = run.s.log.text()
    assert "unstable" in text and "dem.dt_fraction" in text, text
    assert all(np.isfinite(run.s.get(*FORCES)))
    # The instance is in the error state: a further step is refused, reset recovers.
    with pytest.raises(FMICallException):
        run.s.fmu.doStep(run.s.time, H)
    run.s.fmu.reset()
    run.s.init(params={"soil_model": 1})
    run.s.time = 0.0
    run.s.step(H)
    assert run.s.get("Fz")[0] == pytest.approx(W)
    run.free()


def test_default_scene_bed_comes_prebuilt_in_the_fmu_resources(unzipdir, md, tmp_path):
    """The packager ships the default scene's bed: a default DEM instance must find it in
    resources/beds/ and leave the (empty) cache folder untouched."""
    s = Slave(unzipdir, md, name="res", logging_on=True)
    s.init(params={"soil_model": 2, "dem.bed_cache": str(tmp_path)})
    assert "bed loaded from the FMU's resources" in s.log.text(), s.log.text()
    assert list(tmp_path.iterdir()) == []
    s.free()


def test_a_calibrated_preset_material_brings_its_particles(unzipdir, md, bed_cache):
    """issue 9: material = "1311-cal" gave the FMU the preset's coefficients
    but made the literal particle (one size at 0.7 r). The FMU now reads the
    preset from its own resources, builds its particle (shape, radius ratio,
    size distribution: a bed of its own key) and says so; 16 mm spheres keep
    the bed quick to make (the preset's particle is 3.6 radii long by the
    bed's check, and the 0.12 m bed must be two lengths deep)."""
    p = {"soil_model": 2, "dem.bed_cache": bed_cache, "material": "1311-cal",
         "dem.settle_time": SETTLE, "dem.ramp_time": RAMP, "dem.particle_radius": 0.016}
    s = Slave(unzipdir, md, name="cal", logging_on=True)
    s.init(params=p)
    text = s.log.text()
    assert 'material = "1311-cal" is a calibrated preset' in text, text
    # The choices the preset file holds (whatever it is calibrated to).
    t = tomllib.loads((ROOT / "resources" / "presets" / "1311-cal.toml").read_text())["template"]
    assert f"{t['spheres']} spheres {t['distance']!r} radii apart" in text, text
    q = t.get("radius_ratio", 1.0)
    assert (f", the last of {q!r} radii" in text) == (q != 1.0), text
    size = ("one size" if t["size_spread"] == 0 else
            f"{t['size_distribution']} size spread {t['size_spread']!r} in {t['size_classes']} classes")
    assert size in text, text
    s.set(v_travel=v_for(0.216), omega=OMEGA)
    for _ in range(10):
        s.step(H)
    fz, sink = s.get("Fz", "sinkage")
    s.free()
    assert math.isfinite(fz) and math.isfinite(sink)
    assert not s.log.errors()


def test_builtin_material_makes_the_calibrated_particle_and_lit_the_knobs_one(unzipdir, md, bed_cache):
    """issue 9 item 6: material = "1311" (the default) makes the particle of
    preset 1311-cal, from the bed prebuilt in the FMU; "1311-lit" the knobs'
    equal pair (0.7 r apart by default), as 1311 did until 2026-12-17."""
    t = tomllib.loads((ROOT / "resources" / "presets" / "1311-cal.toml").read_text())["template"]
    s = Slave(unzipdir, md, name="def", logging_on=True)
    s.init(params={"soil_model": 2, "dem.settle_time": SETTLE, "dem.ramp_time": RAMP})
    text = s.log.text()
    s.free()
    assert 'material = "1311" makes the calibrated particle of preset 1311-cal' in text, text
    assert f"{t['spheres']} spheres {t['distance']!r} radii apart, the last of {t['radius_ratio']!r} radii" in text, text
    assert "bed loaded from the FMU's resources" in text, text
    s = Slave(unzipdir, md, name="lit", logging_on=True)
    s.init(params={"soil_model": 2, "material": "1311-lit", "dem.bed_cache": bed_cache, "dem.bed_length": 0.6,
                   "dem.settle_time": SETTLE, "dem.ramp_time": RAMP})
    text = s.log.text()
    s.free()
    assert 'material = "1311-lit" makes the particle of the dem.clump_* knobs: a line of 2 spheres 0.7 radii apart, one size' in text, text
    assert "the last of" not in text, text
