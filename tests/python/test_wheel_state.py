"""The wheel-state interface (kinematics = wheel_state) through fmpy.

A wheel driven by its multibody state (position, orientation quaternion,
linear and angular velocity, world frame) must give what the slip interface
gives for the same kinematics, rotated into the world; Bekker/Janosi exactly
(it depends on the slip ratio, side slip and height only). README,
"Wheel-state interface"; docs/conventions.md, "Wheel state".
"""

import math
import struct

import numpy as np
import pytest

from conftest import B, R, W, Slave, expect_error, ref

DEG = math.pi / 180.0
H = 0.01
#: outputs that are the same in both interfaces (wheel frame, travel frame, scalars)
SAME = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "gross_traction",
        "gross_traction_eq16", "sinkage", "slip_ratio", "omega_wheel", "v_wheel", "entry_angle",
        "slip_angle_wheel", "camber"]
LOAD = ["wheel_load.force.x", "wheel_load.force.y", "wheel_load.force.z",
        "wheel_load.moment.x", "wheel_load.moment.y", "wheel_load.moment.z"]
BEKKER_WS = {"soil_model": 1, "vertical_mode": 2, "kinematics": 2}


def yaw_q(psi):
    return (math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2))


def rotz(psi, v):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def state(pos, heading, vel, omega, yaw_rate=0.0):
    """wheel_state.* inputs of an upright wheel at `heading` spinning at `omega`."""
    e = yaw_q(heading)
    axis = (-math.sin(heading), math.cos(heading), 0.0)
    w = [omega * axis[0], omega * axis[1], yaw_rate]
    names = {}
    for k, c in enumerate("xyz"):
        names[f"wheel_state.pos.{c}"] = pos[k]
        names[f"wheel_state.lin_vel.{c}"] = vel[k]
        names[f"wheel_state.ang_vel.{c}"] = w[k]
    for k in range(4):
        names[f"wheel_state.rot.e{k}"] = e[k]
    return names


def sinkage_under_load(i, beta):
    """The sinkage at which the wheel carries W (the independent reference)."""
    return ref.evaluate_load(ref.PRESETS["1311"], R, B, W, i, beta)["sinkage"]


def speeds(i, beta, v=0.4):
    """omega for slip ratio i at travel speed v and side slip beta (docs/conventions.md)."""
    return v, v * math.cos(beta) / (R * (1.0 - i))


def pair(slave_factory, i, beta, psi, v=0.4, n=3):
    """The slip interface along ground x and the wheel state along a line at yaw psi, same
    kinematics; returns the rows of both (n steps each)."""
    v, omega = speeds(i, beta, v)
    z = R - sinkage_under_load(i, beta)
    slip = slave_factory().init(params={"soil_model": 1, "vertical_mode": 2},
                                inputs={"v_travel": v, "omega": omega, "slip_angle": beta, "z": z})
    p0 = np.array([0.4, 0.1, z])
    vel = v * np.array([math.cos(psi), math.sin(psi), 0.0])
    ws = slave_factory().init(params=BEKKER_WS,
                              inputs=state(p0, psi + beta, vel, omega))
    rows = []
    for k in range(n):
        ws.set(**state(p0 + vel * (k * H), psi + beta, vel, omega))
        slip.step(H)
        ws.step(H)
        rows.append((slip.getd(SAME + LOAD), ws.getd(SAME + LOAD)))
    return rows


