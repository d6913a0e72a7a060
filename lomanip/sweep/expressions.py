"""The arithmetic of a study's ``assign`` expressions, evaluated safely (a whitelist of syntax, no Python ``eval``)."""

from __future__ import annotations

import ast
import math
import operator

from lomanip.config.schema import ConfigError

FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "radians": math.radians, "degrees": math.degrees,
             "sqrt": math.sqrt, "abs": abs, "min": min, "max": max}
CONSTANTS = {"pi": math.pi}
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


def parse(text: str, names: list[str], where: str) -> ast.Expression:
    """The syntax tree of ``text``, checked: numbers, the parameter ``names``, pi, + - * / **, the functions of
    ``FUNCTIONS`` and lists of those. ConfigError naming ``where`` otherwise."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as e:
        raise ConfigError(f"{where}: {text!r} is not an expression ({e.msg})") from e
    allowed = set(names) | set(CONSTANTS)
    for node in ast.walk(tree):
        if isinstance(node, (ast.Expression, ast.Load, ast.List, ast.Tuple)):
            continue
        if isinstance(node, (ast.operator, ast.unaryop)) and (type(node) in _BINARY or type(node) in _UNARY):
            continue
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value,
                                                                                                      bool):
            continue
        if isinstance(node, ast.Name):
            if node.id in allowed or node.id in FUNCTIONS:
                continue
            raise ConfigError(f"{where}: {text!r} uses {node.id!r}, not a parameter ({names}) nor pi")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
            if not node.keywords and node.args:
                continue
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            continue
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            continue
        raise ConfigError(f"{where}: {text!r}: only numbers, parameters, pi, + - * / **, lists and the functions "
                          f"{sorted(FUNCTIONS)} are allowed")
    called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in FUNCTIONS and id(node) not in called:
            raise ConfigError(f"{where}: {text!r} names the function {node.id!r} without calling it")
    return tree


def names_used(tree: ast.Expression) -> set[str]:
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and n.id not in FUNCTIONS
            and n.id not in CONSTANTS}


def evaluate(tree: ast.Expression, values: dict[str, float], where: str):
    """The value (a float, or a list of floats) of a checked expression at the parameter ``values``."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            return float(values[node.id]) if node.id in values else CONSTANTS[node.id]
        if isinstance(node, (ast.List, ast.Tuple)):
            return [ev(e) for e in node.elts]
        if isinstance(node, ast.BinOp):
            return _BINARY[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](ev(node.operand))
        return FUNCTIONS[node.func.id](*(ev(a) for a in node.args))

    try:
        value = ev(tree)
    except (ArithmeticError, ValueError, TypeError) as e:
        raise ConfigError(f"{where}: cannot be evaluated at {values} ({e})") from e
    flat = value if isinstance(value, list) else [value]
    if any(not isinstance(v, float) or v != v or v in (float("inf"), float("-inf")) for v in flat):
        raise ConfigError(f"{where}: at {values} it is {value!r}, not a finite real number (or list of them)")
    return value
