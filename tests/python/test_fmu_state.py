"""FMU state (get/set, serialize/deserialize), communication steps, several
instances, reset and the status calls."""

import ctypes
import math
import struct
import threading

import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

from conftest import (B, OMEGA, OUTPUTS, R, W, Slave, check_outputs, expect_error, ref, slip_of,
                      step_and_check, v_for_slip)

DEG = math.pi / 180.0


def inputs(k):
    """A varying input sequence: slip and side slip both move every step."""
    i = -0.05 + 0.55 * ((k * 0.37) % 1.0)
    beta = (k % 4) * 4.0 * DEG
    return v_for_slip(i, beta), OMEGA, beta


def run(slave, ks, h=1e-3, no_prior=False):
    """Step with inputs(k) for k in ks; returns the output rows as raw bytes."""
    rows = []
    for k in ks:
        v, w, b = inputs(k)
        slave.set(v_travel=v, omega=w, slip_angle=b)
        slave.step(h, no_prior=no_prior)
        rows.append(struct.pack(f"{len(OUTPUTS)}d", *slave.get(*OUTPUTS)))
    return rows


def test_get_set_state_rollback_reproduces_outputs_bitwise(slave_factory):
    s = slave_factory().init()
    run(s, range(10))
    t0 = s.time
    state = s.fmu.getFMUstate()
    first = run(s, range(10, 40))
    t_end = s.time
    s.fmu.setFMUstate(state)
    s.time = t0
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == t0
    assert run(s, range(10, 40)) == first
    assert s.time == t_end
    # the state can be used again, and updated in place
    s.fmu.setFMUstate(state)
    s.time = t0
    assert run(s, range(10, 20)) == first[:10]
    s.fmu.fmi2GetFMUstate(s.fmu.component, ctypes.byref(state))  # update in place
    t1 = s.time
    later = run(s, range(20, 30))
    s.fmu.setFMUstate(state)
    s.time = t1
    assert run(s, range(20, 30)) == later == first[10:20]
    s.fmu.freeFMUstate(state)


def test_rollback_after_no_set_prior_steps_is_restored_bitwise_with_a_warning(slave_factory):
    """fmpy's doStep passes noSetFMUStatePriorToCurrentPoint = True by default; the
    common rollback (get state, step, set state) must still work. The FMU restores
    an older state exactly and logs a warning naming the flag (issue 11)."""
    s = slave_factory(logging_on=True).init()
    run(s, range(3))
    old = s.fmu.getFMUstate()
    t_old = s.time
    ref_rows = run(s, range(3, 8), no_prior=True)       # fmpy's default: a promise
    s.log.clear()
    s.fmu.setFMUstate(old)                               # no exception: fmi2OK
    s.time = t_old
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == t_old
    warnings = s.log.messages(1)
    assert any("noSetFMUStatePriorToCurrentPoint" in m for m in warnings), s.log.records
    # bitwise the same steps again, with the flag as fmpy sets it
    assert run(s, range(3, 8), no_prior=True) == ref_rows
    # a restore to a point no promise covers logs nothing
    here = s.fmu.getFMUstate()
    t_here = s.time
    row = run(s, range(8, 9), no_prior=False)
    s.log.clear()
    s.fmu.setFMUstate(here)
    s.time = t_here
    assert not any("noSetFMUStatePriorToCurrentPoint" in m for m in s.log.messages())
    assert run(s, range(8, 9)) == row
    s.fmu.freeFMUstate(old)
    s.fmu.freeFMUstate(here)


def test_serialized_state_into_a_fresh_instance_reproduces_outputs_bitwise(slave_factory):
    a = slave_factory(name="a").init(params={"material": "1111", "wheel.load": 700.0})
    run(a, range(7))
    t0 = a.time
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    first = run(a, range(7, 30))
    b = slave_factory(name="b")            # only instantiated
    st = b.fmu.deSerializeFMUstate(blob)
    b.fmu.setFMUstate(st)
    b.time = t0
    assert run(b, range(7, 30)) == first
    # its parameters came with the state
    assert b.get("wheel.load") == [700.0]
    assert b.fmu.getString([b.vr["material"]]) == [b"1111"]
    # and its state serialises to the same bytes
    assert b.fmu.serializeFMUstate(st) == blob


def _blob(slave):
    return slave.fmu.serializeFMUstate(slave.fmu.getFMUstate())


