"""Nip and neutral angle from a slip profile, and the kinematic nip angle of a density profile
(fem.flow.outputs): against closed forms."""

import math

import numpy as np
from scipy.optimize import brentq

from fem.flow.outputs import kinematic_nip_angle, nip_angle_from_slip

V_R = 0.0314                      # m/s, roll surface speed
TH = np.radians(np.linspace(0.0, 23.5, 471))


def test_nip_angle_of_a_parabolic_slip_profile():
    # s = −c v_R θ²: the slip reaches −f v_R at θ = sqrt(f/c); no positive slip, so the neutral angle is the gap
    c, f = 25.0, 0.05
    s = -c * V_R * TH ** 2
    nip, neutral = nip_angle_from_slip(TH, s, V_R, f)
    assert abs(nip - math.sqrt(f / c)) < 1e-5
    assert neutral == 0.0


def test_an_isolated_slow_slip_patch_upstream_is_not_the_nip():
    # the quasi-stick zone ends at θ_e; further upstream a patch slips less than f v_R again (the fine-mesh band
    # near 20°): the nip is the end of the zone that reaches the gap, not the patch
    c, f = 25.0, 0.05
    s = -c * V_R * TH ** 2
    patch = (TH > math.radians(19.0)) & (TH < math.radians(21.0))
    s_patch = np.where(patch, -0.02 * V_R, s)
    nip, _ = nip_angle_from_slip(TH, s_patch, V_R, f)
    assert abs(nip - math.sqrt(f / c)) < 1e-5
    assert nip < math.radians(19.0)


def test_neutral_angle_where_the_powder_falls_behind_the_roll():
    # faster than the roll below θ_n (extrusion side of the neutral point), slower above
    th_n = math.radians(4.0)
    s = 0.5 * V_R * (th_n - TH)
    nip, neutral = nip_angle_from_slip(TH, s, V_R, 0.05)
    assert abs(neutral - th_n) < 1e-9
    assert abs(nip - (th_n + 0.1)) < 1e-9          # 0.5 v_R (θ_n − θ) = −0.05 v_R at θ = θ_n + 0.1
    # fully stuck: the zone reaches the inlet
    assert nip_angle_from_slip(TH, np.zeros_like(TH), V_R)[0] == TH[-1]


def test_kinematic_nip_angle_of_a_stick_zone_profile():
    S, D, rho_gap = 0.006, 0.10, 0.55
    h = lambda t: S + D * (1 - np.cos(t))               # noqa: E731
    alpha = math.radians(14.0)
    rho_alpha = rho_gap * S / (h(alpha) * math.cos(alpha))
    # stuck below α (ρ h cos θ = ρ_gap S), slipping and slowly compacting above it (ρ h cos θ grows)
    rho = np.where(TH <= alpha, rho_gap * S / (h(TH) * np.cos(TH)), rho_alpha * (1 - 0.2 * (TH - alpha)))
    assert abs(kinematic_nip_angle(TH, rho, rho_gap, S, D) - alpha) < 1e-4
    # a constant density ρ_in: Johanson's identity ρ_in h(α) cos α = ρ_gap S, solved independently
    rho_in = 0.30
    a = brentq(lambda t: rho_in * h(t) * math.cos(t) - rho_gap * S, 1e-6, TH[-1])
    assert abs(kinematic_nip_angle(TH, np.full_like(TH, rho_in), rho_gap, S, D) - a) < 1e-5
    # a denser slip region sticks nearer the gap
    assert kinematic_nip_angle(TH, np.full_like(TH, 1.15 * rho_in), rho_gap, S, D) < a
