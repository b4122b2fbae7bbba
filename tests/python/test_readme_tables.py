"""The README's figure tables are the programs' own printout (issue 11: the DEM
table no longer matched what the main job printed). The DEM is deterministic
for any thread count, so a row of the main job's DEM table must come out to the
printed digits; one row is rerun here (about 5 s of wall time)."""

import importlib.util
import math
import pathlib
import re

import fmpy

ROOT = pathlib.Path(__file__).resolve().parents[2]


def load_main_job():
    spec = importlib.util.spec_from_file_location("main_job", ROOT / "examples" / "main_job.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def readme_dem_rows():
    text = (ROOT / "README.md").read_text()
    sec = text.split("The main job's DEM table")[1].split("\n\n")[1]
    rows = {}
    for line in sec.splitlines():
        cells = [c.strip().replace("−", "-") for c in line.strip().strip("|").split("|")]
        if len(cells) == 10 and re.fullmatch(r"-?[0-9.]+", cells[0]):
            rows[(float(cells[0]), float(cells[1]))] = [float(c) for c in cells[2:9]]
    return rows


def test_readme_dem_table_is_what_the_main_job_prints(fmu_path, unzipdir):
    rows = readme_dem_rows()
    assert len(rows) == 6, rows
    mj = load_main_job()
    md = fmpy.read_model_description(fmu_path)
    m = mj.dem_point(unzipdir, md, "1311", 0.0, 0.216)
    got = [float(x) for x in mj.dem_row_text(0.0, m).split()]
    # beta, slip, DBP, GTE, sinkage, side force, Fz, Mx, Mz (wall/sim is the machine's)
    want = rows[(0.0, 21.6)]
    assert got[0] == 0.0 and math.isclose(got[1], 21.6)
    assert got[2:9] == want, f"README row {want}, main job prints {got[2:9]}: rerun bash scripts/main.sh"
