"""FMU2Slave step by step: refused calls return fmi2Error, log which and why
through the logger callback, and leave the instance working."""

import math

import pytest

from conftest import OMEGA, W, expect_error, step_and_check, v_for_slip

DEG = math.pi / 180.0
V = v_for_slip(0.216, 0.0)
V6 = v_for_slip(0.3, 6 * DEG)


def test_valid_run_logs_no_errors(slave_factory):
    s = slave_factory(logging_on=True)
    s.init()
    for k in range(5):
        step_and_check(s, V6, OMEGA, 6 * DEG)
    assert s.log.errors() == []
    # every message went through a "%s" format
    assert s.log.records and all(r.fmt == "%s" for r in s.log.records)
    assert all(r.instance == "wheel" for r in s.log.records)
    assert any("initialized" in m for m in s.log.messages())


def test_do_step_before_initialization_is_an_illegal_call_sequence(slave_factory):
    s = slave_factory()
    expect_error(s, s.fmu.doStep, 0.0, 1e-3, contains=["fmi2DoStep", "Illegal call sequence"])
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.doStep, 0.0, 1e-3, contains=["fmi2DoStep", "Illegal call sequence"])
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)


def test_setup_experiment_after_initialization_is_an_illegal_call_sequence(slave_factory):
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    expect_error(s, s.fmu.setupExperiment, startTime=0.0,
                 contains=["fmi2SetupExperiment", "Illegal call sequence"])
    expect_error(s, s.fmu.enterInitializationMode,
                 contains=["fmi2EnterInitializationMode", "Illegal call sequence"])
    expect_error(s, s.fmu.exitInitializationMode,
                 contains=["fmi2ExitInitializationMode", "Illegal call sequence"])
    step_and_check(s, V6, OMEGA, 6 * DEG)


def test_exit_initialization_before_enter_is_an_illegal_call_sequence(slave_factory):
    s = slave_factory()
    expect_error(s, s.fmu.exitInitializationMode,
                 contains=["fmi2ExitInitializationMode", "Illegal call sequence"])
    expect_error(s, s.fmu.getReal, [s.vr["Fx"]], contains=["fmi2GetReal", "Illegal call sequence"])
    expect_error(s, s.fmu.terminate, contains=["fmi2Terminate", "Illegal call sequence"])
    s.init()
    step_and_check(s, V, OMEGA, 0.0)


def test_calls_after_terminate(slave_factory):
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    s.fmu.terminate()
    expect_error(s, s.fmu.doStep, s.time, 1e-3, contains=["fmi2DoStep", "Illegal call sequence"])
    expect_error(s, s.fmu.setReal, [s.vr["v_travel"]], [0.1],
                 contains=["fmi2SetReal", "Illegal call sequence"])
    # outputs stay readable after terminate
    assert s.get("Fz") == [pytest.approx(W)]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_refused_and_changes_nothing(slave_factory, bad):
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    before = s.get("v_travel", "omega")
    text = expect_error(s, s.fmu.setReal, [s.vr["v_travel"]], [bad],
                        contains=["fmi2SetReal", "v_travel", "not finite"])
    assert str(bad) in text or "NaN" in text or "inf" in text
    # a batch with one bad value changes none of them
    expect_error(s, s.fmu.setReal, [s.vr["omega"], s.vr["slip_angle"]], [0.5, bad],
                 contains=["slip_angle", "not finite"])
    assert s.get("v_travel", "omega") == before
    step_and_check(s, V6, OMEGA, 6 * DEG)


def test_non_finite_parameter_is_refused_during_initialization(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.setReal, [s.vr["wheel.load"]], [math.nan],
                 contains=["wheel.load", "not finite"])
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)  # still the default load


def test_unknown_value_reference_is_refused(slave_factory):
    s = slave_factory().init()
    for fn, args in [(s.fmu.setReal, ([9999], [1.0])), (s.fmu.getReal, ([9999],)),
                     (s.fmu.setInteger, ([9999], [1])), (s.fmu.getInteger, ([9999],)),
                     (s.fmu.getBoolean, ([9999],)), (s.fmu.getString, ([9999],))]:
        expect_error(s, fn, *args, contains=["unknown value reference 9999"])
    # a valid reference in the same batch is not applied
    expect_error(s, s.fmu.setReal, [s.vr["v_travel"], 9999], [0.01, 1.0],
                 contains=["unknown value reference 9999"])
    assert s.get("v_travel") == [pytest.approx(0.0976 * (1 - 0.216))]
    step_and_check(s, V6, OMEGA, 6 * DEG)


def test_wrong_type_access_is_refused(slave_factory):
    s = slave_factory().init()
    expect_error(s, s.fmu.getInteger, [s.vr["Fx"]], contains=["fmi2GetInteger", "Fx"])
    expect_error(s, s.fmu.getReal, [s.vr["material"]], contains=["fmi2GetReal", "material"])
    expect_error(s, s.fmu.setString, [s.vr["v_travel"]], ["x"], contains=["fmi2SetString", "v_travel"])
    expect_error(s, s.fmu.setInteger, [s.vr["v_travel"]], [1], contains=["fmi2SetInteger", "v_travel"])
    expect_error(s, s.fmu.setReal, [s.vr["drive_mode"]], [1.0], contains=["fmi2SetReal", "drive_mode"])
    step_and_check(s, V, OMEGA, 0.0)


