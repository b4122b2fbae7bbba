"""First use and bad input, as a new user meets them (issue 11): every refused
parameter is named with its value, the limit and the remedy; no input can abort
or exhaust the host; a locked and a reversing wheel behave the same way in both
soil models; the scene says beforehand how far the wheel can travel."""

import math
import time

import numpy as np
import pytest

from conftest import Slave, expect_error

R = 0.5349 / 2
W = 980.33
VC = 0.3
OMEGA = VC / R
H = 0.02
SLIP_LOCKED = 1.0 - 1e6
DEM_FAST = {"soil_model": 2, "dem.settle_time": 0.3, "dem.ramp_time": 0.2}


def v_for(i, beta=0.0):
    return VC * (1.0 - i) / math.cos(beta)


def refused_at_init(unzipdir, md, params, contains):
    """ExitInitializationMode must fail with an error naming what is in `contains`,
    and the host process lives on."""
    s = Slave(unzipdir, md, name="bad")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(**{k.replace(".", "__"): v for k, v in params.items()})
    t0 = time.monotonic()
    text = expect_error(s, s.fmu.exitInitializationMode, contains=contains)
    took = time.monotonic() - t0
    s.free()
    return text, took


def test_particle_radius_at_its_minimum_is_refused_before_any_allocation(unzipdir, md):
    # issue 11: dem.particle_radius = 1e-4 aborted the host ("memory allocation of
    # 112664121472 bytes failed"). Now the bed is sized before anything is allocated.
    text, took = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.particle_radius": 1e-4},
                                 contains=["dem.particle_radius = 0.0001", "dem.max_particles",
                                           "Remedy", "particles"])
    assert took < 5.0, f"the refusal took {took:.1f} s"


def test_bed_beyond_the_particle_budget_is_refused_with_the_radius_that_fits(unzipdir, md):
    # 8 mm spheres in the default 1.2 x 0.48 x 0.12 m bed: about 48,000 particles
    text, _ = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.particle_radius": 0.008,
                                            "dem.max_particles": 10000},
                              contains=["dem.max_particles = 10000", "dem.particle_radius >="])
    r_fit = float(text.split("dem.particle_radius >= ")[1].split(" m")[0])
    assert 0.008 < r_fit < 0.02, text


def test_clump_distance_error_names_the_fmu_variable(unzipdir, md):
    # issue 11: it said "template.distance = 2 must lie in (0, 2)"
    text, _ = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.clump_distance": 2.0},
                              contains=["dem.clump_distance = 2", "Remedy"])
    assert "template." not in text


def test_large_particle_radius_error_names_the_radius_and_the_blocks(unzipdir, md):
    # issue 11: "blocks = 4 makes blocks ... shorter than ..." without the radius
    text, _ = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.particle_radius": 0.04},
                              contains=["dem.particle_radius = 0.04", "dem.bed_blocks = 4",
                                        "dem.bed_length = 1.2", "Remedy"])
    assert "bed: blocks" not in text


def test_bad_bed_cache_is_refused_at_once_naming_the_variable(unzipdir, md):
    # issue 11: "/proc/nope: No such file or directory" after 4 s of factory work
    text, took = refused_at_init(unzipdir, md, {"soil_model": 2, "dem.bed_cache": "/proc/nope"},
                                 contains=['dem.bed_cache = "/proc/nope"', "Remedy"])
    assert took < 2.0, f"the refusal took {took:.1f} s"
    assert "making the bed" not in text


def test_unwritable_stress_csv_is_refused_before_the_run(unzipdir, md):
    refused_at_init(unzipdir, md, {"soil_model": 2, "dem.stress_csv": "/proc/nope/stress.csv"},
                    contains=['dem.stress_csv = "/proc/nope/stress.csv"', "Remedy"])


def test_narrow_wheel_is_refused_in_the_dem(unzipdir, md):
    # issue 11: wheel.width = 0.001 ran and Fz swung 27 -> 3298 -> -0.7 N
    refused_at_init(unzipdir, md, {"soil_model": 2, "wheel.width": 0.001},
                    contains=["wheel.width = 0.001", "particle diameters", "dem.particle_radius",
                              "Remedy"])


