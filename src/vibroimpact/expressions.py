"""Safe parsing of user expressions: a whitelisted Python AST is turned into sympy directly.

A model's equation of motion between impacts, ``s'' = F(s, s', t; p)``, and its stop positions
may be given as strings, e.g. ``"-2*beta*v - s + k3*s**3"`` or ``"-Delta"``. Such text is
untrusted: it is never passed to ``eval``, ``sympify`` or ``parse_expr`` (all of which execute
Python code). Instead :func:`parse_expression` parses the text with :func:`ast.parse` (which
only builds a syntax tree and runs nothing), walks the tree, accepts only the node types listed
below and builds the sympy expression node by node.

Allowed
-------
- numbers: ``int`` and ``float`` literals (``1``, ``0.5``, ``1e-3``); ``1/2`` stays the exact
  rational 1/2;
- names: the keys of the ``symbols`` mapping, and the constants ``pi`` and ``E`` (Euler's e)
  unless the mapping shadows them; a function's name is never a symbol (see
  :data:`RESERVED_NAMES`);
- operators: ``+ - * / **`` and unary ``-`` / ``+``;
- calls of the functions in :data:`ALLOWED_FUNCTIONS`, positional arguments only.

Everything else (attributes, subscripts, lambdas, comprehensions, strings, comparisons, boolean
operators, ``^``, statements, ...) raises :class:`~vibroimpact.errors.ExpressionError` with a
message naming the construct, its column and what is allowed.

Resource limits
---------------
The text is at most :data:`MAX_LENGTH` characters and nested at most :data:`MAX_DEPTH` levels
(a left-associative chain such as ``a + b + c + ...`` counts as one level). A numeric exponent
must satisfy ``|exponent| <= MAX_EXPONENT`` and a power of numbers may not produce more than
about :data:`MAX_POWER_DIGITS` digits, so ``9**9**9`` is rejected before anything is computed.
Every numeric (symbol-free) subexpression must be finite, real and inside the float64 range.
This last check is also what keeps sympy itself safe: its automatic evaluation of, e.g.,
``Abs(sin(x))`` for a numeric ``x`` needs ``log2|x|`` bits of precision, and never terminates
in practice for ``x = exp(10**100)``.
"""

from __future__ import annotations

import ast
import keyword
import math
import numbers
import warnings
from collections.abc import Callable, Mapping

import sympy
from sympy.printing.str import StrPrinter

from .errors import ExpressionError

__all__ = [
    "ALLOWED_FUNCTIONS",
    "MAX_DEPTH",
    "MAX_EXPONENT",
    "MAX_LENGTH",
    "MAX_POWER_DIGITS",
    "RESERVED_NAMES",
    "expression_to_text",
    "parse_expression",
    "to_expr",
]

#: Longest accepted text, in characters.
MAX_LENGTH = 2000
#: Deepest accepted nesting of the syntax tree (a left-associative chain counts once).
MAX_DEPTH = 100
#: Largest accepted magnitude of a numeric exponent.
MAX_EXPONENT = 100
#: Largest accepted number of decimal digits produced by a power of numbers.
MAX_POWER_DIGITS = 1000
#: Largest accepted magnitude of a numeric subexpression (the float64 range).
_MAX_MAGNITUDE = 1.7976931348623157e308
_MAX_INT = int(_MAX_MAGNITUDE)
#: Largest number of arguments of ``min``/``max``.
_MAX_ARGS = 32

