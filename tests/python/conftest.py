"""Shared fixtures of the fmpy-driven FMU tests.

* ``fmu_path`` (session): builds the FMU once with ``cargo run --release --bin
  package-fmu`` (honouring ``CARGO_TARGET_DIR``, default ``./target``) and yields
  the path of ``WheelSoil.fmu``. Set ``WHEELSOIL_FMU`` to test an FMU packaged
  elsewhere without building.
* ``unzipdir``, ``md``, ``vr``: the extracted FMU, its model description and a
  name -> value reference map.
* ``Slave``: a small wrapper of fmpy's ``FMU2Slave`` whose logger callback
  captures every message (``slave.log``) instead of printing it.

Logger callbacks. fmpy's native logger proxy (``addLoggerProxy``) keeps ONE
global pointer to the last Python logger it was given; when that callback is
garbage-collected and another FMU logs, the process crashes. These tests never
use the proxy: the callback below is declared with the sixth (first variadic)
argument as a ``char *``, which is where the FMU passes the message (it always
logs with the format ``"%s"``; on x86-64 and AArch64 Linux the first variadic
pointer argument travels in the same register as a sixth fixed one). Every
callback object is kept in the module-level list ``KEEP_ALIVE`` for the life of
the process. Tests that go through ``simulate_fmu`` never pass ``logger=``.
"""

import ctypes
import os
import pathlib
import subprocess
import sys

import fmpy
import pytest
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

#: Logger callbacks and callback structs, kept alive for the whole process.
KEEP_ALIVE = []

#: The FMU's logger signature with the message of the "%s" format as a 6th argument.
LOGGER6 = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                           ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p)

_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def target_dir():
    t = os.environ.get("CARGO_TARGET_DIR")
    if not t:
        return ROOT / "target"
    p = pathlib.Path(t)
    return p if p.is_absolute() else ROOT / p


@pytest.fixture(scope="session")
def fmu_path():
    pre = os.environ.get("WHEELSOIL_FMU")
    if pre:
        assert os.path.isfile(pre), pre
        yield pre
        return
    subprocess.run(["cargo", "run", "--release", "--bin", "package-fmu"], cwd=ROOT, check=True)
    p = target_dir() / "fmu" / "WheelSoil.fmu"
    assert p.is_file(), f"{p} was not written"
    yield str(p)


