"""The sweep's configuration: a grid of points and a run protocol, from a TOML file
and/or command-line flags, checked against the FMU's model description.

A *point* is one FMU run: the named axes ``material``, ``side_slip_deg``, ``slip``
(the slip ratio, e.g. 0.216 for 21.6 %), ``drive_mode``, ``soil_model``, ``seed``
(-> ``dem.seed``), ``fidelity`` (-> ``dem.fidelity``) and any FMU parameter given under
``[grid.params]`` (a value, or a list of values: another axis). The *protocol* is how
each point is run: ``stop_time``, ``average_window`` (the means and standard errors are
over the last ``average_window`` seconds), ``step`` (communication step), ``rim_speed``
(omega * r), ``stress_profiles`` / ``stress_interval`` (DEM stress CSVs),
``velocity_fields`` / ``velocity_interval`` (DEM velocity-field CSVs) and
``dem_threads``. A file may hold several grids as ``[[grid]]`` tables (each with its
own ``[grid.params]``): the sweep runs the union of their points under one protocol.

Collapsed axes, so no run is repeated for nothing: a Bekker/Janosi point has no seed,
fidelity or ``dem.*`` parameters (the model ignores them), and in ``towed`` and
``self_propelled`` the slip is an output, so those points have no slip.

The point id is a hash of the point and of the protocol values that change results
(not of the FMU: the table records the FMU's GUID and checksum beside each row).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import sys

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on Python < 3.11 only
    import tomli as tomllib

__all__ = ["SweepConfigError", "Point", "DEFAULT_PROTOCOL", "AXES", "load_toml",
           "merge_config", "merge_grids", "expand", "expand_all", "point_id", "fmu_variables", "enum_items"]


class SweepConfigError(ValueError):
    """A configuration the sweep cannot run; the message names the key, its value and
    a remedy."""


#: The named axes: (config key, point key, FMU variable or None).
AXES = [
    ("materials", "material", "material"),
    ("side_slips_deg", "side_slip_deg", "slip_angle"),
    ("slips", "slip", None),
    ("drive_modes", "drive_mode", "drive_mode"),
    ("soil_models", "soil_model", "soil_model"),
    ("seeds", "seed", "dem.seed"),
    ("fidelity", "fidelity", "dem.fidelity"),
]

#: Singular spellings the TOML file and the flags may use for the axes.
ALIASES = {"material": "materials", "side_slip_deg": "side_slips_deg",
           "side_slips": "side_slips_deg", "slip": "slips", "drive_mode": "drive_modes",
           "soil_model": "soil_models", "seed": "seeds", "fidelities": "fidelity"}

DEFAULT_GRID = {
    "materials": ["1311"],
    "side_slips_deg": [0.0],
    "slips": [0.216],
    "drive_modes": ["prescribed"],
    "soil_models": ["bekker_janosi"],
    "seeds": [1],
    "fidelity": [],
}

DEFAULT_PROTOCOL = {
    "stop_time": 1.6,
    "average_window": 0.6,
    "step": 0.01,
    "rim_speed": 0.0976,
    "stress_profiles": False,
    "stress_interval": 0.1,
    "velocity_fields": False,
    "velocity_interval": 0.1,
    "dem_threads": 1,
}

#: Protocol keys that change a point's results, hence part of its id.
PROTOCOL_ID_KEYS = ["stop_time", "average_window", "step", "rim_speed"]


def load_toml(path):
    """The TOML file as a dict with tables ``grid`` (with ``params``), ``protocol`` and
    ``output``; unknown top-level tables are an error."""
    with open(path, "rb") as f:
        data = tomllib.load(f)
    unknown = set(data) - {"grid", "protocol", "output", "report"}
    if unknown:
        raise SweepConfigError(
            f"{path}: unknown table(s) {sorted(unknown)}; the file has [grid], [grid.params], "
            "[protocol], [output] and [report]")
    return data


def _as_list(v):
    return list(v) if isinstance(v, (list, tuple)) else [v]


def _merge_grid(fg, grid=None, params=None, where="[grid]"):
    g = dict(DEFAULT_GRID)
    fg = dict(fg or {})
    fparams = dict(fg.pop("params", {}) or {})
    for k, v in fg.items():
        key = ALIASES.get(k, k)
        if key not in DEFAULT_GRID:
            raise SweepConfigError(
                f"{where} {k} = {v!r} is not an axis; axes are {[a[0] for a in AXES]}, FMU "
                "parameters go under [grid.params] (e.g. \"dem.bed_length\" = 2.4)")
        g[key] = _as_list(v)
    for k, v in (grid or {}).items():
        if v is not None:
            g[ALIASES.get(k, k)] = _as_list(v)
    p = {k: _as_list(v) for k, v in fparams.items()}
    for k, v in (params or {}).items():
        p[k] = _as_list(v)
    return g, p


def _merge_rest(file_cfg, protocol, output):
    pr = dict(DEFAULT_PROTOCOL)
    for k, v in dict(file_cfg.get("protocol", {})).items():
        if k not in DEFAULT_PROTOCOL:
            raise SweepConfigError(f"[protocol] {k} = {v!r} is not a protocol setting; they are "
                                   f"{sorted(DEFAULT_PROTOCOL)}")
        pr[k] = v
    for k, v in (protocol or {}).items():
        if v is not None:
            pr[k] = v
    out = dict(file_cfg.get("output", {}))
    for k, v in (output or {}).items():
        if v is not None:
            out[k] = v
    _check_protocol(pr)
    return pr, out


def merge_config(file_cfg=None, grid=None, params=None, protocol=None, output=None):
    """Defaults, then the TOML file's values, then the flags' (non-None) values, for a
    file with one ``[grid]``. Returns (grid, params, protocol, output) with every grid
    axis a list."""
    file_cfg = file_cfg or {}
    fg = file_cfg.get("grid", {})
    if isinstance(fg, list):
        raise SweepConfigError("the file has several [[grid]] tables: use merge_grids")
    g, p = _merge_grid(fg, grid, params)
    pr, out = _merge_rest(file_cfg, protocol, output)
    return g, p, pr, out


def merge_grids(file_cfg=None, grid=None, params=None, protocol=None, output=None):
    """Like :func:`merge_config` for a file with one ``[grid]`` or several ``[[grid]]``
    tables (e.g. the figure 4 grid and the figure 6 points); the flags apply to every
    grid. Returns ([(grid, params), ...], protocol, output)."""
    file_cfg = file_cfg or {}
    fg = file_cfg.get("grid", {})
    fgs = fg if isinstance(fg, list) else [fg]
    grids = [_merge_grid(x, grid, params, where=f"[[grid]] #{k + 1}" if isinstance(fg, list) else "[grid]")
             for k, x in enumerate(fgs)]
    pr, out = _merge_rest(file_cfg, protocol, output)
    return grids, pr, out


def _check_protocol(pr):
    for k in ("stop_time", "average_window", "step", "rim_speed", "stress_interval",
              "velocity_interval"):
        v = pr[k]
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or v <= 0:
            raise SweepConfigError(f"protocol {k} = {v!r} must be a finite number > 0")
    if pr["average_window"] > pr["stop_time"]:
        raise SweepConfigError(
            f"protocol average_window = {pr['average_window']} s exceeds stop_time = "
            f"{pr['stop_time']} s; remedy: a window at most the stop time (e.g. the last third)")
    if pr["step"] > pr["average_window"]:
        raise SweepConfigError(
            f"protocol step = {pr['step']} s exceeds average_window = {pr['average_window']} s: "
            "the window would hold no sample; remedy: a smaller step (0.01 s)")
    steps = pr["stop_time"] / pr["step"]
    if abs(steps - round(steps)) > 1e-6 * max(steps, 1.0):
        raise SweepConfigError(
            f"protocol stop_time = {pr['stop_time']} s is not a whole number of steps of "
            f"{pr['step']} s; remedy: a stop time that is a multiple of the step")
    if not isinstance(pr["dem_threads"], int) or pr["dem_threads"] < 0:
        raise SweepConfigError(f"protocol dem_threads = {pr['dem_threads']!r} must be an integer >= 0")


def fmu_variables(md):
    """{name: ScalarVariable} of an fmpy model description."""
    return {v.name: v for v in md.modelVariables}


def enum_items(var):
    """{item name: value} of an Enumeration variable (fmpy numbers items from 1 when the
    model description gives no values)."""
    items = var.declaredType.items if var.declaredType is not None else []
    out = {}
    for k, it in enumerate(items, start=1):
        value = getattr(it, "value", None)
        out[it.name] = int(value) if value not in (None, "") else k
    return out


def _typed(md_vars, name, value, where, fmu_label):
    """The value converted to the FMU variable's type (an Enumeration to its item name)."""
    var = md_vars.get(name)
    if var is None:
        close = sorted(n for n in md_vars if n.split(".")[-1] == name.split(".")[-1]
                       or n.startswith(name.split(".")[0] + "."))[:6]
        raise SweepConfigError(
            f"{where}: the FMU variable {name!r} does not exist in {fmu_label}; remedy: a "
            f"name from the FMU's modelDescription.xml (src/soil/variables.rs)"
            + (f", e.g. {close}" if close else ""))
    if var.causality not in ("parameter", "input"):
        raise SweepConfigError(f"{where}: {name!r} is an {var.causality}, not a parameter or input")
    t = var.type
    try:
        if t == "Real":
            if isinstance(value, bool):
                raise ValueError
            return float(value)
        if t == "Integer":
            if isinstance(value, bool) or float(value) != int(float(value)):
                raise ValueError
            return int(float(value))
        if t == "Boolean":
            if isinstance(value, str):
                return value.lower() in ("1", "true", "yes")
            return bool(value)
        if t == "Enumeration":
            items = enum_items(var)
            if isinstance(value, str) and value in items:
                return value
            iv = int(value)
            for k, v in items.items():
                if v == iv:
                    return k
            raise SweepConfigError(
                f"{where}: {name} = {value!r} is not one of its items {items}; remedy: an item name "
                "or its number")
        return str(value)
    except SweepConfigError:
        raise
    except (TypeError, ValueError):
        raise SweepConfigError(f"{where}: {name} = {value!r} is not a valid {t} value") from None


