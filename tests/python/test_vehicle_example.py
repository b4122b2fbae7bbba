"""examples/vehicle_on_sand.py on Bekker/Janosi, briefly: a four-wheel vehicle on one FMU instance
with wheels = 4 (README, "A vehicle on sand"). Physics checks: the four wheel loads carry the
vehicle's weight in steady driving, the path turns the way the steering points, the load moves
to the outer wheels in the turn, and nothing is NaN."""

import csv
import math
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
import vehicle_on_sand as veh  # noqa: E402

T_END = 4.0


@pytest.fixture(scope="module")
def runs(fmu_path, tmp_path_factory):
    out = {}
    for steer in (15.0, -15.0):
        d = tmp_path_factory.mktemp(f"vehicle{int(steer)}")
        subprocess.run([sys.executable, str(ROOT / "examples/vehicle_on_sand.py"), "--fmu", str(fmu_path),
                        "--soil", "bekker", "--time", str(T_END), "--steer", str(steer), "--out", str(d)],
                       check=True, capture_output=True, text=True, timeout=600)
        with open(d / "vehicle_on_sand.csv") as f:
            out[steer] = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
        assert (d / "vehicle_on_sand.png").stat().st_size > 10_000
    return out


def window(rows, a, b):
    return [r for r in rows if a * T_END <= r["t"] <= b * T_END]


def test_no_value_is_nan_and_the_run_reaches_its_end(runs):
    for rows in runs.values():
        assert rows[-1]["t"] == pytest.approx(T_END)
        assert all(math.isfinite(x) for r in rows for x in r.values())


def test_the_four_wheel_loads_carry_the_vehicles_weight_in_steady_driving(runs):
    weight = veh.M * veh.G
    for rows in runs.values():
        # straight, before the spin is raised (after the start transient), and in the steady turn
        for a, b in ((0.15, 0.2), (0.85, 1.0)):
            w = window(rows, a, b)
            total = [sum(r[f"fz{k}"] for k in range(1, 5)) for r in w]
            assert sum(total) / len(total) == pytest.approx(weight, rel=2e-3), (a, b)
            # each wheel carries a share, none lifts off
            assert all(r[f"fz{k}"] > 0.5 * weight / 4 for r in w for k in range(1, 5))


def test_the_path_turns_the_way_the_steering_points_and_loads_the_outer_wheels(runs):
    for steer, rows in runs.items():
        sign = 1.0 if steer > 0 else -1.0
        end = rows[-1]
        assert sign * end["yaw"] > math.radians(2.0)
        assert sign * end["y"] > 0.02
        # before the steering ramp it drove straight
        straight = window(rows, 0.0, 0.44)
        assert max(abs(r["yaw"]) for r in straight) < 1e-9
        # left turn: the right wheels (2, 4) are the outer ones
        w = window(rows, 0.85, 1.0)
        right = sum(r["fz2"] + r["fz4"] for r in w)
        left = sum(r["fz1"] + r["fz3"] for r in w)
        assert sign * (right - left) > 0


def test_the_two_turns_mirror_each_other(runs):
    a, b = runs[15.0][-1], runs[-15.0][-1]
    assert a["x"] == pytest.approx(b["x"], abs=1e-6)
    assert a["y"] == pytest.approx(-b["y"], abs=1e-6)
    assert a["yaw"] == pytest.approx(-b["yaw"], abs=1e-6)
    assert a["fz1"] == pytest.approx(b["fz2"], rel=1e-6)


def test_the_vehicle_runs_on_dem_at_preview_fidelity_and_its_wheels_carry_load(fmu_path, tmp_path):
    t_end = 0.5
    subprocess.run([sys.executable, str(ROOT / "examples/vehicle_on_sand.py"), "--fmu", str(fmu_path),
                    "--soil", "dem", "--fidelity", "preview", "--time", str(t_end), "--out", str(tmp_path)],
                   check=True, capture_output=True, text=True, timeout=1800)
    with open(tmp_path / "vehicle_on_sand.csv") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    assert rows[-1]["t"] == pytest.approx(t_end)
    assert all(math.isfinite(x) for r in rows for x in r.values())
    last = [r for r in rows if r["t"] > t_end - 0.1]
    total = sum(sum(r[f"fz{k}"] for k in range(1, 5)) for r in last) / len(last)
    assert 0.3 * veh.M * veh.G < total < 2.0 * veh.M * veh.G
    for k in range(1, 5):
        assert sum(r[f"fz{k}"] for r in last) > 0
