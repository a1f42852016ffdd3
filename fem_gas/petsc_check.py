"""User PETSc options tried on a small system before a run: PETSc reports a bad type
or value only when the solver is set up, deep in a run, and ignores an option it does
not know (a typo such as ksp_rtoll runs with the default tolerance, silently)."""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager

import dolfinx_solver  # noqa: F401  (must precede petsc4py)
import numpy as np
from petsc4py import PETSc

from fem_gas.linear_system import configure_ksp, nodal_field_rows
from fem_gas.solver_options import solver_options

#: PETSc error codes a bad option raises, in words.
_REASONS = {56: "not supported here", 62: "an invalid argument", 63: "a value out of range",
            73: "an object in the wrong state", 86: "an unknown type",
            92: "a solver package PETSc does not have"}
_PREFIX = "gasgrain_check_"


@contextmanager
def _quiet_stdout():
    """PETSc prints monitors and views to file descriptor 1: keep the trial's off it."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(saved, 1)
            os.close(saved)


def _trial(options: dict) -> int | None:
    """Solve a small system with `options`, laid out as equal order's (two nodes of
    u and p, all coupled): the PETSc error code, or None if it solved."""
    n = 8
    A = PETSc.Mat().createAIJ([n, n], bsize=4, nnz=n, comm=PETSc.COMM_SELF)
    A.setValues(range(n), range(n), (10.0 * np.eye(n) + 0.5 * np.ones((n, n))).ravel())
    A.assemble()
    ksp = PETSc.KSP().create(PETSc.COMM_SELF)
    ksp.setOperators(A)
    try:
        configure_ksp(ksp, options, _PREFIX, lambda: nodal_field_rows(A, 3))
        b = A.createVecLeft()
        b.set(1.0)
        ksp.solve(b, A.createVecRight())
        return None
    except PETSc.Error as e:
        return e.ierr
    finally:
        ksp.destroy()
        A.destroy()


def _clear(options: dict) -> list[str]:
    """Remove the trial's options; those PETSc never read."""
    store = PETSc.Options()
    unread = [k for k in options if not store.used(_PREFIX + k)]
    for k in options:
        store.delValue(_PREFIX + k)
    return unread


def rejected_option(extra: dict, solver: str = "auto",
                    discretisation: str = "equal-order") -> str | None:
    """What is wrong with `extra` on top of the option set of `solver`, in one line,
    or None when PETSc takes them all."""
    _, options = solver_options(solver, discretisation, {})
    added = []
    with _quiet_stdout():
        for name, value in extra.items():  # one at a time: the first refused is named
            options[name] = value
            added.append(name)
            code = _trial(options)
            unread = _clear(options)
            if code is not None:
                return (f"PETSc refuses {name} = {value!r}: {_REASONS.get(code, 'an error')} "
                        f"(PETSc error {code}); see the option's PETSc manual page for the "
                        f"values it takes")
    unread = [k for k in unread if k in added]
    if unread:
        return (f"PETSc does not read {unread[0]!r} with these options: a typo, or an option "
                f"of a solver not in use (written without the leading '-', e.g. "
                f"ksp_rtol = 1e-8)")
    return None