def test_parameter_set_after_initialization_is_refused(slave_factory):
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    expect_error(s, s.fmu.setReal, [s.vr["wheel.load"]], [500.0],
                 contains=["wheel.load", "after initialization"])
    expect_error(s, s.fmu.setString, [s.vr["material"]], ["1111"],
                 contains=["material", "after initialization"])
    expect_error(s, s.fmu.setInteger, [s.vr["drive_mode"]], [2],
                 contains=["drive_mode", "after initialization"])
    assert s.get("wheel.load") == [W]
    assert s.fmu.getString([s.vr["material"]]) == [b"1311"]
    step_and_check(s, V6, OMEGA, 6 * DEG)  # still 1311 at the default load


def test_setting_an_output_is_refused(slave_factory):
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    fx = s.get("Fx")
    expect_error(s, s.fmu.setReal, [s.vr["Fx"]], [1.0], contains=["Fx", "output"])
    expect_error(s, s.fmu.setInteger, [s.vr["dem.contacts"]], [3], contains=["dem.contacts", "output"])
    assert s.get("Fx") == fx
    step_and_check(s, V6, OMEGA, 6 * DEG)


def test_null_string_is_refused(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.setString, [s.vr["material"]], [None], contains=["material", "NULL"])
    assert s.fmu.getString([s.vr["material"]]) == [b"1311"]
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)


def test_out_of_range_enumeration_is_refused(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    for name, bad in [("drive_mode", 7), ("drive_mode", 0), ("vertical_mode", 3), ("soil_model", -1)]:
        text = expect_error(s, s.fmu.setInteger, [s.vr[name]], [bad], contains=[name, "not one of"])
        assert str(bad) in text
    assert s.fmu.getInteger([s.vr["drive_mode"]]) == [1]
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)


def test_out_of_range_reals_are_refused(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    expect_error(s, s.fmu.setReal, [s.vr["wheel.load"]], [0.0], contains=["wheel.load", "minimum"])
    expect_error(s, s.fmu.setReal, [s.vr["wheel.load"]], [2e4], contains=["wheel.load", "maximum"])
    s.fmu.exitInitializationMode()
    expect_error(s, s.fmu.setReal, [s.vr["slip_angle"]], [math.radians(89.5)],
                 contains=["slip_angle", "maximum"])
    step_and_check(s, V, OMEGA, 0.0)


def test_model_error_in_a_step_is_an_error_and_the_instance_recovers(slave_factory):
    """A locked wheel (omega = 0 with v_travel > 0) has no slip ratio: the step
    is refused, the time stays, and a step with valid inputs works."""
    s = slave_factory().init()
    step_and_check(s, V, OMEGA, 0.0)
    t = s.time
    s.set(omega=0.0)
    expect_error(s, s.fmu.doStep, t, 1e-3, contains=["fmi2DoStep", "slip ratio"])
    assert s.time == t
    step_and_check(s, V6, OMEGA, 6 * DEG)


def test_position_mode_with_towed_drive_is_refused_at_initialization(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(drive_mode=2, vertical_mode=2)
    expect_error(s, s.fmu.exitInitializationMode, contains=["fmi2ExitInitializationMode", "vertical_mode"])
    # still in initialization mode: correct it and go on
    s.set(vertical_mode=1, drive_mode=1)
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)


def test_dem_soil_with_a_bin_narrower_than_the_wheel_fails_at_exit_initialization(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set(soil_model=2, dem__bed_width=0.1)
    expect_error(s, s.fmu.exitInitializationMode,
                 contains=["fmi2ExitInitializationMode", "width"])
    s.set(soil_model=1)
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0)


def test_message_with_percent_signs_is_logged_verbatim(slave_factory):
    s = slave_factory()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    weird = "no%such%sfile%n%d%%x%p.txt"
    s.set(material=weird)
    text = expect_error(s, s.fmu.exitInitializationMode, contains=[weird])
    assert all(r.fmt == "%s" for r in s.log.records)
    assert "material" in text
    s.set(material="1111")
    s.fmu.exitInitializationMode()
    step_and_check(s, V, OMEGA, 0.0, material="1111")


def test_debug_logging_categories_filter_messages(slave_factory):
    s = slave_factory(logging_on=False)
    s.init()
    step_and_check(s, V, OMEGA, 0.0)
    # loggingOn = false: only errors
    assert all(r.status == 3 for r in s.log.records), s.log.records
    # only logEvents on
    s.fmu.setDebugLogging(True, ["logEvents"])
    s.log.clear()
    s.fmu.reset()
    s.init()
    step_and_check(s, V, OMEGA, 0.0)
    cats = {r.category for r in s.log.records}
    assert cats == {"logEvents"}, s.log.records
    # logDebug on too: each step is logged
    s.fmu.setDebugLogging(True, ["logDebug"])
    s.log.clear()
    step_and_check(s, V, OMEGA, 0.0)
    assert {r.category for r in s.log.records} == {"logDebug"}, s.log.records
    assert any("fmi2DoStep" in m for m in s.log.messages())
    # all off, errors included: a refused call still returns fmi2Error, silently
    s.fmu.setDebugLogging(False, [])
    s.log.clear()
    with pytest.raises(Exception) as exc:
        s.fmu.setReal([9999], [1.0])
    assert exc.value.status == 3
    assert s.log.records == []
    # errors back on by name
    s.fmu.setDebugLogging(True, ["logStatusError"])
    expect_error(s, s.fmu.setReal, [9999], [1.0], contains=["unknown value reference"])
    # an unknown category is an error that names it and changes nothing
    expect_error(s, s.fmu.setDebugLogging, True, ["logNoSuchThing"], contains=["logNoSuchThing"])
    s.log.clear()
    step_and_check(s, V, OMEGA, 0.0)
    assert s.log.records == []
