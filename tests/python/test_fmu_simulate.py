"""The FMU through fmpy's simulate_fmu with structured input signals, checked
against the independent numpy/scipy reference (bekker_ref.py).

Timing: fmpy sets the inputs at t_{k-1}, calls fmi2DoStep(t_{k-1}, h) and records
at t_k; the FMU computes a step's outputs from the inputs held during the step.
So the row at t_k (k >= 1) belongs to the inputs of t_{k-1}, and the row at t_0
to the start inputs (computed at fmi2ExitInitializationMode). The tests check
that the recorded inputs are indeed those and compare the outputs with the
reference evaluated on the independently computed signal.
"""

import math

import fmpy
import fmpy.validation
import numpy as np
import pytest

from conftest import B, OMEGA, OUTPUTS, R, W, check_outputs, ref, slip_of, v_for_slip

DEG = math.pi / 180.0
I0, I1 = -0.059, 0.548          # slip ramp of the paper's experiments
BETAS = [0.0, 3.0 * DEG, 6.0 * DEG, 12.0 * DEG]
SEG = 1.0                       # one second per side-slip value
RAMP = 0.99                     # the ramp reaches I1 at s + 0.99 and holds it
DT = 0.01


def test_validate_fmu_reports_no_problems(fmu_path):
    problems = fmpy.validation.validate_fmu(fmu_path)
    assert problems == [], problems


def test_model_description_capabilities(md):
    cs = md.coSimulation
    assert md.fmiVersion == "2.0"
    assert md.modelExchange is None
    assert cs.canHandleVariableCommunicationStepSize
    assert cs.canGetAndSetFMUstate
    assert cs.canSerializeFMUstate
    names = {v.name for v in md.modelVariables}
    for n in ["soil_model", "material", "wheel.diameter", "wheel.width", "wheel.load", "drive_mode",
              "vertical_mode", "v_travel", "omega", "slip_angle", "z", "Fx", "Fy", "Fz", "Mx", "My",
              "Mz", "drawbar_pull", "side_force", "sinkage", "slip_ratio", "gross_traction"]:
        assert n in names, n


def ramp_signals():
    """Slip ramp I0 -> I1 (omega fixed, v_travel ramping) at each side-slip step."""
    rows = []
    for s, beta in enumerate(BETAS):
        t0 = s * SEG
        va, vb = v_for_slip(I0, beta), v_for_slip(I1, beta)
        rows += [(t0, va, OMEGA, beta, 0.25), (t0 + RAMP, vb, OMEGA, beta, 0.25),
                 (t0 + SEG, vb, OMEGA, beta, 0.25)]
    rows = rows[:-1]  # the last segment ends at the stop time
    dtype = [("time", float), ("v_travel", float), ("omega", float), ("slip_angle", float), ("z", float)]
    return np.array(rows, dtype=dtype)


def signal_at(t):
    """The input fmpy applies at time t, computed independently (events: the value after)."""
    s = min(int(math.floor(t / SEG + 1e-9)), len(BETAS) - 1)
    beta = BETAS[s]
    u = min(max(t - s * SEG, 0.0) / RAMP, 1.0)
    va, vb = v_for_slip(I0, beta), v_for_slip(I1, beta)
    return va + (vb - va) * u, OMEGA, beta


def run_ramp(fmu_path, start_values):
    stop = len(BETAS) * SEG
    return fmpy.simulate_fmu(
        fmu_path, start_time=0.0, stop_time=stop, output_interval=DT,
        input=ramp_signals(), start_values=start_values,
        output=OUTPUTS + ["v_travel", "omega", "slip_angle"],
    )


@pytest.mark.parametrize("material", ["1311", "1111"])
def test_slip_ramp_with_side_slip_steps_matches_reference(fmu_path, material):
    res = run_ramp(fmu_path, {"material": material})
    p = ref.PRESETS[material]
    assert len(res) == 401
    assert np.allclose(res["time"], np.arange(401) * DT, rtol=0, atol=1e-12)
    slips, worst = [], 0.0
    for k, row in enumerate(res):
        t_in = res["time"][max(k - 1, 0)]
        v, omega, beta = signal_at(t_in)
        # the inputs the FMU held during the step are those of t_{k-1}
        assert row["v_travel"] == pytest.approx(v, rel=1e-12), (k, row["time"])
        assert row["slip_angle"] == pytest.approx(beta, abs=1e-15), (k, row["time"])
        i = slip_of(v, omega, beta)
        want = ref.evaluate_load(p, R, B, W, i, beta)
        got = {n: row[n] for n in OUTPUTS}
        worst = max(worst, check_outputs(got, want, where=f"{material} t={row['time']:.2f}"))
        slips.append(i)
    # the scene covered what it should
    assert min(slips) == pytest.approx(I0, abs=1e-12)
    assert max(slips) == pytest.approx(I1, abs=1e-12)
    assert set(np.round(res["slip_angle"] / DEG, 9)) == {0.0, 3.0, 6.0, 12.0}
    # traction rises with slip; side slip costs drawbar pull at high slip
    seg0 = res[(res["time"] > 0.05) & (res["time"] <= 0.99)]
    assert np.all(np.diff(seg0["gross_traction"]) > 0)
    end = [res[np.isclose(res["time"], s * SEG + 0.995, atol=0.006)][0] for s in range(4)]
    dbp_end = [r["drawbar_pull"] for r in end]
    assert all(a > b for a, b in zip(dbp_end, dbp_end[1:])), dbp_end
    side_end = [r["side_force"] for r in end]
    assert side_end[0] == 0.0 and all(b > a for a, b in zip(side_end, side_end[1:])), side_end
    assert worst <= 1e-9