def fnv1a(data):
    h = 0xcbf29ce484222325
    for x in data:
        h ^= x
        h = (h * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def reseal(blob):
    """Recompute the checksum of a (modified) blob."""
    body = blob[:-8]
    return body + struct.pack("<Q", fnv1a(body))


# Layout (src/io/container.rs): magic 8, kind 8, version u32 at 16, GUID length u32 at 20,
# GUID at 24, payload length u64, payload, checksum u64.
VERSION_AT = 16


def payload_offset(blob):
    glen = struct.unpack_from("<I", blob, 20)[0]
    return 24 + glen + 8


@pytest.mark.parametrize("damage, message", [
    ("flip", "checksum"),
    ("truncate", "bytes"),
    ("truncate_header", "truncated"),
    ("version", "format version"),
    ("magic", "magic"),
    ("guid", "belongs to FMU"),
    ("garbage", "magic"),
    ("empty", "truncated"),
    ("extend", "bytes"),
    ("payload", "corrupt"),
])
def test_damaged_blob_is_refused_and_the_instance_keeps_working(slave_factory, damage, message):
    s = slave_factory().init()
    run(s, range(3))
    blob = bytearray(_blob(s))
    if damage == "flip":
        blob[len(blob) // 2] ^= 0x01
    elif damage == "truncate":
        blob = blob[:-9]
    elif damage == "truncate_header":
        blob = blob[:10]
    elif damage == "version":
        # One past the version written (a fixed value broke when the format moved to it).
        blob[VERSION_AT] = (blob[VERSION_AT] + 1) % 256
    elif damage == "magic":
        blob[0] ^= 0xFF
    elif damage == "guid":
        blob[25] = ord("0") if blob[25] != ord("0") else ord("1")
        blob = bytearray(reseal(bytes(blob)))
    elif damage == "garbage":
        blob = bytearray(np.random.default_rng(1).integers(0, 256, 500, dtype=np.uint8).tobytes())
    elif damage == "empty":
        blob = bytearray()
    elif damage == "extend":
        blob = blob + b"\0" * 16
    elif damage == "payload":
        # valid checksum, payload cut in the middle of the values (length fields fixed up)
        off = payload_offset(blob)
        body = bytes(blob[off:-8])[:40]
        head = bytes(blob[:off - 8]) + struct.pack("<Q", len(body))
        blob = bytearray(reseal(head + body + b"\0" * 8))
    expect_error(s, s.fmu.deSerializeFMUstate, bytes(blob),
                 contains=["fmi2DeSerializeFMUstate", message])
    step_and_check(s, *inputs(5))


def test_state_blob_with_a_state_machine_outside_the_live_states_is_refused(slave_factory):
    """Regression: a blob whose call-sequence state is StartAndEnd (index 0) or
    StepInProgress (6) was accepted and, once set, left the instance where no
    call (not even fmi2Reset) was allowed."""
    s = slave_factory().init()
    run(s, range(3))
    blob = _blob(s)
    off = payload_offset(blob)
    # bincode of Snapshot: time (f64), then the machine index (u8)
    assert blob[off + 8] == 5  # StepComplete
    for bad in (0, 6, 11, 200):
        b = bytearray(blob)
        b[off + 8] = bad
        expect_error(s, s.fmu.deSerializeFMUstate, reseal(bytes(b)),
                     contains=["fmi2DeSerializeFMUstate", "call-sequence state"])
    step_and_check(s, *inputs(4))
    s.fmu.reset()


def test_state_of_another_instance_is_refused(slave_factory):
    a = slave_factory(name="a").init()
    b = slave_factory(name="b").init()
    st = a.fmu.getFMUstate()
    expect_error(b, b.fmu.setFMUstate, st, contains=["fmi2SetFMUstate", "not an FMU state of this instance"])
    step_and_check(b, *inputs(1))


def test_variable_step_sizes_match_the_equations(slave_factory):
    s = slave_factory().init(stop=2.0)
    hs = [1e-3, 7e-3, 0.05] * 12
    for k, h in enumerate(hs):
        step_and_check(s, *inputs(k), h=h)
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(sum(hs), rel=1e-12)


def test_wrong_communication_point_and_bad_step_sizes_are_errors(slave_factory):
    s = slave_factory().init(stop=1.0)
    step_and_check(s, *inputs(0))
    t = s.time
    for tt, h in [(t + 0.5, 1e-3), (t - 1e-3, 1e-3), (0.0, 1e-3), (math.nan, 1e-3)]:
        expect_error(s, s.fmu.doStep, tt, h, contains=["fmi2DoStep", "currentCommunicationPoint"])
    for h in [0.0, -1e-3, math.nan, math.inf]:
        expect_error(s, s.fmu.doStep, t, h, contains=["fmi2DoStep", "communicationStepSize"])
    expect_error(s, s.fmu.doStep, t, 2.0, contains=["fmi2DoStep", "stopTime"])
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == t
    step_and_check(s, *inputs(1))
    # a start time other than 0 is honoured
    s.fmu.reset()
    s.init(start=10.0)
    expect_error(s, s.fmu.doStep, 0.0, 1e-3, contains=["currentCommunicationPoint"])
    step_and_check(s, *inputs(2))
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == 10.0 + 1e-3


def test_two_instances_with_different_parameters_stepped_alternately(slave_factory):
    a = slave_factory(name="a").init(params={"material": "1311"})
    b = slave_factory(name="b").init(params={"material": "1111", "wheel.load": 450.0})
    for k in range(40):
        step_and_check(a, *inputs(k), material="1311", load=W)
        step_and_check(b, *inputs(k + 7), material="1111", load=450.0)
    # freeing one leaves the other intact
    a.fmu.terminate()
    step_and_check(b, *inputs(99), material="1111", load=450.0)


def test_reset_returns_to_start_values_and_initializes_again(slave_factory, md):
    s = slave_factory()
    start = {v.name: v.start for v in md.modelVariables if v.start is not None}
    s.init(params={"material": "1311", "bekker.source": 2, "bekker.n": 1.3, "wheel.load": 300.0, "output.filter_window": 0.1})
    for k in range(5):
        s.set(v_travel=inputs(k)[0], omega=OMEGA, slip_angle=inputs(k)[2])
        s.step(1e-3)
    s.fmu.reset()
    # back to the start values
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    for n in ["wheel.load", "bekker.n", "output.filter_window", "v_travel", "omega", "slip_angle"]:
        assert s.get(n) == [float(start[n])], n
    assert s.fmu.getString([s.vr["material"]]) == [start["material"].encode()]
    # initialize again with other parameters: a pure 1111 preset (bekker.n of the
    # first run is forgotten) at another load, stepped from t = 0 again
    s.set(material="1111", wheel__load=650.0)
    s.fmu.exitInitializationMode()
    s.time = 0.0
    for k in range(5):
        step_and_check(s, *inputs(k), material="1111", load=650.0)
    # reset works from the terminated state too
    s.fmu.terminate()
    s.fmu.reset()
    s.init()
    step_and_check(s, *inputs(0))


def test_status_functions(slave_factory):
    s = slave_factory().init()
    for k in range(3):
        step_and_check(s, *inputs(k))
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == s.time
    assert s.fmu.getBooleanStatus(fmi2Terminated) is False
    expect_error(s, s.fmu.getRealStatus, fmi2Terminated, contains=["fmi2GetRealStatus"])
    expect_error(s, s.fmu.getStatus, 0, contains=["fmi2GetStatus"])
    expect_error(s, s.fmu.getIntegerStatus, 0, contains=["fmi2GetIntegerStatus"])
    expect_error(s, s.fmu.getStringStatus, 1, contains=["fmi2GetStringStatus"])
    step_and_check(s, *inputs(3))


def test_unsupported_functions_return_error(slave_factory):
    s = slave_factory().init()
    step_and_check(s, *inputs(0))
    expect_error(s, s.fmu.getDirectionalDerivative, [s.vr["Fx"]], [s.vr["v_travel"]], [1.0],
                 contains=["fmi2GetDirectionalDerivative", "not supported"])
    expect_error(s, s.fmu.setRealInputDerivatives, [s.vr["v_travel"]], [1], [0.0],
                 contains=["fmi2SetRealInputDerivatives", "not supported"])
    expect_error(s, s.fmu.getRealOutputDerivatives, [s.vr["Fx"]], [1],
                 contains=["fmi2GetRealOutputDerivatives", "not supported"])
    # steps are synchronous: there is never a step to cancel
    expect_error(s, s.fmu.cancelStep, contains=["fmi2CancelStep"])
    step_and_check(s, *inputs(1))


def test_two_instances_stepped_from_two_threads_match_serial(unzipdir, md):
    n = 3000
    params = [({"material": "1311"}, 0), ({"material": "1111", "wheel.load": 600.0}, 11)]

    def work(p, off, out):
        s = Slave(unzipdir, md, name=f"thread{off}").init(params=p)
        out.extend(run(s, range(off, off + n)))
        s.fmu.terminate()
        s.free()

    serial = []
    for p, off in params:
        rows = []
        work(p, off, rows)
        serial.append(rows)
    par = [[], []]
    threads = [threading.Thread(target=work, args=(p, off, par[j])) for j, (p, off) in enumerate(params)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert par[0] == serial[0]
    assert par[1] == serial[1]
    # and they are what the equations give
    for j, (p, off) in enumerate(params):
        for k in (0, n // 2, n - 1):
            v, w, beta = inputs(off + k)
            got = dict(zip(OUTPUTS, struct.unpack(f"{len(OUTPUTS)}d", par[j][k])))
            want = ref.evaluate_load(ref.PRESETS[p["material"]], R, B, p.get("wheel.load", W),
                                     slip_of(v, w, beta), beta)
            check_outputs(got, want)
