"""wheelsoil.calsummary: the README's table of calibration runs from their CSVs."""

import csv

from wheelsoil import calsummary

HEAD = ["candidate", "shape", "spheres", "distance_r", "mean_volume_ratio", "size_distribution", "size_spread",
        "rolling_friction_pp_surrogate", "seeds"]
OUT = ["bulk_density", "repose_drawdown_deg", "dbp_s21.6_b12", "gte_s21.6_b12", "sink_s21.6_b12"]


def write(folder, rows):
    folder.mkdir()
    cols = HEAD + [f"{o}_{k}" for o in OUT for k in ["mean", "sem", "target", "tol"]] + ["score", "best"]
    with open(folder / "calibration.csv", "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)


def row(k, rf, sink, best):
    r = {"candidate": k, "shape": "line", "spheres": 2, "distance_r": 0.7, "mean_volume_ratio": 1.504,
         "size_distribution": "uniform", "size_spread": 0, "rolling_friction_pp_surrogate": rf, "seeds": "1 2",
         "score": 4.4 + k, "best": "true" if best else "false"}
    for o in OUT:
        r.update({f"{o}_mean": 10.0 * k, f"{o}_sem": 1.0, f"{o}_target": 5.0, f"{o}_tol": 2.0})
    r["sink_s21.6_b12_mean"], r["sink_s21.6_b12_sem"] = sink, 0.0012
    r["sink_s21.6_b12_target"], r["sink_s21.6_b12_tol"] = 0.0322, 0.00966
    return r


def test_rows_marks_and_units(tmp_path):
    write(tmp_path / "a", [row(1, 0, 0.0662, True), row(2, 0.1, 0.0746, False)])
    write(tmp_path / "b", [row(1, 0, 0.0666, True)])
    lines, targets = calsummary.table([tmp_path / "a", tmp_path / "b"])
    assert len(lines) == 2 + 3
    assert "| a | 1 (best) | line of 2, d 0.70 r, V 1.50, one size, μr,pp 0 |" in lines[2]
    # sinkage in millimetres, with its standard error
    assert "| 66.2 ± 1.2 |" in lines[2] and "| 74.6 ± 1.2 |" in lines[3]
    assert lines[0].count("|") == lines[2].count("|")
    # identical targets are listed once, naming both runs
    assert len(targets) == 1 and targets[0].startswith("a, b: ") and "sinkage 32.2 ± 9.7 mm" in targets[0]


def test_a_missing_table_is_a_clear_error(tmp_path, capsys):
    assert calsummary.main([str(tmp_path / "nothing")]) == 2
    assert "no calibration table" in capsys.readouterr().err
