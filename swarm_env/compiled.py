"""Compiled (numba) kernels for the step's hot spots, each equal bit for bit to its numpy reference.

At a dozen robots a numpy step is a few hundred array calls of a few
microseconds each, so call overhead, not arithmetic, sets its cost
(docs/architecture.md, "Speed"). A kernel replaces one stage's calls with a
single compiled loop over robots. Each kernel repeats its numpy reference
operation for operation, so that trajectories, and every result measured
with the numpy code, stay the same bit for bit (each module's tests, and
tests/test_compiled.py for whole trajectories):
IEEE addition, multiplication, division and square root round the same
way in both, and numpy's complex multiply, which uses fused multiply-adds
where the CPU has them, is matched by :func:`cmul` (the import-time probe
:func:`numpy_fuses_complex_multiply` says which form numpy uses here). Its
complex absolute value is matched the same way by :func:`cabs`
(:func:`numpy_complex_abs_form`).

``SWARM_ENV_COMPILED=0`` in the environment runs the numpy references
instead (for debugging, and to time one against the other).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

from swarm_env.errors import ConfigError

_SWITCH = "SWARM_ENV_COMPILED"


def _enabled() -> bool:
    value = os.environ.get(_SWITCH, "1")
    if value not in ("0", "1"):
        raise ConfigError(_SWITCH, value, "'1' (compiled kernels, the default) or '0' (numpy references)")
    return value == "1"


ENABLED = _enabled()
"""Whether the simulator uses the compiled kernels (read once, at import)."""


def _fused(x: float, y: float, z: float) -> float:
    """x * y + z rounded once, as a fused multiply-add does (exact rationals, one rounding)."""
    return float(Fraction(x) * Fraction(y) + Fraction(z))


def numpy_fuses_complex_multiply() -> bool:
    """Whether numpy's complex multiply rounds ``re = x*u - y*v`` and ``im = x*v + y*u`` with one fused
    multiply-add each (as its AVX2/FMA loops do) rather than rounding every product."""
    a, b = 0.397 - 0.416j, 0.742 - 0.449j
    product = complex((np.array([a]) * np.array([b]))[0])
    fused = complex(_fused(a.real, b.real, -(a.imag * b.imag)), _fused(a.real, b.imag, a.imag * b.real))
    plain = complex(a.real * b.real - a.imag * b.imag, a.real * b.imag + a.imag * b.real)
    if fused.real == plain.real or fused.imag == plain.imag:
        raise AssertionError("the probe's operands must round differently fused and unfused, in both parts")
    return product == fused


FUSED = numpy_fuses_complex_multiply()


def numpy_complex_abs_form() -> str:
    """How numpy's ``abs`` of a complex array rounds here: ``"fused"`` or ``"plain"`` when it computes
    ``larger * sqrt(r * r + 1)`` with ``r = smaller / larger`` (its SIMD loops), with ``r * r + 1`` as one
    fused multiply-add or rounded twice; ``"other"`` when it does neither (a scalar ``hypot``, say), and
    no kernel can match it."""
    x, y = 0.468, 0.141
    ratio = y / x
    fused = math.sqrt(_fused(ratio, ratio, 1.0)) * x
    plain = math.sqrt(ratio * ratio + 1.0) * x
    if fused == plain:
        raise AssertionError("the probe's operands must round differently fused and unfused")
    value = float(np.abs(np.array([complex(x, y)]))[0])
    return "fused" if value == fused else "plain" if value == plain else "other"


ABS_FORM = numpy_complex_abs_form()
_ABS_FUSED = ABS_FORM == "fused"


@numba.njit(cache=True)
def _libm_math_into(x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    """``sin``, ``cos``, ``atan2``, ``asin`` (of ``y / 20``, for ``y`` in [-20, 20]) and ``exp`` as a kernel
    takes them (numba calls the C library's), into ``out``."""
    for i in range(len(x)):
        out[0, i] = math.sin(x[i])
        out[1, i] = math.cos(x[i])
        out[2, i] = math.atan2(y[i], x[i])
        out[3, i] = math.asin(y[i] / 20.0)
        out[4, i] = math.exp(x[i])


def numpy_math(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """numpy's forms of :func:`_libm_math_into`'s five, stacked as it fills them."""
    return np.stack((np.sin(x), np.cos(x), np.arctan2(y, x), np.arcsin(y / 20.0), np.exp(x)))


def numpy_math_is_libms() -> bool:
    """Whether numpy's float64 ``sin``, ``cos``, ``arctan2``, ``arcsin`` and ``exp``, and its ``exp(1j *
    angle)``, give a kernel's results here, bit for bit, on 4,096 seeded arguments over several turns and
    near zero (both zeros among them).

    Where the CPU lacks AVX-512 numpy calls the C library for these, as a
    kernel does, so the two agree on every argument. On AVX-512 machines
    numpy's SIMD ``arctan2``, ``arcsin`` and ``exp`` round differently for
    5-9 % of arguments (docs/architecture.md, "Compiled kernels"), which
    this sample cannot miss. The tests of the kernels that use them check them
    wherever the probe says yes.
    """
    rng = np.random.default_rng(20261222)
    x = np.concatenate((rng.uniform(-20.0, 20.0, 3072), rng.uniform(-1e-3, 1e-3, 1022), [0.0, -0.0]))
    y = rng.uniform(-20.0, 20.0, len(x))
    kernel = np.empty((5, len(x)))
    _libm_math_into(x, y, kernel)
    units = np.empty(len(x), dtype=np.complex128)
    _phasors_into(x, units)
    return kernel.tobytes() == numpy_math(x, y).tobytes() and units.tobytes() == np.exp(1j * x).tobytes()


@numba.njit(cache=True)
def _phasors_into(angle: np.ndarray, out: np.ndarray) -> None:
    """``np.exp(1j * angle)`` as ``cos + i sin``, into ``out``. ``1j * -0.0`` has a +0 imaginary part, so
    numpy's phasor of -0.0 is ``1 + 0i``, where ``sin(-0.0)`` is -0.0: a zero angle's sine is taken as +0."""
    for i in range(angle.shape[0]):
        a = angle[i]
        out[i] = complex(math.cos(a), math.sin(a) if a != 0.0 else 0.0)


LIBM_MATH = numpy_math_is_libms()
"""Whether kernels may take ``sin``, ``cos``, ``atan2``, ``asin`` and ``exp`` in their own loops and still
equal numpy (and numpy's ``exp(1j * angle)`` is their ``cos + i sin``): then the controllers run their step
as one kernel, the camera its sight lines in one, the radio its strength noise in one and :func:`phasors`
is a kernel, and otherwise they take those functions from numpy between kernels."""


def phasors(angle: np.ndarray) -> np.ndarray:
    """``np.exp(1j * angle)`` of a 1-D float array: one kernel where ``LIBM_MATH`` holds (about a quarter
    of numpy's two calls at a dozen robots), numpy otherwise."""
    if ENABLED and LIBM_MATH:
        out = np.empty(angle.shape[0], dtype=np.complex128)
        _phasors_into(angle, out)
        return out
    return np.exp(1j * angle)


@intrinsic
def _fma(typingctx: Any, x: Any, y: Any, z: Any) -> tuple[Any, Callable[..., Any]]:
    """LLVM's fused multiply-add, x * y + z with one rounding (numba typing: returns the signature and
    the code generator)."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context: Any, builder: ir.IRBuilder, sig: Any, args: list[Any]) -> Any:
        double = ir.DoubleType()
        function = builder.module.declare_intrinsic("llvm.fma", [double], ir.FunctionType(double, [double] * 3))
        return builder.call(function, args)

    return signature, codegen


@numba.njit(inline="always")
def cmul(a: complex, b: complex) -> complex:
    """Complex product rounded as numpy rounds it on this machine."""
    x, y, u, v = a.real, a.imag, b.real, b.imag
    if FUSED:
        return complex(_fma(x, u, -(y * v)), _fma(x, v, y * u))
    return complex(x * u - y * v, x * v + y * u)


@numba.njit(inline="always")
def cabs(x: float, y: float) -> float:
    """``abs(x + iy)`` rounded as numpy's complex absolute value rounds it here (``ABS_FORM`` "fused" or
    "plain"; a caller must not use this where it is "other")."""
    x, y = abs(x), abs(y)
    larger, smaller = max(x, y), min(x, y)
    if larger == 0.0:
        return 0.0
    ratio = smaller / larger
    if _ABS_FUSED:
        return math.sqrt(_fma(ratio, ratio, 1.0)) * larger
    return math.sqrt(ratio * ratio + 1.0) * larger


@numba.njit(inline="always")
def remainder(a: float, b: float) -> float:
    """numpy's float ``remainder`` (``np.mod``) for ``b > 0``: ``fmod``, moved into [0, b), with +0 for an
    exact zero."""
    mod = np.fmod(a, b)
    if mod != 0.0:
        if mod < 0.0:
            mod += b
    else:
        mod = 0.0
    return mod


def first_non_finite(values: np.ndarray) -> int:
    """The flat index (row by row) of the first entry of a 2-D float array that is not finite, or -1 when
    all are: one compiled loop unless ``SWARM_ENV_COMPILED=0`` (a check, not arithmetic, so both give
    the same answer)."""
    if ENABLED:
        return _first_non_finite_compiled(values)
    bad = np.flatnonzero(~np.isfinite(values))
    return int(bad[0]) if len(bad) else -1


@numba.njit(cache=True)
def _first_non_finite_compiled(values: np.ndarray) -> int:
    rows, columns = values.shape
    for row in range(rows):
        for column in range(columns):
            if not np.isfinite(values[row, column]):
                return row * columns + column
    return -1


@numba.njit(cache=True)
def lexsort(keys: np.ndarray) -> np.ndarray:
    """``np.lexsort(keys)`` for a 2-D integer ``keys``: the stable order by its last row, then the one
    before, and so on, as one stable merge sort per row from the first (least significant) on."""
    order = np.arange(keys.shape[1])
    for row in range(keys.shape[0]):
        order = order[np.argsort(keys[row][order], kind="mergesort")]
    return order