# name -> (sympy constructor, minimum arity, maximum arity)
_FUNCTIONS: dict[str, tuple[Callable[..., sympy.Expr], int, int]] = {
    "sin": (sympy.sin, 1, 1),
    "cos": (sympy.cos, 1, 1),
    "tan": (sympy.tan, 1, 1),
    "asin": (sympy.asin, 1, 1),
    "acos": (sympy.acos, 1, 1),
    "atan": (sympy.atan, 1, 1),
    "atan2": (sympy.atan2, 2, 2),
    "sinh": (sympy.sinh, 1, 1),
    "cosh": (sympy.cosh, 1, 1),
    "tanh": (sympy.tanh, 1, 1),
    "exp": (sympy.exp, 1, 1),
    "log": (sympy.log, 1, 2),
    "sqrt": (sympy.sqrt, 1, 1),
    "abs": (sympy.Abs, 1, 1),
    "Abs": (sympy.Abs, 1, 1),
    "sign": (sympy.sign, 1, 1),
    "sgn": (sympy.sign, 1, 1),
    "min": (sympy.Min, 2, _MAX_ARGS),
    "max": (sympy.Max, 2, _MAX_ARGS),
    # sympy's own spellings, so that str(expr) parses back
    "Min": (sympy.Min, 2, _MAX_ARGS),
    "Max": (sympy.Max, 2, _MAX_ARGS),
    "heaviside": (sympy.Heaviside, 1, 2),
    "Heaviside": (sympy.Heaviside, 1, 2),
}

#: Names of the functions an expression may call.
ALLOWED_FUNCTIONS: tuple[str, ...] = tuple(_FUNCTIONS)

_CONSTANTS: dict[str, sympy.Expr] = {"pi": sympy.pi, "E": sympy.E}

#: Names a model parameter may not have: the functions and constants of the expression syntax,
#: and the names sympy prints for the imaginary unit and the special values (``I``, ``oo``,
#: ``zoo``, ``nan``), which would make a printed equation ambiguous.
RESERVED_NAMES: frozenset[str] = frozenset({*_FUNCTIONS, *_CONSTANTS, "I", "oo", "zoo", "nan"})

_BINOPS: dict[type[ast.operator], tuple[str, Callable[[sympy.Expr, sympy.Expr], sympy.Expr]]] = {
    ast.Add: ("+", lambda a, b: a + b),
    ast.Sub: ("-", lambda a, b: a - b),
    ast.Mult: ("*", lambda a, b: a * b),
    ast.Div: ("/", lambda a, b: a / b),  # Integer/Integer is an exact sympy Rational
    ast.Pow: ("**", lambda a, b: a**b),
}
_FORBIDDEN_BINOPS: dict[type[ast.operator], str] = {
    ast.BitXor: "^",
    ast.Mod: "%",
    ast.FloorDiv: "//",
    ast.MatMult: "@",
    ast.LShift: "<<",
    ast.RShift: ">>",
    ast.BitAnd: "&",
    ast.BitOr: "|",
}
_UNARYOPS = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
_FORBIDDEN_UNARYOPS = {ast.Not: "not", ast.Invert: "~"}
_COMPARE_OPS = {
    ast.Eq: "==", ast.NotEq: "!=", ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=",
    ast.Is: "is", ast.IsNot: "is not", ast.In: "in", ast.NotIn: "not in",
}
_CONSTRUCT_NAMES = {
    ast.Attribute: "attribute access",
    ast.Subscript: "subscript",
    ast.Lambda: "lambda expression",
    ast.ListComp: "list comprehension",
    ast.SetComp: "set comprehension",
    ast.DictComp: "dict comprehension",
    ast.GeneratorExp: "generator expression",
    ast.IfExp: "conditional expression (x if c else y)",
    ast.NamedExpr: "assignment expression ':='",
    ast.Tuple: "tuple",
    ast.List: "list",
    ast.Set: "set",
    ast.Dict: "dict",
    ast.JoinedStr: "f-string",
    ast.FormattedValue: "f-string",
    ast.Starred: "starred expression",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
    ast.Slice: "slice",
}
_BAD_VALUES = (sympy.zoo, sympy.oo, -sympy.oo, sympy.nan)


