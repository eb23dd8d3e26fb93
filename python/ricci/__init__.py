"""Ricci: discrete surface Ricci flow and conformal maps of triangle meshes.

Meshes are numpy arrays: V (n, 3) float64 positions, F (m, 3) integer vertex indices.

    import ricci
    V, F = ricci.read_mesh("face.obj")
    m = ricci.conformal_map(V, F, to="disk")
    m["report"]["distortion"]["qc_mean"], m["corner_uv"].shape   # (3 m, 2)

Library errors raise ricci.Error subclasses: InvalidInput (a ValueError), TopologyError (an
InvalidInput), IOError (an OSError), FormatError (an IOError).
"""
from ._ricci import (Error, FlowSolver, FormatError, InvalidInput, IOError, TopologyError,
                     conformal_map, flow, info, read_mesh, write_mesh)

__all__ = ["Error", "FlowSolver", "FormatError", "InvalidInput", "IOError", "TopologyError", "conformal_map",
           "flow", "info", "read_mesh", "write_mesh"]