def test_dem_threads_beyond_the_cores_are_clamped_with_a_log_line(unzipdir, md):
    # issue 11: dem.threads = 1024 was accepted and made steps 100x slower
    s = Slave(unzipdir, md, name="threads", logging_on=True)
    s.init(params=dict(DEM_FAST, **{"dem.threads": 1024}))
    text = "\n".join(s.log.messages(1))
    assert "dem.threads = 1024" in text and "using" in text, text
    s.free()


def test_default_scene_says_how_far_the_wheel_can_travel(unzipdir, md):
    # issue 11: a default run ended after ~3 s with "the wheel reached the end of
    # the 1.2 m bin" and nothing told the user beforehand.
    s = Slave(unzipdir, md, name="travel", logging_on=True)
    s.init(params={"soil_model": 2})
    text = s.log.text()
    # 1.2 m bin, start at 0.4 m, radius 0.26745 m, 1 cm margin: 0.523 m ahead
    assert "can travel 0.523 m forward and 0.123 m backward" in text, text
    s.free()


def run_dem(unzipdir, md, n, name, params=None, **inputs):
    s = Slave(unzipdir, md, name=name, logging_on=True)
    s.init(params=dict(DEM_FAST, **(params or {})), inputs=inputs)
    names = ["drawbar_pull", "gross_traction", "Fz", "Fx", "My", "slip_ratio", "sinkage"]
    rows = []
    for _ in range(n):
        s.step(H)
        rows.append(dict(zip(names, s.get(*names)), time=s.time))
    return s, rows


def mean(rows, key, t_from):
    return float(np.mean([r[key] for r in rows if r["time"] > t_from + 1e-9]))


def test_locked_wheel_in_the_dem_skids_and_reports_the_saturated_slip(unzipdir, md):
    # issue 11: the DEM ran a locked wheel and reported slip_ratio = 0
    from wheelsoil.stats import mean_sem, seed_mean

    # A skidding wheel is braked by the soil: drawbar pull and gross traction
    # both resist the motion. Drawbar pull does so at every start (-311 to -364 N
    # on one bed). Gross traction depends on the patch the wheel crosses: -39 to
    # -123 N over these four starts on one bed, -137 and -63 N at two of them on
    # another, so a single start at 3 standard errors failed on noise. It is
    # asserted negative on the mean over the starts, at 3 standard errors by the
    # sweep's rule (the larger of the runs' own errors and their scatter).
    t0 = 0.6
    gtes, sems = [], []
    for x0 in [0.3, 0.35, 0.4, 0.45]:
        s, rows = run_dem(unzipdir, md, 75, f"locked{x0}", v_travel=VC, omega=0.0, params={"dem.wheel_x0": x0})
        s.free()
        assert all(r["slip_ratio"] == SLIP_LOCKED for r in rows if r["time"] > 0.3 + 1e-9)
        dbp = mean(rows, "drawbar_pull", t0)
        gte, se = mean_sem([r["gross_traction"] for r in rows if r["time"] > t0 + 1e-9])
        assert dbp < -0.1 * W, (x0, dbp)
        assert abs(mean(rows, "Fz", t0) - W) < 0.1 * W
        gtes.append(gte)
        sems.append(se)
    m, se = seed_mean(gtes, sems)
    assert m < -3.0 * se, (gtes, sems, m, se)


def test_locked_wheel_in_bekker_is_refused_naming_the_model_that_runs_it(unzipdir, md):
    s = Slave(unzipdir, md, name="locked-bj")
    s.init(params={"soil_model": 1})
    s.set(v_travel=VC, omega=0.0)
    text = expect_error(s, s.step, 0.01, contains=["locked wheel", "soil_model = dem", "Remedy"])
    assert "slip" in text
    # the instance stays at its time and steps again with a turning wheel
    s.set(omega=OMEGA)
    s.step(0.01)
    s.free()


