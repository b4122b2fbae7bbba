"""wheelsoil-report from the committed results table tests/python/data/report_table.csv
(made by wheelsoil-sweep with tests/python/data/report_dem.toml: five short DEM points
with stress profiles, material 1111; and report_bekker.toml: the figure 4/5 grid on
Bekker/Janosi): the PNGs and the Markdown tables, checked against the table and the
independent Bekker/Janosi reference; the stress averaging and the seed aggregation on
hand-made data; the paper's Table 4 as parsed; the fitted parameters loaded back into
the FMU."""

import csv
import json
import math
import pathlib
import re

import numpy as np
import pytest

import bekker_ref as ref
from wheelsoil import report
from wheelsoil.table import read_rows

DATA = pathlib.Path(__file__).resolve().parent / "data"
TABLE = DATA / "report_table.csv"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert report.main(["--table", str(TABLE), "--out", str(out), "--fit-soil-model",
                        "bekker_janosi"]) == 0
    return out, (out / "report.md").read_text()


def md_row(text, *cells):
    """The first Markdown table row whose leading cells are ``cells``, as a list."""
    for line in text.splitlines():
        parts = [c.strip() for c in line.strip().strip("|").split("|")]
        if parts[:len(cells)] == list(cells):
            return parts
    raise AssertionError(f"no row {cells} in the report")


def test_report_writes_the_figures_as_pngs(built):
    import matplotlib.image as mpimg

    out, text = built
    names = ["fig4_bekker_janosi.png", "fig5_bekker_janosi.png", "fig4_dem.png", "fig5_dem.png",
             "fig6_stress_profiles.png", "fig8_stress_angles.png"]
    for n in names:
        img = mpimg.imread(out / n)
        assert img.ndim == 3 and img.shape[0] > 300 and img.shape[1] > 300, n
        assert img[..., :3].std() > 0.05, f"{n} is blank"
        assert f"]({n})" in text


def test_report_tables_hold_the_table_values(built):
    _, text = built
    rows = read_rows(TABLE)
    # Bekker/Janosi rows against the independent reference
    for mat, beta, slip in [("1311", 0, 0.216), ("1111", 12, 0.548), ("1311", 6, -0.059)]:
        want = ref.evaluate_load(ref.PRESETS[mat], ref.WHEEL_RADIUS, ref.WHEEL_WIDTH, ref.WHEEL_LOAD,
                                 slip, math.radians(beta))
        r = md_row(text, mat, f"{beta:g}", f"{100 * slip:.1f}")
        assert r[4] == f"{want['drawbar_pull']:.1f}" and r[5] == f"{want['gross_traction']:.1f}", r
        assert r[6] == f"{want['sinkage'] * 1e3:.2f}" and r[7] == f"{want['side_force']:.1f}", r
    # a DEM row: mean ± standard error as the table has them
    d = next(x for x in rows if x["soil_model"] == "dem" and x["drive_mode"] == "prescribed"
             and x["slip"] == 0.216)
    r = md_row(text, "1111", "0", "21.6", "1", f"{d['drawbar_pull_mean']:.1f} ± {d['drawbar_pull_sem']:.1f}")
    assert r[6] == f"{d['sinkage_mean'] * 1e3:.2f} ± {d['sinkage_sem'] * 1e3:.2f}"
    # towed and self-propelled rows with their measured slip
    for mode in ("towed", "self_propelled"):
        x = next(x for x in rows if x["drive_mode"] == mode)
        r = md_row(text, "1111", "0", mode)
        assert r[4].startswith(f"{100 * x['slip_ratio_mean']:.1f} ±"), r
    assert "61 points, 61 finished, 0 failed" in text


def test_report_stress_section_and_fits(built):
    out, text = built
    assert text.count("| 1111 0° ") >= 5  # five stress cases in the fit table
    try:
        from wheelsoil import fits  # noqa: F401
    except ImportError:
        assert "not installed" in text
        return
    r = md_row(text, "1111 0° slip 21.6 %")
    theta1, r2 = float(r[2]), float(r[6])
    assert 0.0 < theta1 < 90.0 and 0.5 < r2 <= 1.0, r


def test_table4_fit_to_bekker_rows_recovers_the_presets_and_loads_into_the_fmu(built, fmu_path):
    pytest.importorskip("wheelsoil.fits")
    from fmpy import simulate_fmu

    out, text = built
    nested = json.loads((out / "bekker_fit.json").read_text())
    assert set(nested) == {"1311", "1111"}
    paper = report.paper_table4()
    for mat in nested:
        for k in ("bekker.kphi", "bekker.n", "bekker.kx", "bekker.d", "bekker.mu_rr", "bekker.alpha"):
            assert nested[mat][k] == pytest.approx(paper[mat][k], rel=1e-3), (mat, k)
    r = md_row(text, "R² drawbar_pull")
    assert all(c == "–" or float(c) > 0.999 for c in r[1:]), r
    flat = json.loads((out / "bekker_fit_1111.json").read_text())
    assert flat["bekker.source"] == 2 and all(k.startswith("bekker.") for k in flat)
    res = simulate_fmu(fmu_path, stop_time=0.01, output_interval=0.01,
                       start_values={**flat, "soil_model": 1, "material": "1311",  # 1311 preset ignored
                                     "omega": 0.0976 / ref.WHEEL_RADIUS,
                                     "v_travel": 0.0976 * (1 - 0.216)},
                       output=["drawbar_pull", "sinkage"])
    want = ref.evaluate_load(ref.PRESETS["1111"], ref.WHEEL_RADIUS, ref.WHEEL_WIDTH, ref.WHEEL_LOAD,
                             0.216, 0.0)
    assert res[-1]["drawbar_pull"] == pytest.approx(want["drawbar_pull"], rel=1e-3)
    assert res[-1]["sinkage"] == pytest.approx(want["sinkage"], rel=1e-3)


