"""The conveyor's scene keys: the procedure block (device.procedure) feeds the run settings, and the blade-casing
clearance rule differs by device (B050H: every particle passes, thesis 3.2.3; conveyor: larger particles allowed,
thesis 2.2, but a wedged one must stay under the overlap watch)."""
import copy

import pytest
import yaml

from dem.scenes import conveyor as C
from pipeline.scene import SceneError, load_scene, parse_scene


@pytest.fixture(scope="module")
def data(scenes_dir):
    return yaml.safe_load((scenes_dir / "conveyor_ch2.yaml").read_text())


def test_thesis_particles_and_procedure(scenes_dir):
    sc = load_scene(scenes_dir / "conveyor_ch2.yaml")
    assert (sc.particles.radius, sc.particles.polydispersity) == (0.001, 0.10)      # thesis 2.2: 1 mm ± 10 %
    pr = sc.device.procedure
    assert (pr.transient_time, pr.gather_time, pr.snapshot_interval, pr.level_window) == (10.0, 10.0, 0.05, 0.5)
    st = C.ConveyorSettings.from_scene(sc)
    assert st.n_pitches == 5 and st.transient_time == 10.0 and st.packing_fraction == 0.63
    st = C.ConveyorSettings.from_scene(sc, n_pitches=1, gather_time=1.0, threads=1)     # overrides win
    assert (st.n_pitches, st.gather_time, st.settle_time) == (1, 1.0, pr.settle_time)


def test_procedure_windows_are_checked(data):
    d = copy.deepcopy(data)
    d["device"]["procedure"].update(level_window=0.01, snapshot_interval=0.05)
    with pytest.raises(SceneError, match="device.procedure") as e:
        parse_scene(d)
    assert "level_window" in str(e.value)


def test_conveyor_clearance_rule_is_the_overlap_watch(data):
    # 2.2 mm particles in a 2 mm clearance: a wedged one overlaps each face by 0.1 mm = 0.0909 r_max
    parse_scene(copy.deepcopy(data))
    d = copy.deepcopy(data)
    d["dem"]["max_overlap"] = 0.09                      # 0.0909 is not below 0.09
    with pytest.raises(SceneError, match="particles.radius") as e:
        parse_scene(d)
    assert "max_overlap" in str(e.value) and "0.0909" in str(e.value)


def test_b050h_keeps_the_strict_clearance_rule():
    # thesis 3.2.3: the press' particles were sized so that every one passes the 2 mm clearance
    d = {"name": "b", "particles": {"radius": 0.001, "polydispersity": 0.10}, "dem": {"max_overlap": 0.1},
         "contacts": {"particle_particle": {"restitution": 0.8, "friction": 0.5, "rolling_friction": 0.2},
                      "particle_wall": {"restitution": 0.8, "friction": 0.2, "rolling_friction": 0.1}}}
    with pytest.raises(SceneError, match="particles.radius") as e:
        parse_scene(d)
    assert "must pass the blade-casing clearance" in str(e.value)
