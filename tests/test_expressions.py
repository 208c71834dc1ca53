"""Tests of the safe expression parser (AST whitelist -> sympy, never eval)."""

from __future__ import annotations

import time

import pytest
import sympy
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from vibroimpact.errors import ExpressionError, ModelError
from vibroimpact.expressions import (
    ALLOWED_FUNCTIONS,
    MAX_DEPTH,
    MAX_LENGTH,
    expression_to_text,
    parse_expression,
)

s, v, t, beta, k3, Delta = sympy.symbols("s v t beta k3 Delta")
SYMS = {"s": s, "v": v, "t": t, "beta": beta, "k3": k3, "Delta": Delta}
ALLOWED_SET = set(SYMS.values())


def parse(text: str, what: str = "expression") -> sympy.Expr:
    return parse_expression(text, SYMS, what=what)


def same(a: sympy.Expr, b: sympy.Expr) -> bool:
    """Symbolic equality, per design.md: simplify(a - b) == 0."""
    return sympy.simplify(a - b) == 0


# -- correct parses ------------------------------------------------------------------------

@pytest.mark.parametrize(("text", "expected"), [
    ("-2*beta*v - s + k3*s**3", -2 * beta * v - s + k3 * s**3),
    ("-Delta", -Delta),
    ("s + v*t", s + v * t),
    ("(s - Delta)**2 / 2", (s - Delta) ** 2 / 2),
    ("sin(s) + cos(v) + tan(t)", sympy.sin(s) + sympy.cos(v) + sympy.tan(t)),
    ("asin(s) + acos(s) + atan(s)", sympy.asin(s) + sympy.acos(s) + sympy.atan(s)),
    ("atan2(s, v)", sympy.atan2(s, v)),
    ("sinh(s) - cosh(s) + tanh(s)", sympy.sinh(s) - sympy.cosh(s) + sympy.tanh(s)),
    ("exp(-beta*t) * log(s)", sympy.exp(-beta * t) * sympy.log(s)),
    ("log(s, 2)", sympy.log(s, 2)),
    ("sqrt(s**2 + v**2)", sympy.sqrt(s**2 + v**2)),
    ("abs(s) + Abs(v)", sympy.Abs(s) + sympy.Abs(v)),
    ("sign(s) + sgn(v)", sympy.sign(s) + sympy.sign(v)),
    ("min(s, v) + max(s, v, t)", sympy.Min(s, v) + sympy.Max(s, v, t)),
    ("Min(s, v) - Max(s, v)", sympy.Min(s, v) - sympy.Max(s, v)),
    ("heaviside(s) + Heaviside(v, 0)", sympy.Heaviside(s) + sympy.Heaviside(v, 0)),
    ("pi*s + E", sympy.pi * s + sympy.E),
    ("  s +\tv  ", s + v),
    ("(s\n + v)", s + v),
    ("1_000*s", 1000 * s),
])
def test_parses_match_sympy(text, expected):
    got = parse(text)
    assert isinstance(got, sympy.Expr)
    assert got == expected  # structural
    assert same(got, expected)


def test_numbers_keep_their_kind():
    half = parse("1/2")
    assert half == sympy.Rational(1, 2) and isinstance(half, sympy.Rational)
    assert isinstance(parse("3"), sympy.Integer)
    f = parse("0.1")
    assert isinstance(f, sympy.Float) and float(f) == 0.1
    assert parse("1.5e3*s") == sympy.Float(1500.0) * s
    assert parse("-1/3*s") == -sympy.Rational(1, 3) * s


def test_precedence():
    assert parse("-s**2") == -(s**2)
    assert parse("2**-1") == sympy.Rational(1, 2)
    assert parse("2**3**2") == sympy.Integer(512)  # right associative: 2**(3**2)
    assert parse("s - v - t") == s - v - t
    assert parse("s / v / t") == s / (v * t)
    assert parse("-s + +v") == v - s
    assert parse("(-s)**2") == s**2


