"""The velocity subscale u' of equal order's stabilisation, kept at the cells'
quadrature points from one gas step to the next (fem_gas.forms: its step and why).

A step's forms read `previous` (u'_n); after the solve `advance` evaluates u' at the
new level into `current`, and the next step starts by taking it as its u'_n. So the
forms of a finished step (GasSolver.momentum_residual, boundary forces) still see the
u'_n that step used."""

from __future__ import annotations

import basix.ufl
import numpy as np
from dolfinx import fem
from petsc4py import PETSc


class Subscales:
    def __init__(self, mesh, quadrature_degree: int, components: int) -> None:
        element = basix.ufl.quadrature_element(mesh.basix_cell(), value_shape=(components,),
                                               degree=quadrature_degree)
        self.space = fem.functionspace(mesh, element)
        self.previous = fem.Function(self.space, name="subscale_previous")
        self.current = fem.Function(self.space, name="subscale")
        self.rate = fem.Constant(mesh, PETSc.ScalarType(0.0))  # 1 / dt; 0 when steady
        self._mesh, self._components = mesh, components
        index_map = mesh.topology.index_map(mesh.topology.dim)
        self._cells = np.arange(index_map.size_local + index_map.num_ghosts, dtype=np.int32)
        self._update = None

    def bind(self, update, jit_options: dict | None = None) -> None:
        """`update`: the UFL expression of u' at the new level (forms.subscale_update),
        compiled with the forms' `jit_options`."""
        self._update = fem.Expression(update, self.space.element.interpolation_points,
                                      jit_options=jit_options)

    def start_step(self, dt: float | None) -> None:
        """Before a solve: the last u' becomes u'_n; dt None is a steady solve."""
        self.previous.x.array[:] = self.current.x.array
        self.rate.value = 0.0 if dt is None else 1.0 / dt

    def advance(self) -> None:
        """After a solve: u' of the solution just found. (Evaluated cell by cell into
        the dofs of each cell's points: a third of the time of Function.interpolate.)"""
        values = self._update.eval(self._mesh, self._cells)
        nodes = self.space.dofmap.list[self._cells].ravel()
        self.current.x.array.reshape(-1, self._components)[nodes] = \
            values.reshape(-1, self._components)