@pytest.mark.parametrize("psi_deg", [0.0, 30.0, -135.0])
@pytest.mark.parametrize("beta_deg", [0.0, 6.0, -12.0])
@pytest.mark.parametrize("i", [-0.05, 0.216, 0.548])
def test_bekker_on_a_straight_line_at_a_yaw_is_the_slip_interface_rotated(slave_factory, i, beta_deg, psi_deg):
    beta, psi = beta_deg * DEG, psi_deg * DEG
    for a, b in pair(slave_factory, i, beta, psi):
        for k in SAME:
            assert b[k] == pytest.approx(a[k], rel=1e-9, abs=1e-9), k
        fa = rotz(psi, [a[k] for k in LOAD[:3]])
        ma = rotz(psi, [a[k] for k in LOAD[3:]])
        np.testing.assert_allclose([b[k] for k in LOAD[:3]], fa, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose([b[k] for k in LOAD[3:]], ma, rtol=1e-9, atol=1e-9)
        # the derived kinematics are the inputs'
        assert b["slip_ratio"] == pytest.approx(i, abs=1e-12)
        assert b["slip_angle_wheel"] == pytest.approx(beta, abs=1e-12)
        assert b["camber"] == 0.0
        # the load is carried, vertical in the world
        assert b["wheel_load.force.z"] == pytest.approx(W, rel=1e-9)
        # the world force is the wheel-frame force turned by the heading
        np.testing.assert_allclose([b[k] for k in LOAD[:3]], rotz(psi + beta, [b["Fx"], b["Fy"], b["Fz"]]),
                                   rtol=1e-12, atol=1e-9)


def test_bekker_along_x_is_the_slip_interface_bitwise(slave_factory):
    for a, b in pair(slave_factory, 0.216, 0.0, 0.0):
        for k in SAME + LOAD:
            assert struct.pack("d", a[k]) == struct.pack("d", b[k]), (k, a[k], b[k])


def test_bekker_reversing_along_a_yawed_line_is_the_reversing_slip_interface_rotated(slave_factory):
    i, beta, psi = 0.2, 5 * DEG, 30 * DEG
    v, omega = speeds(i, beta, -0.4)
    z = R - sinkage_under_load(i, beta)
    slip = slave_factory().init(params={"soil_model": 1, "vertical_mode": 2},
                                inputs={"v_travel": v, "omega": omega, "slip_angle": beta, "z": z})
    p0 = np.array([0.4, 0.1, z])
    vel = v * np.array([math.cos(psi), math.sin(psi), 0.0])  # v < 0: backward along psi
    ws = slave_factory().init(params=BEKKER_WS, inputs=state(p0, psi + beta, vel, omega))
    slip.step(H)
    ws.step(H)
    a, b = slip.getd(SAME + LOAD), ws.getd(SAME + LOAD)
    assert b["v_wheel"] == pytest.approx(v, rel=1e-12) and b["v_wheel"] < 0
    for k in SAME:
        assert b[k] == pytest.approx(a[k], rel=1e-9, abs=1e-9), k
    np.testing.assert_allclose([b[k] for k in LOAD[:3]], rotz(psi, [a[k] for k in LOAD[:3]]), rtol=1e-9, atol=1e-9)


RC = 5.0        # circle radius [m]
V = 1.0         # travel speed [m/s]
H_CIRCLE = 0.05


def circle(slave_factory, turn, beta, i=0.2, length=20.0):
    """A Bekker wheel on a circle of radius RC, turning left (turn = +1, centre at (0, RC))
    or right (turn = -1, centre at (0, -RC)), heading at beta from the travel direction;
    returns (centre, rows of (pos, outputs))."""
    _, omega = speeds(i, beta, V)
    z = R - sinkage_under_load(i, beta)
    centre = np.array([0.0, turn * RC, z])

    def at(t):
        phi = V * t / RC
        pos = np.array([RC * math.sin(phi), turn * (RC - RC * math.cos(phi)), z])
        travel = turn * phi
        vel = V * np.array([math.cos(travel), math.sin(travel), 0.0])
        return pos, state(pos, travel + beta, vel, omega, yaw_rate=turn * V / RC)

    s = slave_factory().init(params=BEKKER_WS, inputs=at(0.0)[1])
    rows = []
    n = int(round(length / V / H_CIRCLE))
    for k in range(n):
        pos, inp = at(k * H_CIRCLE)
        s.set(**inp)
        s.step(H_CIRCLE)
        rows.append((pos, s.getd(SAME + LOAD)))
    return centre, rows


def lateral_toward_centre(centre, rows):
    """The horizontal soil force's component towards the circle's centre, per step [N]."""
    out = []
    for pos, o in rows:
        to_c = (centre - pos)[:2]
        to_c /= np.linalg.norm(to_c)
        out.append(o["wheel_load.force.x"] * to_c[0] + o["wheel_load.force.y"] * to_c[1])
    return np.array(out)


def test_bekker_wheel_on_a_5m_circle_carries_the_load_and_is_pushed_to_the_centre(slave_factory):
    """Heading turned into the turn by 6 degrees (beta > 0 in a left turn, < 0 in a right one):
    the soil pushes the wheel towards the centre. With the turn's sense flipped and the same
    beta (the heading turned out of the turn) the force points away: the check can fail."""
    beta = 6 * DEG
    for turn in (+1, -1):
        centre, rows = circle(slave_factory, turn, turn * beta)
        assert len(rows) == 400  # 20 m of travel
        # 20 m along the circle (0.64 of a turn), every point on it
        path = np.array([p[:2] for p, _ in rows])
        assert np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)) == pytest.approx(20.0 - V * H_CIRCLE, rel=1e-4)
        assert np.allclose(np.linalg.norm(path - centre[:2], axis=1), RC)
        lat = lateral_toward_centre(centre, rows)
        assert np.all(lat > 0.05 * W), (turn, lat.min())
        for _, o in rows:
            assert o["wheel_load.force.z"] == pytest.approx(W, rel=1e-9)
            assert o["slip_angle_wheel"] == pytest.approx(turn * beta, abs=1e-9)
            assert o["slip_ratio"] == pytest.approx(0.2, abs=1e-9)
    # the heading turned out of the turn: pushed outward
    centre, rows = circle(slave_factory, -1, beta, length=2.0)
    assert np.all(lateral_toward_centre(centre, rows) < -0.05 * W)