def test_paper_table4_is_the_papers():
    t = report.paper_table4()
    for mat, p in ref.PRESETS.items():
        for k in ("kc", "kphi", "n", "kx", "ky", "d", "e", "mu_rr", "alpha"):
            assert t[mat][f"bekker.{k}"] == pytest.approx(p[k], rel=1e-12), (mat, k)


def test_average_profile_weights_the_records_in_the_window_by_their_steps(tmp_path):
    p = tmp_path / "s.csv"
    recs = [(0.5, -5.0, 100.0, 1.0, 10), (0.5, 5.0, 999.0, 9.0, 10),   # before the window
            (1.0, -5.0, 10.0, 2.0, 10), (1.0, 5.0, 20.0, -4.0, 10),
            (1.5, -5.0, 40.0, 8.0, 30), (1.5, 5.0, 0.0, 4.0, 30)]
    with open(p, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "theta_deg", "normal_stress_pa", "shear_stress_pa", "steps"])
        w.writerows(recs)
    th, n, s, k = report.average_profile(p, t_from=0.5)
    assert list(th) == [-5.0, 5.0] and k == 2
    assert n == pytest.approx([(10 * 10 + 40 * 30) / 40, (20 * 10 + 0) / 40])
    assert s == pytest.approx([(2 * 10 + 8 * 30) / 40, (-4 * 10 + 4 * 30) / 40])
    assert report.average_profile(p, t_from=2.0) is None


def test_seed_average_takes_the_larger_of_the_run_errors_and_the_seed_scatter():
    rows = [{"k": 1, "x_mean": 10.0, "x_sem": 0.1}, {"k": 1, "x_mean": 14.0, "x_sem": 0.1},
            {"k": 2, "x_mean": 5.0, "x_sem": 3.0}, {"k": 2, "x_mean": 5.2, "x_sem": 4.0}]
    agg = report.aggregate(rows, ["k"], ["x"])
    m, s = agg[(1,)]["x"]
    assert m == 12.0 and s == pytest.approx(np.std([10, 14], ddof=1) / math.sqrt(2))
    m, s = agg[(2,)]["x"]
    assert m == pytest.approx(5.1) and s == pytest.approx(math.sqrt(9 + 16) / 2)


def test_missing_table_is_a_clear_error(tmp_path, capsys):
    assert report.main(["--table", str(tmp_path / "nope.csv")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_stress_selection_limits_figure_6_and_the_default_fit_to_dem_rows_says_why_not(tmp_path):
    assert report.main(["--table", str(TABLE), "--out", str(tmp_path), "--stress-slips", "0.216"]) == 0
    text = (tmp_path / "report.md").read_text()
    cases = [ln for ln in text.splitlines() if ln.startswith("| 1111 0° ")]
    assert len(cases) == 3, cases  # 21.6 %, towed, self-propelled
    assert "slip 21.6 %" in cases[0] and "towed" in cases[1] and "self_propelled" in cases[2]
    if "fit_bekker_janosi` is not installed" not in text:
        assert re.search(r"not fitted: 1111: 3 dem rows, need 12", text), text
    assert not (tmp_path / "bekker_fit.json").exists()


def test_no_fit_switches_the_table4_fit_off(tmp_path):
    # the 1311 Bekker/Janosi rows (enough to fit, so only --no-fit keeps it from fitting) and
    # the DEM rows with their stress profiles (the flag was once lost after the stress section)
    import shutil

    with open(TABLE, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        keep = [ln for ln in r if ln[header.index("material")] == "1311"
                or ln[header.index("soil_model")] == "dem"]
    t = tmp_path / "t.csv"
    with open(t, "w", newline="") as f:
        csv.writer(f).writerows([header] + keep)
    shutil.copytree(DATA / "report_table_stress", tmp_path / "report_table_stress")
    assert len(keep) == 28 + 5
    out = tmp_path / "rep"
    assert report.main(["--table", str(t), "--out", str(out), "--fit-soil-model", "bekker_janosi",
                        "--no-fit"]) == 0
    text = (out / "report.md").read_text()
    assert "fig6_stress_profiles.png" in text
    assert "- not fitted: fits switched off (--no-fit)" in text
    assert not list(out.glob("*.json"))