def parse_expression(text: str, symbols: Mapping[str, sympy.Symbol], *,
                     what: str = "expression") -> sympy.Expr:
    """Parse untrusted ``text`` into a sympy expression, without executing any of it.

    Parameters
    ----------
    text : str
        The expression, in Python syntax, e.g. ``"-2*beta*v - s + k3*s**3"`` for the
        equation of motion ``s'' = F(s, s', t; p)`` between impacts, or ``"-Delta"`` for a
        stop position. At most :data:`MAX_LENGTH` characters; may span several lines inside
        parentheses.
    symbols : Mapping[str, sympy.Symbol]
        The names the text may use, mapped to their sympy symbols (the model's parameters
        and its variables, e.g. ``s``, ``v``, ``t``). The constants ``pi`` and ``E`` are
        also available unless a key shadows them. For :func:`expression_to_text` to round
        trip, each key should equal its symbol's name.
    what : str, optional
        What the text is, for error messages (e.g. ``"equation of motion"``).

    Returns
    -------
    sympy.Expr
        The expression, evaluated the way sympy evaluates on construction (``s + s`` is
        ``2*s``); integer literals become ``Integer``, float literals ``Float`` and a quotient
        of integers an exact ``Rational``.

    Raises
    ------
    ExpressionError
        If ``text`` is not a string, is empty, too long, too deeply nested, not valid Python
        syntax, uses a construct outside the whitelist (see the module docstring), a name not
        in ``symbols``, a function not in :data:`ALLOWED_FUNCTIONS` or with the wrong number
        of arguments, an oversized exponent or number, or if a numeric part of it is not
        finite (``1/0``), not real (``sqrt(-1)``) or outside the float64 range. The message
        names ``what``, the construct and its column, and what is allowed.

    Examples
    --------
    >>> import sympy
    >>> s, v, beta = sympy.symbols("s v beta")
    >>> parse_expression("-2*beta*v - s + s**3/2", {"s": s, "v": v, "beta": beta})
    -2*beta*v + s**3/2 - s
    """
    return _Parser(text, symbols, what).run()


def to_expr(value, *, what: str = "expression") -> sympy.Expr:
    """A sympy expression from a sympy object, a real number or (untrusted) text.

    Text is parsed by :func:`parse_expression` (never ``eval``/``sympify``), every free name
    becoming a real symbol of that name (the model then binds names to its own symbols).
    Anything else is refused with an :class:`ExpressionError` naming ``what``.
    """
    if isinstance(value, str):
        try:
            tree = ast.parse(value.strip(), mode="eval")
        except SyntaxError:
            tree = None  # parse_expression reports it with the column
        names = set()
        if tree is not None:
            called = {id(n.func) for n in ast.walk(tree) if isinstance(n, ast.Call)}
            names = {n.id for n in ast.walk(tree)
                     if isinstance(n, ast.Name) and id(n) not in called}
        names -= {*_CONSTANTS, *_FUNCTIONS}
        return parse_expression(value, {n: sympy.Symbol(n, real=True) for n in names},
                                what=what)
    if isinstance(value, bool):
        raise ExpressionError(f"{what} must be an expression or a number, got {value!r}")
    if isinstance(value, sympy.Basic):
        return value
    if isinstance(value, numbers.Integral):
        return sympy.Integer(int(value))
    if isinstance(value, numbers.Real):
        return sympy.Float(float(value))
    raise ExpressionError(f"{what} must be a sympy expression, a real number or a text "
                          f"expression, got {type(value).__name__}")


class _FloatExactPrinter(StrPrinter):
    """``str`` printer that writes a double-precision Float with all its digits."""

    def _print_Float(self, expr: sympy.Float) -> str:
        if expr._prec <= 53:
            x = float(expr)
            if math.isfinite(x):
                return repr(x)
        return super()._print_Float(expr)


def expression_to_text(expr: sympy.Expr) -> str:
    """Write ``expr`` as text that :func:`parse_expression` reads back to the same expression.

    Parameters
    ----------
    expr : sympy.Expr
        An expression built from the allowed pieces: symbols, integers, rationals, floats,
        ``pi``, ``E``, ``+ - * / **`` and the functions in :data:`ALLOWED_FUNCTIONS`.

    Returns
    -------
    str
        sympy's ``str`` form, except that double-precision floats are written with all their
        digits (``repr``), so that ``parse_expression(expression_to_text(e), syms) == e``.
    """
    return _FloatExactPrinter().doprint(sympy.sympify(expr))