def test_constants_can_be_shadowed():
    E_sym, pi_sym = sympy.symbols("E pi")
    got = parse_expression("E + pi", {"E": E_sym, "pi": pi_sym})
    assert got == E_sym + pi_sym
    assert got.free_symbols == {E_sym, pi_sym}


def test_long_flat_sum_is_not_too_deep():
    # a left-associative chain counts as one nesting level
    text = " + ".join(f"{i}*s**{i % 7}" for i in range(1, 150))
    assert len(text) < MAX_LENGTH
    assert same(parse(text), sum(i * s ** (i % 7) for i in range(1, 150)))


# -- rejections ----------------------------------------------------------------------------

def rejected(text, *fragments, what="equation of motion"):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, SYMS, what=what)
    msg = str(info.value)
    assert msg.startswith(f"{what}: ") or msg.startswith(what), msg
    for frag in fragments:
        assert frag in msg, f"{frag!r} not in {msg!r}"
    return msg


def test_error_is_model_error_and_value_error():
    assert issubclass(ExpressionError, ModelError)
    with pytest.raises(ValueError):
        parse("os")


def test_unknown_name_message():
    msg = rejected("os", "name 'os' is not allowed at column 1", "allowed names: s, v, t")
    assert msg.endswith("pi, E")
    rejected("s + foo", "name 'foo'", "column 5")
    rejected("sin", "name 'sin'", "must be called")


@pytest.mark.parametrize(("text", "fragments"), [
    ("s.__class__", ["attribute access '.__class__'", "column 1", "allowed are"]),
    ("s[0]", ["subscript", "column 1"]),
    ("lambda: 0", ["lambda expression", "column 1"]),
    ("[x for x in ()]", ["list comprehension"]),
    ("{x for x in ()}", ["set comprehension"]),
    ("(x for x in ())", ["generator expression"]),
    ("{1: 2}", ["dict"]),
    ("(s, v)", ["tuple"]),
    ("[s]", ["list"]),
    ("s if v else t", ["conditional expression"]),
    ("'abc'", ["string literal 'abc'", "only int and float"]),
    ("b'x'", ["bytes literal"]),
    ("f'{s}'", ["f-string"]),
    ("True", ["boolean constant True"]),
    ("None", ["constant None"]),
    ("1j", ["complex literal"]),
    ("...", ["constant Ellipsis"]),
    ("s < v", ["comparison '<'"]),
    ("s == v", ["comparison '=='"]),
    ("s and v", ["boolean operator 'and'"]),
    ("s or v", ["boolean operator 'or'"]),
    ("not s", ["operator 'not'"]),
    ("~s", ["operator '~'"]),
    ("s ^ 2", ["operator '^'", "column 3", "use '**' for powers"]),
    ("s % 2", ["operator '%'", "allowed operators: + - * / **"]),
    ("s // 2", ["operator '//'"]),
    ("s @ v", ["operator '@'"]),
    ("s | v", ["operator '|'"]),
    ("s << 1", ["operator '<<'"]),
])
def test_forbidden_constructs(text, fragments):
    rejected(text, *fragments)


def test_calls():
    rejected("eval('1')", "function 'eval' is not allowed at column 1", "allowed functions: sin")
    rejected("open('f')", "function 'open'")
    rejected("s(1)", "function 's'")
    rejected("(s + 1)(2)", "call of 's + 1'")
    rejected("sin(x=1)", "keyword argument 'x'", "'sin'", "column 5", "by position")
    rejected("sin(**{})", "'**' argument")
    rejected("sin(*s)", "starred argument")
    rejected("atan2(s)", "'atan2' takes 2 arguments, got 1")
    rejected("sin(s, v)", "'sin' takes 1 argument, got 2")
    rejected("log()", "'log' takes 1 or 2 arguments, got 0")
    rejected("min(s)", "'min' takes 2 to 32 arguments, got 1")
    rejected("sin()", "got 0")


