"""The moving soil patch (dem.patch = moving) through fmpy: soil that travels with the wheel.

At the preview fidelity (20 mm particles, 0.48 m tiles 0.15 m deep). README, "Moving soil
patch"; the Rust tests in src/scene/patch_tests.rs check the same physics on the scene
(force on steps where tiles change, two wheels in one soil, rollback with two wheels); the
circle here is the full 20 m (as `cargo run --release --example moving_patch -- circle --travel 20`).
"""

import math
import struct

import numpy as np
import pytest

from conftest import R, W, Slave

H = 0.01
DEG = math.pi / 180.0
SETTLE = 0.2
LOAD = ["wheel_load.force.x", "wheel_load.force.y", "wheel_load.force.z",
        "wheel_load.moment.x", "wheel_load.moment.y", "wheel_load.moment.z"]


@pytest.fixture(scope="module")
def bed_cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("tiles"))


def params(bed_cache, **kw):
    p = {"soil_model": 2, "vertical_mode": 2, "kinematics": 2, "dem.fidelity": 2, "dem.patch": 2,
         "dem.settle_time": SETTLE, "dem.ramp_time": 0.0, "dem.bed_cache": bed_cache}
    p.update({k.replace("__", "."): v for k, v in kw.items()})
    return p


def state(pos, heading, vel, omega, yaw_rate=0.0):
    """wheel_state.* of an upright wheel at `heading` spinning at `omega`."""
    e = (math.cos(heading / 2), 0.0, 0.0, math.sin(heading / 2))
    axis = (-math.sin(heading), math.cos(heading), 0.0)
    w = [omega * axis[0], omega * axis[1], yaw_rate]
    out = {f"wheel_state.rot.e{k}": e[k] for k in range(4)}
    for k, c in enumerate("xyz"):
        out[f"wheel_state.pos.{c}"] = pos[k]
        out[f"wheel_state.lin_vel.{c}"] = vel[k]
        out[f"wheel_state.ang_vel.{c}"] = w[k]
    return out


def ar1_sem(x):
    """Standard error of the mean with the lag-1 autocorrelation (scene::run::ar1_sem)."""
    x = np.asarray(x, float)
    d = x - x.mean()
    var = np.mean(d * d)
    rho = 0.0
    if len(d) > 2 and var > 0:
        rho = min(max(np.sum(d[1:] * d[:-1]) / (len(d) - 1) / var, 0.0), 0.99)
    return math.sqrt(var / max(len(d) * (1 - rho) / (1 + rho), 1.0))


def circle_run(s, rc, v, beta, slip, n, z0):
    """Drive along a circle of radius rc about (0, rc), anticlockwise from the origin, heading
    beta into the turn; the height follows the load (0.2 m/s per load of imbalance, sent as
    the vertical velocity too, so the state is one consistent motion)."""
    z, fz = z0, W
    rows = []
    for k in range(n):
        t = max(0.0, k * H - SETTLE)
        moving = k * H >= SETTLE - 1e-12
        phi = v * t / rc
        vz = 0.2 * (fz - W) / W
        z += H * vz
        pos = [rc * math.sin(phi), rc - rc * math.cos(phi), z]
        vel = [v * math.cos(phi), v * math.sin(phi), vz] if moving else [0.0, 0.0, vz]
        omega = v / (R * (1 - slip)) if moving else 0.0
        s.set(**state(pos, phi + beta, vel, omega, yaw_rate=v / rc if moving else 0.0))
        s.step(H)
        o = s.getd(LOAD + ["sinkage"])
        rows.append((pos, o))
        fz = o["wheel_load.force.z"]
    return rows


