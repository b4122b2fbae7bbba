"""``wheelsoil-sweep``: run a grid of FMU points on Dask, appending each finished point
to a CSV results table; rerun the same command to resume an interrupted sweep.

    wheelsoil-sweep --config python/configs/tiny.toml
    wheelsoil-sweep --materials 1311,1111 --side-slips 0,12 --slips 0,0.216,0.548 \\
        --soil-model dem --param dem.bed_length=2.4 --stop-time 3 --window 1 --table out/s.csv

Each point is one FMU run (``wheelsoil.runner.run_point``) in a worker process of a
``distributed.LocalCluster`` (one single-threaded worker process per core by default;
``--workers N``), or of an existing cluster (``--scheduler ADDRESS``: its workers need
this package and fmpy installed and the FMU path readable).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import logging
import os
import pathlib
import subprocess
import sys
import time

from . import grid as G
from .runner import OUTPUTS
from .table import ResultsTable, latest_by_id, read_rows

__all__ = ["main", "run_sweep", "columns_for", "default_fmu"]

ROOT = pathlib.Path(__file__).resolve().parents[2]


def default_fmu():
    """``$WHEELSOIL_FMU``, else the repo's ``target/fmu/WheelSoil.fmu``."""
    return os.environ.get("WHEELSOIL_FMU") or str(ROOT / "target" / "fmu" / "WheelSoil.fmu")


def _git_id():
    try:
        sha = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (sha + ("-dirty" if dirty else "")) if sha else ""
    except (OSError, subprocess.SubprocessError):
        return ""


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()[:16]


PROTOCOL_COLUMNS = ["stop_time", "average_window", "step", "rim_speed"]
META_COLUMNS = ["n_samples", "wall_s", "wall_per_sim", "stress_csv", "velocity_csv", "git_commit", "fmu_guid",
                "fmu_sha256", "finished_utc", "worker", "error"]


def columns_for(point_keys):
    """The table's columns for a grid with these point keys."""
    outs = [f"{n}_{s}" for n in OUTPUTS for s in ("mean", "sem")]
    return ["point_id"] + list(point_keys) + PROTOCOL_COLUMNS + outs + META_COLUMNS


def _csv_list(s, conv=str):
    if s is None:
        return None
    return [conv(x) for x in s.split(",") if x.strip() != ""]


def _num(x):
    x = x.strip()
    try:
        return int(x)
    except ValueError:
        return float(x)


def _param_flag(items):
    out = {}
    for it in items or []:
        if "=" not in it:
            raise G.SweepConfigError(f"--param {it!r}: expected NAME=VALUE[,VALUE...], "
                                     "e.g. --param dem.bed_length=2.4")
        name, vals = it.split("=", 1)

        def conv(v):
            try:
                return _num(v)
            except ValueError:
                return v.strip()
        out[name.strip()] = [conv(v) for v in vals.split(",")]
    return out