@pytest.mark.parametrize(("text", "fragments"), [
    ("__import__('os').system('x')", ["attribute access '.system'"]),
    ("__import__('os')", ["function '__import__'"]),
    ("().__class__.__bases__[0].__subclasses__()", ["attribute access '.__subclasses__'"]),
    ("eval('1')", ["function 'eval'"]),
    ("exec('import os')", ["function 'exec'"]),
    ("open('f')", ["function 'open'"]),
    ("lambda: 0", ["lambda"]),
    ("[x for x in ()]", ["comprehension"]),
    ("globals()", ["function 'globals'"]),
    ("sin.__globals__", ["attribute access '.__globals__'"]),
    ("(lambda: __import__('os'))()", ["call of"]),
    ("[c for c in ().__class__.__base__.__subclasses__()]", ["list comprehension"]),
])
def test_malicious_payloads(text, fragments):
    rejected(text, *fragments)


def test_statements_and_syntax_errors():
    rejected("import os", "statement (import)", "single expression")
    rejected("s = 1", "statement (assign)")
    rejected("s; v", "several expressions")
    rejected("s + * v", "invalid syntax at column 5")
    rejected("sin(s", "invalid syntax", "was never closed")
    rejected("s)", "invalid syntax at column 2", "unmatched ')'")
    rejected("s\x00", "null bytes")
    rejected("s ^^ 2", "use '**' for powers")


def test_empty_and_non_string():
    rejected("", "empty")
    rejected("  \n ", "empty")
    rejected(None, "must be a string, got NoneType")
    rejected(3.0, "must be a string, got float")
    rejected(sympy.Symbol("s"), "must be a string, got Symbol")


def test_bad_symbols_mapping():
    with pytest.raises(ExpressionError, match="not a valid identifier"):
        parse_expression("s", {"lambda": s})
    with pytest.raises(ExpressionError, match="must be a sympy symbol"):
        parse_expression("s", {"s": 1.0})
    with pytest.raises(ExpressionError, match="must be a mapping"):
        parse_expression("s", ["s"])


def test_columns_count_characters_and_lines():
    rejected("s + os", "column 5")
    rejected("  os", "column 3")
    rejected("(s +\n os)", "line 2, column 2")
    # non-ASCII: columns count characters, not UTF-8 bytes
    with pytest.raises(ExpressionError, match="name 'os' is not allowed at column 5"):
        parse_expression("β + os", {"β": sympy.Symbol("β")})


# -- resource limits -----------------------------------------------------------------------

def test_length_and_depth_limits():
    rejected("s" * (MAX_LENGTH + 1), "too long", str(MAX_LENGTH))
    rejected("-" * (MAX_DEPTH + 5) + "s", "nested too deeply")
    rejected("sin(" * (MAX_DEPTH + 1) + "s" + ")" * (MAX_DEPTH + 1), "nested too deeply")
    rejected("(" * 250 + "s" + ")" * 250, "invalid syntax")  # Python's own parenthesis limit


@pytest.mark.parametrize(("text", "fragments"), [
    ("9**9**9", ["exponent 387420489", "too large"]),
    ("s**101", ["exponent 101", "|exponent| <= 100"]),
    ("s**-101", ["exponent -101"]),
    ("s**(50 + 51)", ["exponent 101"]),
    ("2**1000", ["exponent 1000"]),
    ("2.5**100.5", ["exponent 100.5"]),
    ("(10**50*s)**100", ["would build a number", "digits"]),
    ("(10**10)**100", ["would build a number"]),
    ("1e400", ["float64 range"]),
    ("1e300*1e300", ["float64 range"]),
    ("10**100*10**100*10**100*10**100", ["float64 range"]),
    ("9" * 400, ["float64 range"]),
    ("exp(10**100)", ["'exp(10**100)'", "float64 range"]),
    ("Abs(sin(exp(10**100)))", ["'exp(10**100)' at column 9", "float64 range"]),
    ("sin(exp(exp(10)))", ["float64 range"]),
])
def test_huge_numbers_rejected_fast(text, fragments):
    t0 = time.perf_counter()
    rejected(text, *fragments)
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(("text", "fragments"), [
    ("1/0", ["'1/0' at column 1 is not finite", "zoo"]),
    ("s/0", ["not finite"]),
    ("0**-1", ["not finite"]),
    ("log(0)", ["not finite"]),
    ("tan(pi/2)", ["not finite"]),
    ("atan2(0, 0)", ["not finite", "nan"]),
    ("sqrt(-1)", ["not real"]),
    ("log(-1)", ["not real"]),
    ("asin(2)", ["not real"]),
    ("(-8)**(1/3)", ["not real"]),
])
def test_non_finite_or_complex_rejected(text, fragments):
    rejected(text, *fragments)


