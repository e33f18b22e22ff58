"""Engine adapters: the journal-in-bearing contact in general-purpose engines.

`ENGINES` maps each engine name to ``"module:Class"``; nothing is imported until the
registry (``comparisons.registry``) resolves a name, so a missing engine package
breaks only that engine.
"""

ENGINES = {
    "exudyn": "engines.exudyn_adapter:ExudynHollowSphere",
    "exudyn-stiction": "engines.exudyn_adapter:ExudynStiction",
    "pymunk-ring": "engines.pymunk_adapter:PymunkRing",
    "pymunk-tangent": "engines.pymunk_adapter:PymunkTangent",
}

#: The Python package each engine needs, and how to install it.
REQUIRES = {
    "exudyn": ("exudyn", "pip install exudyn"),
    "exudyn-stiction": ("exudyn", "pip install exudyn"),
    "pymunk-ring": ("pymunk", "pip install pymunk"),
    "pymunk-tangent": ("pymunk", "pip install pymunk"),
}