def test_dem_wheel_on_a_5m_circle_in_the_moving_patch_carries_the_load_and_is_pushed_to_the_centre(
        unzipdir, md, bed_cache):
    """5 m radius, 1 m/s, heading 15 deg into the turn, 20 % slip, 20 m of travel (issue 14:
    four radians of the circle, tiles laid and dropped all the way), averaged from 0.5 m on.
    The fixed bin (1.2 m) would end the run within a metre."""
    rc, v = 5.0, 1.0
    z0 = R - 0.03  # the wheel sinks to it through the settle, then follows the load
    s = Slave(unzipdir, md, name="circle").init(params=params(bed_cache), inputs=state([0, 0, z0], 15 * DEG, [0, 0, 0], 0))
    travel = 20.0
    rows = circle_run(s, rc, v, 15 * DEG, 0.2, int(round((SETTLE + travel / v) / H)), z0)
    s.free()
    # Round the circle to phi = 4 rad: out to x = rc and on to y = rc (1 - cos 4).
    assert max(p[0] for p, _ in rows) > 0.99 * rc
    assert rows[-1][0][1] == pytest.approx(rc * (1 - math.cos(travel / rc)), abs=0.05)
    half = rows[int(round((SETTLE + 0.5 / v) / H)):]
    fz = [o["wheel_load.force.z"] for _, o in half]
    assert abs(np.mean(fz) - W) < 3 * ar1_sem(fz) + 0.02 * W, (np.mean(fz), ar1_sem(fz))
    inward = []
    for pos, o in half:
        to_c = np.array([0.0 - pos[0], rc - pos[1]])
        to_c /= np.linalg.norm(to_c)
        inward.append(o["wheel_load.force.x"] * to_c[0] + o["wheel_load.force.y"] * to_c[1])
    assert np.mean(inward) > 3 * ar1_sem(inward), (np.mean(inward), ar1_sem(inward))
    sink = [o["sinkage"] for _, o in half]
    assert 0.005 < np.mean(sink) < 0.5 * R


def bits(rows):
    return [tuple(struct.pack("d", o[k]) for k in LOAD + ["sinkage"]) for _, o in rows]


def line_path(k, v=2.0, z=R - 0.02):
    """At rest through the settle, then 2 m/s along x: a tile change every quarter second."""
    moving = k * H >= SETTLE - 1e-12
    x = v * max(0, k - int(round(SETTLE / H))) * H
    return state([x, 0.0, z], 0.0, [v, 0.0, 0.0] if moving else [0.0, 0.0, 0.0], v / R / 0.8 if moving else 0.0)


def line_run(s, ks):
    rows = []
    for k in ks:
        s.set(**line_path(k))
        s.step(H)
        rows.append((None, s.getd(LOAD + ["sinkage"])))
    return rows


def test_dem_patch_moving_causes_no_force_jump_beyond_the_noise(unzipdir, md, bed_cache):
    """2 m/s along x for 8 m: a tile laid or dropped about every fifth step, about 40 such steps
    (with 3 m, 8 of them, their scatter alone reached 3 standard errors: the run is sized for it). The step-to-step
    change of the wheel load on the steps where dem.patch_tiles changed must not exceed the
    change on the other steps by more than 3 standard errors of the difference (a tile laid
    under or against the wheel, or soil spilling at a dropped edge, kicks the load by far
    more than that)."""
    s = Slave(unzipdir, md, name="jump").init(params=params(bed_cache), inputs=line_path(0))
    vr_tiles = s.vr["dem.patch_tiles"]
    n0 = int(round(SETTLE / H))
    rows = []
    for k in range(n0 + int(round(8.0 / 2.0 / H))):
        s.set(**line_path(k))
        s.step(H)
        o = s.getd(["wheel_load.force.x", "wheel_load.force.z"])
        o["tiles"] = s.fmu.getInteger([vr_tiles])[0]
        rows.append(o)
    s.free()
    rows = rows[n0 + int(round(0.5 / H)):]  # rolling, past the start-up
    tiles = [r["tiles"] for r in rows]
    assert tiles[-1] - tiles[0] >= 30, tiles  # the patch moved: tiles laid and dropped
    for q in ("wheel_load.force.x", "wheel_load.force.z"):
        d = np.abs(np.diff([r[q] for r in rows]))
        moved = np.diff(tiles) > 0
        assert moved.sum() >= 20 and (~moved).sum() > 200
        a, b = d[moved], d[~moved]
        se = math.sqrt(np.var(a) / len(a) + ar1_sem(b) ** 2)
        assert a.mean() - b.mean() < 3 * se, (q, a.mean(), b.mean(), se, len(a))


