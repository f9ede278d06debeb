"""Moved to ``tests/references/scene_a.py``; kept only for test_cli.py's import.

(test_cli.py is changed by another branch this session; its import becomes
``from references.scene_a import SceneA, impulse_train`` and this file goes.)
"""

from references.scene_a import SceneA, impulse_train  # noqa: F401
