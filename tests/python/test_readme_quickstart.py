"""The README's "Quick start with fmpy" runs as printed.

The ```python blocks of that section are extracted by its heading and each is
run in a fresh interpreter with ``WHEELSOIL_FMU`` set to the FMU under test:
the Bekker/Janosi script's figures must equal what the FMU gives in-process for
the same inputs, the DEM script's means must carry the wheel load. Two short
runs check the travel budget the section states (auto start at x = 0.4 m, the
end 1 cm before the end wall, the settle/ramp formula for the time).
"""

import math
import os
import re
import subprocess
import sys

import pytest

from conftest import ROOT, W, FMI2_ERROR

from fmpy.fmi1 import FMICallException

HEADING = "## Quick start with fmpy"
R = 0.5349 / 2


def section():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.find("\n" + HEADING + "\n")
    assert start >= 0, f"README.md has no '{HEADING}' section"
    body = text[start + len(HEADING) + 2:]
    end = body.find("\n## ")
    return body if end < 0 else body[:end]


def blocks():
    found = re.findall(r"^```python\n(.*?)^```$", section(), flags=re.S | re.M)
    assert len(found) == 2, f"expected 2 python blocks (Bekker/Janosi, DEM) in '{HEADING}', found {len(found)}"
    bekker, dem = found
    assert '"soil_model": 1' in bekker and "simulate_fmu" in bekker, "first block is not the Bekker/Janosi script"
    assert "FMU2Slave" in dem and "[2, 1, 1]" in dem, "second block is not the DEM script"
    return bekker, dem


def run_script(code, fmu_path, tmp_path, timeout):
    env = dict(os.environ, WHEELSOIL_FMU=os.path.abspath(fmu_path))
    p = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=timeout)
    assert p.returncode == 0, f"exit {p.returncode}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}"
    return p.stdout


def numeric_rows(out, width):
    rows = []
    for line in out.splitlines():
        f = line.split()
        if len(f) != width:
            continue
        try:
            rows.append([float(x) for x in f])
        except ValueError:
            pass
    return rows


def test_the_section_has_both_scripts():
    bekker, dem = blocks()
    for code in (bekker, dem):
        assert 'os.environ.get("WHEELSOIL_FMU", "target/fmu/WheelSoil.fmu")' in code
        compile(code, "<README>", "exec")


def test_bekker_script_prints_what_the_fmu_gives_in_process(fmu_path, tmp_path, slave_factory):
    bekker, _ = blocks()
    out = run_script(bekker, fmu_path, tmp_path, timeout=120)
    rows = numeric_rows(out, 6)
    assert len(rows) >= 4, out
    assert len({(b, round(i, 4)) for b, i, *_ in rows}) == len(rows), "repeated (beta, slip) rows"
    assert {b for b, *_ in rows} >= {0.0} and len({b for b, *_ in rows}) >= 2, "no side slip swept"
    s = slave_factory(name="readme-bekker").init(params={"soil_model": 1, "material": "1311"})
    omega = 0.0976 / R
    for beta_deg, i, dbp, gte, side, sink_mm in rows:
        beta = math.radians(beta_deg)
        s.set(omega=omega, v_travel=0.0976 * (1 - i) / math.cos(beta), slip_angle=beta)
        s.step(1e-3)
        g = s.getd(["slip_ratio", "drawbar_pull", "gross_traction", "side_force", "sinkage"])
        where = f"beta {beta_deg} deg, slip {i}: {g}"
        assert abs(g["slip_ratio"] - i) < 1e-9, where
        # The script prints two decimals.
        assert abs(g["drawbar_pull"] - dbp) <= 0.0051, where
        assert abs(g["gross_traction"] - gte) <= 0.0051, where
        assert abs(g["side_force"] - side) <= 0.0051, where
        assert abs(g["sinkage"] * 1e3 - sink_mm) <= 0.0051, where
        assert 0.0 < sink_mm < R * 1e3
    # Drawbar pull rises with slip at each side slip.
    for b in {b for b, *_ in rows}:
        dbps = [d for bb, i, d, *_ in sorted(rows, key=lambda r: r[1]) if bb == b]
        assert dbps == sorted(dbps), (b, dbps)


def test_dem_script_runs_past_start_up_and_carries_the_load(fmu_path, tmp_path):
    _, dem = blocks()
    out = run_script(dem, fmu_path, tmp_path, timeout=300)
    table = numeric_rows(out, 6)
    assert [round(r[0], 1) for r in table] == [round(0.1 * k, 1) for k in range(1, 17)], out
    assert all(all(math.isfinite(x) for x in r) for r in table), out
    # 0-0.1 s: the wheel is still being lowered onto the bed (measured 0 N).
    assert table[0][1] < 0.05 * W, out
    # After settle + ramp the 0.1 s means carry the load (measured 956-1049 N).
    for r in table[10:]:
        assert abs(r[1] - W) < 0.25 * W, out
    m = re.search(r"mean over 1\.0-1\.6 s: Fz (\S+) N, sinkage (\S+) mm, drawbar pull (\S+) N,"
                  r" gross traction (\S+) N, side force (\S+) N", out)
    assert m, out
    fz, sink_mm, dbp, gte, side = map(float, m.groups())
    # Measured: Fz 975.8 N, sinkage 45.7 mm, DBP -50.0 N, GTE 130.5 N, side 1.6 N.
    assert abs(fz - W) < 0.10 * W, out
    assert 20.0 < sink_mm < 80.0, out
    assert gte > 0.0, out
    assert abs(dbp) < 0.5 * W and abs(side) < 0.3 * W, out


def test_default_scene_starts_the_wheel_at_0_4_m(slave_factory):
    s = slave_factory(name="readme-x0", logging_on=True).init(params={"soil_model": 2})
    assert "wheel at x = 0.400 m" in s.log.text(), s.log.text()


def test_wheel_stops_1_cm_before_the_end_wall_when_the_travel_formula_says(slave_factory):
    # The README's t_end = settle + ramp + (travel - v ramp / 2) / v, here with a
    # start 0.0726 m before the end so the run is short.
    x0, v_c, i, h = 0.85, 0.3, 0.216, 0.01
    v = v_c * (1 - i)
    travel = 1.2 - 0.01 - R - x0
    t_end = 0.5 + 0.5 + (travel - v * 0.5 / 2) / v
    s = slave_factory(name="readme-end").init(params={"soil_model": 2, "dem.wheel_x0": x0},
                                              inputs={"omega": v_c / R, "v_travel": v})
    with pytest.raises(FMICallException) as exc:
        for _ in range(int(t_end / h) + 5):
            s.step(h)
    assert exc.value.status == FMI2_ERROR
    assert "the wheel reached the end of the 1.2 m bin" in "\n".join(s.log.errors()), s.log.text()
    # The instance stays at the failed step's start; that step would have crossed
    # x + r = 1.19 m, the one before did not.
    assert s.time < t_end + 1e-9 <= s.time + h + 2e-9, (s.time, t_end)