def test_a_non_unit_quaternion_is_an_error_naming_the_variable_and_the_norm(slave_factory):
    s = slave_factory(logging_on=True).init(params=BEKKER_WS)
    s.step(H)
    s.set(wheel_state__rot__e0=1.001)
    expect_error(s, s.fmu.doStep, s.time, H, contains=("wheel_state.rot", "norm 1.001"))
    # the instance stays usable
    s.set(wheel_state__rot__e0=1.0, wheel_state__pos__x=0.4 + 0.0976 * (1 - 0.216) * H)
    s.step(H)


def test_a_state_that_jumps_is_an_error_naming_both_values(slave_factory):
    s = slave_factory(logging_on=True).init(params=BEKKER_WS, inputs=state([0.4, 0, 0.24], 0.0, [1.0, 0, 0], 4.0))
    s.step(H)
    s.set(**state([0.4 + H, 0, 0.24], 0.0, [1.0, 0, 0], 4.0))
    s.step(H)
    # the position stands still while the velocity says 1 m/s
    s.set(**state([0.4 + H, 0, 0.24], 0.0, [1.0, 0, 0], 4.0))
    expect_error(s, s.fmu.doStep, s.time, H, contains=("wheel_state.pos jumped", "0.410000", "0.010000"))


def test_wheel_state_needs_position_mode_and_prescribed_drive(unzipdir, md):
    from fmpy.fmi1 import FMICallException
    for params, name in [({"soil_model": 1, "kinematics": 2}, "vertical_mode"),
                         ({"soil_model": 1, "kinematics": 2, "vertical_mode": 2, "drive_mode": 2}, "drive_mode")]:
        s = Slave(unzipdir, md, logging_on=True)
        with pytest.raises(FMICallException):
            s.init(params=params)
        assert any(name in m for m in s.log.errors()), s.log.records
        s.free()


