"""The extremes sweep (python -m wheelsoil.extremes) on a handful of edge points: each
ends in the outcome class it should, every fmi2Error names the FMU variable and a
remedy, and the isolation records a dead or hung point instead of dying with it.

Regression tests of the bugs the sweep found are named after what broke."""

import csv
import math

import pytest

from wheelsoil import extremes as ex

R = ex.RADIUS


def run(fmu_path, p):
    res = ex.run_isolated(str(fmu_path), p)
    return res["outcome"], res["message"], res


def assert_clear(msg, *names):
    """The message names each of ``names`` and gives a remedy."""
    assert "Remedy:" in msg, msg
    for n in names:
        assert n in msg, f"{n!r} not named in: {msg}"


def test_bekker_edges_finish_finite_or_with_a_clear_error(fmu_path):
    # 99 % slip at 60 deg and 3 m/s rim speed is inside the model: finite, Fz = load
    out, msg, res = run(fmu_path, ex.Point("a", 1, slip=0.99, beta_deg=60.0, rim_speed=3.0))
    assert out == "ok", msg
    assert res["fz_mean_over_load"] == 1.0 and 0 < res["sinkage_mm"] < 1e3 * R
    # slip -100 %: the bulldozing term cancels the load; the message gives the limit
    out, msg, _ = run(fmu_path, ex.Point("b", 1, slip=-1.0))
    assert out == "error", msg
    assert_clear(msg, "v_travel", "omega", "bekker.d", "above -0.")
    # 5 kN at 99 % slip would sink past the centre: the message gives the largest load
    out, msg, _ = run(fmu_path, ex.Point("c", 1, slip=0.99, load=5000.0))
    assert out == "error", msg
    w_max = float(msg.split("at most wheel.load = ")[1].split(" N")[0])
    assert 980.33 < w_max < 5000.0, msg
    assert ex.run_isolated(str(fmu_path), ex.Point("d", 1, slip=0.99, load=0.99 * w_max))["outcome"] == "ok"
    # lifted clear: no force; dropped back in: where z puts it
    out, msg, _ = run(fmu_path, ex.Point("e", 1, vertical_mode=2, stop_time=0.06,
                                         z_schedule=[(0.0, R - 0.02), (0.02, R + 0.05), (0.04, R - 0.02)]))
    assert out == "ok", msg


def test_bekker_self_propelled_without_equilibrium_names_slip_angle_and_remedy(fmu_path):
    # The sweep: at 60 deg side slip there is no slip with DBP = 0; the error named
    # neither an FMU variable nor a remedy.
    out, msg, _ = run(fmu_path, ex.Point("sp", 1, drive_mode=3, beta_deg=60.0, load=100.0))
    assert out == "error", msg
    assert_clear(msg, "slip_angle", "drive_mode", "wheel.load")


def test_bekker_buried_wheel_error_names_z(fmu_path):
    # The sweep: z below the surface by more than r was refused naming v_travel,
    # omega and slip_angle but not z, the input that was out of range.
    out, msg, _ = run(fmu_path, ex.Point("z", 1, vertical_mode=2, z_schedule=[(0.0, -0.05)],
                                         stop_time=0.02))
    assert out == "error", msg
    assert_clear(msg, "z = -0.05 m", "z >= 0 m")


def test_dem_tiny_bed_extremes(fmu_path):
    # slip -100 % on the tiny bed: finite, and the wheel carries its load
    out, msg, res = run(fmu_path, ex.Point("dem slip -1", 2, slip=-1.0))
    assert out == "ok", msg
    assert 0.5 < res["fz_mean_over_load"] < 2.0 and math.isfinite(res["drawbar_pull_N"])
    # the whole Rayleigh step: unstable, stopped by the guard, naming the step first
    out, msg, res = run(fmu_path, ex.Point("dem dt 1", 2, params={"dem.dt_fraction": 1.0}))
    assert out == "error", msg
    assert_clear(msg, "dem.dt_fraction")
    assert msg.index("dem.dt_fraction") < msg.index("omega"), msg


def test_dem_position_through_the_floor_names_z_and_bed_depth(fmu_path):
    # The sweep: a z input below the bin floor was reported as an instability
    # with "a smaller dem.dt_fraction" as the remedy.
    out, msg, res = run(fmu_path, ex.Point("floor", 2, vertical_mode=2, z_schedule=[(0.0, 0.1)]))
    assert out == "error" and res["t_fail"] == 0.0, msg
    depth = ex.DEM_BED["dem.bed_depth"]
    assert_clear(msg, "z = 0.1 m", f"dem.bed_depth = {depth:g} m", f"z >= {R - depth:.4f} m")


