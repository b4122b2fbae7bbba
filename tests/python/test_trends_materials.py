"""``wheelsoil.trends --materials``: the two materials in the roles of 1311 and
1111 (the calibrated presets' sweep, ``python/configs/trends_cal.toml``), on a
synthetic table whose differences are known."""

import csv

from wheelsoil import trends

OUTS = ("drawbar_pull", "sinkage", "Fy", "Mx", "Mz", "Fz")


def _table(path, materials):
    """Sinkage 0.030 m for the first material and 0.040 m for the second, drawbar
    pull 100 N at 0 deg and 60 N at 12 deg (20 N less for the second); seed s
    adds 0.001 s to every mean so the seeds scatter."""
    head = ["point_id", "material", "side_slip_deg", "seed", "error"]
    head += [f"{o}_{k}" for o in OUTS for k in ("mean", "sem")]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head)
        for mi, m in enumerate(materials):
            for beta in (0, 12):
                for s in (1, 2, 3):
                    v = {"drawbar_pull": (100 if beta == 0 else 60) - 20 * mi, "sinkage": 0.030 + 0.010 * mi,
                         "Fy": 10 * beta, "Mx": 2 * beta, "Mz": 0.2 * beta, "Fz": 980.33}
                    row = [f"{m}-{beta}-{s}", m, beta, s, ""]
                    for o in OUTS:
                        row += [v[o] + 0.001 * s, 1.0 if o != "sinkage" else 0.001]
                    w.writerow(row)


def test_named_materials_take_the_roles_of_1311_and_1111(tmp_path, capsys):
    p = tmp_path / "t.csv"
    _table(p, ("1311-cal", "1111-cal"))
    assert trends.main([str(p), "--materials", "1311-cal,1111-cal"]) == 0
    out = capsys.readouterr().out
    rows = {line.split(" | ")[0].lstrip("| "): line for line in out.splitlines() if line.startswith("| ")}
    assert "| 10.00 ± " in rows["sinkage 1111-cal minus 1311-cal [mm] (both side slips)"], out
    assert "| 20.00 ± " in rows["drawbar pull 1311-cal minus 1111-cal (both side slips)"], out
    assert "| 40.00 ± " in rows["drawbar pull at 0° minus 12° (both materials)"], out
    # The default names are not in this table: a clear error, not a wrong table.
    assert trends.main([str(p)]) == 2
    assert "1311" in capsys.readouterr().err
    assert trends.main([str(p), "--materials", "1311-cal"]) == 2
