"""The report's periodic-state section and caveats say what the FEM metrics say, with their numbers."""
from types import SimpleNamespace

from pipeline.report import caveats, nip_state_lines


def fem_metrics(reached=True, storage=1e-4):
    return {"periodic_state": {"reached": reached, "periods_to_reach": 5.0 if reached else None,
                               "t_reached_s": 6.25 if reached else None, "cpu_time_march_s": 18.2,
                               "periods_marched": 5.0 if reached else 8.0, "requested": True,
                               "criterion": "2 consecutive screw periods each …"},
            "inlet_plane": {"carried_from_cg_plane": True, "roll_angle_deg": 35.0, "z_in_m": 0.0881, "z_cg_m": 0.0585,
                            "area_ratio": 2.49, "transit_s": 3.65, "transit_periods": 2.92},
            "mass_in_last_period": 4.5e-6, "mass_out_last_period": 4.5e-6 * (1 - storage),
            "mass_storage_rate_last_period": 4.5e-6 * storage, "mass_clipped_rate_last_period": 0.0,
            "mass_moved_rate_last_period": 0.0,
            "feed_zone": {"z_from_m": 0.0881, "z_to_m": 0.0939, "rho_mean_last_period": 0.3304,
                          "rho_max_last_period": 0.612, "rho_in": 0.3},
            "inlet_normal_stress_Pa": 4.36e5,
            "domain_mass": {"fem": 5.72e-6, "no_slip": 4.83e-6, "fem_over_no_slip": 1.184, "johanson": 6.23e-6,
                            "fem_over_johanson": 0.918, "johanson_nip_angle_deg": 12.54, "johanson_rho_alpha": 0.463,
                            "cold_start": 3.86e-6},
            "peak_pressure_Pa": 3.89e7,
            "die_curve": {"rho_gap": 0.6199, "die_pressure_at_rho_gap_Pa": 3.03e7, "peak_over_die": 1.286}}


def test_numbers_come_from_the_metrics():
    text = "\n".join(nip_state_lines({"fem": fem_metrics()}))
    assert "roll angle 35.0°" in text and "z1 = 5.85 cm" in text and "transit 3.65 s = 2.92 T_S" in text
    assert "after 5 screw periods" in text and "18 s of CPU" in text
    assert "mean relative density 0.330, largest 0.612" in text and "no plug" in text and "0.436 MPa" in text
    assert "5.72 cm³" in text and "(ratio 1.18)" in text and "(ratio 0.92)" in text and "12.5°" in text
    assert "38.9 MPa" in text and "30.3 MPa" in text and "ratio 1.29" in text


def test_a_compacted_feed_zone_is_called_a_plug():
    m = fem_metrics()
    m["feed_zone"]["rho_mean_last_period"] = 0.41
    assert "compacted (a plug)" in "\n".join(nip_state_lines({"fem": m}))


def scene():
    return SimpleNamespace(fidelity="quick")


def test_caveat_follows_the_periodic_criterion():
    ok = caveats(scene(), {"fem": fem_metrics(True)})
    assert not any("periodic state" in c for c in ok)
    bad = caveats(scene(), {"fem": fem_metrics(False, storage=0.03)})
    assert any("has not reached its periodic state" in c and "stored 3 %" in c for c in bad)
    text = "\n".join(nip_state_lines({"fem": fem_metrics(False)}))
    assert "NOT reached in 8.0 screw periods" in text


def side(resolved, mean=0.02, amp=0.03):
    def rec(a, m=0.0):
        return {"mean_difference": m, "amplitude": a, "phase_rad": 0.5, "amplitude_half_width": 0.004,
                "mean_half_width": 0.003, "amplitude_resolved": resolved, "mean_resolved": resolved}
    return {"period_s": 1.25, "density": rec(amp, mean), "pressure": rec(2e6), "density_A": rec(0.01),
            "density_B": rec(0.012), "pressure_A": rec(1e6), "pressure_B": rec(1.2e6), "lag_inlet_to_gap_s": 0.4,
            "lag_inlet_to_gap_periods": 0.32}


def test_thesis_paragraph_follows_the_harmonic_test():
    from pipeline.report import thesis_comparison_lines
    m = fem_metrics()
    m["side_to_side"] = side(True)
    text = "\n".join(thesis_comparison_lines({"fem": m}))
    assert "sinusoidal pattern with the screw period\": agrees" in text and "A₁ = 0.01 ± 0.004" in text
    assert "denser than the other\": agrees" in text and "mean +0.02 ± 0.003" in text and "0.4 s (0.32 T_S)" in text
    # settled from 6.25 - 2 x 1.25 = 3.75 s: within a period of the thesis' 3 s
    assert "Steady after about 3 s\": agrees" in text and "t = 3.75 s" in text
    m["side_to_side"] = side(False)
    text = "\n".join(thesis_comparison_lines({"fem": m}))
    assert "screw period\": not resolved" in text and "than the other\": not resolved" in text
    assert "agrees —" in text                                  # the steady time still agrees
