"""The paper's trends on DEM soil through the FMU (issue 9 item 6).

The sweep of ``python/configs/trends_cal.toml`` (the calibrated presets
1311-cal and 1111-cal, side slip 0 and 12 degrees, 21.6 % slip, the
``standard`` preset, three bed seeds each, 3.5 s runs averaged over the last
2.5 s) runs once on two worker processes, and ``wheelsoil.trends`` takes the
differences (side slips compared seed by seed, on the same bed; materials
compared on the same seeds) with their standard errors. Every trend of the
paper's section 4 is asserted at 3 standard errors: drawbar pull falls with
side slip (pooled over the two materials); 1111 sinks deeper and pulls less
than 1311; lateral force and overturning moment grow with side slip; the
aligning moment at 12 degrees is positive and far below the overturning
moment (the paper's bed: Mz/Mx = 0.19); the load is carried. Until
2026-12-17 the sweep ran the literal materials, on which the material trends
stood within 1 standard error (README "The paper's trends").
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from wheelsoil import trends

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "python" / "configs" / "trends_cal.toml"
MATERIALS = ("1311-cal", "1111-cal")


@pytest.fixture(scope="module")
def runs(fmu_path, tmp_path_factory):
    table = tmp_path_factory.mktemp("trends") / "trends.csv"
    env = dict(os.environ, PYTHONPATH=str(ROOT / "python"))
    subprocess.run([sys.executable, "-m", "wheelsoil.sweep", "--config", str(CONFIG), "--fmu", str(fmu_path),
                    "--table", str(table), "--workers", "2", "--quiet"], check=True, env=env, timeout=2400)
    runs = trends.load(table)
    assert len(runs) == 12, sorted(runs)
    return runs


def test_every_resolved_trend_of_the_paper_stands_at_3_standard_errors(runs):
    rows = trends.evaluate(runs, MATERIALS, materials_resolved=True)
    assert sum(a for *_, a in rows) == 9
    weak = [f"{name}: {d:.4g} ± {se:.3g}" for name, d, se, asserted in rows if asserted and not d > 3.0 * se]
    assert not weak, weak


def test_the_load_is_carried(runs):
    assert not trends.load_carried(runs)