def test_bekker_ignores_camber_with_one_warning_and_refuses_it_above_30_degrees(slave_factory):
    g = 5 * DEG
    q = (math.cos(g / 2), math.sin(g / 2), 0.0, 0.0)  # about the heading x: the top leans right
    tilted = {f"wheel_state.rot.e{k}": q[k] for k in range(4)}
    # spinning about the tilted axis (0, cos g, sin g) at the default spin
    omega = 0.0976 / R
    tilted.update({"wheel_state.ang_vel.y": omega * math.cos(g), "wheel_state.ang_vel.z": omega * math.sin(g)})
    s = slave_factory(logging_on=True).init(params=BEKKER_WS, inputs=tilted)
    upright = slave_factory().init(params=BEKKER_WS)
    for k in range(3):
        p = {"wheel_state.pos.x": 0.4 + 0.0976 * (1 - 0.216) * H * k}
        s.set(**p)
        upright.set(**p)
        s.step(H)
        upright.step(H)
    assert s.get("camber")[0] == pytest.approx(g, abs=1e-12)
    warned = [m for m in s.log.messages(1) if "ignores camber" in m]
    assert len(warned) == 1, s.log.records
    for k in LOAD + ["Fx", "Fy", "Fz", "sinkage"]:
        assert s.get(k) == upright.get(k), k
    g = 31 * DEG
    s.set(wheel_state__rot__e0=math.cos(g / 2), wheel_state__rot__e1=math.sin(g / 2))
    expect_error(s, s.fmu.doStep, s.time, H, contains=("camber", "soil_model = dem"))


def run_rows(s, ks, path):
    rows = []
    for k in ks:
        s.set(**path(k))
        s.step(H)
        rows.append(struct.pack(f"{len(SAME + LOAD)}d", *s.get(*(SAME + LOAD))))
    return rows


def test_state_get_set_and_serialize_are_bitwise_in_wheel_state_mode(slave_factory):
    """Along a curving path with changing slip; the jump check's memory travels with the state."""
    def path(k):
        t = k * H
        pos = [0.4 + 0.5 * t, 0.0, R - 0.03]
        return state(pos, 0.1 * math.sin(3 * t), [0.5, 0.0, 0.0], 2.0 + 0.5 * math.sin(2 * t))

    a = slave_factory().init(params=BEKKER_WS, inputs=path(0))
    run_rows(a, range(0, 5), path)
    st = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(st)
    t0 = a.time
    first = run_rows(a, range(5, 25), path)
    a.fmu.setFMUstate(st)
    a.time = t0
    assert run_rows(a, range(5, 25), path) == first
    a.fmu.freeFMUstate(st)
    b = slave_factory().init(params=BEKKER_WS, inputs=path(0))
    st2 = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(st2)
    b.time = t0
    assert run_rows(b, range(5, 25), path) == first
    b.fmu.freeFMUstate(st2)
    # the restored track refuses a jump from where the state was, not from where b started
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    b.time = t0
    far = path(5)
    far["wheel_state.pos.x"] += 0.1
    b.set(**far)
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        b.fmu.doStep(b.time, H)


# --- DEM (the small default scene, its bed prebuilt in the FMU; position mode) ----------

DEM_S = 0.15          # dem.settle_time: the wheel sinks to pos.z, at rest
DEM_N = 40            # 0.4 s: settle, then 0.25 s rolling
DEM_F = ["Fx", "Fy", "Fz", "Mx", "My", "Mz", "drawbar_pull", "side_force", "gross_traction",
         "gross_traction_eq16", "sinkage", "entry_angle", "exit_angle"] + LOAD
VC, I_DEM = 0.3, 0.2
Z_DEM = R - 0.02      # 2 cm below the surface


@pytest.fixture(scope="module")
def bed_cache(tmp_path_factory):
    return str(tmp_path_factory.mktemp("beds"))


def dem_params(bed_cache, **kw):
    p = {"soil_model": 2, "vertical_mode": 2, "dem.settle_time": DEM_S, "dem.ramp_time": 0.0,
         "dem.bed_cache": bed_cache}
    p.update({k.replace("__", "."): v for k, v in kw.items()})
    return p


