"""The C-level entry of :meth:`sixr.Robot.ik` (``rust/py/entry.rs``).

``Robot.ik`` as defined in Python (documented, typed, the general path) becomes
``Robot._ik``, and ``Robot.ik`` a method descriptor of the compiled module that solves
``robot.ik(T)`` and ``robot.ik(T, solver)`` itself, by the binding's fast path (the
Python method's first step), and passes every other call to ``Robot._ik`` unchanged.
A Python method with keyword-only parameters costs about 1,250 instructions per call
before its body runs, a tenth of a single IK call. The descriptor carries the
method's signature (without annotations) and docstring; type checkers read the
Python definition.
"""

from __future__ import annotations

import inspect
from typing import Any

from . import _core


def install_ik(cls: type[Any]) -> None:
    """Make ``cls.ik`` (a Python function) ``cls._ik`` and install the entry."""
    fn = cls.__dict__["ik"]
    sig = inspect.signature(fn)
    params = [p.replace(annotation=inspect.Parameter.empty) for p in sig.parameters.values()]
    text = str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty))
    if not text.startswith("(self"):
        raise TypeError(f"install_ik: expected a method (self, ...), got {text}")
    text = "($self" + text[len("(self") :]
    cls._ik = fn
    cls.ik = _core.ik_entry(cls, text, fn.__doc__ or "")
