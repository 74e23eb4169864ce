"""The step-kernel template is a module of its own (it imports, with every compile-time name bound), and the
generator replaces its stand-in block by the scene's header (a periodic variant is periodic, its pair kernel the
scene's)."""
import inspect

import dem._step_template as template
from dem.contact import ContactModel
from dem.kernels import make_stepper


def test_template_imports_with_its_compile_time_names_bound():
    for name in ("pair", "PERIODIC", "MAX_WALL_CONTACTS", "w_contacts", "w_distance", "w_active", "w_material",
                 "build_pairs", "split_chunks", "advance", "rebuild", "forces"):
        assert hasattr(template, name), name


def test_generated_variant_replaces_the_stand_ins():
    mod = make_stepper(ContactModel(rolling="cdt"), True, None)
    src = inspect.getsource(mod)
    assert "# --- build-time names" not in src
    assert "pair = make_pair_kernel" not in src
    assert mod.PERIODIC is True
    assert mod.w_distance.py_func.__module__ == mod.__name__      # the no-wall stand-ins, not dem.walls
    assert "rolling_cdt" in mod.rolling.py_func.__module__
