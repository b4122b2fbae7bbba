"""wheelsoil-sweep on a tiny Bekker/Janosi grid on Dask LocalClusters of 2 worker
processes: every row against the independent reference (tests/python/bekker_ref.py),
a failing point (slip 1: Bekker/Janosi refuses it) records the FMU's error while the
rest finish, and a sweep stopped after k points then resumed gives the table of an
uninterrupted sweep (same values for the same point ids), also when the last line
was cut off mid-write. Every cluster is closed by the test that made it."""

import csv
import math
import os
import pathlib

import fmpy
import pytest
from distributed import LocalCluster

import bekker_ref as ref
from wheelsoil import grid as G
from wheelsoil import sweep
from wheelsoil.table import latest_by_id, read_rows

GRID = ["--materials", "1311,1111", "--side-slips", "0,12", "--slips", "0,0.216,1.0",
        "--soil-model", "bekker_janosi", "--stop-time", "0.03", "--window", "0.02",
        "--step", "0.01", "--quiet"]
N_POINTS, N_FAILING = 12, 4
ROOT = pathlib.Path(__file__).resolve().parents[2]
#: Columns that differ between two runs of the same point by design (git_commit: the
#: checkout may get a commit between the two runs).
VOLATILE = {"wall_s", "wall_per_sim", "finished_utc", "worker", "git_commit"}


def run(fmu, table, *extra):
    return sweep.main(GRID + ["--fmu", fmu, "--table", str(table), *extra])


@pytest.fixture(scope="module")
def full_table(fmu_path, tmp_path_factory):
    """The uninterrupted sweep, on its own LocalCluster (the default path: --workers 2)."""
    t = tmp_path_factory.mktemp("sweep") / "full.csv"
    assert run(fmu_path, t, "--workers", "2") == 0
    return t


@pytest.fixture(scope="module")
def cluster():
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                     dashboard_address=None)
    yield c
    c.close()


def test_tiny_bekker_grid_matches_the_reference_and_records_the_failing_points(full_table):
    rows = read_rows(full_table)
    assert len(rows) == N_POINTS and len({r["point_id"] for r in rows}) == N_POINTS
    failed = [r for r in rows if r["error"]]
    assert len(failed) == N_FAILING and all(r["slip"] == 1.0 for r in failed)
    for r in failed:
        assert "fmi2ExitInitializationMode" in r["error"]
        assert "slip = 1 outside [-1, 1)" in r["error"] and "soil_model = dem" in r["error"], r["error"]
        assert r["drawbar_pull_mean"] == ""
    pids = set()
    for r in rows:
        pids.add(r["worker"].rsplit(":", 1)[1])
        assert r["fmu_guid"].startswith("{") and len(r["fmu_sha256"]) == 16
        assert r["n_samples"] == (2 if not r["error"] else "")
        if r["error"]:
            continue
        beta = math.radians(r["side_slip_deg"])
        want = ref.evaluate_load(ref.PRESETS[str(r["material"])], ref.WHEEL_RADIUS,
                                 ref.WHEEL_WIDTH, ref.WHEEL_LOAD, r["slip"], beta)
        for col, field, scale in [("drawbar_pull", "drawbar_pull", 1.0),
                                  ("gross_traction", "gross_traction", 1.0),
                                  ("side_force", "side_force", 1.0), ("Fz", "fz", 1.0),
                                  ("sinkage", "sinkage", 1e-3)]:
            got = r[f"{col}_mean"]
            assert abs(got - want[field]) <= 1e-9 * max(abs(want[field]), scale), (r, col)
            assert r[f"{col}_sem"] <= 1e-9 * max(abs(want[field]), scale)  # steady: no scatter
        assert r["slip_ratio_mean"] == pytest.approx(r["slip"], abs=1e-12)
        assert r["wall_s"] > 0 and r["wall_per_sim"] == pytest.approx(r["wall_s"] / 0.03)
    # one FMU run per task in the cluster's worker processes, never in this one
    assert str(os.getpid()) not in pids and 1 <= len(pids) <= 2


