"""The engine with the real wall provider (dem.walls): a sphere dropped on a moving belt (a plane translating in
its own plane) ends up rolling at 2/7 of the belt speed (impulse theory: v + ωR = V, m v = J, (2/5) m R² ω = J R)."""
import math

import numpy as np
from dem import Callback, ContactModel, DemSetup, Material, MaterialTable, Particles, Simulation, walls


def test_sphere_on_moving_belt_reaches_two_sevenths_of_belt_speed():
    mt = MaterialTable()
    mt.add(Material("p", 1e7, 0.3, 1500.0))
    mt.set_pair(0, 0, restitution=0.5, mu_slide=0.5, mu_roll=0.0)
    V = 0.1
    ws = walls.WallSet()
    ws.add_plane((0, 0, 0), (0, 1, 0), material=0, velocity=(V, 0, 0))
    R = 1e-3
    m = 1500.0 * 4 / 3 * math.pi * R ** 3
    d_eq = (3 * m * 9.81 / (4 * (1e7 / (2 * 0.91)) * math.sqrt(R))) ** (2 / 3)
    sim = Simulation(DemSetup(materials=mt, dt=2e-6, particles=Particles([[0, R - d_eq, 0]], [R], 0),
                              walls=ws, contact=ContactModel(rolling="cdt"), progress=False))
    vx = []
    sim.run(0.02, callbacks=[Callback(500, lambda s: vx.append(s.velocity[0, 0]))])
    # sliding phase: a = μ g -> t_slide = 2V/(7 μ g) ≈ 5.8 ms; then pure rolling at 2V/7
    assert abs(vx[-1] - 2 * V / 7) / (2 * V / 7) < 0.01
    assert abs(sim.omega[0, 2] * (R - d_eq / 2) + vx[-1] - V) < 0.01 * V   # contact point moves with the belt
    assert np.all(np.isfinite(sim.position))