def dem_path(k, x0=0.4, heading=0.0, camber=0.0):
    """The slip interface's motion along x as a wheel state: at rest at x0 through the
    settle, then v and omega at once (dem.ramp_time = 0 makes the slip interface do the same)."""
    v, omega = speeds(I_DEM, 0.0, VC * (1 - I_DEM))
    t = k * H
    moving = t >= DEM_S - 1e-12
    d = v * max(0, k - int(round(DEM_S / H))) * H
    c, s = math.cos(heading), math.sin(heading)
    pos = [x0 + d * c, d * s, Z_DEM]
    vel = [v * c, v * s, 0.0] if moving else [0.0, 0.0, 0.0]
    q = yaw_q(heading)
    if camber:
        g = (math.cos(camber / 2), math.sin(camber / 2), 0.0, 0.0)
        q = (q[0] * g[0] - q[3] * g[3], q[0] * g[1] - q[3] * g[2], q[0] * g[2] + q[3] * g[1], q[3] * g[0] + q[0] * g[3])
    axis = (-s * math.cos(camber), c * math.cos(camber), math.sin(camber))
    w = [omega * a for a in axis] if moving else [0.0, 0.0, 0.0]
    out = {f"wheel_state.rot.e{j}": q[j] for j in range(4)}
    for j, comp in enumerate("xyz"):
        out[f"wheel_state.pos.{comp}"] = pos[j]
        out[f"wheel_state.lin_vel.{comp}"] = vel[j]
        out[f"wheel_state.ang_vel.{comp}"] = w[j]
    return out


def dem_run(s, ks, path=None):
    rows = []
    for k in ks:
        if path:
            s.set(**path(k))
        s.step(H)
        rows.append(s.getd(DEM_F + ["slip_ratio", "camber"]))
    return rows


def bits(rows, keys=DEM_F):
    return [tuple(struct.pack("d", r[k]) for k in keys) for r in rows]


def test_dem_along_x_is_the_slip_interface_bitwise_through_the_settle_and_within_noise_after(
        unzipdir, md, bed_cache):
    """Through the settle both wheels are at rest at x0 and sink at the same rate: the same
    DEM steps, so every output is bitwise the same. From the first rolling step on they
    differ: the slip interface starts rolling at the first DEM step after dem.settle_time,
    the wheel state at the communication point, up to one DEM step apart; the DEM is chaotic
    and the difference grows to the noise within a few steps. So the rolling part is
    compared as means, within 4 standard errors (per-step samples taken as independent,
    which understates the error: a strict bound)."""
    v = VC * (1 - I_DEM)
    a = Slave(unzipdir, md, name="slip").init(params=dem_params(bed_cache, dem__wheel_x0=0.4),
                                              inputs={"v_travel": v, "omega": VC / R, "z": Z_DEM})
    ra = dem_run(a, range(DEM_N))
    a.free()
    b = Slave(unzipdir, md, name="ws").init(params=dem_params(bed_cache, kinematics=2), inputs=dem_path(0))
    rb = dem_run(b, range(DEM_N), dem_path)
    b.free()
    ns = int(round(DEM_S / H))
    assert bits(ra[:ns]) == bits(rb[:ns])
    assert max(r["Fz"] for r in ra[:ns]) > 50.0  # the wheel is in the soil before it rolls
    for k in ("Fz", "drawbar_pull", "My", "Fy"):
        x = np.array([r[k] for r in ra[ns + 3:]])
        y = np.array([r[k] for r in rb[ns + 3:]])
        se = math.hypot(x.std(ddof=1) / math.sqrt(len(x)), y.std(ddof=1) / math.sqrt(len(y)))
        assert abs(x.mean() - y.mean()) < 4 * se, (k, x.mean(), y.mean(), se)
    for r in rb[ns:]:
        assert r["slip_ratio"] == pytest.approx(I_DEM, abs=1e-12)
        # heading 0, no camber: the world frame is the wheel frame
        for f, w in zip(("Fx", "Fy", "Fz"), LOAD[:3]):
            assert r[w] == pytest.approx(r[f], rel=1e-12, abs=1e-9)
        assert r["sinkage"] == pytest.approx(0.02, abs=2e-3)


