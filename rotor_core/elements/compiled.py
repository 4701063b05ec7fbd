"""How link laws reach compiled code: bound as data, with no generated source, compiled once per combination.

A law's compiled twin is two plain functions marked :func:`law_function`, ``prepare(t, shaft_angle, params,
work)`` and ``force(r, params, work, g, dg)`` (see :class:`~rotor_core.elements.protocol.CompiledLaw`).
:func:`bind` turns a model's link groups into one such pair for all of them: each group's law is called on its
own rows of ``params`` / ``work`` and its own link coordinates, through closures whose cells hold the law
functions and those offsets. The time-step kernel (:func:`rotor_core.kernel.run_chunk_for`) and the harmonic
balance's grid evaluation (:func:`evaluator_for`) are closures over a binding, compiled with ``cache=True``.

Why plain functions (numba's ``register_jitable``) and not ``@njit`` dispatchers: numba keys a cached closure by
the pickle of its cells. A plain module-level function pickles as its module and name, the same in every
process, so a combination of laws compiles once and later processes load it from the cache. A dispatcher
pickles with an id drawn afresh in each process, so a closure over one would compile in every process and
leave a new cache file each time. The cells also hold a digest of the laws' source files, so an edited law is
compiled afresh instead of loaded stale from the cache.

A law needs nothing here: a new file with its two functions and its element class is enough (a test adds one
from a test file: ``tests/test_elements.py``).
"""

from __future__ import annotations

import hashlib
import inspect
import marshal
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from numba import njit
from numba.core.dispatcher import Dispatcher
from numba.extending import register_jitable


def law_function(fn: Callable | None = None, **jit_options):
    """Mark a law's ``prepare`` or ``force`` for compiled callers (numba's ``register_jitable``; ``jit_options``
    such as ``fastmath`` apply where it is compiled). Usable bare (``@law_function``) or with options."""
    if fn is None:
        return register_jitable(**jit_options) if jit_options else register_jitable
    return register_jitable(**jit_options)(fn) if jit_options else register_jitable(fn)


@law_function
def _no_prepare(t, shaft_angle, params, work) -> None:
    pass


@law_function
def _no_force(r, params, work, g, dg) -> None:
    pass


class Binding(NamedTuple):
    """One ``prepare`` / ``force`` pair for all link groups of a model, and what identifies it."""

    prepare: Callable
    force: Callable
    salt: int  # digest of the laws' source: part of the compiled kernels' cache key
    key: tuple


_BINDINGS: dict = {}


def _checked(fn: Callable, role: str) -> Callable:
    if isinstance(fn, Dispatcher):
        raise TypeError(
            f"law function {fn.py_func.__module__}.{fn.py_func.__qualname__} ({role}) is an @njit dispatcher; mark "
            "it @law_function (rotor_core.elements.compiled) instead, so the kernels that call it can be cached"
        )
    if not callable(fn):
        raise TypeError(f"law {role} must be a function, got {type(fn).__name__}")
    return fn


def _source_digest(fns: list[Callable]) -> int:
    """A 62-bit digest of the files the law functions live in (their code object where there is no file)."""
    h = hashlib.sha256()
    for fn in fns:
        try:
            with open(inspect.getsourcefile(fn), "rb") as fh:
                h.update(fh.read())
        except (OSError, TypeError):
            h.update(marshal.dumps(fn.__code__))
    return int.from_bytes(h.digest()[:8], "little") >> 2


def _append(prev_prepare, prev_force, prepare, force, r0, r1, c0, c1, p_cols, w_cols):
    """prev's laws, then ``prepare`` / ``force`` on rows [r0, r1) and coordinates [c0, c1)."""

    @register_jitable
    def both_prepare(t, shaft_angle, params, work):
        prev_prepare(t, shaft_angle, params, work)
        prepare(t, shaft_angle, params[r0:r1, :p_cols], work[r0:r1, :w_cols])

    @register_jitable
    def both_force(r, params, work, g, dg):
        prev_force(r, params, work, g, dg)
        force(r[c0:c1], params[r0:r1, :p_cols], work[r0:r1, :w_cols], g[c0:c1], dg[c0:c1, c0:c1])

    return both_prepare, both_force


def bind(groups: list) -> Binding:
    """The binding of ``groups`` (:class:`~rotor_core.elements.protocol.CompiledLaw` per group of stacked links,
    in coordinate order), with the params / work layout of :func:`~rotor_core.elements.protocol.stacked_data`.
    One group is its law's own functions (no slicing on the hot path); no group is a pair that does nothing."""
    key = tuple((g.prepare, g.force, g.instances, g.params.shape[1], max(g.work_size, 1), g.coords) for g in groups)
    if key in _BINDINGS:
        return _BINDINGS[key]
    fns = [_checked(g.prepare, "prepare") for g in groups] + [_checked(g.force, "force") for g in groups]
    if not groups:
        prepare, force = _no_prepare, _no_force
    elif len(groups) == 1:
        prepare, force = groups[0].prepare, groups[0].force
    else:
        prepare, force = _no_prepare, _no_force
        row = coord = 0
        for g in groups:
            r1, c1 = row + g.instances, coord + g.instances * g.coords
            prepare, force = _append(
                prepare, force, g.prepare, g.force, row, r1, coord, c1, g.params.shape[1], max(g.work_size, 1)
            )
            row, coord = r1, c1
    binding = Binding(prepare, force, _source_digest(fns), key)
    _BINDINGS[key] = binding
    return binding


_EVALUATORS: dict = {}


def evaluator_for(binding: Binding) -> Callable:
    """``evaluate(u, shaft_angles, params, work, g, dg)``: the bound laws at each row of ``u`` (link coordinates
    at one instant each, with that instant's shaft angle), filling ``g[m]`` and ``dg[m]``. Compiled once per
    binding and cached across processes (see the module's docstring)."""
    if binding.key in _EVALUATORS:
        return _EVALUATORS[binding.key]
    evaluate = _make_evaluator(binding.prepare, binding.force, binding.salt)
    _EVALUATORS[binding.key] = evaluate
    return evaluate


def _make_evaluator(prepare, force, salt):
    @njit(cache=True)
    def evaluate(u, shaft_angles, params, work, g, dg):
        if salt < 0:  # never: the salt is in the closure so that it keys the cache
            return
        n = u.shape[1]
        gi = np.zeros(n)
        dgi = np.zeros((n, n))
        for m in range(u.shape[0]):
            prepare(0.0, shaft_angles[m], params, work)
            gi[:] = 0.0
            dgi[:, :] = 0.0
            force(u[m], params, work, gi, dgi)
            g[m, :] = gi
            dg[m, :, :] = dgi

    return evaluate
