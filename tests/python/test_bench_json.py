"""`dem_bench --json`: one JSON object on stdout that machines can read, with the
sweep's rows as asked for (issue 10, benchmark output for machines)."""

import json
import os
import pathlib
import pty
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]


def bench_binary():
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    subprocess.run(["cargo", "build", "--release", "--quiet", "--example", "dem_bench"], cwd=ROOT, check=True)
    return target / "release" / "examples" / "dem_bench"


def test_dem_bench_json_is_one_object_with_a_row_per_sweep_point():
    out = subprocess.run(
        [str(bench_binary()), "--no-fill", "--sweep", "--sizes", "1500,3000", "--sweep-steps", "2", "--threads", "1",
         "--json"],
        cwd=ROOT, check=True, capture_output=True, text=True, timeout=300,
    )
    doc = json.loads(out.stdout)  # the whole of stdout, nothing else on it
    assert doc["bench"] == "dem_bench"
    assert doc["threads"] == 1
    assert doc["fill"] is None
    rows = doc["sweep"]
    assert [(r["kind"], r["spheres"]) for r in rows] == [
        ("spheres", 1500), ("spheres", 3000), ("clumps", 1500), ("clumps", 3000)]
    for r in rows:
        assert r["bodies"] == (r["spheres"] if r["kind"] == "spheres" else r["spheres"] // 2)
        assert r["steps"] == 2
        assert r["us_per_sphere_step"] > 0
        # ms per step and µs per sphere-step are one measurement in two units.
        assert abs(r["ms_per_step"] * 1e3 / r["spheres"] - r["us_per_sphere_step"]) < 1e-6 * r["us_per_sphere_step"] + 1e-9
        shares = [r[k] for k in ("neighbors_pct", "pair_forces_pct", "geometry_pct", "gather_pct", "integrate_pct")]
        assert all(s >= 0 for s in shares)
        assert abs(sum(shares) - 100.0) < 1e-6
    # The human report went to stderr, and no progress bar where it is not a terminal.
    assert "scaling sweep" in out.stderr
    assert "of the sphere-steps" not in out.stderr


def test_dem_bench_sweep_rounds_give_each_point_its_median_and_minimum_over_the_rounds():
    # issue 10: the sweep in rounds; each row's figures are those of its own
    # rounds, which JSON lists.
    out = subprocess.run(
        [str(bench_binary()), "--no-fill", "--sweep", "--sizes", "1500,3000", "--sweep-steps", "2", "--sweep-rounds",
         "3", "--threads", "1", "--json"],
        cwd=ROOT, check=True, capture_output=True, text=True, timeout=300,
    )
    rows = json.loads(out.stdout)["sweep"]
    assert [(r["kind"], r["spheres"]) for r in rows] == [
        ("spheres", 1500), ("spheres", 3000), ("clumps", 1500), ("clumps", 3000)]
    for r in rows:
        runs = r["rounds_us_per_sphere_step"]
        assert r["rounds"] == 3 and len(runs) == 3 and all(x > 0 for x in runs)
        assert r["us_per_sphere_step"] == sorted(runs)[1]
        assert r["us_per_sphere_step_min"] == min(runs)
    assert out.stderr.count("dearest over cheapest point") == 2


def test_dem_bench_sweep_warmup_lets_the_lattice_fall_into_contact_and_rows_say_how_much():
    # issue 10: a per-sphere cost compares only at equal work per sphere, so
    # each row names its warm-up and its contacts and listed pairs per sphere.
    # The lattice starts at rest with a gap between neighbours: without a
    # warm-up nothing touches; after one, gravity has pressed it into contact.
    def rows(warmup):
        out = subprocess.run(
            [str(bench_binary()), "--no-fill", "--sweep", "--sizes", "1500", "--sweep-steps", "2", "--sweep-warmup",
             str(warmup), "--threads", "1", "--json"],
            cwd=ROOT, check=True, capture_output=True, text=True, timeout=300,
        )
        assert f"{warmup} warm-up steps" in out.stderr
        return {r["kind"]: r for r in json.loads(out.stdout)["sweep"]}

    cold, warm = rows(0), rows(1500)
    for kind in ("spheres", "clumps"):
        for r, w in ((cold[kind], 0), (warm[kind], 1500)):
            assert r["warmup"] == w
            assert 0 <= r["pair_contacts_per_sphere"] <= r["listed_pairs_per_sphere"]
        assert cold[kind]["pair_contacts_per_sphere"] < 0.01, cold[kind]
        assert warm[kind]["pair_contacts_per_sphere"] > 0.3, warm[kind]


def test_dem_bench_sweep_shows_progress_on_a_terminal_and_keeps_stdout_clean():
    # A sweep with a long warm-up runs minutes without a row: where stderr is
    # a terminal it shows a bar per kind, and stdout stays one JSON object.
    master, slave = pty.openpty()
    proc = subprocess.Popen(
        [str(bench_binary()), "--no-fill", "--sweep", "--sizes", "1500", "--sweep-steps", "2", "--sweep-warmup", "300",
         "--threads", "1", "--json"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=slave,
    )
    os.close(slave)
    seen = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the terminal's other end closed: the child is done
            break
        if not data:
            break
        seen.append(data)
    os.close(master)
    stdout, _ = proc.communicate(timeout=300)
    assert proc.returncode == 0
    tty = b"".join(seen).decode("utf-8", "replace")
    assert "spheres 1500: warm-up" in tty and "clumps 1500: warm-up" in tty
    assert "100 % of the sphere-steps" in tty
    rows = json.loads(stdout)["sweep"]
    assert [(r["kind"], r["spheres"]) for r in rows] == [("spheres", 1500), ("clumps", 1500)]


def test_dem_bench_sweep_refuses_zero_rounds():
    out = subprocess.run(
        [str(bench_binary()), "--no-fill", "--sweep", "--sweep-rounds", "0", "--threads", "1"],
        cwd=ROOT, capture_output=True, text=True, timeout=60,
    )
    assert out.returncode == 2
    assert "--sweep-rounds" in out.stderr


def test_dem_bench_balance_json_predicts_at_most_linear_speed_up_from_every_stage():
    # issue 10 item 2: the work-balance rows, on tiny beds.
    out = subprocess.run(
        [str(bench_binary()), "--no-fill", "--balance", "--balance-sizes", "3000", "--balance-steps", "3",
         "--balance-rounds", "1", "--balance-warmup", "5", "--threads", "1", "--json"],
        cwd=ROOT, check=True, capture_output=True, text=True, timeout=300,
    )
    doc = json.loads(out.stdout)
    rows = doc["balance"]
    assert [(r["kind"], r["spheres"]) for r in rows] == [("spheres", 3000), ("clumps", 3000)]
    for r in rows:
        assert r["workers"] == [2, 4, 8, 16]
        for pred in (r["predicted_queue"], r["predicted_blocks"]):
            assert len(pred) == 4
            # The serial part and the regions' own cost stay: never more
            # than linear.
            assert all(1.0 <= s <= p + 1e-9 for s, p in zip(pred, r["workers"])), pred
        # Blocks for 4, 8 and 16 workers split those for 2: never slower.
        assert r["predicted_blocks"] == sorted(r["predicted_blocks"]), r["predicted_blocks"]
        names = {g["region"] for g in r["regions"]}
        assert {"pair_forces/rows", "gather/bodies", "integrate/bodies", "geometry/contacts"} <= names, names
        for g in r["regions"]:
            assert all(0.0 < e <= 1.0 for e in g["efficiency_queue"] + g["efficiency_blocks"]), g
        lo, hi = r["measured_2t_range"]
        assert 0 < lo <= r["measured_2t"] + 1e-3 and r["measured_2t"] <= hi + 1e-3, (lo, r["measured_2t"], hi)
        assert r["serial_us_per_step"] >= 0 and r["rounds"] == 1
    assert "work balance" in out.stderr
