"""The scene registry: what a subclass defined in a script does to the scenes the command
line and the sweeps find by name.

A test built scene B with Coulomb friction by subclassing RigidSelfExcited; the
subclass inherited the scene's name and variant and replaced the real scene for
the rest of the process (a later ``vibrolib simulate self-excited --set
variant=rigid --estimate-error`` took the exact solver as its reference: the
Coulomb network is linear).  A subclass now registers only a name or choice it
states itself.
"""

import gc

from vibrolib.scenes import RigidSelfExcited
from vibrolib.scenes.base import find


def test_a_subclass_that_inherits_name_and_choice_does_not_replace_the_scene():
    class Tweaked(RigidSelfExcited):
        def build(self):
            return super().build()

    assert find("self-excited").scene_class("rigid") is RigidSelfExcited


def test_a_subclass_that_names_its_choice_is_registered():
    class Soft(RigidSelfExcited):
        variant = "soft-test-variant"

    try:
        assert find("self-excited").scene_class("soft-test-variant") is Soft
        assert find("self-excited").scene_class("rigid") is RigidSelfExcited
    finally:
        # gone again once nothing refers to it (later tests list the variants)
        del Soft
        gc.collect()
    assert "soft-test-variant" not in find("self-excited").classes
