"""Several wheels on one soil (wheels = 1-4, kinematics = wheel_state) through fmpy.

Bekker/Janosi: the wheels share one ground with a rut memory (docs/modelling.md, "Ruts and
multi-pass"): a wheel off every rut sees virgin soil, bit for bit the single wheel; a wheel in a
rut reloads the pre-compacted soil along the stiff line p = p_max - k_u (z_max - z),
k_u = rut_k0 + rut_au z_max, up to the depth of the rut, then follows the virgin law. The
expected depths below come from that law written out here, independently of the FMU.
DEM: two wheels in line in one DEM soil on the moving patch (dem.patch = 2).
README, "Several wheels".
"""

import math
import struct

import pytest

from conftest import B, R, W, Slave, expect_error, ref
from test_wheel_state import H, bed_cache, dem_params, speeds, yaw_q  # noqa: F401 (bed_cache: a fixture)

BEKKER_WS = {"soil_model": 1, "vertical_mode": 2, "kinematics": 2}
LOAD = ["wheel_load.force.x", "wheel_load.force.y", "wheel_load.force.z",
        "wheel_load.moment.x", "wheel_load.moment.y", "wheel_load.moment.z"]
DERIVED = ["slip_ratio", "slip_angle", "camber", "sinkage"]
AU = 5.0e8   # bekker.rut_au's default [Pa/m^2]
I = 0.216


def wheel_names(k):
    """wheel[k]'s load and derived outputs."""
    return [f"wheel[{k}].{n}" for n in LOAD + DERIVED]


def state(k, pos, heading, vel, omega):
    """wheel[k].wheel_state.* of an upright wheel at `heading` spinning at `omega`."""
    e = yaw_q(heading)
    axis = (-math.sin(heading), math.cos(heading), 0.0)
    out = {f"wheel[{k}].wheel_state.rot.e{j}": e[j] for j in range(4)}
    for j, c in enumerate("xyz"):
        out[f"wheel[{k}].wheel_state.pos.{c}"] = pos[j]
        out[f"wheel[{k}].wheel_state.lin_vel.{c}"] = vel[j]
        out[f"wheel[{k}].wheel_state.ang_vel.{c}"] = omega * axis[j]
    return out


def line(k, x0, y0, z, step, v=0.4):
    """wheel[k] along +x from (x0, y0) at height z, slip I, after `step` steps."""
    v, omega = speeds(I, 0.0, v)
    return state(k, [x0 + v * step * H, y0, z], 0.0, [v, 0.0, 0.0], omega)


def run(slave, paths, n, keys):
    rows = []
    for s in range(n):
        inputs = {}
        for p in paths:
            inputs.update(p(s))
        slave.set(**inputs)
        slave.step(H)
        rows.append(slave.getd(keys))
    return rows


def bits(rows):
    return [tuple(struct.pack("d", r[k]) for k in sorted(r)) for r in rows]


# --- the independent rut law -----------------------------------------------------------

P = ref.PRESETS["1311"]


def k_bekker():
    return P["kc"] / B + P["kphi"]


def fz_in_rut(z, zmax, i=I):
    """Fz of the wheel at sinkage z in a rut pressed to zmax over its whole patch (c = 0)."""
    kk, n = k_bekker(), P["n"]
    p = kk * z ** n if z >= zmax else min(kk * z ** n, max(0.0, kk * zmax ** n - AU * zmax * (zmax - z)))
    area = math.sqrt(2 * R * z - z * z) * B * (1 - i) ** P["alpha"]
    return p * area / (1 + P["d"] * i * math.exp(-P["e"] * i))


def depth_for(load, zmax):
    lo, hi = 1e-6, R
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fz_in_rut(mid, zmax) < load else (lo, mid)
    return 0.5 * (lo + hi)


# --- parameters ------------------------------------------------------------------------