def test_dem_yawed_and_cambered_wheel_reports_its_load_in_the_world(unzipdir, md, bed_cache):
    """Heading 20 deg along its heading, 5 deg of camber (the mesh is tilted): runs, and the
    world load is the wheel-frame (TYDEX C axes) load turned by the heading and the camber."""
    psi, g = 20 * DEG, 5 * DEG
    path = lambda k: dem_path(k, heading=psi, camber=g)  # noqa: E731
    s = Slave(unzipdir, md, name="yawed").init(params=dem_params(bed_cache, kinematics=2), inputs=path(0))
    rows = dem_run(s, range(25), path)
    s.free()
    c, sg = math.cos(g), math.sin(g)
    for r in rows:
        assert r["camber"] == pytest.approx(g, abs=1e-12)
        f = [r["Fx"], r["Fy"] * c - r["Fz"] * sg, r["Fy"] * sg + r["Fz"] * c]
        np.testing.assert_allclose([r[k] for k in LOAD[:3]], rotz(psi, f), rtol=1e-9, atol=1e-6)
    # The rotation check above means something only on a real load: at rest at the end of the
    # settle the wheel carries several hundred newtons, and once moving it stays in contact.
    # (The moving load itself is a transient of one bed realization: 9-93 N over the last ten
    # rows on one bed, more on another, so a threshold on its mean failed on noise.)
    fz = [r["Fz"] for r in rows]
    assert max(fz) > 0.3 * W, fz
    assert all(z > 0.0 for z in fz[-10:]), fz


def test_dem_state_rollback_and_serialization_are_bitwise_in_wheel_state_mode(unzipdir, md, bed_cache):
    a = Slave(unzipdir, md, name="a").init(params=dem_params(bed_cache, kinematics=2), inputs=dem_path(0))
    dem_run(a, range(18), dem_path)
    st = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(st)
    t = a.time
    first = dem_run(a, range(18, 26), dem_path)
    a.fmu.setFMUstate(st)
    a.time = t
    assert bits(dem_run(a, range(18, 26), dem_path)) == bits(first)
    a.fmu.freeFMUstate(st)
    a.free()
    b = Slave(unzipdir, md, name="b").init(params=dem_params(bed_cache, kinematics=2), inputs=dem_path(0))
    st2 = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(st2)
    b.time = t
    assert bits(dem_run(b, range(18, 26), dem_path)) == bits(first)
    b.fmu.freeFMUstate(st2)
    b.free()


def test_dem_wheel_leaving_the_bin_is_an_error_naming_the_remedy(unzipdir, md, bed_cache):
    """Sideways towards the wall at y = +0.24 m, the wheel above the soil."""
    def path(k):
        p = state([0.4, 0.1 + 0.5 * k * H, R + 0.01], 0.0, [0.0, 0.5, 0.0], 0.0)
        return p
    s = Slave(unzipdir, md, name="exit", logging_on=True).init(
        params=dem_params(bed_cache, kinematics=2, dem__settle_time=0.0), inputs=path(0))
    from fmpy.fmi1 import FMICallException
    with pytest.raises(FMICallException):
        for k in range(20):
            s.set(**path(k))
            s.step(H)
    assert 3 <= k < 20
    text = "\n".join(s.log.errors())
    assert "left the soil bin" in text and "dem.bed_width" in text, text
    s.free()


def test_dem_start_outside_the_bin_is_refused_at_initialization(unzipdir, md, bed_cache):
    from fmpy.fmi1 import FMICallException
    s = Slave(unzipdir, md, name="out", logging_on=True)
    with pytest.raises(FMICallException):
        s.init(params=dem_params(bed_cache, kinematics=2), inputs=dem_path(0, x0=0.1))
    assert any("wheel_state.pos" in m and "dem.bed_length" in m for m in s.log.errors()), s.log.records
    s.free()
