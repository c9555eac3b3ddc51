r"""Residuals and Jacobians of a kind at many points at once, by NumPy (linear in N).

A kind's CasADi distance is built for a fixed bucket of points
(:mod:`~tactile_opt.fitting.solvers`); evaluating it at N points means N / bucket calls of
CasADi's scalar virtual machine plus a copy of the points into CasADi matrices (slow: about a
microsecond per number). For large sets (:mod:`~tactile_opt.fitting.reduction`) the distance
of *one* point and its gradient in θ are instead built once as an SX function and its
instruction list is replayed with NumPy arrays: each instruction becomes one vectorised
operation over all N points, and the parameters θ and the reference rotation stay scalars.

A kind whose expression uses an operation not in :data:`_UNARY` / :data:`_BINARY` is evaluated
by the bucket functions instead (:func:`pointwise` returns ``None``); a test checks that every
registered kind is covered and agrees with the bucket functions to rounding.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np

from tactile_opt._validation import FloatArray
from tactile_opt.fitting._casadi import casadi_module
from tactile_opt.fitting.parameterisations import kind_spec
from tactile_opt.fitting.residuals import distance_expr

__all__ = ["CHUNK", "Pointwise", "pointwise"]

#: Points per vectorised pass (arrays of 64 KiB: in cache, and no page faults per operation).
CHUNK = 8192


def _ops(ca: Any) -> tuple[dict[int, Any], dict[int, Any]]:
    unary = {
        ca.OP_NEG: np.negative, ca.OP_SQRT: np.sqrt, ca.OP_SQ: np.square,
        ca.OP_EXP: np.exp, ca.OP_LOG: np.log, ca.OP_SIN: np.sin, ca.OP_COS: np.cos,
        ca.OP_TAN: np.tan, ca.OP_ASIN: np.arcsin, ca.OP_ACOS: np.arccos, ca.OP_ATAN: np.arctan,
        ca.OP_FABS: np.abs, ca.OP_SIGN: np.sign, ca.OP_INV: np.reciprocal,
        ca.OP_TWICE: lambda x: 2.0 * x, ca.OP_SINH: np.sinh, ca.OP_COSH: np.cosh,
        ca.OP_TANH: np.tanh, ca.OP_FLOOR: np.floor, ca.OP_CEIL: np.ceil,
        ca.OP_NOT: lambda x: np.logical_not(x).astype(float),
    }
    binary = {
        ca.OP_ADD: np.add, ca.OP_SUB: np.subtract, ca.OP_MUL: np.multiply,
        ca.OP_DIV: np.divide, ca.OP_POW: np.power, ca.OP_CONSTPOW: np.power,
        ca.OP_ATAN2: np.arctan2, ca.OP_FMIN: np.fmin, ca.OP_FMAX: np.fmax,
        ca.OP_HYPOT: np.hypot, ca.OP_FMOD: np.fmod, ca.OP_COPYSIGN: np.copysign,
        ca.OP_LT: lambda a, b: np.less(a, b).astype(float),
        ca.OP_LE: lambda a, b: np.less_equal(a, b).astype(float),
        ca.OP_EQ: lambda a, b: np.equal(a, b).astype(float),
        ca.OP_NE: lambda a, b: np.not_equal(a, b).astype(float),
        ca.OP_AND: lambda a, b: np.logical_and(a, b).astype(float),
        ca.OP_OR: lambda a, b: np.logical_or(a, b).astype(float),
        ca.OP_IF_ELSE_ZERO: lambda c, x: np.where(c != 0, x, 0.0),
    }  # fmt: skip
    return unary, binary


@dataclass(frozen=True, eq=False)
class Pointwise:
    """The replayable instruction list of one kind's single-point distance and gradient.

    The function's inputs are ``(theta (dof,), point (3,), r0 (9,) column-major)``; its
    outputs the distance ``d`` and the gradient row ``∂d/∂θ`` (dof entries, dense).
    """

    kind: str
    dof: int
    program: tuple[tuple[Any, ...], ...]  # (op, out, a, b, const) per instruction
    work_size: int
    jac_rows: tuple[int, ...]  # the gradient's non-zero entries (indices into θ)

    def evaluate(
        self, theta: FloatArray, local: FloatArray, r0: FloatArray
    ) -> tuple[FloatArray, FloatArray]:
        """Distances (N,) and Jacobian (N, dof) of ``local`` points (local units)."""
        n = local.shape[0]
        theta = np.asarray(theta, dtype=float)
        r0 = np.asarray(r0, dtype=float).ravel(order="F")
        d = np.zeros(n)
        jac = np.zeros((n, self.dof))
        w: list[Any] = [0.0] * self.work_size
        with np.errstate(all="ignore"):  # non-finite values are the caller's to judge
            for i in range(0, n, CHUNK):  # arrays that stay in cache (no page faults)
                cols = np.ascontiguousarray(local[i : i + CHUNK].T)
                self._run(w, (theta, cols, r0), d[i : i + CHUNK], jac[i : i + CHUNK])
        return d, jac

    def _run(self, w: list[Any], inputs: tuple, d: FloatArray, jac: FloatArray) -> None:
        for op, out, a, b, c in self.program:
            if op == 0:  # input: a = input index, b = entry
                w[out] = inputs[a][b]
            elif op == 1:  # output: a = output index, b = entry, c = source
                if a == 0:
                    d[:] = w[c]
                else:
                    jac[:, self.jac_rows[b]] = w[c]
            elif op == 2:  # constant
                w[out] = c
            elif op == 3:
                w[out] = c(w[a])
            else:
                w[out] = c(w[a], w[b])


@functools.cache
def pointwise(kind: str) -> Pointwise | None:
    """The vectorised single-point evaluation of ``kind`` (``None``: an operation this module
    cannot replay; the bucket functions are used then)."""
    ca = casadi_module()
    dof = kind_spec(kind).dof
    theta, pt, r0 = ca.SX.sym("theta", dof), ca.SX.sym("x", 1, 3), ca.SX.sym("r0", 9)
    d = distance_expr(kind, theta, ca.reshape(r0, 3, 3), pt)
    grad = ca.jacobian(d, theta)
    rows = tuple(int(j) for j in grad.sparsity().get_col())
    fn = ca.Function(f"pointwise_{kind}", [theta, ca.reshape(pt, 3, 1), r0], [d, grad])
    unary, binary = _ops(ca)
    program = []
    for k in range(fn.n_instructions()):
        op, args, outs = fn.instruction_id(k), fn.instruction_input(k), fn.instruction_output(k)
        if op == ca.OP_INPUT:
            program.append((0, outs[0], args[0], args[1], None))
        elif op == ca.OP_OUTPUT:
            program.append((1, -1, outs[0], outs[1], args[0]))
        elif op == ca.OP_CONST:
            program.append((2, outs[0], -1, -1, fn.instruction_constant(k)))
        elif op == ca.OP_ASSIGN:
            program.append((3, outs[0], args[0], -1, lambda x: x))
        elif op in unary:
            program.append((3, outs[0], args[0], -1, unary[op]))
        elif op in binary:
            program.append((4, outs[0], args[0], args[1], binary[op]))
        else:
            return None
    return Pointwise(kind, dof, tuple(program), int(fn.sz_w()), rows)
