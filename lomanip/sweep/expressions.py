"""The arithmetic of a study's ``assign`` expressions, evaluated safely (a whitelist of syntax, no Python ``eval``)."""

from __future__ import annotations

import ast
import math
import operator
import re

from lomanip.config.schema import ConfigError, require

MAX_EXPRESSION_LENGTH = 10_000
"""Characters in one ``assign`` expression: a vector field of a few hundred entries fits; more is not a formula."""

MAX_EXPRESSION_DEPTH = 100
"""Levels an ``assign`` expression nests: its brackets, and its syntax tree's (an operator, a call, a list is one
level: ``a + b + c`` is two). Checked before it is evaluated (whose recursion it bounds); a formula needs a dozen."""

_OPENING, _CLOSING = "([{", ")]}"
_OPERATOR = re.compile(r"\*\*|[-+*/]")

FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "radians": math.radians, "degrees": math.degrees,
             "sqrt": math.sqrt, "abs": abs, "min": min, "max": max}
CONSTANTS = {"pi": math.pi}
_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv,
           ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


def parse(text: str, names: list[str], where: str) -> ast.Expression:
    """The syntax tree of ``text``, checked: numbers, the parameter ``names``, pi, + - * / **, the functions of
    ``FUNCTIONS`` and lists of those, at most ``MAX_EXPRESSION_LENGTH`` characters nesting at most
    ``MAX_EXPRESSION_DEPTH`` levels. ConfigError naming ``where`` otherwise."""
    shown = text if len(text) <= 60 else text[:57] + "..."
    _require_depth(_text_depth(text), where, shown)
    require(len(text) <= MAX_EXPRESSION_LENGTH, where, f"{shown!r} has {len(text)} characters; at most "
            f"MAX_EXPRESSION_LENGTH = {MAX_EXPRESSION_LENGTH}")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as e:
        raise ConfigError(f"{where}: {shown!r} is not an expression ({e.msg})") from e
    except ValueError as e:  # a literal Python refuses to convert (an integer of more than 4300 digits)
        raise ConfigError(f"{where}: {shown!r} is not an expression ({' '.join(str(e).split()[:12])})") from e
    except (RecursionError, MemoryError) as e:  # operators chained beyond what Python's parser follows
        raise ConfigError(f"{where}: {shown!r} chains {len(_OPERATOR.findall(text))} operators, nested too deeply "
                          f"for Python's parser; at most MAX_EXPRESSION_DEPTH = {MAX_EXPRESSION_DEPTH} levels") from e
    _require_depth(_tree_depth(tree), where, shown)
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
            raise ConfigError(f"{where}: {shown!r} uses {node.id!r}, not a parameter ({names}) nor pi")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FUNCTIONS:
            if not node.keywords and node.args:
                continue
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            continue
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            continue
        raise ConfigError(f"{where}: {shown!r}: only numbers, parameters, pi, + - * / **, lists and the functions "
                          f"{sorted(FUNCTIONS)} are allowed")
    called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and node.id in FUNCTIONS and id(node) not in called:
            raise ConfigError(f"{where}: {shown!r} names the function {node.id!r} without calling it")
    return tree


def _require_depth(depth: int, where: str, shown: str) -> None:
    require(depth <= MAX_EXPRESSION_DEPTH, where, f"{shown!r} nests {depth} levels (brackets and operators); at "
            f"most MAX_EXPRESSION_DEPTH = {MAX_EXPRESSION_DEPTH}")


def _text_depth(text: str) -> int:
    """How deep ``text``'s brackets nest, and its runs of signs (``--x`` nests 2), in one pass: what Python's parser
    would otherwise refuse or recurse on before the tree can be measured."""
    deepest = depth = signs = 0
    for ch in text:
        if ch in _OPENING:
            depth += 1
        elif ch in _CLOSING:
            depth -= 1
        if ch in "+-":
            signs += 1
        elif not ch.isspace():
            signs = 0
        deepest = max(deepest, depth + signs)
    return deepest


def _tree_depth(tree: ast.AST) -> int:
    """The levels of ``tree`` that ``evaluate`` recurses through (iteratively: any depth is measured)."""
    deepest, stack = 0, [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        counted = isinstance(node, (ast.BinOp, ast.UnaryOp, ast.Call, ast.List, ast.Tuple))
        depth += counted
        deepest = max(deepest, depth)
        stack.extend((child, depth) for child in ast.iter_child_nodes(node))
    return deepest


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