def comparable(path):
    return {k: {c: v for c, v in r.items() if c not in VOLATILE}
            for k, r in latest_by_id(read_rows(path, numbers=False)).items()}


def test_resume_after_an_interrupted_sweep_gives_the_uninterrupted_table(fmu_path, full_table,
                                                                          cluster, tmp_path):
    t = tmp_path / "resumed.csv"
    addr = ["--scheduler", cluster.scheduler_address]
    assert run(fmu_path, t, *addr, "--max-points", "5") == 0
    assert len(read_rows(t)) == 5
    # a kill in the middle of a write leaves a partial last line: it is dropped on resume
    with open(t, "a") as f:
        f.write("deadbeefdeadbeef,1311,0.0")
    assert run(fmu_path, t, *addr) == 0
    rows = read_rows(t)
    assert len(rows) == N_POINTS and len({r["point_id"] for r in rows}) == N_POINTS
    assert comparable(t) == comparable(full_table)
    with open(t) as f:
        assert all(len(r) == len(rows[0]) for r in csv.reader(f))
    # a third run finds nothing to do and leaves the table as it was
    before = t.read_bytes()
    assert run(fmu_path, t, *addr) == 0
    assert t.read_bytes() == before


def test_retry_errors_reruns_only_the_failing_points(fmu_path, full_table, cluster, tmp_path):
    t = tmp_path / "retry.csv"
    t.write_bytes(full_table.read_bytes())
    assert run(fmu_path, t, "--scheduler", cluster.scheduler_address, "--retry-errors") == 0
    rows = read_rows(t)
    assert len(rows) == N_POINTS + N_FAILING
    assert all(r["error"] for r in rows[N_POINTS:])
    assert comparable(t) == comparable(full_table)


def test_unknown_fmu_variable_and_missing_fidelity_are_clear_errors(fmu_path, tmp_path, capsys):
    t = tmp_path / "x.csv"
    assert run(fmu_path, t, "--param", "dem.nonsense=1", "--dry-run") == 2
    err = capsys.readouterr().err
    assert "'dem.nonsense' does not exist" in err and "remedy" in err, err
    has_fidelity = any(v.name == "dem.fidelity" for v in fmpy.read_model_description(fmu_path).modelVariables)
    code = sweep.main(["--fmu", fmu_path, "--table", str(t), "--soil-model", "dem",
                       "--fidelity", "preview", "--dry-run"])
    err = capsys.readouterr().err
    if has_fidelity:
        assert code == 0
    else:
        assert code == 2 and "dem.fidelity" in err and "does not declare" in err, err
    assert not t.exists()  # a dry run writes nothing
    for bad, words in [(["--stop-time", "0.105"], "not a whole number of steps"),
                       (["--window", "5"], "exceeds stop_time"),
                       (["--materials", "9999"], "unknown material")]:
        code = run(fmu_path, t, *bad, "--dry-run" if bad[0] != "--materials" else "--quiet")
        err = capsys.readouterr().err
        if bad[0] == "--materials":  # an unknown material fails in the FMU: every point records it
            assert code == 0 and all("9999" in r["error"] for r in read_rows(t)), read_rows(t)
        else:
            assert code == 2 and words in err, err


def test_point_ids_follow_the_point_and_the_protocol_not_the_order(fmu_path):
    md = fmpy.read_model_description(fmu_path)
    g, p, pr, _ = G.merge_config({}, {"materials": ["1311", "1111"], "slips": [0.1, 0.2],
                                      "soil_models": ["dem"]}, {"dem.bed_length": [2.4]})
    pts, _ = G.expand(g, p, pr, md)
    g2 = dict(g, materials=["1111", "1311"], slips=[0.2, 0.1])
    pts2, _ = G.expand(g2, p, pr, md)
    assert {x.id for x in pts} == {x.id for x in pts2} and len(pts) == 4
    pr3 = dict(pr, stop_time=pr["stop_time"] + 1)
    pts3, _ = G.expand(g, p, pr3, md)
    assert not {x.id for x in pts} & {x.id for x in pts3}
    # Bekker/Janosi ignores seeds and dem.* knobs; towed has no slip axis
    g4 = dict(g, soil_models=["bekker_janosi"], seeds=[1, 2, 3], drive_modes=["prescribed", "towed"])
    pts4, _ = G.expand(g4, p, pr, md)
    assert len(pts4) == 2 * 2 + 2
    assert all("seed" not in x.values and "dem.bed_length" not in x.values for x in pts4)
    assert all("slip" not in x.values for x in pts4 if x.values["drive_mode"] == "towed")