def test_allowed_functions_constant():
    assert isinstance(ALLOWED_FUNCTIONS, tuple)
    for name in ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
                 "exp", "log", "sqrt", "abs", "Abs", "sign", "sgn", "min", "max", "heaviside"):
        assert name in ALLOWED_FUNCTIONS
    for name in ALLOWED_FUNCTIONS:  # every listed function really parses
        n = 2 if name in ("atan2", "min", "max", "Min", "Max") else 1
        parse(f"{name}({', '.join(['s'] * n)})")


# -- round trip ----------------------------------------------------------------------------

@pytest.mark.parametrize("expr", [
    -2 * beta * v - s + k3 * s**3,
    sympy.Rational(1, 3) * s**-2 - sympy.sqrt(s) / 7,
    sympy.Float(0.1) + sympy.Float(0.2) * s,  # 0.30000000000000004-style digits survive
    sympy.Float(1e-7) * s + sympy.Float(-2.5e20) * v,
    s ** sympy.Float(-0.5) + s ** sympy.Rational(1, 3),
    sympy.exp(-beta * t) * sympy.sin(2 * sympy.pi * t) + sympy.E * s,
    sympy.Abs(s) + sympy.sign(v) + sympy.Heaviside(s) + sympy.Heaviside(v, 0),
    sympy.Min(s, v, t) + sympy.Max(s, 1) + sympy.atan2(s, v),
    sympy.log(s) + sympy.asin(s) + sympy.acos(v) + sympy.atan(t),
    sympy.sinh(s) + sympy.cosh(v) + sympy.tanh(t) + sympy.tan(s),
])
def test_round_trip_examples(expr):
    text = expression_to_text(expr)
    assert parse(text) == expr, text


def test_expression_to_text_is_readable():
    assert expression_to_text(-2 * beta * v - s) == "-2*beta*v - s"
    assert expression_to_text(sympy.Float(0.1) * s) == "0.1*s"


# -- property tests ------------------------------------------------------------------------

TOKENS = ["s", "v", "t", "beta", "k3", "Delta", "pi", "E", "x", "os", "sin", "abs", "min",
          "heaviside", "atan2", "log", "sqrt", "exp", "(", ")", ",", "+", "-", "*", "/", "**",
          "^", "%", "1", "2", "0", "0.5", "1e308", "9", "100", "lambda", ":", "[", "]", ".",
          "__class__", "'a'", "import", " ", "=", "<", "and", "if", "else", "for", "in", "\n",
          "j", "_", "e", "True", "{", "}", "*", "@", "~"]

random_text = st.one_of(
    st.text(max_size=60),
    st.text(alphabet="svtE0123456789.+-*/()^,_ e[]'<=:\n", max_size=60),
    st.lists(st.sampled_from(TOKENS), max_size=30).map("".join),
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_text)
def test_any_text_parses_or_raises_expression_error(text):
    try:
        result = parse(text)
    except ExpressionError:
        return
    assert isinstance(result, sympy.Expr)
    assert result.free_symbols <= ALLOWED_SET


LEAF_SYMBOLS = [s, v, t, beta, k3]
UNARY = [sympy.sin, sympy.cos, sympy.tan, sympy.asin, sympy.acos, sympy.atan, sympy.sinh,
         sympy.cosh, sympy.tanh, sympy.exp, sympy.log, sympy.sqrt, sympy.Abs, sympy.sign,
         sympy.Heaviside]