def test_materials_differ(fmu_path):
    """1311 and 1111 give different results (the material parameter reaches the model)."""
    a = run_ramp(fmu_path, {"material": "1311"})
    b = run_ramp(fmu_path, {"material": "1111"})
    assert np.all(np.abs(a["sinkage"] - b["sinkage"]) > 1e-4)


def test_overridden_bekker_parameter_is_used(fmu_path):
    """With bekker.source = parameters, the bekker.* values are used as set."""
    starts = {v.name: float(v.start) for v in fmpy.read_model_description(fmu_path).modelVariables
              if v.name.startswith("bekker.") and v.name != "bekker.source"}
    # Start from the 1111 preset, then change n.
    for k, val in ref.PRESETS["1111"].items():
        starts["bekker." + k] = val
    starts.update({"bekker.source": 2, "material": "1111", "bekker.n": 1.7, "wheel.load": 500.0})
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.02, output_interval=DT,
                            start_values=starts,
                            output=OUTPUTS)
    p = dict(ref.PRESETS["1111"], n=1.7)
    i = slip_of(0.0976 * (1 - 0.216), OMEGA, 0.0)
    want = ref.evaluate_load(p, R, B, 500.0, i, 0.0)
    for row in res:
        check_outputs({n: row[n] for n in OUTPUTS}, want, where=f"t={row['time']}")


def test_position_mode_matches_reference(fmu_path):
    """vertical_mode = position: the wheel-centre height z is an input; Fz follows."""
    n = 50
    t = np.arange(n + 1) * DT
    sink = np.linspace(0.002, 0.05, n + 1)
    beta = 6.0 * DEG
    i = 0.2
    sig = np.array([(tt, v_for_slip(i, beta), OMEGA, beta, R - zz) for tt, zz in zip(t, sink)],
                   dtype=[("time", float), ("v_travel", float), ("omega", float),
                          ("slip_angle", float), ("z", float)])
    res = fmpy.simulate_fmu(fmu_path, stop_time=n * DT, output_interval=DT, input=sig,
                            start_values={"vertical_mode": 2, "material": "1311"},
                            output=OUTPUTS + ["z"])
    p = ref.PRESETS["1311"]
    for k, row in enumerate(res):
        zin = R - sink[max(k - 1, 0)]
        assert row["z"] == pytest.approx(zin, rel=1e-12)
        want = ref.evaluate_sinkage(p, R, B, R - zin, slip_of(v_for_slip(i, beta), OMEGA, beta), beta)
        check_outputs({n_: row[n_] for n_ in OUTPUTS}, want, where=f"t={row['time']:.2f}")
    # deeper -> more vertical force
    assert np.all(np.diff(res["Fz"][1:]) > 0)


def test_position_mode_out_of_contact_gives_zero_forces(fmu_path):
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.02, output_interval=DT,
                            start_values={"vertical_mode": 2, "z": R + 0.01},
                            output=["Fx", "Fy", "Fz", "My", "sinkage"])
    for n in ["Fx", "Fy", "Fz", "My", "sinkage"]:
        assert np.all(res[n] == 0.0), n


