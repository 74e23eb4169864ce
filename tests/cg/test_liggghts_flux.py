"""Flux consistency on a real DEM run (LIGGGHTS): dense-ish granular flow down a periodic tube of the casing radius,
Hertz contacts with friction and a viscous drag so that the flow is steady; the time mean of ∫∫ p̄_z dA on a plane
must equal the mass counted crossing it between the dump frames (issue 5: within 2 %)."""
import math
import shutil
import subprocess

import pytest

from coarse_grain.settings import CGSettings
from coarse_grain.stage import run_dumps

pytestmark = [pytest.mark.liggghts]

DECK = """atom_style granular
atom_modify map array
boundary f f p
newton off
communicate single vel yes
units si
region reg block -0.021 0.021 -0.021 0.021 0.0 0.06 units box
create_box 1 reg
neighbor 0.0004 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.0e6
fix m2 all property/global poissonsRatio peratomtype 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 1 0.5
fix m4 all property/global coefficientFriction peratomtypepair 1 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 2.0e-5
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix cyl all wall/gran model hertz tangential history primitive type 1 zcylinder 0.0195 0.0 0.0
region ins cylinder z 0.0 0.0 0.0185 0.0 0.06 units box
fix pts all particletemplate/sphere 15485863 atom_type 1 density constant 1560 radius constant 0.0009
fix pdd all particledistribution/discrete 32452843 1 pts 1.0
fix ins all insert/pack seed 32452867 distributiontemplate pdd insert_every once overlapcheck yes all_in yes particles_in_region 1500 region ins
fix integr all nve/sphere
fix visc all viscous 0.0005
thermo 5000
run 5000
dump d all custom 500 dump.flow id radius mass x y z vx vy vz
run 20000
"""


@pytest.mark.skipif(shutil.which("liggghts") is None, reason="liggghts not on PATH (apt-get install liggghts)")
def test_flux_vs_crossings_on_a_liggghts_flow(tmp_path):
    (tmp_path / "in.flow").write_text(DECK)
    r = subprocess.run(["liggghts", "-in", "in.flow", "-log", "log.flow"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-2000:]
    s = CGSettings(plane_z=0.03, grid_length=0.046, n_x=45, n_y=45, chamber_width=None, omega=2 * math.pi / 0.1,
                   n_periods=3, diagnostic_planes=(0.02, 0.03, 0.04), profile_z=(0.0, 0.06), width=2.25e-3,
                   t_start=0.1)
    m = run_dumps(s, tmp_path / "cg", tmp_path / "dump.flow", timestep_size=2e-5, max_jump=0.02)
    assert m["n_snapshots"] == 30
    assert m["flux_crossings_kg_s"] < -1e-3  # a real downward flow, hundreds of crossings
    assert m["flux_ratio"] == pytest.approx(1.0, abs=0.02)