def bekker_outputs(unzipdir, md, v, omega, beta, drive_mode=1):
    names = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "sinkage",
             "slip_ratio", "gross_traction", "gross_traction_eq16", "omega_wheel", "v_wheel"]
    s = Slave(unzipdir, md, name="rev-bj")
    s.init(params={"soil_model": 1, "drive_mode": drive_mode},
           inputs={"v_travel": v, "omega": omega, "slip_angle": beta})
    s.step(0.01)
    out = s.getd(names)
    s.free()
    return out


@pytest.mark.parametrize("drive_mode", [1, 2, 3])
@pytest.mark.parametrize("beta_deg", [0.0, 6.0])
def test_reversing_in_bekker_mirrors_the_forward_forces(unzipdir, md, drive_mode, beta_deg):
    # issue 11: reversing gave the forward result with forward signs
    beta = math.radians(beta_deg)
    f = bekker_outputs(unzipdir, md, v_for(0.216, beta), OMEGA, beta, drive_mode)
    b = bekker_outputs(unzipdir, md, -v_for(0.216, beta), -OMEGA, beta, drive_mode)
    for k in ["Fx", "Fy", "My", "drawbar_pull", "side_force", "gross_traction",
              "gross_traction_eq16", "omega_wheel", "v_wheel"]:
        assert b[k] == -f[k], (k, f[k], b[k])
    for k in ["Fz", "Mx", "Mz", "sinkage", "slip_ratio"]:
        assert b[k] == f[k], (k, f[k], b[k])
    if drive_mode != 2:  # towed: no gross traction by definition
        assert f["gross_traction"] > 0 > b["gross_traction"]


def test_reversing_in_the_dem_starts_at_the_far_end_and_is_driven_backward(unzipdir, md):
    # issue 11: the DEM reversed into the start of its bin and said "use a longer
    # dem.bed_length"; now a wheel that starts reversing starts at the far end.
    s, rows = run_dem(unzipdir, md, 45, "reverse", v_travel=-v_for(0.216), omega=-OMEGA)
    text = s.log.text()
    s.free()
    assert "wheel at x = 0.800 m" in text, text
    t0 = 0.6
    assert all(abs(r["slip_ratio"] - 0.216) < 1e-9 for r in rows if r["time"] > 0.5 + 1e-9)
    # driven backward: the soil pushes it towards -x (gross traction < 0; forward
    # runs of this scene give +170 N at 21.6 %), and it carries the load
    gte = mean(rows, "gross_traction", t0)
    assert gte < -0.05 * W, gte
    assert abs(mean(rows, "Fz", t0) - W) < 0.1 * W


def test_reversing_into_the_start_of_the_bin_names_dem_wheel_x0(unzipdir, md):
    s = Slave(unzipdir, md, name="rev-end")
    s.init(params=dict(DEM_FAST, **{"dem.wheel_x0": 0.3}), inputs={"v_travel": 0.0, "omega": 0.0})
    for _ in range(25):  # settle and ramp in place
        s.step(H)
    s.set(v_travel=-0.5, omega=-0.5 / R)
    text = None
    for _ in range(20):
        try:
            s.step(H)
        except Exception:
            text = "\n".join(s.log.errors())
            break
    s.free()
    assert text is not None, "the wheel left the bin without an error"
    assert "start of the 1.2 m bin" in text and "dem.wheel_x0" in text and "Remedy" in text, text


@pytest.mark.parametrize("name,value,limit", [("dem.bed_width", 0.05, "3 particle lengths"),
                                               ("dem.bed_depth", 0.02, "2 particle lengths")])
def test_bed_narrower_or_shallower_than_the_particles_names_both_variables(unzipdir, md, name, value, limit):
    refused_at_init(unzipdir, md, {"soil_model": 2, name: value},
                    contains=[f"{name} = {value} m", limit, "dem.particle_radius = 0.015", "Remedy"])
