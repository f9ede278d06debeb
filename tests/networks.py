"""Builders and helpers shared by the tests: write a network once, use it everywhere.

* :func:`both`, a regex for ``pytest.raises(match=...)`` that requires every part
  of an error message, in any order;
* :func:`build`, a network assembled from its components and connections;
* :func:`oscillator`, the smallest valid network with a state (rock | spring | bit);
* scene A at the scale of SCENES.md (``M1``, ``K3``, ``D``, ``I``, :func:`c3`):
  :func:`scene_a_parts` (components and connections, to combine in a larger
  system) and :func:`scene_a` (assembled).

The independent reference solutions live in ``tests/references/`` (scene A in
``scene_a.py``, scene B in ``scene_b.py``); they use no vibrolib.
"""

from __future__ import annotations

import math

import vibrolib as vl

# Scene A, SCENES.md defaults
M1 = 10.0        # kg, the bit
K3 = 5e6         # N/m, the medium
D = 1e5          # N, the plug's threshold
I = 600.0        # N s, one blow: v0 = 60 m/s, peak force ~2.3 D


def both(*parts):
    """Regex matching a message that contains every one of ``parts`` (any order)."""
    return "(?s)" + "".join(f"(?=.*{p})" for p in parts)


def build(components, connections, name="net"):
    """``vl.assemble`` of a System of these components and connections."""
    return vl.assemble(vl.System(name, components=components, connections=connections))


def oscillator():
    """rock | spring | bit, assembled: the smallest valid network with a state."""
    bit, spring, rock = vl.Mass("bit"), vl.Spring("spring"), vl.Fixed("rock")
    return build([bit, spring, rock], [vl.connect(rock.flange, spring.flange_a),
                                       vl.connect(spring.flange_b, bit.flange_a)])


def c3(zeta, k3=K3, m1=M1):
    """Dashpot of damping ratio ``zeta`` on the bit and the medium [N s/m]."""
    return 2.0 * zeta * math.sqrt(k3 * m1)


def scene_a_parts(*sources, zeta=0.5, k3=K3, d=D, m1=M1, media=1, suffix=""):
    """Scene A's components and connections: the bit on ``media`` Prandtl media
    (``medium``, or ``medium1``, ``medium2``, ... in parallel) and the dashpot
    ``c3(zeta)``, with ``sources`` (anything with a ``flange``: impulse trains,
    forces) on the bit.  ``suffix`` is appended to every name of the network
    (``bit_left``), so that two copies fit in one system.

    Returns ``(components, connections, parts)``, ``parts`` by role: ``bit``,
    ``dashpot``, ``rock`` and ``media`` (a list).
    """
    bit = vl.Mass("bit" + suffix, m=m1)
    names = ["medium"] if media == 1 else [f"medium{k + 1}" for k in range(media)]
    plugs = [vl.PrandtlPlug(n + suffix, k=k3, D=d) for n in names]
    rock = vl.Fixed("rock" + suffix)
    dashpot = vl.Dashpot("dashpot" + suffix, c=c3(zeta, k3, m1))
    node = [bit.flange_b] + [m.flange_a for m in plugs] + [dashpot.flange_a] + \
        [s.flange for s in sources]
    far = [m.flange_b for m in plugs] + [rock.flange, dashpot.flange_b]
    components = [bit, *plugs, rock, dashpot, *sources]
    return (components, [vl.connect(*node), vl.connect(*far)],
            {"bit": bit, "dashpot": dashpot, "rock": rock, "media": plugs})


def scene_a(*sources, name="scene_a", **options):
    """Scene A with ``sources`` on the bit, assembled (options: :func:`scene_a_parts`)."""
    components, connections, _ = scene_a_parts(*sources, **options)
    return build(components, connections, name)
