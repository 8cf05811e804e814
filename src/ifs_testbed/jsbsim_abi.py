"""JSBSim's own C++ entry points, for a loop compiled in C (``fly --engine c``, issue 26).

The Python binding (``jsbsim._jsbsim``, Cython) exports JSBSim's C++ symbols. Three of them are
all a 50 Hz loop needs, and each is a plain non-virtual member function, which the Itanium C++
ABI (Linux, macOS) calls as a C function with ``this`` first:

- ``bool JSBSim::FGFDMExec::Run()``: one frame, what ``FGFDMExec.run()`` calls;
- ``double SGPropertyNode::getDoubleValue() const`` and ``bool SGPropertyNode::setDoubleValue
  (double)``: what ``FGPropertyNode.get_double_value`` / ``set_double_value`` call.

The ``this`` pointers are the ones the binding's objects wrap (``FGFDMExec.thisptr``,
``FGPropertyNode.thisptr``), read from the objects at the offsets of the binding's layout
(jsbsim 1.3: after the object header, ``FGFDMExec`` holds ``baseptr`` then ``thisptr``, the same
pointer; ``FGPropertyNode`` holds its Cython vtable then ``thisptr``). Every assumption is
checked before a pointer is used: the symbols, the objects' sizes, ``baseptr == thisptr``, one
vtable for every node, and each node read through C giving the binding's value bit for bit. A
binding that differs is a one-line :class:`NativeLayoutError`; the caller then steps JSBSim from
Python (the same numbers, more time).
"""

from __future__ import annotations

import ctypes
import functools
import math
from dataclasses import dataclass
from typing import Any

from .errors import IfsError

SYMBOLS = {
    "run": "_ZN6JSBSim9FGFDMExec3RunEv",
    "get": "_ZNK14SGPropertyNode14getDoubleValueEv",
    "set": "_ZN14SGPropertyNode14setDoubleValueEd",
}
"""The mangled names of the three entry points."""

_WORD = ctypes.sizeof(ctypes.c_void_p)
_HEADER = object.__basicsize__  # the object header before a Cython class's own fields


class NativeLayoutError(IfsError):
    """This JSBSim binding's layout or symbols are not the ones :mod:`jsbsim_abi` knows."""


@dataclass(frozen=True)
class NativeHost:
    """Addresses for a compiled loop: the executive, the three entry points, the nodes read each
    sample (with the factor that makes each SI) and the command nodes written. ``keep`` holds the
    Python objects that own them, alive as long as this."""

    fdm: int
    run: int
    get: int
    set: int
    reads: tuple[int, ...]
    scales: tuple[float, ...]
    commands: tuple[int, ...]
    keep: tuple[Any, ...]


def _word(obj: object, i: int) -> int:
    return ctypes.c_void_p.from_address(id(obj) + _HEADER + _WORD * i).value or 0


@functools.cache
def _library() -> dict[str, Any]:
    """The three entry points of the loaded binding, typed for the checks; looked up once."""
    try:
        from jsbsim import _jsbsim
        lib = ctypes.CDLL(_jsbsim.__file__)
        fns = {key: lib[name] for key, name in SYMBOLS.items()}
    except (ImportError, AttributeError, OSError) as exc:
        raise NativeLayoutError(f"the jsbsim binding does not export JSBSim's C++ entry points "
                                f"({exc})") from None
    fns["get"].restype, fns["get"].argtypes = ctypes.c_double, [ctypes.c_void_p]
    return fns


def fdm_pointer(fdm) -> int:
    """``FGFDMExec.thisptr`` of a binding object, checked (module docstring)."""
    kind = type(fdm)
    if kind.__name__ != "FGFDMExec" or kind.__basicsize__ != _HEADER + 3 * _WORD:
        raise NativeLayoutError(f"{kind.__name__} of this jsbsim ({kind.__basicsize__} bytes) "
                                f"is not the layout of jsbsim 1.3's FGFDMExec")
    base, this = _word(fdm, 0), _word(fdm, 1)
    if not this or base != this:
        raise NativeLayoutError("FGFDMExec's baseptr and thisptr differ: not jsbsim 1.3's layout")
    return this


def node_pointers(nodes) -> tuple[int, ...]:
    """``FGPropertyNode.thisptr`` of each node, checked (module docstring); the values are read
    through C and compared with the binding's, so call it where they do not change."""
    nodes = tuple(nodes)
    kinds = {(type(n).__name__, type(n).__basicsize__) for n in nodes}
    if kinds != {("FGPropertyNode", _HEADER + 2 * _WORD)}:
        raise NativeLayoutError(f"property nodes {sorted(kinds)} are not the layout of jsbsim "
                                f"1.3's FGPropertyNode")
    if len({_word(n, 0) for n in nodes}) != 1:
        raise NativeLayoutError("property nodes do not share one Cython vtable")
    pointers = tuple(_word(n, 1) for n in nodes)
    if not all(pointers):
        raise NativeLayoutError("a property node wraps no JSBSim node")
    get = _library()["get"]
    for node, p in zip(nodes, pointers, strict=True):
        c, py = get(p), node.get_double_value()
        if c != py and not (math.isnan(c) and math.isnan(py)):
            raise NativeLayoutError("a property node read through C differs from the binding's")
    return pointers


def native_host(fdm, reads, scales, commands) -> NativeHost:
    """The :class:`NativeHost` of executive ``fdm``, nodes ``reads`` (× ``scales``) and
    ``commands``."""
    fns = _library()
    address = {key: ctypes.cast(fn, ctypes.c_void_p).value for key, fn in fns.items()}
    reads, commands = tuple(reads), tuple(commands)
    return NativeHost(fdm=fdm_pointer(fdm), run=address["run"], get=address["get"],
                      set=address["set"], reads=node_pointers(reads),
                      scales=tuple(float(s) for s in scales), commands=node_pointers(commands),
                      keep=(fdm, reads, commands))
