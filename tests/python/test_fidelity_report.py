"""The fidelity trade in the report: each preset's difference from `paper` at the same
point, with the standard error of the difference, and the error-against-cost plot."""

import csv
import math

from wheelsoil import fidelity
from wheelsoil.report import build_report

OUTS = ["drawbar_pull", "gross_traction", "sinkage", "side_force", "Fx", "Fy", "Fz", "Mx", "My", "Mz"]


def row(pid, fid, seed, dbp, dbp_se, sink, wall):
    r = {"point_id": pid, "material": "1311", "side_slip_deg": "0", "slip": "0.216",
         "drive_mode": "prescribed", "soil_model": "dem", "seed": str(seed), "fidelity": fid,
         "stop_time": "2.5", "average_window": "1.5", "step": "0.01", "rim_speed": "0.3",
         "wall_per_sim": str(wall), "wall_s": str(2.5 * wall), "error": ""}
    for o in OUTS:
        r[f"{o}_mean"], r[f"{o}_sem"] = "0", "0"
    r["drawbar_pull_mean"], r["drawbar_pull_sem"] = str(dbp), str(dbp_se)
    r["gross_traction_mean"], r["gross_traction_sem"] = "200", "10"
    r["sinkage_mean"], r["sinkage_sem"] = str(sink), "0.001"
    r["Fz_mean"] = "980"
    return r


ROWS = [
    row("a", "paper", 1, -10.0, 4.0, 0.050, 150.0),
    row("b", "preview", 1, -100.0, 3.0, 0.060, 1.0),
    row("c", "preview", 2, -80.0, 3.0, 0.064, 3.0),
]


def test_errors_are_differences_from_paper_with_the_error_of_the_difference():
    by_point, errors = fidelity.compare(ROWS)
    p = ("1311", 0.0, 0.216)
    assert set(by_point[p]) == {"paper", "preview"}
    assert by_point[p]["preview"]["n"] == 2
    d, se = errors[p]["preview"]["drawbar_pull"]
    assert d == -90.0 + 10.0
    # Two seeds 20 N apart: the scatter between them (10 N) beats the per-run errors
    # (sqrt(3² + 3²)/2), so the preview's error is 10 N; paper's is 4 N.
    assert math.isclose(se, math.sqrt(10.0 ** 2 + 4.0 ** 2), rel_tol=1e-12)
    ds, _ = errors[p]["preview"]["sinkage"]
    assert math.isclose(ds, 0.012, rel_tol=1e-9)
    assert by_point[p]["preview"]["wall_per_sim"][0] == 2.0


def test_points_without_a_paper_row_are_left_out():
    by_point, errors = fidelity.compare(ROWS[1:])
    assert by_point == {} and errors == {}


def test_report_has_the_fidelity_table_and_plot(tmp_path):
    table = tmp_path / "t.csv"
    with open(table, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(ROWS[0]))
        w.writeheader()
        w.writerows(ROWS)
    md = open(build_report(str(table), str(tmp_path / "out"), fit=False)).read()
    assert "## Fidelity presets against `paper`" in md
    assert "| 1311, 0°, 21.6 % | preview | 2 | 2.0 | -90.0 ± 10.0 |" in md
    assert "| | vs paper | | 75× faster | Δ -80.0 ± 10.8 |" in md
    assert (tmp_path / "out" / "fidelity_trade.png").stat().st_size > 10_000