def _truncate(s: str, n: int = 40) -> str:
    return s if len(s) <= n else s[: n - 3] + "..."


class _Parser:
    """One parse: holds the text, the allowed names and the position bookkeeping."""

    def __init__(self, text: object, symbols: Mapping[str, sympy.Symbol], what: str) -> None:
        self.what = str(what)
        if not isinstance(text, str):
            raise ExpressionError(
                f"{self.what} must be a string, got {type(text).__name__} {_truncate(repr(text))}")
        self.text = text
        self.names = self._check_symbols(symbols)

    # -- set-up -----------------------------------------------------------------------------
    def _check_symbols(self, symbols: Mapping[str, sympy.Symbol]) -> dict[str, sympy.Expr]:
        if not isinstance(symbols, Mapping):
            raise ExpressionError(
                f"{self.what}: symbols must be a mapping of names to sympy symbols, "
                f"got {type(symbols).__name__}")
        names: dict[str, sympy.Expr] = {}
        for key, value in symbols.items():
            if not isinstance(key, str) or not key.isidentifier() or keyword.iskeyword(key):
                raise ExpressionError(
                    f"{self.what}: symbol name {key!r} is not a valid identifier")
            if key in _FUNCTIONS:
                raise ExpressionError(
                    f"{self.what}: symbol name {key!r} is the name of a function; rename it")
            if not isinstance(value, sympy.Expr):
                raise ExpressionError(
                    f"{self.what}: symbol {key!r} must be a sympy symbol, "
                    f"got {type(value).__name__}")
            names[key] = value
        for key, value in _CONSTANTS.items():
            names.setdefault(key, value)
        return names

    def allowed_names(self) -> str:
        return ", ".join(self.names)

    def allowed_summary(self) -> str:
        return (f"allowed are numbers, the names {self.allowed_names()}, the operators "
                f"+ - * / ** and calls of {', '.join(ALLOWED_FUNCTIONS)}")

    # -- positions --------------------------------------------------------------------------
    def _where(self, index: int) -> str:
        """Describe the 0-based character ``index`` of the original text."""
        line = self.text.count("\n", 0, index) + 1
        col = index - (self.text.rfind("\n", 0, index) + 1) + 1
        return f"line {line}, column {col}" if "\n" in self.text else f"column {col}"

    def _index(self, lineno: int, col_offset: int) -> int:
        """Absolute character index in the original text of an AST position (bytes in line)."""
        line = self.lines[lineno - 1] if 0 < lineno <= len(self.lines) else ""
        col = len(line.encode("utf-8")[:col_offset].decode("utf-8", errors="ignore"))
        return self.lead + sum(len(x) for x in self.lines[: lineno - 1]) + col

    def at(self, node: ast.AST) -> str:
        return self._where(self._index(node.lineno, node.col_offset))

    def op_at(self, node: ast.BinOp, symbol: str) -> str:
        """Position of the operator of ``node`` (between its operands)."""
        start = self._index(node.left.end_lineno, node.left.end_col_offset)
        stop = self._index(node.right.lineno, node.right.col_offset)
        found = self.text.find(symbol, start, stop)
        return self._where(found if found >= 0 else start)

    def source(self, node: ast.AST) -> str:
        seg = ast.get_source_segment(self.body, node)
        return _truncate(seg if seg is not None else type(node).__name__)

    def fail(self, message: str) -> ExpressionError:
        return ExpressionError(f"{self.what}: {message}")

    # -- the parse --------------------------------------------------------------------------
    def run(self) -> sympy.Expr:
        text = self.text
        if len(text) > MAX_LENGTH:
            raise self.fail(f"text is too long ({len(text)} characters; at most {MAX_LENGTH})")
        self.body = text.strip()
        if not self.body:
            raise self.fail(f"the expression is empty; {self.allowed_summary()}")
        self.lead = len(text) - len(text.lstrip())
        self.lines = self.body.splitlines(keepends=True)
        tree = self._parse()
        self._check_depth(tree.body)
        try:
            result = self.convert(tree.body)
        except RecursionError:  # pragma: no cover - guarded by MAX_DEPTH
            raise self.fail(f"the expression is nested too deeply (at most {MAX_DEPTH} "
                            "levels)") from None
        if result.has(*_BAD_VALUES):
            raise self.fail(f"the expression is not finite (it evaluates to {result})")
        if result.has(sympy.I):
            raise self.fail(f"the expression is not real (it evaluates to {result})")
        return result

    def _parse(self) -> ast.Expression:
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return ast.parse(self.body, mode="eval")
        except SyntaxError as exc:
            err = exc
        except (ValueError, RecursionError, MemoryError) as exc:
            raise self.fail(f"cannot parse the text ({type(exc).__name__}: {exc})") from None
        # a statement (import, assignment, ...) parses in 'exec' mode; say so plainly
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                module = ast.parse(self.body, mode="exec")
        except (SyntaxError, ValueError, RecursionError, MemoryError):
            module = None
        if module is not None and module.body and not isinstance(module.body[0], ast.Expr):
            stmt = module.body[0]
            kind = type(stmt).__name__.lower()
            raise self.fail(f"a statement ({kind}) is not allowed at {self.at(stmt)}; give a "
                            f"single expression; {self.allowed_summary()}") from None
        if module is not None and len(module.body) > 1:
            raise self.fail(f"several expressions are not allowed (found {len(module.body)} "
                            f"lines); give a single expression") from None
        where = ""
        if err.lineno is not None and err.offset is not None:
            line = self.lines[err.lineno - 1] if 0 < err.lineno <= len(self.lines) else ""
            # SyntaxError.offset is 1-based and counts characters of the line
            index = (self.lead + sum(len(x) for x in self.lines[: err.lineno - 1])
                     + min(max(err.offset - 1, 0), len(line)))
            where = f" at {self._where(min(index, len(self.text)))}"
        hint = "; use '**' for powers" if "^" in self.body else ""
        raise self.fail(f"invalid syntax{where}: {err.msg}{hint}") from None

    def _check_depth(self, root: ast.AST) -> None:
        """Reject trees deeper than MAX_DEPTH, iteratively (no recursion on hostile input)."""
        stack: list[tuple[ast.AST, int]] = [(root, 1)]
        while stack:
            node, depth = stack.pop()
            if depth > MAX_DEPTH:
                raise self.fail(f"the expression is nested too deeply at {self.at(node)} "
                                f"(at most {MAX_DEPTH} levels)")
            if isinstance(node, ast.BinOp) and not isinstance(node.op, ast.Pow):
                # left-associative chains (a + b + c ...) are converted iteratively
                stack.append((node.left, depth))
                stack.append((node.right, depth + 1))
            else:
                stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))

    def convert(self, node: ast.AST) -> sympy.Expr:
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):  # right-associative: recurse (depth is checked)
                return self._binop(node, self.convert(node.left), self.convert(node.right))
            return self._binop_chain(node)
        if isinstance(node, ast.Constant):
            return self._constant(node)
        if isinstance(node, ast.Name):
            return self._name(node)
        if isinstance(node, ast.UnaryOp):
            op = _UNARYOPS.get(type(node.op))
            if op is None:
                sym = _FORBIDDEN_UNARYOPS.get(type(node.op), type(node.op).__name__)
                raise self.fail(f"operator {sym!r} is not allowed at {self.at(node)}; "
                                f"{self.allowed_summary()}")
            return self.check(op(self.convert(node.operand)), node)
        if isinstance(node, ast.Call):
            return self._call(node)
        raise self.fail(self._describe_forbidden(node))

    def _describe_forbidden(self, node: ast.AST) -> str:
        where = self.at(node)
        if isinstance(node, ast.Compare):
            ops = " ".join(_COMPARE_OPS.get(type(o), "?") for o in node.ops)
            return (f"comparison {ops!r} is not allowed at {where}; {self.allowed_summary()}")
        if isinstance(node, ast.BoolOp):
            op = "and" if isinstance(node.op, ast.And) else "or"
            return (f"boolean operator {op!r} is not allowed at {where}; "
                    f"{self.allowed_summary()}")
        if isinstance(node, ast.Attribute):
            return (f"attribute access '.{node.attr}' is not allowed at {where}; "
                    f"{self.allowed_summary()}")
        name = _CONSTRUCT_NAMES.get(type(node), f"{type(node).__name__} expression")
        return (f"{name} {self.source(node)!r} is not allowed at {where}; "
                f"{self.allowed_summary()}")

    def _binop_chain(self, node: ast.BinOp) -> sympy.Expr:
        # walk down the left spine of + - * / so that long sums do not recurse
        spine: list[ast.BinOp] = []
        cur: ast.AST = node
        while isinstance(cur, ast.BinOp) and not isinstance(cur.op, ast.Pow):
            spine.append(cur)
            cur = cur.left
        value = self.convert(cur)
        for op_node in reversed(spine):
            value = self._binop(op_node, value, self.convert(op_node.right))
        return value

    def _binop(self, node: ast.BinOp, left: sympy.Expr, right: sympy.Expr) -> sympy.Expr:
        entry = _BINOPS.get(type(node.op))
        if entry is None:
            sym = _FORBIDDEN_BINOPS.get(type(node.op), type(node.op).__name__)
            hint = "use '**' for powers" if sym == "^" else "allowed operators: + - * / **"
            raise self.fail(f"operator {sym!r} is not allowed at {self.op_at(node, sym)}; "
                            f"{hint}")
        if isinstance(node.op, ast.Pow):
            self._check_power(node, left, right)
        return self.check(entry[1](left, right), node)

    def _check_power(self, node: ast.BinOp, base: sympy.Expr, exponent: sympy.Expr) -> None:
        """Refuse powers whose evaluation would build huge numbers (before building them)."""
        if not exponent.is_Number:
            return  # a symbolic exponent is never evaluated
        where = self.op_at(node, "**")
        if abs(exponent) > MAX_EXPONENT:
            raise self.fail(f"exponent {_truncate(str(exponent))} of the power at {where} is "
                            f"too large (|exponent| <= {MAX_EXPONENT} for numeric exponents)")
        # sympy distributes numeric powers over products: (10**50*x)**100 -> 10**5000*x**100
        digits = max((_digits(a) for a in base.atoms(sympy.Rational)), default=1)
        estimate = digits * max(abs(float(exponent)), 1.0)
        if estimate > MAX_POWER_DIGITS:
            raise self.fail(f"the power {self.source(node)!r} at {where} would build a number "
                            f"with about {estimate:.0f} digits (at most {MAX_POWER_DIGITS})")

    def _constant(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            kind = {str: "string literal", bytes: "bytes literal", complex: "complex literal",
                    bool: "boolean constant"}.get(type(value), "constant")
            raise self.fail(f"{kind} {_truncate(repr(value))} is not allowed at "
                            f"{self.at(node)}; only int and float numbers are; "
                            f"{self.allowed_summary()}")
        if isinstance(value, float):
            if not math.isfinite(value):
                raise self.fail(f"number {self.source(node)!r} at {self.at(node)} is outside "
                                "the float64 range")
            return sympy.Float(value)
        if abs(value) > _MAX_MAGNITUDE:
            raise self.fail(f"integer {self.source(node)!r} at {self.at(node)} is outside the "
                            "float64 range")
        return sympy.Integer(value)

    def _name(self, node: ast.Name) -> sympy.Expr:
        try:
            return self.names[node.id]
        except KeyError:
            hint = ""
            if node.id in _FUNCTIONS:
                hint = f" (the function {node.id!r} must be called, e.g. {node.id}(s))"
            raise self.fail(f"name {node.id!r} is not allowed at {self.at(node)}{hint}; "
                            f"allowed names: {self.allowed_names()}") from None

    def _call(self, node: ast.Call) -> sympy.Expr:
        where = self.at(node)
        if not isinstance(node.func, ast.Name):
            if isinstance(node.func, ast.Attribute):
                raise self.fail(f"attribute access '.{node.func.attr}' is not allowed at "
                                f"{self.at(node.func)}; {self.allowed_summary()}")
            raise self.fail(f"call of {self.source(node.func)!r} is not allowed at {where}; "
                            f"only the functions {', '.join(ALLOWED_FUNCTIONS)} may be called")
        name = node.func.id
        entry = _FUNCTIONS.get(name)
        if entry is None:
            raise self.fail(f"function {name!r} is not allowed at {where}; allowed functions: "
                            f"{', '.join(ALLOWED_FUNCTIONS)}")
        func, low, high = entry
        if node.keywords:
            kw = node.keywords[0]
            label = f"keyword argument {kw.arg!r}" if kw.arg else "'**' argument"
            raise self.fail(f"{label} in the call of {name!r} is not allowed at "
                            f"{self.at(kw)}; pass arguments by position")
        for arg in node.args:
            if isinstance(arg, ast.Starred):
                raise self.fail(f"starred argument in the call of {name!r} is not allowed at "
                                f"{self.at(arg)}; pass arguments by position")
        n = len(node.args)
        if not low <= n <= high:
            expected = (str(low) if low == high else
                        f"{low} or {high}" if high == low + 1 else f"{low} to {high}")
            raise self.fail(f"function {name!r} takes {expected} argument"
                            f"{'s' if high > 1 else ''}, got {n}, at {where}")
        args = [self.convert(arg) for arg in node.args]
        return self.check(func(*args), node)

    # -- value checks -----------------------------------------------------------------------
    def check(self, value: sympy.Expr, node: ast.AST) -> sympy.Expr:
        """Refuse non-finite, non-real or out-of-range numeric parts as soon as they appear.

        Each node's result is checked together with its direct arguments, so a bad value is
        caught at the node that creates it; numeric (symbol-free) results are evaluated.
        """
        for part in (value, *value.args):
            if part in _BAD_VALUES:
                raise self.fail(f"{self.source(node)!r} at {self.at(node)} is not finite "
                                f"(it evaluates to {_truncate(str(value))})")
            if part is sympy.I:
                raise self.fail(f"{self.source(node)!r} at {self.at(node)} is not real "
                                f"(it evaluates to {_truncate(str(value))})")
            if part.is_Number and not _in_range(part):
                raise self.fail(f"{self.source(node)!r} at {self.at(node)} is outside the "
                                "float64 range")
        if value.is_Number or not value.is_number:
            return value
        try:
            z = complex(value.evalf(15))
        except (TypeError, ValueError, OverflowError):  # pragma: no cover - defensive
            return value  # not evaluable to a number: leave it symbolic
        if not (math.isfinite(z.real) and math.isfinite(z.imag)) or abs(z) > _MAX_MAGNITUDE:
            raise self.fail(f"{self.source(node)!r} at {self.at(node)} is outside the float64 "
                            f"range (it evaluates to {_truncate(str(value.evalf(5)))})")
        if abs(z.imag) > 1e-12 * max(1.0, abs(z.real)):
            raise self.fail(f"{self.source(node)!r} at {self.at(node)} is not real "
                            f"(it evaluates to {_truncate(str(value))})")
        return value


def _digits(r: sympy.Rational) -> int:
    """Decimal digits of the larger of numerator and denominator of ``r``."""
    p, q = int(r.p), int(r.q)
    return int(max(abs(p).bit_length(), q.bit_length()) * 0.30103) + 1


def _in_range(x: sympy.Number) -> bool:
    """Whether a sympy Number is finite and inside the float64 range."""
    if isinstance(x, sympy.Rational):
        return abs(int(x.p)) <= _MAX_INT * int(x.q)
    try:
        f = float(x)
    except (TypeError, ValueError, OverflowError):  # pragma: no cover - defensive
        return False
    return math.isfinite(f) and abs(f) <= _MAX_MAGNITUDE