def test_dem_patch_rollback_and_serialization_are_bitwise(unzipdir, md, bed_cache):
    """Saved mid-run, then 0.4 s at 2 m/s (tiles laid and dropped after the save)."""
    a = Slave(unzipdir, md, name="a").init(params=params(bed_cache), inputs=line_path(0))
    line_run(a, range(30))
    st = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(st)
    t = a.time
    first = line_run(a, range(30, 70))
    assert max(abs(o["wheel_load.force.z"]) for _, o in first) > 50.0
    a.fmu.setFMUstate(st)
    a.time = t
    assert bits(line_run(a, range(30, 70))) == bits(first)
    a.fmu.freeFMUstate(st)
    a.free()
    b = Slave(unzipdir, md, name="b").init(params=params(bed_cache), inputs=line_path(0))
    st2 = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(st2)
    b.time = t
    assert bits(line_run(b, range(30, 70))) == bits(first)
    b.fmu.freeFMUstate(st2)
    b.free()


def test_dem_slip_interface_in_the_moving_patch_runs_past_the_bin_end(unzipdir, md, bed_cache):
    """The slip interface along x at 2 m/s for 1.2 s: 2.4 m, twice the preview's 1.2 m bin,
    which would stop the run with an error at its end."""
    p = params(bed_cache, kinematics=1, vertical_mode=1, dem__settle_time=0.2)
    s = Slave(unzipdir, md, name="slip", logging_on=True).init(params=p, inputs={"v_travel": 2.0, "omega": 2.0 / R / 0.8})
    n = int(round((0.2 + 1.2) / H))
    fz = []
    for _ in range(n):
        s.step(H)
        fz.append(s.get("Fz")[0])
    assert any("moving soil patch" in m for m in s.log.messages()), s.log.text()
    s.free()
    fz = np.array(fz[n // 2:])
    assert abs(fz.mean() - W) < 3 * ar1_sem(fz) + 0.05 * W, (fz.mean(), ar1_sem(fz))


def test_dem_patch_size_smaller_than_the_wheel_is_refused(unzipdir, md, bed_cache):
    from fmpy.fmi1 import FMICallException
    s = Slave(unzipdir, md, name="small", logging_on=True)
    with pytest.raises(FMICallException):
        s.init(params=params(bed_cache, dem__patch_size=0.2), inputs=line_path(0))
    assert any("dem.patch_size = 0.2" in m for m in s.log.errors()), s.log.records
    s.free()


def test_dem_default_scene_tile_is_prebuilt_in_the_fmu(unzipdir, md, tmp_path):
    """The default scene's tile ships in resources/beds/, as its bed does: no factory run, the
    (empty) cache folder untouched."""
    p = {"soil_model": 2, "vertical_mode": 2, "kinematics": 2, "dem.patch": 2, "dem.settle_time": 0.05,
         "dem.bed_cache": str(tmp_path)}
    s = Slave(unzipdir, md, name="prebuilt", logging_on=True).init(params=p, inputs=line_path(0))
    for k in range(3):
        s.set(**line_path(k))
        s.step(H)
    assert any("soil tile loaded from the FMU's resources" in m for m in s.log.messages()), s.log.text()
    assert list(tmp_path.iterdir()) == []
    s.free()


def test_dem_patch_over_the_particle_budget_is_refused_naming_its_knobs(unzipdir, md, bed_cache):
    from fmpy.fmi1 import FMICallException
    s = Slave(unzipdir, md, name="budget", logging_on=True)
    with pytest.raises(FMICallException):
        s.init(params=params(bed_cache, dem__max_particles=20000), inputs=line_path(0))
    text = "\n".join(s.log.errors())
    assert "dem.max_particles = 20000" in text and "dem.patch_size" in text and "Remedy" in text, text
    s.free()
