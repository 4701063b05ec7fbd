"""A shaft node's degrees of freedom: x, y [m] and the rotations phi (about x), psi (about y) [rad]. Their own
module, so the elements placed at nodes (disks, couplings) and the shaft that holds them each import it without
importing one another."""

DOFS_PER_NODE = 4
SHAFT_COMPONENTS = ("x", "y", "phi", "psi")
