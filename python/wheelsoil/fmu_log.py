"""fmi2 callbacks whose logger collects the FMU's messages, for masters that drive
``FMU2Slave`` directly (the sweep runner, the quarter car, the vehicle on sand).

The callback objects are kept alive for the life of the process: fmpy crashed when a
logger callback was freed while another FMU was loaded in the same process."""

import ctypes

from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

__all__ = ["callbacks"]

_LOGGER6 = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int,
                            ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p)
_KEEP = []
_libc = ctypes.CDLL(None)
_libc.calloc.restype = ctypes.c_void_p
_libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_libc.free.argtypes = [ctypes.c_void_p]


def callbacks(records):
    """fmi2CallbackFunctions whose logger appends (status, message) to the list `records`.
    The FMU always logs through the format "%s", so the message is the first variadic
    (sixth) argument; any other format is taken as the message itself."""

    def logger(env, name, status, category, fmt, arg):
        msg = arg if fmt == b"%s" else fmt
        records.append((int(status), (msg or b"").decode("utf-8", "replace")))

    cb = _LOGGER6(logger)
    cbs = fmi2CallbackFunctions()
    cbs.logger = ctypes.cast(cb, fmi2CallbackLoggerTYPE)
    cbs.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_libc.calloc)
    cbs.freeMemory = fmi2CallbackFreeMemoryTYPE(_libc.free)
    cbs.componentEnvironment = None
    _KEEP.extend([logger, cb, cbs])
    return cbs