def test_dem_overlap_at_5kN_and_3mps_names_speed_and_load_before_the_step(fmu_path):
    # The sweep: this overlap stays above the limit at dem.dt_fraction 0.2, 0.1 and
    # 0.05, and the message put "a smaller dem.dt_fraction" first.
    out, msg, _ = run(fmu_path, ex.Point("5kN", 2, slip=0.99, load=5000.0, rim_speed=3.0))
    assert out == "error", msg
    assert_clear(msg, "wheel.load (now 5000 N)", "omega")
    assert msg.index("omega") < msg.index("dem.dt_fraction"), msg


def test_a_message_without_variable_or_remedy_is_unclear():
    names = ["dem.dt_fraction", "wheel.load", "z"]
    assert ex.classify_message("dem.dt_fraction = 2 is too large. Remedy: 0.2", names)[0]
    clear, why = ex.classify_message("the DEM went unstable. Remedy: a smaller step", names)
    assert not clear and "names no FMU variable" in why
    clear, why = ex.classify_message("wheel.load = 1e9 N is too large", names)
    assert not clear and "no remedy" in why
    # a name inside another word does not count
    assert not ex.classify_message("xwheel.loads Remedy: none", names)[0]


def test_a_dead_or_hung_point_is_recorded_not_fatal(fmu_path, tmp_path):
    bogus = tmp_path / "not-an-fmu.fmu"
    bogus.write_text("not a zip")
    res = ex.run_isolated(str(bogus), ex.Point("dead", 1))
    assert res["outcome"] == "crash" and "the process died" in res["message"], res
    res = ex.run_isolated(str(fmu_path), ex.Point("hung", 1, timeout=0.05))
    assert res["outcome"] == "hang", res


def test_command_writes_csv_and_markdown(fmu_path, tmp_path):
    names = ["bj slip -1 beta 0 W 100 vc 0.01", "bj slip 0.99 beta 60 W 5000 vc 3",
             "bj position lifted and dropped"]
    rc = ex.main(["--fmu", str(fmu_path), "--soil", "bekker", "--only", ",".join(names),
                  "--out", str(tmp_path)])
    assert rc == 0
    rows = list(csv.DictReader(open(tmp_path / "extremes.csv")))
    assert [r["name"] for r in rows] == names
    assert {r["name"]: r["outcome"] for r in rows} == {names[0]: "error", names[1]: "error", names[2]: "ok"}
    assert all(float(r["wall_s"]) > 0 for r in rows)
    md = (tmp_path / "extremes.md").read_text()
    assert "| bekker_janosi | 3 | 1 | 2 | 0 |" in md and names[2] in md
    with pytest.raises(SystemExit):
        ex.main(["--soil", "clay"])


def test_fidelity_preset_edges_run_at_the_preset_and_a_step_set_as_well_wins(fmu_path):
    pts = {p["name"]: p for p in ex.fidelity_points(["preview"])}
    assert all(p["params"]["dem.fidelity"] == 2 for p in pts.values())
    out, msg, res = run(fmu_path, pts["preview base"])
    assert out == "ok", msg
    assert 0.5 < res["fz_mean_over_load"] < 2.0
    # dem.dt_fraction set beside the preset is used: 1.0 (the Rayleigh step itself,
    # against the preset's 0.3) goes unstable and is stopped by the guard, which it
    # would not if the preset's 0.3 had won.
    p = ex.Point("preview dt 1", 2, bed={"dem.fidelity": 2, "dem.threads": 1}, params={"dem.dt_fraction": 1.0})
    out, msg, _ = run(fmu_path, p)
    assert out == "error", msg
    assert_clear(msg, "dem.dt_fraction")


def test_preset_steps_of_the_table_match_the_fmus_presets(fmu_path):
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    items = {int(i.value): i.description for t in md.typeDefinitions if t.name == "Fidelity" for i in t.items}
    assert set(items) == set(ex.PRESET_DT)
    for v, desc in items.items():
        if v != 1:  # custom: the knobs as set
            assert f"step {ex.PRESET_DT[v]:g} of Rayleigh" in desc, (v, desc)