EXPONENTS = [sympy.Integer(k) for k in (-3, -2, -1, 2, 3)] + [
    sympy.Rational(1, 2), sympy.Rational(-1, 2), sympy.Rational(1, 3), sympy.Float(1.5)]

numbers = st.one_of(
    st.integers(-50, 50).map(sympy.Integer),
    st.builds(sympy.Rational, st.integers(-20, 20), st.integers(1, 9)),
    st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False).map(sympy.Float),
    st.sampled_from([sympy.pi, sympy.E]),
)
symbolic_leaf = st.sampled_from(LEAF_SYMBOLS)


def _safe(fn):
    """sympy refuses some combinations (Min of zoo, ...): map them to nan, filtered later."""
    def build(*args):
        try:
            return fn(*args)
        except (ValueError, TypeError, ZeroDivisionError):
            return sympy.nan
    return build


def _extend(children):
    return st.one_of(
        st.builds(lambda a, b: a + b, children, children),
        st.builds(lambda a, b: a - b, children, children),
        st.builds(lambda a, b: a * b, children, children),
        st.builds(lambda a, c: c * a, children, numbers),
        st.builds(lambda a, c: a + c, children, numbers),
        st.builds(lambda a, e: a**e, children, st.sampled_from(EXPONENTS)),
        st.builds(lambda f, a: f(a), st.sampled_from(UNARY), children),
        st.builds(_safe(sympy.atan2), children, children),
        st.builds(_safe(sympy.Min), children, children),
        st.builds(_safe(sympy.Max), children, children),
        st.builds(lambda a, b: a / b, children, children),
    )


# leaves are symbols, so every function argument is symbolic; numbers enter as coefficients
expression_trees = st.recursive(symbolic_leaf, _extend, max_leaves=8)


def _within_limits(expr: sympy.Expr) -> bool:
    if expr.has(sympy.zoo, sympy.oo, -sympy.oo, sympy.nan, sympy.I):
        return False
    if not expr.free_symbols:
        return False
    for p in sympy.preorder_traversal(expr):
        if p.is_Pow and p.exp.is_Number and abs(p.exp) > 100:
            return False
        if p.is_Number and abs(float(p)) > 1e300:
            return False
    return True


def _equal(a: sympy.Expr, b: sympy.Expr) -> bool:
    """Structural equality, else a zero difference after expansion, else at sample points."""
    if a == b or sympy.expand(a - b) == 0:
        return True
    rng = [0.31, -0.72, 1.37, 0.55, -1.9]
    for shift in (0.0, 0.173):
        point = {sym: x + shift for sym, x in zip(LEAF_SYMBOLS, rng, strict=True)}
        va, vb = complex(a.evalf(30, subs=point)), complex(b.evalf(30, subs=point))
        if abs(va - vb) > 1e-9 * max(1.0, abs(va)):
            return False
    return True


@settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(expression_trees)
def test_round_trip_random_trees(expr):
    """parse(expression_to_text(e)) equals e, and is a fixed point of the round trip.

    Structural equality holds except where sympy's own automatic evaluation is not
    idempotent on its printed form: ``Mul(-1, s + v, 1/s)`` prints as ``-(s + v)/s``,
    which sympy (and ``sympify``) re-evaluates to ``(-s - v)/s``. Hence: mathematically
    equal, and after one pass the text no longer changes.
    """
    assume(_within_limits(expr))
    text = expression_to_text(expr)
    back = parse(text)
    assert _equal(back, expr), text
    assert parse(expression_to_text(back)) == back, text


@pytest.mark.parametrize("name", ALLOWED_FUNCTIONS)
def test_a_function_name_is_never_a_symbol(name):
    with pytest.raises(ExpressionError, match=f"symbol name '{name}' is the name of a function"):
        parse_expression("s", {"s": sympy.Symbol("s"), name: sympy.Symbol(name)})
    # to_expr makes no symbol of a bare function name either: the parser explains the call
    from vibroimpact.expressions import to_expr

    with pytest.raises(ExpressionError, match=f"the function '{name}' must be called"):
        to_expr(f"2*{name}")
