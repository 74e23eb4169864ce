"""The scene's `effects.dem.cohesion` reaches the engine: elasto-plastic normal law and per-pair parameters."""
from dem.scenes.phases import B050HRun, materials_of
from pipeline.scene import load_scene, parse_scene


def _tiny(cohesion: str, **contacts):
    data = load_scene("scenes/tiny.yaml").model_dump(mode="json")
    data["effects"]["dem"]["cohesion"] = cohesion
    data["contacts"].update(contacts)
    return parse_scene(data)


def test_cohesive_scene_selects_the_elastoplastic_law(tmp_path):
    run = B050HRun(_tiny("elastoplastic"), tmp_path)
    assert run._contact().normal == "elastoplastic"
    ep = materials_of(run.scene).compile().elastoplastic
    c = run.scene.contacts.cohesion
    assert ep.known.all()
    assert (ep.k_p[0, 0], ep.k_e_max[0, 0], ep.k_c[0, 0], ep.phi[0, 0]) == (c.k_p, c.k_e_max, c.k_c, c.phi)


def test_walls_are_not_adhesive_by_default_and_can_be():
    ep = materials_of(_tiny("elastoplastic")).compile().elastoplastic
    assert ep.k_c[0, 1] == 0 and ep.k_c[1, 1] == 0 and ep.k_c[0, 0] > 0
    law = {"k_p": 900.0, "k_e_max": 4000.0, "k_c": 100.0, "phi": 0.1}
    ep2 = materials_of(_tiny("elastoplastic", cohesion_wall=law)).compile().elastoplastic
    assert ep2.k_c[0, 1] == 100.0 and ep2.k_p[0, 1] == 900.0


def test_cohesion_free_scene_keeps_hertz(tmp_path):
    run = B050HRun(_tiny("none"), tmp_path)
    assert run._contact().normal == "hertz"
    assert getattr(materials_of(run.scene).compile(), "elastoplastic", None) is None
