"""The sizes this tool takes, in one place (a leaf module: the schema, the parameters and the dashboard read it).

A model's shafts hold at most :data:`MAX_SHAFT_ELEMENTS` elements in all (about 1300 DOFs, 60 us a time step) in at
most :data:`MAX_SHAFTS` shafts; the solvers number :data:`MAX_NODES` nodes at most (each shaft after the first adds
one node, the coupling's), and ``RotorParams.n_elements``, which counts nodes less one, is bounded to match.
"""

MAX_SHAFT_ELEMENTS = 300
MAX_SHAFTS = 20
MAX_NODES = MAX_SHAFT_ELEMENTS + MAX_SHAFTS
