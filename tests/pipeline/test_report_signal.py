"""The report's screw-signal section says what the CG metrics say, with their numbers."""
from pipeline.report import screw_signal_lines


def rec(amp, ci, p, resolved, stable=True):
    return {"amplitude": amp, "amplitude_ci95": ci, "phase_rad": 0.1, "phase_ci95_rad": 0.2, "mean": 0.0,
            "p_value": p, "resolved": resolved, "stability_p": 0.5 if stable else 0.001, "stable": stable}


def metrics(resolved_y):
    sig = {"planes_z": [0.1, 0.2], "alpha": 0.05, "order": 1, "omega_rad_s": 5.0265,
           "v_x": [rec(1e-3, 2e-4, 1e-6, True), rec(5e-4, 4e-4, 0.2, False)],
           "v_y": [rec(9e-4, 2e-4, 1e-5, resolved_y), rec(5e-4, 4e-4, 0.3, False, stable=False)],
           "v_z": [rec(1e-4, 1e-4, 0.4, False), rec(2e-4, 1e-4, 0.01, True)],
           "phase_lag_vx_minus_vy_rad": [1.5, 0.3], "phase_lag_vx_minus_vy_ci95_rad": [0.2, 2.0],
           "quarter_period_lag_expected_rad": 1.5707963, "quarter_period_lag_consistent": [True, False]}
    inl = {"alpha": 0.05, "valid_nodes": 400, "v_x_resolved_fraction": 0.25, "v_y_resolved_fraction": 0.5,
           "v_z_resolved_fraction": 0.75, "order": 1}
    band = {"replicates": 4, "cpu_time_s": 40.0, "mean_density_gap_half_width": 0.0123,
            "peak_pressure_max_half_width_Pa": 5.4e5}
    return {"cg": {"screw_signal": sig, "inlet_harmonic": inl}, "fem": {"noise_band": band}}


def test_numbers_and_verdicts_come_from_the_metrics():
    text = "\n".join(screw_signal_lines(metrics(True)))
    assert "0.1 ± 0.02 cm/s, resolved (p = 1e-06)" in text           # v_x at z0 in cm/s
    assert "not resolved (p = 0.2)" in text
    assert ", changes" in text                                      # v_y at z1 unstable across periods
    assert "+1.50 ± 0.20 rad" in text
    assert "agrees at z = 10.00 cm" in text and "not resolved at z = 20.00 cm" in text
    assert "v_x is resolved at 25 %" in text and "of v_z at 75 %" in text
    assert "mean ρ_gap 0.0123" in text and "0.54 MPa" in text


def test_an_unresolved_component_is_not_judged_against_the_thesis():
    text = "\n".join(screw_signal_lines(metrics(False)))
    assert "not resolved at z = 10.00 cm" in text and "agrees" not in text


def test_no_signal_metrics_no_section():
    assert screw_signal_lines({"cg": {}}) == []