@pytest.fixture(scope="session")
def unzipdir(fmu_path, tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    fmpy.extract(fmu_path, unzipdir=str(d))
    return str(d)


@pytest.fixture(scope="session")
def md(fmu_path):
    return fmpy.read_model_description(fmu_path)


@pytest.fixture(scope="session")
def vr(md):
    return {v.name: v.valueReference for v in md.modelVariables}


class LogRecord:
    __slots__ = ("instance", "status", "category", "fmt", "message")

    def __init__(self, instance, status, category, fmt, message):
        self.instance, self.status, self.category, self.fmt, self.message = (
            instance, status, category, fmt, message)

    def __repr__(self):
        return f"[{self.status} {self.category}] {self.message}"


class Log:
    """Messages one instance logged."""

    def __init__(self):
        self.records = []

    def clear(self):
        self.records.clear()

    def messages(self, status=None):
        return [r.message for r in self.records if status is None or r.status == status]

    def errors(self):
        return self.messages(3)

    def text(self):
        return "\n".join(self.messages())


def make_callbacks(log):
    """An fmi2CallbackFunctions whose logger appends to ``log``; kept alive forever."""

    def logger(env, name, status, category, fmt, arg):
        def dec(b):
            return b.decode("utf-8", "replace") if b is not None else None

        fmt_s = dec(fmt)
        # The FMU always logs through "%s"; anything else would mean the message
        # was passed as the format (and the 6th argument is garbage).
        message = dec(arg) if fmt_s == "%s" else fmt_s
        log.records.append(LogRecord(dec(name), status, dec(category), fmt_s, message))

    cb6 = LOGGER6(logger)
    cbs = fmi2CallbackFunctions()
    cbs.logger = ctypes.cast(cb6, fmi2CallbackLoggerTYPE)
    cbs.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
    cbs.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
    cbs.componentEnvironment = None
    KEEP_ALIVE.extend([logger, cb6, cbs])
    return cbs


def set_values(fmu, md, values):
    """Set {name: value} through the setter of each variable's type."""
    by_name = {v.name: v for v in md.modelVariables}
    for name, value in values.items():
        v = by_name[name]
        if v.type == "Real":
            fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            fmu.setString([v.valueReference], [str(value)])


class Slave:
    """An FMU2Slave with a capturing logger and name-based access."""

    def __init__(self, unzipdir, md, name="wheel", logging_on=False, guid=None):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.log = Log()
        self.fmu = FMU2Slave(guid=md.guid if guid is None else guid, unzipDirectory=unzipdir,
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)
        self.callbacks = make_callbacks(self.log)
        self.fmu.instantiate(callbacks=self.callbacks, loggingOn=logging_on)
        self.time = 0.0

    def init(self, params=None, inputs=None, start=0.0, stop=None):
        self.fmu.setupExperiment(startTime=start, stopTime=stop)
        self.fmu.enterInitializationMode()
        set_values(self.fmu, self.md, params or {})
        set_values(self.fmu, self.md, inputs or {})
        self.fmu.exitInitializationMode()
        self.time = start
        return self

    def set(self, **values):
        set_values(self.fmu, self.md, {k.replace("__", "."): v for k, v in values.items()})

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def getd(self, names):
        return dict(zip(names, self.get(*names)))

    def step(self, h, no_prior=False):
        self.fmu.doStep(self.time, h, noSetFMUStatePriorToCurrentPoint=no_prior)
        self.time += h

    def free(self):
        self.fmu.freeInstance()


@pytest.fixture
def slave_factory(unzipdir, md):
    made = []

    def make(**kw):
        s = Slave(unzipdir, md, **kw)
        made.append(s)
        return s

    yield make
    for s in made:
        try:
            s.fmu.terminate()
        except Exception:
            pass
        s.free()


# --- the independent reference and how FMU outputs map onto it -------------

import math  # noqa: E402

import bekker_ref as ref  # noqa: E402

R = ref.WHEEL_RADIUS
B = ref.WHEEL_WIDTH
W = ref.WHEEL_LOAD
OMEGA = 0.0976 / R

#: FMU output -> (bekker_ref field, scale below which the tolerance is absolute).
OUT_MAP = {
    "Fx": ("fx", 1.0), "Fy": ("fy", 1.0), "Fz": ("fz", 1.0), "My": ("my", 1.0),
    "drawbar_pull": ("drawbar_pull", 1.0), "side_force": ("side_force", 1.0),
    "gross_traction": ("gross_traction", 1.0), "gross_traction_eq16": ("gross_traction", 1.0),
    "sinkage": ("sinkage", 1e-3), "slip_ratio": ("slip", 1e-3), "entry_angle": ("entry_angle", 1e-3),
}
OUTPUTS = list(OUT_MAP) + ["Mx", "Mz"]


def slip_of(v, omega, beta, r=R):
    """Slip ratio i = 1 - v cos(beta) / (omega r) (docs/conventions.md)."""
    return 1.0 - v * math.cos(beta) / (omega * r)


def v_for_slip(i, beta, omega=OMEGA, r=R):
    return (1.0 - i) * omega * r / math.cos(beta)


def check_outputs(got, want, rtol=1e-9, where="", keys=None):
    """Compare FMU outputs {name: value} with a bekker_ref dict; returns the worst ratio."""
    worst = 0.0
    for name in keys or OUTPUTS:
        g = got[name]
        if name in ("Mx", "Mz"):
            assert g == 0.0, f"{where}: {name} = {g}, not modelled so 0"
            continue
        field, scale = OUT_MAP[name]
        e = want[field]
        err = abs(g - e) / max(abs(e), scale)
        assert err <= rtol, f"{where}: {name} = {g!r}, reference {e!r} (rel. error {err:.3g})"
        worst = max(worst, err)
    return worst


# --- error expectations -------------------------------------------------------

from fmpy.fmi1 import FMICallException  # noqa: E402

FMI2_ERROR = 3


def expect_error(slave, fn, *args, contains=(), **kw):
    """Call fn(*args); it must raise FMICallException with status fmi2Error and
    log an error whose text contains every string of ``contains``. Returns that text."""
    slave.log.clear()
    with pytest.raises(FMICallException) as exc:
        fn(*args, **kw)
    assert exc.value.status == FMI2_ERROR, f"status {exc.value.status}, expected fmi2Error"
    errors = slave.log.errors()
    assert errors, f"no error was logged for {getattr(fn, '__name__', fn)}"
    text = "\n".join(errors)
    for c in contains:
        assert c in text, f"{c!r} not in the logged error {text!r}"
    return text


def step_and_check(slave, v, omega, beta, material="1311", load=W, h=1e-3, rtol=1e-9):
    """Set the inputs, do one step, compare all outputs with the reference."""
    slave.set(v_travel=v, omega=omega, slip_angle=beta)
    slave.step(h)
    got = slave.getd(OUTPUTS)
    want = ref.evaluate_load(ref.PRESETS[material], R, B, load, slip_of(v, omega, beta), beta)
    check_outputs(got, want, rtol=rtol, where=f"{slave.fmu.instanceName} t={slave.time}")
    return got
