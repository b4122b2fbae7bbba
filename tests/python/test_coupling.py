"""Coupling stability in vertical_mode = position (issue 14, item 5).

A quarter-car master (examples/quarter_car.py) on the DEM soil's default scene: at a short
communication step the wheel settles under its load and the FMU stays quiet; at a step too long
for the wheel-soil contact the loop goes unstable (the wheel hops in and out of the soil) and the
FMU says so with fmi2Warning, naming the step and the remedy. The watch itself is checked on the
Bekker/Janosi soil (instant): a growing fast oscillation of z warns in position mode only.
"""

import importlib.util
import math

import pytest
from conftest import ROOT, Slave

spec = importlib.util.spec_from_file_location("quarter_car", ROOT / "examples" / "quarter_car.py")
qc = importlib.util.module_from_spec(spec)
spec.loader.exec_module(qc)

#: Short runs on the default scene (its bed ships in the FMU): 0.3 s settle, 0.1 s ramp, 0.2 s rolling.
SHORT = dict(settle=0.3, ramp=0.1, roll=0.2, window=0.15)


def test_quarter_car_at_a_short_step_settles_under_its_load_without_a_warning(fmu_path, unzipdir):
    r = qc.run(fmu_path, 0.001, unzipdir=unzipdir, **SHORT)
    assert r["error"] is None, r["error"]
    assert r["verdict"] == "stable", (r["verdict"], r["z_pp_mm"], r["fz_mean"])
    # The soil carries the quarter car's weight (body + wheel = wheel.load): the master's
    # equilibrium, which a wrong sign or a lost load would miss by far more than the noise.
    assert abs(r["fz_mean"] - qc.LOAD) < 0.2 * qc.LOAD, r["fz_mean"]
    # The wheel sank further than where it was held (the held wheel's soil relaxed), and stayed in
    # the soil, above its centre.
    depth = qc.R - r["z"][r["t"] > 0.45]
    assert depth.min() > 0.030 and depth.max() < 0.12, (depth.min(), depth.max())
    assert r["warnings"] == [] and not r["warned_status"], r["warnings"]


def test_quarter_car_at_a_too_long_step_is_warned_about_with_the_step_and_the_remedy(fmu_path, unzipdir):
    h = 0.005
    r = qc.run(fmu_path, h, unzipdir=unzipdir, **SHORT)
    # The coupling really is unstable at this step: the wheel oscillates by centimetres (the
    # master's own verdict, independent of the FMU's watch) ...
    assert r["verdict"] in ("oscillating", "diverged", "fmu_error"), (r["verdict"], r["z_pp_mm"])
    # ... and the FMU said so, through doStep's status and the log, early in the run.
    assert r["warned_status"], "no fmi2Warning from fmi2DoStep"
    assert len(r["warnings"]) >= 1
    m = r["warnings"][0]
    assert f"communicationStepSize h = {h} s" in m, m
    assert "smaller communication step" in m and f"h = {h / 2} s" in m, m
    assert r["first_warning_t"] is not None and r["first_warning_t"] < 0.6, r["first_warning_t"]


def _bekker_slave(unzipdir, md, vertical_mode):
    s = Slave(unzipdir, md, logging_on=True)
    s.init({"soil_model": 1, "vertical_mode": vertical_mode}, {"z": 0.24})
    return s


@pytest.mark.parametrize("vertical_mode", [2, 1])
def test_watch_warns_on_a_growing_fast_oscillation_of_z_in_position_mode_only(unzipdir, md, vertical_mode):
    s = _bekker_slave(unzipdir, md, vertical_mode)
    h = 0.004
    statuses = []
    for k in range(150):
        t = k * h
        # 18 Hz, 3 mm growing 1.1 times a swing: the default scene's unstable loop.
        a = 0.003 * 1.1 ** (2 * 18 * t)
        s.set(z=0.24 + min(a, 0.015) * math.sin(2 * math.pi * 18 * t))
        statuses.append(s.fmu.fmi2DoStep(s.fmu.component, s.time, h, 0))
        s.time += h
    warnings = [m for m in s.log.messages(1) if "coupling unstable" in m]
    if vertical_mode == 2:
        assert len(warnings) == 1, warnings
        assert statuses.count(1) == 1 and set(statuses) <= {0, 1}, statuses
        assert f"h = {h} s" in warnings[0] and "output.filter_window does not help" in warnings[0]
    else:
        # In load mode z is not an input the model uses: nothing to watch.
        assert warnings == [] and set(statuses) == {0}, (warnings, set(statuses))
    s.free()


def test_watch_is_part_of_the_fmu_state(unzipdir, md):
    """A run restored to before the warning warns again at the same step, as the original did."""
    s = _bekker_slave(unzipdir, md, 2)
    h = 0.004

    def step(k):
        t = k * h
        s.set(z=0.24 + min(0.003 * 1.1 ** (2 * 18 * t), 0.015) * math.sin(2 * math.pi * 18 * t))
        st = s.fmu.fmi2DoStep(s.fmu.component, s.time, h, 0)
        s.time += h
        return st

    for k in range(40):
        assert step(k) == 0
    state = s.fmu.getFMUState()
    t0 = s.time
    first = [k for k in range(40, 150) if step(k) == 1]
    s.fmu.setFMUState(state)
    s.time = t0
    again = [k for k in range(40, 150) if step(k) == 1]
    assert len(first) == 1 and again == first, (first, again)
    s.free()