CONFIGS = sorted((ROOT / "python" / "configs").glob("*.toml")) + sorted(
    (ROOT / "tests" / "python" / "data").glob("*.toml"))


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.name)
def test_committed_configs_expand_against_the_fmu(path, fmu_path):
    md = fmpy.read_model_description(fmu_path)
    grids, pr, out = G.merge_grids(G.load_toml(path))
    pts, keys = G.expand_all(grids, pr, md)
    assert pts and len({p.id for p in pts}) == len(pts) and out.get("table")
    if path.name == "paper_fig4.toml":
        # figure 4/5 grid: 2 materials x 4 side slips x 9 slips; figure 6 adds slip -40 %,
        # towed and self-propelled (-5.9 and 21.6 % are in the first grid)
        assert len(grids) == 2 and len(pts) == 72 + 3
        assert {p.values["drive_mode"] for p in pts} == {"prescribed", "towed", "self_propelled"}


def test_ctrl_c_mid_sweep_keeps_the_finished_rows_stops_the_workers_and_resumes(fmu_path, cluster,
                                                                                tmp_path):
    import signal
    import subprocess
    import sys
    import time

    import psutil

    t = tmp_path / "sigint.csv"
    # Bekker/Janosi with 2,000 steps a point: a quarter of a second each, long enough to interrupt
    args = ["--materials", "1311,1111", "--side-slips", "0,12", "--slips", "0,0.1,0.216",
            "--soil-model", "1", "--stop-time", "2", "--window", "1", "--step", "0.001",
            "--fmu", fmu_path, "--table", str(t)]
    # SIGINT back to its default in the child: a runner started in the background of a
    # non-interactive shell passes SIGINT on as ignored, and Python then installs no
    # KeyboardInterrupt handler, so the sweep would never see the interrupt.
    p = subprocess.Popen([sys.executable, "-m", "wheelsoil.sweep", *args, "--workers", "2"],
                         stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline = time.monotonic() + 60
        while not (t.exists() and len(t.read_text().splitlines()) >= 3):
            assert p.poll() is None and time.monotonic() < deadline, "no rows came"
            time.sleep(0.05)
        kids = psutil.Process(p.pid).children(recursive=True)
        p.send_signal(signal.SIGINT)
        err = p.communicate(timeout=60)[1]
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    n = len(read_rows(t))
    assert 2 <= n < 12 and f"interrupted; {n} of 12 points written" in err, err
    gone = psutil.wait_procs(kids, timeout=20)[1]
    assert not gone, f"worker processes left running: {gone}"
    before = t.read_text()
    assert sweep.main(args + ["--quiet", "--scheduler", cluster.scheduler_address]) == 0
    after = t.read_text()
    assert after.startswith(before)  # finished rows are kept as they were
    rows = read_rows(t)
    assert len(rows) == 12 and len({r["point_id"] for r in rows}) == 12
    for r in rows:
        want = ref.evaluate_load(ref.PRESETS[str(r["material"])], ref.WHEEL_RADIUS, ref.WHEEL_WIDTH,
                                 ref.WHEEL_LOAD, r["slip"], math.radians(r["side_slip_deg"]))
        assert r["drawbar_pull_mean"] == pytest.approx(want["drawbar_pull"], rel=1e-9, abs=1e-9)
        assert r["n_samples"] == 1000