def parser():
    p = argparse.ArgumentParser(
        prog="wheelsoil-sweep",
        description="Run a grid of WheelSoil FMU points on Dask into a resumable CSV table.")
    p.add_argument("--config", help="TOML file with [grid], [grid.params], [protocol], [output]")
    g = p.add_argument_group("grid (comma-separated lists; override the config)")
    g.add_argument("--materials")
    g.add_argument("--side-slips", help="side-slip angles in degrees")
    g.add_argument("--slips", help="slip ratios, e.g. -0.059,0.216 (prescribed drive mode)")
    g.add_argument("--drive-modes", help="prescribed, towed, self_propelled (names or 1-3)")
    g.add_argument("--soil-model", help="bekker_janosi (1) and/or dem (2)")
    g.add_argument("--seeds", help="dem.seed values")
    g.add_argument("--fidelity", help="dem.fidelity values (needs an FMU that declares it)")
    g.add_argument("--param", action="append", metavar="NAME=V[,V...]",
                   help="any FMU parameter, one value or an axis (repeatable)")
    r = p.add_argument_group("protocol")
    r.add_argument("--stop-time", type=float)
    r.add_argument("--window", type=float, help="averaging window at the end of the run [s]")
    r.add_argument("--step", type=float, help="communication step [s]")
    r.add_argument("--rim-speed", type=float, help="omega * r [m/s]")
    r.add_argument("--stress", action="store_true", default=None,
                   help="DEM points write a stress-profile CSV beside the table")
    r.add_argument("--stress-interval", type=float)
    r.add_argument("--velocity", action="store_true", default=None,
                   help="DEM points write a velocity-field CSV (dem.velocity_csv) beside the table")
    r.add_argument("--velocity-interval", type=float)
    r.add_argument("--dem-threads", type=int, help="dem.threads of each DEM run (default 1)")
    o = p.add_argument_group("run")
    o.add_argument("--table", help="results CSV (default out/sweep.csv)")
    o.add_argument("--fmu", help="the FMU (default $WHEELSOIL_FMU or target/fmu/WheelSoil.fmu)")
    o.add_argument("--workers", type=int, help="LocalCluster worker processes (default: cores)")
    o.add_argument("--scheduler", help="address of an existing Dask scheduler")
    o.add_argument("--max-points", type=int,
                   help="run at most this many of the points not yet in the table, then stop")
    o.add_argument("--retry-errors", action="store_true",
                   help="run again the points whose row has an error")
    o.add_argument("--dry-run", action="store_true", help="list the points to run and exit")
    o.add_argument("--quiet", action="store_true", help="no progress line")
    return p


class Progress:
    """A one-line text progress report on stderr (rewritten in place on a terminal)."""

    def __init__(self, total, skipped, quiet=False, stream=sys.stderr):
        self.total, self.skipped, self.quiet, self.stream = total, skipped, quiet, stream
        self.done = self.errors = 0
        self.t0 = time.monotonic()
        self.tty = hasattr(stream, "isatty") and stream.isatty()

    def update(self, row):
        self.done += 1
        self.errors += bool(row.get("error"))
        if self.quiet:
            return
        el = time.monotonic() - self.t0
        eta = el / self.done * (self.total - self.done)
        bar_n = 24
        fill = int(bar_n * self.done / max(self.total, 1))
        line = (f"[{'#' * fill}{'.' * (bar_n - fill)}] {self.done}/{self.total} points"
                f" ({self.errors} failed, {self.skipped} already in the table)"
                f" {el:.0f} s elapsed, ETA {eta:.0f} s")
        if self.tty:
            self.stream.write("\r" + line + ("\n" if self.done == self.total else ""))
        else:
            self.stream.write(line + f"  [{row.get('point_id', '')}]\n")
        self.stream.flush()


