"""Deck writer: text of the commands, validation and refusals (no LIGGGHTS needed)."""

import numpy as np
import pytest

from dem.liggghts.deck import Deck, DeckError, UnsupportedByLiggghts
from dem.liggghts.runner import LiggghtsNotFound, liggghts_command, parse_loop_times, run_liggghts

from liggghts_helpers import write_square_stl


def deck(**kw):
    base = dict(box_lo=(0, 0, 0), box_hi=(1, 1, 1), youngs=(1e10, 1.8e11), poisson=(0.3, 0.3),
                restitution=[[0.83, 0.80], [0.80, 0.80]], friction=[[0.53, 0.2], [0.2, 0.2]],
                rolling_friction=[[0.25, 0.1], [0.1, 0.1]], rolling="cdt", dt=1e-6)
    base.update(kw)
    return Deck(**base)


def test_models_materials_and_hard_particles():
    d = deck()
    d.add_plane("z", 0.0, 2)
    d.run(10)
    t = d.text()
    assert "pair_style gran model hertz tangential history rolling_friction cdt" in t
    assert "hard_particles yes" in t
    assert "coefficientRestitution peratomtypepair 2 0.83 0.8 0.8 0.8" in t
    assert "coefficientFriction peratomtypepair 2 0.53 0.2 0.2 0.2" in t
    assert "coefficientRollingFriction peratomtypepair 2 0.25 0.1 0.1 0.1" in t
    assert "youngsModulus peratomtype 10000000000.0 180000000000.0" in t
    assert "wall/gran model hertz tangential history rolling_friction cdt primitive type 2 zplane 0.0" in t
    assert t.strip().endswith("run 10")
    soft = deck(youngs=(1e7, 1e7), rolling="epsd2").text()
    assert "hard_particles" not in soft and "rolling_friction epsd2" in soft
    assert "coefficientRollingFriction" not in deck(rolling="none").text()
    assert "soft_particles yes" in deck(youngs=(1e6, 1e7)).text() and "soft_particles" not in soft


@pytest.mark.parametrize(
    "kw, exc, match",
    [
        (dict(restitution=0.01), UnsupportedByLiggghts, "restitution"),
        (dict(restitution=[[0.5, 0.6], [0.4, 0.5]]), DeckError, "symmetric"),
        (dict(youngs=(0.0, 1e7)), DeckError, "positive"),
        (dict(rolling="luding_xyz"), UnsupportedByLiggghts, "rolling"),
        (dict(poisson=(0.3,)), DeckError, "per atom type"),
        (dict(dt=0.0), DeckError, "dt"),
        (dict(box_hi=(1, 0, 1)), DeckError, "box"),
        (dict(friction=[[0.5, 0.5, 0.5]] * 3), DeckError, "2x2"),
    ],
)
def test_bad_parameters_are_refused(kw, exc, match):
    with pytest.raises(exc, match=match):
        deck(**kw)


def test_analytic_shapes_without_primitive_are_refused():
    d = deck()
    with pytest.raises(UnsupportedByLiggghts, match="helicoid.*STL"):
        d.add_analytic_wall("helicoid", pitch=0.0195)
    with pytest.raises(UnsupportedByLiggghts, match="cone"):
        d.add_analytic_wall("cone")
    with pytest.raises(DeckError, match="wall_type"):
        d.add_plane("z", 0.0, 3)


def test_mesh_rotation_insertion_dump(tmp_path):
    d = deck()
    stl = write_square_stl(tmp_path / "sq.stl", 0.4, 0.1)
    d.add_mesh("screw", stl, 2, rotate=((0.5, 0.5, 0.0), (0, 0, 1), 1.25))
    d.add_insertion((0.1, 0.1, 0.5), (0.9, 0.9, 0.9), radii=[0.8e-3, 0.9e-3], weights=[1, 2], density=1560,
                    rate=7500, n_particles=100)
    d.add_dump(2000)
    d.run(100)
    out = d.write(tmp_path / "deck")
    t = out.read_text()
    assert (tmp_path / "deck" / "mesh_screw.stl").is_file()
    assert "fix screw all mesh/surface file mesh_screw.stl type 2" in t
    assert "fix mv1_screw all move/mesh mesh screw rotate origin 0.5 0.5 0.0 axis 0 0 1 period 1.25" in t
    assert "wall/gran model hertz tangential history rolling_friction cdt mesh n_meshes 1 meshes screw" in t and "fix wg_walls" in t
    assert "particledistribution/discrete/numberbased" in t and "insert/rate/region" in t
    assert "dump dmp all custom 2000 post/dump.*.txt id radius mass x y z vx vy vz omegax omegay omegaz" in t
    with pytest.raises(DeckError, match="before the first run"):
        d.add_mesh("late", stl, 2)
    with pytest.raises(DeckError, match="not found"):
        deck().add_mesh("x", tmp_path / "missing.stl", 2)


def test_particles_data_file_round_trip(tmp_path):
    rng = np.random.default_rng(1)
    x = rng.uniform(0.1, 0.9, (5, 3))
    r = rng.uniform(1e-3, 2e-3, 5)
    d = deck()
    d.add_particles(x, r, 1560.0, velocities=np.ones((5, 3)))
    d.run(0)
    d.write(tmp_path)
    lines = (tmp_path / "particles.data").read_text().splitlines()
    atoms = np.array([ln.split() for ln in lines[lines.index("Atoms") + 2:lines.index("Atoms") + 7]], float)
    np.testing.assert_array_equal(atoms[:, 2], 2 * r)  # diameter column, exact text round trip
    np.testing.assert_array_equal(atoms[:, 4:7], x)
    assert "read_data particles.data" in d.text() and "create_box" not in d.text()
    with pytest.raises(DeckError, match="outside"):
        deck().add_particles([[2.0, 0, 0]], [1e-3], 1000.0)


def test_missing_liggghts_gives_install_command(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("LIGGGHTS_EXE", raising=False)
    (tmp_path / "in.deck").write_text("run 0\n")
    with pytest.raises(LiggghtsNotFound, match="apt-get install liggghts"):
        run_liggghts(tmp_path)
    with pytest.raises(ValueError, match="np"):
        liggghts_command(np=0)


def test_parse_loop_times():
    log = "Loop time of 2.5 on 2 procs for 1000 steps with 20000 atoms\n"
    (lt,) = parse_loop_times(log)
    assert lt.procs == 2 and lt.us_per_particle_step == pytest.approx(0.125)