@pytest.mark.parametrize("beta_deg", [0.0, 6.0])
def test_towed_wheel_has_no_gross_traction(fmu_path, beta_deg):
    """drive_mode = towed: omega is free; GTE = 0 so DBP = -RR."""
    beta = beta_deg * DEG
    v = 0.08
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.03, output_interval=DT,
                            start_values={"drive_mode": 2, "v_travel": v, "slip_angle": beta},
                            output=OUTPUTS + ["omega_wheel", "v_wheel"])
    p = ref.PRESETS["1311"]
    want = ref.solve_towed(p, R, B, W, beta)
    rr = p["mu_rr"] * W
    for row in res:
        assert abs(row["gross_traction"]) <= 1e-6 * rr, row["gross_traction"]
        assert row["drawbar_pull"] == pytest.approx(-rr, rel=1e-6)
        assert row["slip_ratio"] == pytest.approx(want["slip"], abs=1e-9)
        assert row["sinkage"] == pytest.approx(want["sinkage"], rel=1e-7)
        assert row["v_wheel"] == v
        omega = v * math.cos(beta) / (R * (1 - row["slip_ratio"]))
        assert row["omega_wheel"] == pytest.approx(omega, rel=1e-12)
        assert slip_of(v, row["omega_wheel"], beta) == pytest.approx(row["slip_ratio"], abs=1e-12)
        check_outputs({n: row[n] for n in OUTPUTS}, want, rtol=1e-6,
                      keys=["Fz", "side_force", "sinkage", "entry_angle"])
    assert want["slip"] < 0  # a towed wheel skids


@pytest.mark.parametrize("beta_deg", [0.0, 6.0])
def test_self_propelled_wheel_has_no_drawbar_pull(fmu_path, beta_deg):
    """drive_mode = self_propelled: v_travel is free; DBP = 0."""
    beta = beta_deg * DEG
    omega = 0.4
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.03, output_interval=DT,
                            start_values={"drive_mode": 3, "omega": omega, "slip_angle": beta},
                            output=OUTPUTS + ["omega_wheel", "v_wheel"])
    p = ref.PRESETS["1311"]
    want = ref.solve_self_propelled(p, R, B, W, beta)
    rr = p["mu_rr"] * W
    for row in res:
        assert abs(row["drawbar_pull"]) <= 1e-6 * rr, row["drawbar_pull"]
        assert row["gross_traction"] == pytest.approx(rr, rel=1e-6)
        assert row["slip_ratio"] == pytest.approx(want["slip"], abs=1e-9)
        assert row["omega_wheel"] == omega
        v = omega * R * (1 - row["slip_ratio"]) / math.cos(beta)
        assert row["v_wheel"] == pytest.approx(v, rel=1e-12)
        assert slip_of(row["v_wheel"], omega, beta) == pytest.approx(row["slip_ratio"], abs=1e-12)
        check_outputs({n: row[n] for n in OUTPUTS}, want, rtol=1e-6,
                      keys=["Fz", "side_force", "sinkage", "entry_angle"])
    if beta == 0:
        # DBP = A tau_x (eq. 25 without side slip) vanishes with the slip
        assert abs(want["slip"]) < 1e-12
    else:
        assert want["slip"] > 0  # tau_x must balance the side-slip term


def test_output_filter_averages_over_its_window(fmu_path):
    """output.filter_window: time-weighted moving average of the force outputs."""
    sig = ramp_signals()
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.5, output_interval=DT, input=sig,
                            start_values={"output.filter_window": 0.05},
                            output=["drawbar_pull", "sinkage"])
    raw = fmpy.simulate_fmu(fmu_path, stop_time=0.5, output_interval=DT, input=sig,
                            output=["drawbar_pull", "sinkage"])
    # sinkage is not filtered
    assert np.array_equal(res["sinkage"], raw["sinkage"])
    # at t_k (k >= 5) the filtered value is the mean of the last 5 raw step values
    for k in range(6, len(res)):
        m = np.mean(raw["drawbar_pull"][k - 4:k + 1])
        assert res["drawbar_pull"][k] == pytest.approx(m, rel=1e-9), k


def test_material_from_a_material_file(fmu_path, unzipdir):
    """material = path#name reads a material file (here the FMU's own resources file)."""
    import os
    spec = os.path.join(unzipdir, "resources", "materials.txt") + "#1111"
    res = fmpy.simulate_fmu(fmu_path, stop_time=0.02, output_interval=DT,
                            start_values={"material": spec}, output=OUTPUTS)
    i = slip_of(0.0976 * (1 - 0.216), OMEGA, 0.0)
    want = ref.evaluate_load(ref.PRESETS["1111"], R, B, W, i, 0.0)
    for row in res:
        check_outputs({n: row[n] for n in OUTPUTS}, want, where=f"t={row['time']}")


def test_setting_parameters_to_their_start_values_changes_nothing(unzipdir, md):
    """Regression: a master that writes every start value (as many importers do) used to get
    1311's Bekker parameters with material = 1111, because any bekker.* set overrode the preset.
    Now bekker.source (default material_preset) decides."""
    from conftest import Slave, step_and_check
    s = Slave(unzipdir, md)
    starts = {v.name: v.start for v in md.modelVariables
              if v.causality == "parameter" and v.start is not None}
    starts["material"] = "1111"
    s.init(params=starts)
    try:
        step_and_check(s, v_for_slip(0.2, 0.0), OMEGA, 0.0, material="1111")
    finally:
        s.fmu.terminate()
        s.free()