def run_sweep(args):
    """Run the sweep the parsed arguments describe; returns the process exit code."""
    import fmpy

    cfg = G.load_toml(args.config) if args.config else {}
    grid_flags = {
        "materials": _csv_list(args.materials),
        "side_slips_deg": _csv_list(args.side_slips, float),
        "slips": _csv_list(args.slips, float),
        "drive_modes": _csv_list(args.drive_modes, lambda x: _num(x) if x.isdigit() else x),
        "soil_models": _csv_list(args.soil_model, lambda x: _num(x) if x.isdigit() else x),
        "seeds": _csv_list(args.seeds, int),
        "fidelity": _csv_list(args.fidelity),
    }
    prot_flags = {"stop_time": args.stop_time, "average_window": args.window, "step": args.step,
                  "rim_speed": args.rim_speed, "stress_profiles": args.stress,
                  "stress_interval": args.stress_interval, "velocity_fields": args.velocity,
                  "velocity_interval": args.velocity_interval, "dem_threads": args.dem_threads}
    grids, protocol, output = G.merge_grids(cfg, grid_flags, _param_flag(args.param),
                                            prot_flags, {"table": args.table})
    fmu = args.fmu or output.get("fmu") or default_fmu()
    if not os.path.isfile(fmu):
        raise G.SweepConfigError(
            f"the FMU {fmu} does not exist; remedy: `cargo run --release --bin package-fmu` "
            "builds target/fmu/WheelSoil.fmu, or set WHEELSOIL_FMU / --fmu")
    fmu = os.path.abspath(fmu)
    md = fmpy.read_model_description(fmu)
    points, keys = G.expand_all(grids, protocol, md, fmu_label=f"the FMU {fmu}")
    table_path = output.get("table") or "out/sweep.csv"
    if args.dry_run:  # writes nothing, not even the header
        table = None
        last = latest_by_id(read_rows(table_path, numbers=False)) if os.path.exists(table_path) else {}
        done = {k for k, r in last.items() if not (args.retry_errors and r.get("error"))}
    else:
        table = ResultsTable(table_path, columns_for(keys))
        done = table.done(include_errors=not args.retry_errors)
    todo = [p for p in points if p.id not in done]
    skipped = len(points) - len(todo)
    if args.max_points is not None:
        todo = todo[:max(0, args.max_points)]
    print(f"wheelsoil-sweep: {len(points)} points, {skipped} already in {table_path}, "
          f"running {len(todo)}", file=sys.stderr)
    if args.dry_run:
        for p in todo:
            print(p.id, p.values)
        return 0
    if not todo:
        return 0

    stem = os.path.splitext(os.path.basename(table_path))[0]
    stress_dir = velocity_dir = None
    if protocol["stress_profiles"]:
        stress_dir = os.path.join(os.path.dirname(os.path.abspath(table_path)), f"{stem}_stress")
        os.makedirs(stress_dir, exist_ok=True)
    if protocol.get("velocity_fields"):
        velocity_dir = os.path.join(os.path.dirname(os.path.abspath(table_path)), f"{stem}_velocity")
        os.makedirs(velocity_dir, exist_ok=True)
    meta = {"git_commit": _git_id(), "fmu_guid": md.guid, "fmu_sha256": _sha256(fmu)}
    prot_cols = {k: protocol[k] for k in PROTOCOL_COLUMNS}

    from distributed import Client, LocalCluster, as_completed

    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        n = args.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    progress = Progress(len(todo), skipped, quiet=args.quiet)
    futures = {}
    rows_before = len(table.rows)
    try:
        from .runner import run_point

        for p in todo:
            stress = velocity = None
            if stress_dir and p.values["soil_model"] == "dem":
                stress = os.path.join(stress_dir, f"{p.id}.csv")
                if os.path.exists(stress):
                    os.remove(stress)  # a run cut off earlier left a partial profile
            if velocity_dir and p.values["soil_model"] == "dem":
                velocity = os.path.join(velocity_dir, f"{p.id}.csv")
                if os.path.exists(velocity):
                    os.remove(velocity)  # likewise a partial field
            f = client.submit(run_point, fmu, p.values, protocol, stress, velocity,
                              key=f"wheelsoil-point-{p.id}", pure=False)
            futures[f] = (p, stress, velocity)
        for f in as_completed(list(futures)):
            p, stress, velocity = futures[f]
            try:
                res = f.result()
            except Exception as e:  # the worker died (KilledWorker) or the task raised
                res = {"error": f"the worker running this point failed: {type(e).__name__}: {e}"}
            row = {"point_id": p.id, **p.values, **prot_cols, **res, **meta}
            if stress and os.path.exists(stress):
                row["stress_csv"] = os.path.relpath(stress, os.path.dirname(os.path.abspath(table_path)))
            if velocity and os.path.exists(velocity):
                row["velocity_csv"] = os.path.relpath(velocity, os.path.dirname(os.path.abspath(table_path)))
            row["finished_utc"] = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
            table.append(row)
            progress.update(row)
    except KeyboardInterrupt:
        # counted from the file: the interrupt may land between a row's write and its bookkeeping
        written = len(read_rows(table_path, numbers=False)) - rows_before
        print(f"\nwheelsoil-sweep: interrupted; {written} of {len(todo)} points written to "
              f"{table_path}; rerun the same command to resume", file=sys.stderr)
        return 130
    finally:
        for f in futures:
            f.cancel()
        client.close()
        if cluster is not None:
            cluster.close()
    failed = progress.errors
    print(f"wheelsoil-sweep: {progress.done} points written to {table_path} ({failed} failed)",
          file=sys.stderr)
    return 0


def main(argv=None):
    args = parser().parse_args(argv)
    try:
        return run_sweep(args)
    except G.SweepConfigError as e:
        print(f"wheelsoil-sweep: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