class Point:
    """One grid point: ``values`` (point key -> value, in axis order, then params) and
    its ``id``."""

    __slots__ = ("values", "id")

    def __init__(self, values, protocol):
        self.values = values
        self.id = point_id(values, protocol)

    def __repr__(self):
        return f"Point({self.id}, {self.values})"


def point_id(values, protocol):
    """16 hex digits of the SHA-256 of the point and the result-changing protocol values."""
    key = {"point": values, "protocol": {k: float(protocol[k]) for k in PROTOCOL_ID_KEYS}}
    blob = json.dumps(key, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def expand(grid, params, protocol, md, fmu_label="the FMU"):
    """The list of Points of the grid (duplicates after collapsing removed, order kept).
    Every name is checked against the model description ``md``; a requested variable
    the FMU lacks is a SweepConfigError naming it."""
    mv = fmu_variables(md)
    axes = []
    for cfg_key, pkey, var in AXES:
        vals = grid.get(cfg_key, [])
        if cfg_key == "fidelity":
            if not vals:
                continue
            if var not in mv:
                raise SweepConfigError(
                    f"[grid] fidelity = {vals!r} needs the FMU parameter {var}, which {fmu_label} "
                    "does not declare; remedy: an FMU built with fidelity presets, or no fidelity "
                    "axis (set the dem.* knobs under [grid.params] instead)")
        if not vals:
            raise SweepConfigError(f"[grid] {cfg_key} is empty; give at least one value")
        if cfg_key == "slips":
            conv = []
            for s in vals:
                if isinstance(s, bool) or not isinstance(s, (int, float)) or not math.isfinite(s):
                    raise SweepConfigError(f"[grid] slips: {s!r} is not a finite slip ratio "
                                           "(e.g. 0.216 for 21.6 %)")
                conv.append(float(s))
        elif cfg_key == "side_slips_deg":
            conv = []
            for b in vals:
                if isinstance(b, bool) or not isinstance(b, (int, float)) or not math.isfinite(b):
                    raise SweepConfigError(f"[grid] side_slips_deg: {b!r} is not an angle in degrees")
                conv.append(float(b))
        else:
            conv = [_typed(mv, var, v, f"[grid] {cfg_key}", fmu_label) for v in vals]
        axes.append((pkey, conv))
    for name, vals in params.items():
        if name in {a[2] for a in AXES if a[2]} or name in ("v_travel", "omega"):
            raise SweepConfigError(
                f"[grid.params] {name!r} is set by the sweep itself (an axis or the protocol); "
                "remedy: use the grid axis or the protocol setting instead")
        axes.append((name, [_typed(mv, name, v, "[grid.params]", fmu_label) for v in vals]))

    seen = set()
    points = []
    keys = [a[0] for a in axes]
    for combo in itertools.product(*[a[1] for a in axes]):
        values = dict(zip(keys, combo))
        if values["soil_model"] == "bekker_janosi":
            for k in list(values):
                if k in ("seed", "fidelity") or k.startswith("dem."):
                    del values[k]
        if values["drive_mode"] != "prescribed":
            values.pop("slip", None)
        p = Point(values, protocol)
        if p.id not in seen:
            seen.add(p.id)
            points.append(p)
    return points, keys


def expand_all(grids, protocol, md, fmu_label="the FMU"):
    """The union of the points of several grids (first occurrence kept) and the union
    of their point keys, in order."""
    points, keys, seen = [], [], set()
    for g, p in grids:
        pts, ks = expand(g, p, protocol, md, fmu_label)
        keys += [k for k in ks if k not in keys]
        for x in pts:
            if x.id not in seen:
                seen.add(x.id)
                points.append(x)
    return points, keys
