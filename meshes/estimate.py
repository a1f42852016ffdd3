"""How many cells a vessel generator would make, estimated before gmsh runs, so that a
request for billions is refused instead of attempted."""

from __future__ import annotations

import inspect
import math

from meshes import VESSELS

#: Tetrahedra per h^3 of volume: gmsh's of size ~h hold about h^3 / 5 each (the default
#: cylinder, 0.05 x 0.3 m at h = 1 cm: 11,570 of them).
TETRAHEDRA_PER_H3 = 5.0
#: The generators' local refinement: (its mesh size key, the radius of the surface it
#: refines); the refined region is taken as a ball of that radius.
REFINED = {"silo": ("orifice_h", "orifice_radius"), "spouted": ("inlet_h", "inlet_radius")}


def estimated_cells(kind: str, parameters: dict) -> float:
    """The generator `kind`'s cell count with `parameters` (its defaults for the rest);
    inf beyond what a float holds, nan for a mesh size of zero (which the generator
    refuses, naming it)."""
    try:
        return _estimate(kind, parameters)
    except OverflowError:
        return math.inf
    except ZeroDivisionError:
        return math.nan


def _estimate(kind: str, parameters: dict) -> float:
    p = {name: par.default for name, par in inspect.signature(VESSELS[kind]).parameters.items()
         if name != "path"}
    p.update(parameters)
    if kind == "box":
        n = float(math.prod(p["cells"]))
        return n if p["hexahedra"] else 6.0 * n  # (each hexahedron split into six)
    n = math.pi * p["radius"] ** 2 * p["height"] / p["h"] ** 3 * TETRAHEDRA_PER_H3
    if kind in REFINED:
        size, radius = REFINED[kind]
        if p[size]:
            n += 4.0 / 3.0 * math.pi * p[radius] ** 3 / p[size] ** 3 * TETRAHEDRA_PER_H3
    return n
