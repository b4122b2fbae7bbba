"""fmi2Instantiate through the C function itself (ctypes): the NULL cases with
their logged reason, and fmuResourceLocation as a file: URI in its forms."""

import ctypes
import os
import pathlib
import shutil
import urllib.parse

import pytest

from conftest import Log, Slave, make_callbacks, step_and_check, v_for_slip, OMEGA

CO_SIMULATION, MODEL_EXCHANGE = 1, 0


@pytest.fixture(scope="module")
def lib(unzipdir, md):
    path = os.path.join(unzipdir, "binaries", "linux64", md.coSimulation.modelIdentifier + ".so")
    dll = ctypes.CDLL(path)
    dll.fmi2Instantiate.restype = ctypes.c_void_p
    dll.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    dll.fmi2FreeInstance.argtypes = [ctypes.c_void_p]
    dll.fmi2FreeInstance.restype = None
    for f in ["fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
              "fmi2DoStep", "fmi2Terminate"]:
        getattr(dll, f).restype = ctypes.c_int
    dll.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double,
                                        ctypes.c_double, ctypes.c_int, ctypes.c_double]
    dll.fmi2EnterInitializationMode.argtypes = [ctypes.c_void_p]
    dll.fmi2ExitInitializationMode.argtypes = [ctypes.c_void_p]
    dll.fmi2DoStep.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    dll.fmi2Terminate.argtypes = [ctypes.c_void_p]
    return dll


def instantiate(lib, name=b"w", kind=CO_SIMULATION, guid=None, resources=None, md=None,
                callbacks=True, logging_on=1):
    log = Log()
    cbs = ctypes.byref(make_callbacks(log)) if callbacks else None
    c = lib.fmi2Instantiate(name, kind, guid if guid is not None else md.guid.encode(),
                            resources, cbs, 0, logging_on)
    return c, log


def run_a_step(lib, c):
    assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert lib.fmi2EnterInitializationMode(c) == 0
    assert lib.fmi2ExitInitializationMode(c) == 0
    assert lib.fmi2DoStep(c, 0.0, 1e-3, 1) == 0
    assert lib.fmi2Terminate(c) == 0


def test_valid_instantiation_through_ctypes(lib, md, unzipdir):
    uri = pathlib.Path(unzipdir, "resources").as_uri().encode()
    c, log = instantiate(lib, md=md, resources=uri)
    assert c
    assert log.errors() == [] and not [m for m in log.messages(1)]
    run_a_step(lib, c)
    lib.fmi2FreeInstance(c)


def test_model_exchange_is_refused(lib, md):
    c, log = instantiate(lib, kind=MODEL_EXCHANGE, md=md)
    assert not c
    assert any("Co-Simulation only" in m for m in log.errors()), log.records


def test_wrong_guid_is_refused(lib, md):
    c, log = instantiate(lib, guid=b"{00000000-0000-0000-0000-000000000000}", md=md)
    assert not c
    assert any("GUID" in m and md.guid in m for m in log.errors()), log.records


def test_wrong_guid_through_fmpy_raises(unzipdir, md):
    with pytest.raises(Exception, match="Failed to instantiate"):
        Slave(unzipdir, md, guid="{not-the-guid}")


@pytest.mark.parametrize("name", [b"", None])
def test_empty_instance_name_is_refused(lib, md, name):
    c, log = instantiate(lib, name=name, md=md)
    assert not c
    assert any("instanceName" in m for m in log.errors()), log.records


def test_null_callbacks_are_refused(lib, md):
    c, _ = instantiate(lib, md=md, callbacks=False)
    assert not c


def test_null_component_is_an_error_not_a_crash(lib):
    assert lib.fmi2DoStep(None, 0.0, 1e-3, 1) == 3
    assert lib.fmi2Terminate(None) == 3
    lib.fmi2FreeInstance(None)


@pytest.fixture(scope="module")
def spaced_copy(unzipdir, tmp_path_factory):
    """The extracted FMU in a folder whose name needs percent-encoding."""
    d = tmp_path_factory.mktemp("uri") / "a folder with spaces %41nd \u00fcmlaut #1"
    shutil.copytree(unzipdir, d)
    return d


@pytest.fixture(scope="module")
def plain_spaced_copy(unzipdir, tmp_path_factory):
    d = tmp_path_factory.mktemp("uri") / "plain folder with spaces"
    shutil.copytree(unzipdir, d)
    return d


def uri_forms(folder):
    res = pathlib.Path(folder, "resources")
    quoted = urllib.parse.quote(str(res))
    return {
        "pathlib": res.as_uri(),                 # file:///...%20...
        "no_authority": "file:" + quoted,         # file:/...
        "localhost": "file://localhost" + quoted,
        "host": "file://some-host" + quoted,
        "trailing_slash": res.as_uri() + "/",
        "lower_hex": "file://" + quoted.replace("%C3%BC", "%c3%bc"),
    }


@pytest.mark.parametrize("form", ["pathlib", "no_authority", "localhost", "host", "trailing_slash",
                                  "lower_hex"])
def test_resource_location_forms_are_accepted(lib, md, spaced_copy, form):
    uri = uri_forms(spaced_copy)[form]
    c, log = instantiate(lib, md=md, resources=uri.encode())
    assert c
    # a location it could not decode to an existing folder would be warned about
    assert log.messages(1) == [], log.records
    assert log.errors() == []
    run_a_step(lib, c)
    lib.fmi2FreeInstance(c)


def test_unencoded_spaces_in_resource_location_are_accepted(lib, md, plain_spaced_copy):
    uri = "file://" + str(pathlib.Path(plain_spaced_copy, "resources"))
    c, log = instantiate(lib, md=md, resources=uri.encode())
    assert c
    assert log.messages(1) == [], log.records
    lib.fmi2FreeInstance(c)


def test_resource_location_that_is_not_a_folder_is_warned(lib, md, spaced_copy):
    """Regression: any syntactically valid file: URI was accepted, so a wrongly
    decoded one went unnoticed. Here the unencoded '%41' decodes to 'A'."""
    raw = "file://" + str(pathlib.Path(spaced_copy, "resources"))
    for uri in [raw, pathlib.Path(spaced_copy, "no-such-folder").as_uri()]:
        c, log = instantiate(lib, md=md, resources=uri.encode())
        assert c
        warnings = log.messages(1)
        assert warnings and "not a folder" in warnings[0], log.records
        lib.fmi2FreeInstance(c)


@pytest.mark.parametrize("uri", [b"http://example.com/resources", b"file:relative/path",
                                 b"file:///tmp/%zz", None])
def test_unusable_resource_location_is_a_warning(lib, md, uri):
    c, log = instantiate(lib, md=md, resources=uri)
    assert c
    warnings = log.messages(1)
    assert warnings and all("using built-in resources" in w for w in warnings), log.records
    run_a_step(lib, c)
    lib.fmi2FreeInstance(c)


def test_fmpy_slave_from_a_folder_with_spaces_works(spaced_copy, md):
    s = Slave(str(spaced_copy), md, logging_on=True)
    s.init()
    assert s.log.messages(1) == []
    step_and_check(s, v_for_slip(0.1, 0.0), OMEGA, 0.0)
    s.fmu.terminate()
    s.free()
