"""Derived values: arithmetic expressions over the other parameters of an episode.

An expression is a string such as ``"-speed * cos(angle)"``: numbers, the names of the
episode's parameters, ``pi``, the operators ``+ - * / // % **``, comparisons,
``a if cond else b``, lists ``[x, y]`` and the functions listed in :data:`FUNCTIONS`. Nothing
else is allowed (no attributes, no subscripts, no other calls), so a campaign file cannot run
code.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from typing import Any

from coexistence.errors import ParameterError

#: Functions a derived value may call.
FUNCTIONS: dict[str, Callable[..., Any]] = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "atan2": math.atan2,
    "sqrt": math.sqrt,
    "hypot": math.hypot,
    "exp": math.exp,
    "log": math.log,
    "abs": abs,
    "min": min,
    "max": max,
    "radians": math.radians,
    "degrees": math.degrees,
    "round": round,
    "int": int,
    "float": float,
}
CONSTANTS = {"pi": math.pi}

_BINARY: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
    ast.Pow: operator.pow,
}
_COMPARE: dict[type, Callable[[Any, Any], Any]] = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
}


def parse_expression(text: str) -> ast.Expression:
    """Parse and check ``text``; :class:`ParameterError` naming what is not allowed."""
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as error:
        raise ParameterError(f"expression {text!r} is not valid: {error.msg}") from error
    for node in ast.walk(tree):
        allowed = (
            ast.Expression,
            ast.BinOp,
            ast.UnaryOp,
            ast.Compare,
            ast.IfExp,
            ast.Call,
            ast.Name,
            ast.Constant,
            ast.List,
            ast.Load,
            ast.USub,
            ast.UAdd,
            *_BINARY,
            *_COMPARE,
        )
        if not isinstance(node, allowed):
            raise ParameterError(
                f"expression {text!r}: {type(node).__name__} is not allowed (numbers, names, "
                f"arithmetic, comparisons, `a if c else b` and {', '.join(FUNCTIONS)})"
            )
        if isinstance(node, ast.Call) and (
            not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS or node.keywords
        ):
            raise ParameterError(
                f"expression {text!r}: only the functions {', '.join(FUNCTIONS)} may be called"
            )
    return tree


def names_in(tree: ast.Expression) -> set[str]:
    """The parameter names an expression reads (functions and constants excluded)."""
    called = {n.func.id for n in ast.walk(tree) if isinstance(n, ast.Call)}  # type: ignore[attr-defined]
    return {
        n.id
        for n in ast.walk(tree)
        if isinstance(n, ast.Name) and n.id not in called and n.id not in CONSTANTS
    }


def evaluate(tree: ast.Expression, values: Mapping[str, Any], *, text: str = "") -> Any:
    """The value of a checked expression with ``values`` for its names."""

    def ev(node: ast.AST) -> Any:
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.Name):
            if node.id in values:
                return values[node.id]
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            raise ParameterError(
                f"expression {text!r}: unknown name {node.id!r}; known: "
                f"{', '.join(sorted([*values, *CONSTANTS]))}"
            )
        if isinstance(node, ast.UnaryOp):
            operand = ev(node.operand)
            return -operand if isinstance(node.op, ast.USub) else +operand
        if isinstance(node, ast.BinOp):
            return _BINARY[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.Compare):
            left = ev(node.left)
            for op, right_node in zip(node.ops, node.comparators, strict=True):
                right = ev(right_node)
                if not _COMPARE[type(op)](left, right):
                    return False
                left = right
            return True
        if isinstance(node, ast.List):
            return [ev(e) for e in node.elts]
        if isinstance(node, ast.IfExp):
            return ev(node.body) if ev(node.test) else ev(node.orelse)
        if isinstance(node, ast.Call):
            assert isinstance(node.func, ast.Name)
            return FUNCTIONS[node.func.id](*(ev(a) for a in node.args))
        raise AssertionError(f"unchecked node {type(node).__name__}")

    try:
        result = ev(tree)
    except (ArithmeticError, TypeError, ValueError) as error:
        if isinstance(error, ParameterError):
            raise
        raise ParameterError(f"expression {text!r} failed: {error}") from error
    if isinstance(result, float) and not math.isfinite(result):
        raise ParameterError(f"expression {text!r} is not finite: {result}")
    return result
