"""wheelsoil.samecheck: two sweep tables compared point by point over seeds. Checked
on synthetic tables: draws of one distribution stay inside 3 standard errors, a
shift of 10 standard errors is caught, and the difference is computed on the means
over seeds (a per-seed mix-up or a sign error would show)."""

import csv

import numpy as np

from wheelsoil import samecheck

COLS = ["point_id"] + list(samecheck.KEY) + ["seed", "error"] + [f"{o}_{s}" for o in samecheck.OUTPUTS for s in ("mean", "sem")]


def write(path, shift, rng, seeds=6, sd=5.0):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLS)
        w.writeheader()
        for beta in (0, 12):
            for seed in range(seeds):
                r = {"point_id": f"p{beta}-{seed}", "material": "1311", "side_slip_deg": beta, "slip": 0.216, "drive_mode": "prescribed",
                     "soil_model": "dem", "fidelity": "standard", "seed": seed, "error": ""}
                for o in samecheck.OUTPUTS:
                    r[f"{o}_mean"] = 100.0 + beta + shift + rng.normal(0.0, sd)
                    r[f"{o}_sem"] = 1.0
                w.writerow(r)


def test_same_distribution_passes_and_a_shift_of_ten_standard_errors_fails(tmp_path):
    rng = np.random.default_rng(5)
    a, b, c = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"
    write(a, 0.0, rng)
    write(b, 0.0, rng)
    # Standard error of a 6-seed mean of sd 5 is about 2, of the difference about 2.9.
    write(c, 29.0, rng)
    assert samecheck.main([str(a), str(b)]) == 0
    assert samecheck.main([str(a), str(c)]) == 1
    rows = samecheck.compare(a, c)
    assert len(rows) == 2 * len(samecheck.OUTPUTS)
    for _, _, before, after, d, z in rows:
        assert abs(d - (after[0] - before[0])) < 1e-12
        assert 20.0 < d < 38.0 and z > 5.0


def test_tables_without_a_common_point_are_an_error(tmp_path, capsys):
    rng = np.random.default_rng(1)
    a = tmp_path / "a.csv"
    write(a, 0.0, rng)
    rows = list(csv.DictReader(open(a)))
    for r in rows:
        r["material"] = "1111"
        r["point_id"] += "-1111"
    b = tmp_path / "b.csv"
    with open(b, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLS)
        w.writeheader()
        w.writerows(rows)
    assert samecheck.main([str(a), str(b)]) == 2
    assert "share no grid point" in capsys.readouterr().err