def test_wheels_outside_1_to_4_or_without_the_wheel_state_interface_is_an_error(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(Exception):
        s.set(wheels=5)
    assert any("wheels" in m for m in s.log.messages()), s.log.text()
    s2 = slave_factory()
    expect_error(s2, s2.init, params={"wheels": 2, "vertical_mode": 2},
                 contains=("wheels = 2 needs kinematics = wheel_state",))


def test_wheel_1s_variables_are_aliases_of_the_unprefixed_ones(md):
    vrs = {v.name: (v.valueReference, v.causality, v.start) for v in md.modelVariables}
    for n in ["wheel_state.pos.x", "wheel_state.rot.e3", "wheel_state.ang_vel.y", "wheel_load.force.z",
              "wheel_load.moment.y", "slip_ratio", "camber", "sinkage"]:
        assert vrs[f"wheel[1].{n}"] == vrs[n], n
    assert vrs["wheel[1].slip_angle"] == vrs["slip_angle_wheel"]
    for k in (2, 3, 4):
        got = [vrs[f"wheel[{k}].{n}"][0] for n in ["wheel_state.pos.x", "wheel_load.force.x", "sinkage"]]
        assert got == [300 + 100 * (k - 2), 320 + 100 * (k - 2), 333 + 100 * (k - 2)]


# --- Bekker/Janosi: one ground, ruts ----------------------------------------------------

def test_bekker_wheel_off_the_rut_sees_virgin_soil_bitwise_the_single_wheel(slave_factory):
    z = R - ref.evaluate_load(P, R, B, W, I, 0.0)["sinkage"]
    # wheel 2 on its own line 0.5 m to the left, starting ahead: neither meets the other's rut
    a, b = (lambda s: line(1, 0.4, 0.0, z, s)), (lambda s: line(2, 0.7, 0.5, z - 0.002, s))
    both = slave_factory().init(params={**BEKKER_WS, "wheels": 2}, inputs={**a(0), **b(0)})
    rows = run(both, [a, b], 60, wheel_names(1) + wheel_names(2))
    for k, p in ((1, a), (2, b)):
        one_path = lambda s, p=p, k=k: {n.replace(f"wheel[{k}].", "wheel[1]."): x for n, x in p(s).items()}
        one = slave_factory().init(params=BEKKER_WS, inputs=one_path(0))
        alone = run(one, [one_path], 60, wheel_names(1))
        assert bits([{n: r[n.replace("wheel[1].", f"wheel[{k}].")] for n in wheel_names(1)} for r in rows]) == bits(alone)
    assert abs(rows[-1]["wheel[1].wheel_load.force.z"] - W) < 1e-6 * W


@pytest.mark.parametrize("rear_load", [1.0, 0.5])
def test_bekker_rear_wheel_in_the_front_wheels_rut_reloads_it_and_sinks_less_additional_depth(slave_factory, rear_load):
    """Front wheel 0.8 m ahead at the depth where it carries W; the rear one, in line, at the
    depth where the rut law says it carries rear_load W. Its load is checked where it runs in the
    rut, against a wheel at the same depth on virgin soil."""
    zf = ref.evaluate_load(P, R, B, W, I, 0.0)["sinkage"]
    zr = depth_for(rear_load * W, zf)
    pf = k_bekker() * zf ** P["n"]
    surface = zf - pf / (AU * zf)           # the rut's surface after the elastic rebound
    front, rear = (lambda s: line(1, 1.2, 0.0, R - zf, s)), (lambda s: line(2, 0.4, 0.0, R - zr, s))
    virgin = lambda s: line(3, 0.4, 1.0, R - zr, s)   # wheel 3: the rear one's twin beside the rut
    s = slave_factory().init(params={**BEKKER_WS, "wheels": 3}, inputs={**front(0), **rear(0), **virgin(0)})
    rows = run(s, [front, rear, virgin], 400, wheel_names(1) + wheel_names(2) + wheel_names(3))
    for r in rows[10:]:
        assert abs(r["wheel[1].wheel_load.force.z"] - W) < 1e-6 * W
    # the rear wheel's patch lies wholly in the rut once it is 0.8 m + a patch length on
    inside = [r for k, r in enumerate(rows) if 0.4 + 0.4 * k * H > 1.2 + 0.2]
    assert len(inside) > 50
    for r in inside:
        got = r["wheel[2].wheel_load.force.z"]
        assert abs(got - rear_load * W) < 1e-6 * W, got
        assert r["wheel[2].sinkage"] == pytest.approx(zr, abs=1e-12)
    # additional sinkage below the rut's surface is less than the front wheel's into virgin soil
    assert zr - surface < zf
    if rear_load == 1.0:
        # the same load: it reloads to the rut's depth and no further, the total rut as deep as the front's
        assert zr == pytest.approx(zf, abs=1e-9)
        assert zr - surface == pytest.approx(pf / (AU * zf), rel=1e-6)
    else:
        # lighter: it rides in the rut, deeper than it would sink in virgin soil
        zv = ref.evaluate_load(P, R, B, rear_load * W, I, 0.0)["sinkage"]
        assert surface < zr < zf and zr > zv
        assert inside[-1]["wheel[3].wheel_load.force.z"] > 1.05 * rear_load * W
        # before the rut, it was on virgin soil at that depth: it carried more
        assert rows[5]["wheel[2].wheel_load.force.z"] == pytest.approx(inside[-1]["wheel[3].wheel_load.force.z"], rel=1e-12)


def test_bekker_rut_is_forgotten_once_its_wheel_has_travelled_rut_keep_further(slave_factory):
    """The rear wheel 0.8 m behind, 2 mm higher: in the rut (kept 20 m) it carries less than
    alone; with bekker.rut_keep = 0.5 m the rut is gone before it arrives: bitwise alone."""
    zf = R - ref.evaluate_load(P, R, B, W, I, 0.0)["sinkage"]
    front, rear = (lambda s: line(1, 1.2, 0.0, zf, s)), (lambda s: line(2, 0.4, 0.0, zf + 0.002, s))
    alone_path = lambda s: {n.replace("wheel[2].", "wheel[1]."): x for n, x in rear(s).items()}
    alone = run(slave_factory().init(params=BEKKER_WS, inputs=alone_path(0)), [alone_path], 400, wheel_names(1))
    for keep, forgotten in ((20.0, False), (0.5, True)):
        s = slave_factory().init(params={**BEKKER_WS, "wheels": 2, "bekker.rut_keep": keep},
                                 inputs={**front(0), **rear(0)})
        rows = run(s, [front, rear], 400, wheel_names(1) + wheel_names(2))
        got = [{n: r[n.replace("wheel[1].", "wheel[2].")] for n in wheel_names(1)} for r in rows]
        late = slice(360, 400)   # the rear wheel 1.44-1.6 m on, in the front one's track
        if forgotten:
            assert bits(got[late]) == bits(alone[late])
        else:
            assert all(g["wheel[1].wheel_load.force.z"] < a["wheel[1].wheel_load.force.z"]
                       for g, a in zip(got[late], alone[late]))


def test_bekker_two_wheels_rollback_and_serialization_are_bitwise(slave_factory):
    zf = R - ref.evaluate_load(P, R, B, W, I, 0.0)["sinkage"]
    front = lambda s: line(1, 0.9, 0.0, zf, s)

    def weaving(k, y0):
        return lambda s: state(k, [0.4 + 0.4 * s * H, y0 + 0.01 * math.sin(0.1 * s), zf + 0.002],
                               0.0, [0.4, 0.1 * 0.01 / H * math.cos(0.1 * s), 0.0], speeds(I, 0.0)[1])

    rear, twin = weaving(2, 0.0), weaving(3, 1.0)   # the twin weaves beside the rut
    keys = wheel_names(1) + wheel_names(2) + wheel_names(3)
    params = {**BEKKER_WS, "wheels": 3}
    a = slave_factory().init(params=params, inputs={**front(0), **rear(0), **twin(0)})
    run(a, [front, rear, twin], 150, keys)
    st = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(st)
    t0 = a.time
    shifted = [lambda s, p=p: p(s + 150) for p in (front, rear, twin)]
    first = run(a, shifted, 150, keys)
    # the rear wheel runs in the rut: it carries less than its twin on virgin soil
    assert all(r["wheel[2].wheel_load.force.z"] < r["wheel[3].wheel_load.force.z"] for r in first[10:])
    a.fmu.setFMUstate(st)
    a.time = t0
    assert bits(run(a, shifted, 150, keys)) == bits(first)
    b = slave_factory().init(params=params, inputs={**front(0), **rear(0), **twin(0)})
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    b.time = t0
    assert bits(run(b, shifted, 150, keys)) == bits(first)


def test_a_second_wheels_bad_state_is_refused_naming_it(slave_factory):
    z = R - 0.03
    s = slave_factory().init(params={**BEKKER_WS, "wheels": 2},
                             inputs={**line(1, 0.4, 0.0, z, 0), **line(2, 0.4, 1.0, z, 0)})
    bad = line(2, 0.4, 1.0, z, 1)
    bad["wheel[2].wheel_state.rot.e0"] = 2.0
    s.set(**{**line(1, 0.4, 0.0, z, 1), **bad})
    expect_error(s, s.step, H, contains=("wheel[2].wheel_state.rot", "norm 2"))


# --- DEM: several wheels in one soil ----------------------------------------------------

def test_dem_two_wheels_in_line_each_carry_load_and_the_rear_meets_the_rut(unzipdir, md, bed_cache):
    """Two wheels in line at the same height on the preview scene: both carry load; the rear one,
    in the soil the front one pressed down, meets less of it than it does alone on the same path.

    Until 2026-12-18 the test compared the rear wheel with the front one in the same run: 221.7
    against 224.7 N, a difference far inside what one perturbation of the run moves (the
    single-precision pair law read 294.8 against 274.1 N). The front rolls over other soil than
    the rear, so the two do not isolate the rut. The same rear wheel alone on the same path is the
    control: 418.0 N before that change, 388.6 N after, against 221.7 and 294.8 N behind the front
    (means over the last 0.4 s)."""
    zc = R - 0.02
    v, omega = speeds(0.2, 0.0, 0.4)
    settle = 0.15

    def path(k, x0):
        def p(s):
            t = s * H
            d = v * max(0.0, t - settle)
            vel = [v, 0.0, 0.0] if t >= settle - 1e-12 else [0.0, 0.0, 0.0]
            return state(k, [x0 + d, 0.0, zc], 0.0, vel, omega if t >= settle - 1e-12 else 0.0)
        return p

    n = int(round((settle + 0.9 / v) / H))

    def mean_loads(paths):
        k = len(paths)
        s = Slave(unzipdir, md, name=f"line{k}").init(
            params={**dem_params(bed_cache, kinematics=2), "dem.fidelity": 2, "dem.patch": 2, "wheels": k},
            inputs={name: x for p in paths for name, x in p(0).items()})
        rows = run(s, paths, n, [x for j in range(1, k + 1) for x in wheel_names(j)])
        s.free()
        last = rows[-int(0.4 / H):]
        f = [[r[f"wheel[{j}].wheel_load.force.z"] for r in last] for j in range(1, k + 1)]
        assert all(math.isfinite(x) for fj in f for x in fj)
        return [sum(fj) / len(fj) for fj in f]

    f1, f2 = mean_loads([path(1, 1.0), path(2, 0.35)])
    (alone,) = mean_loads([path(1, 0.35)])
    assert f1 > 100.0 and f2 > 0.0, (f1, f2)
    assert f2 < alone, f"the rear wheel carries {f2:.1f} N behind the front one and {alone:.1f} N alone"
