#!/usr/bin/env python3
"""Symbolic derivation of the manufactured solution (MMS) used by the
bloodflow1d tests.  Generates tests/common/mms.rs.

Usage (from the crate root):
    python3 tests/common/mms_derivation.py            # writes tests/common/mms.rs
    python3 tests/common/mms_derivation.py --check    # also runs the numerical checks

PDE (physical variables, conservative form), u = (A, Q):
    d/dt u + d/dz F(u, z) = S(u, u_z, z) + f(z, t)

Classical model
    F = [Q, alpha Q^2/A + G A^(3/2)/(3 rho)]
    S = [0, -K_R Q/A + (G/rho) A d/dz sqrtA0]
Extended model, a(z) = alpha + alpha_c(z), alpha_c = -(2/35) R0'^2
    F = [Q, a Q^2/A + G A^(3/2)/(3 rho)]
    S = [0, -K_R Q/A + (G/rho) A d/dz sqrtA0 + (Q^2/A) d/dz alpha_c
            - s nu ((Q_z - (Q/A) A_z) d/dz ln R0 + Q d2/dz2 ln R0)]
with alpha = (gamma+2)/(gamma+1), K_R = 2 pi (gamma+2) nu, s = gamma + 2.

The forcing f = u_t + d/dz[F(u(z,t), z)] - S is obtained with *total*
z-derivatives (through u and through the explicit z-dependence of R0).
"""
import os
import re
import sys

import sympy as sp

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "mms.rs")

# ---------------------------------------------------------------------------
# Symbols.  Physical / geometric constants are kept symbolic and printed as
# the Rust constant names, so the generated code refers to the `pub const`s.
# ---------------------------------------------------------------------------
z, t = sp.symbols("z t")
RHO, NU, GAMMA, G = sp.symbols("RHO NU GAMMA STIFFNESS_G")
RMAX, SEV, CEN, WSQ = sp.symbols("RMAX SEVERITY CENTER WIDTH_SQ")

# exact (rational) values, used only by the checks
CONST_VALUES = {
    RHO: sp.Integer(1), NU: sp.Rational(1, 20), GAMMA: sp.Integer(9), G: sp.Integer(10),
    RMAX: sp.Rational(1, 4), SEV: sp.Rational(3, 10), CEN: sp.Rational(1, 2), WSQ: sp.Rational(1, 50),
}

pi = sp.pi
R = sp.Rational

# Geometry.  The explicit profile is used for r0/dr0/d2r0; the PDE terms are
# derived with an abstract R0(z) whose derivatives are then replaced by the
# values r = r0(z), dr = dr0(z), d2r = d2r0(z) (no third derivative occurs).
R0_explicit = RMAX * (1 - SEV * sp.exp(-(z - CEN) ** 2 / WSQ))
dR0_explicit = sp.diff(R0_explicit, z)
d2R0_explicit = sp.diff(R0_explicit, z, 2)

R0 = sp.Function("R0")(z)
r_s, dr_s, d2r_s = sp.symbols("r dr d2r", positive=True)  # R0 > 0 on [0, 1]
A0 = pi * R0 ** 2
sqrtA0 = sp.sqrt(pi) * R0

# Closure
alpha = (GAMMA + 2) / (GAMMA + 1)
K_R = 2 * pi * (GAMMA + 2) * NU
s_prof = GAMMA + 2
alpha_c = -R(2, 35) * sp.diff(R0, z) ** 2
lnR0 = sp.log(R0)

# Manufactured solution
A = A0 * (1 + R(1, 10) * sp.sin(2 * pi * (z - t)))
Q = R(1, 20) + R(1, 50) * sp.cos(2 * pi * z) * sp.sin(2 * pi * t) \
    + R(1, 100) * sp.sin(2 * pi * (z - R(7, 10) * t))

A_z = sp.diff(A, z)
Q_z = sp.diff(Q, z)


def pressure_flux(Aexpr):
    return G * Aexpr ** R(3, 2) / (3 * RHO)


# Classical model
F_cl = [Q, alpha * Q ** 2 / A + pressure_flux(A)]
S_cl = [sp.Integer(0), -K_R * Q / A + (G / RHO) * A * sp.diff(sqrtA0, z)]

# Extended model
a_ext = alpha + alpha_c
F_ex = [Q, a_ext * Q ** 2 / A + pressure_flux(A)]
S_ex = [
    sp.Integer(0),
    -K_R * Q / A + (G / RHO) * A * sp.diff(sqrtA0, z)
    + (Q ** 2 / A) * sp.diff(alpha_c, z)
    - s_prof * NU * ((Q_z - (Q / A) * A_z) * sp.diff(lnR0, z) + Q * sp.diff(lnR0, z, 2)),
]

U = [A, Q]


def to_geometry_symbols(e):
    """R0'' -> d2r, R0' -> dr, R0 -> r (highest derivative first)."""
    e = e.subs(sp.Derivative(R0, (z, 2)), d2r_s)
    e = e.subs(sp.Derivative(R0, z), dr_s)
    e = e.subs(R0, r_s)
    assert not e.has(sp.Derivative) and not e.has(sp.Function("R0")), e
    return e


def forcing(F, S):
    return [to_geometry_symbols(sp.diff(U[i], t) + sp.diff(F[i], z) - S[i]) for i in range(2)]


f_cl = forcing(F_cl, S_cl)
f_ex = forcing(F_ex, S_ex)
U_sym = [to_geometry_symbols(u) for u in U]
GEOM_PRELUDE = [(r_s, "r0(z)"), (dr_s, "dr0(z)"), (d2r_s, "d2r0(z)")]
GEOM_EXPLICIT = {r_s: R0_explicit, dr_s: dR0_explicit, d2r_s: d2R0_explicit}


# ---------------------------------------------------------------------------
# A small, careful Rust printer (sympy's RustCodePrinter prints integer
# literals like `2*x`, which does not type-check against f64, and in 1.14 it
# mis-parenthesises some casts, e.g. sin(pi*(2x-2y)) -> (PI*2*x - 2*y).sin()).
# ---------------------------------------------------------------------------
def lit(v):
    """Rust f64 literal for a python float/int."""
    s = repr(float(v))
    if "e" in s or "E" in s:
        mant, ex = s.lower().split("e")
        if "." not in mant:
            mant += ".0"
        s = mant + "e" + ex
    elif "." not in s:
        s += ".0"
    return s


def is_atom_code(e):
    return isinstance(e, sp.Symbol) or e is sp.pi


def number_code(e, suffix=False):
    """Code for a (positive or negative) number; parenthesised if compound.

    With ``suffix`` the first literal carries ``_f64`` so the result can be
    the receiver of a method call (``{float}`` is ambiguous for methods).
    """
    sfx = "_f64" if suffix else ""
    if e is sp.pi:
        return "PI"
    if isinstance(e, sp.Integer):
        c = lit(abs(int(e))) + sfx
        return "(-" + c + ")" if e < 0 else c
    if isinstance(e, sp.Rational):
        c = "%s%s/%s" % (lit(abs(e.p)), sfx, lit(e.q))
        return "(-" + c + ")" if e < 0 else "(" + c + ")"
    if isinstance(e, sp.Float):
        c = lit(abs(float(e))) + sfx
        return "(-" + c + ")" if e < 0 else c
    raise TypeError(e)


def receiver(e):
    """Code suitable as the receiver of a method call: `x`, `PI`, `2.0_f64`, `(..)`."""
    if isinstance(e, sp.Symbol):
        return e.name
    if e is sp.pi:
        return "PI"
    if e.is_Number:
        return number_code(e, suffix=True)
    if isinstance(e, (sp.Pow, sp.Function)):
        c = rs(e)
        # method-call chains are postfix: safe as receiver unless they start with '-'
        if not c.startswith("-") and not c.startswith("("):
            return c
    return "(" + rs(e) + ")"


FUNCS = {sp.sin: "sin", sp.cos: "cos", sp.exp: "exp", sp.log: "ln"}


def pow_code(b, ex):
    if ex == R(1, 2):
        return receiver(b) + ".sqrt()"
    if ex == -1:
        return receiver(b) + ".recip()"
    if ex.is_Integer:
        return receiver(b) + ".powi(%d)" % int(ex)
    return receiver(b) + ".powf(%s)" % lit(float(ex))


def factor_code(f):
    """Factor inside a product: parenthesise sums and negative things."""
    if isinstance(f, sp.Add):
        return "(" + rs(f) + ")"
    c = rs(f)
    if c.startswith("-"):
        return "(" + c + ")"
    return c


def mul_code(e):
    coeff, factors = e.as_coeff_mul()
    num, den = [], []
    for f in factors:
        if isinstance(f, sp.Pow) and f.exp.is_Rational and f.exp < 0:
            den.append(sp.Pow(f.base, -f.exp))
        else:
            num.append(f)
    sign = ""
    if coeff < 0:
        sign = "-"
        coeff = -coeff
    parts = []
    if coeff != 1:
        if isinstance(coeff, sp.Rational) and not isinstance(coeff, sp.Integer):
            # p/q * rest  ->  p*rest/q
            if coeff.p != 1:
                parts.append(lit(coeff.p))
            if coeff.q != 1:
                den.append(sp.Integer(coeff.q))
        else:
            parts.append(number_code(coeff))
    parts += [factor_code(f) for f in num]
    numer = "*".join(parts) if parts else "1.0"
    if den:
        if len(den) == 1:
            d = factor_code(den[0]) if not den[0].is_Number else number_code(den[0])
            if not (is_atom_code(den[0]) or den[0].is_Number or d.startswith("(")
                    or isinstance(den[0], (sp.Pow, sp.Function))):
                d = "(" + d + ")"
        else:
            d = "(" + "*".join(factor_code(f) if not f.is_Number else number_code(f)
                               for f in den) + ")"
        return sign + numer + "/" + d
    return sign + numer


def rs(e):
    e = sp.sympify(e)
    if isinstance(e, sp.Symbol):
        return e.name
    if e.is_Number or e is sp.pi:
        return number_code(e)
    if isinstance(e, sp.Add):
        terms = sp.Add.make_args(e)
        # put numbers last for readability
        terms = sorted(terms, key=lambda x: (x.is_Number, sp.default_sort_key(x)))
        out = ""
        for i, term in enumerate(terms):
            c, _ = term.as_coeff_Mul()
            if i > 0 and c.is_Number and c < 0:
                out += " - " + rs(-term)
            else:
                tc = rs(term)
                out += (" + " if i > 0 else "") + tc
        return out
    if isinstance(e, sp.Mul):
        return mul_code(e)
    if isinstance(e, sp.Pow):
        if e.exp.is_Rational and e.exp < 0 and e.exp != -1 and not e.exp.is_Integer:
            return "1.0/" + pow_code(e.base, -e.exp)
        return pow_code(e.base, e.exp)
    if e.func in FUNCS:
        return receiver(e.args[0]) + "." + FUNCS[e.func] + "()"
    raise TypeError("cannot print %r (%s)" % (e, type(e)))


def top(e):
    """Code for a whole right-hand side (no redundant outer parentheses)."""
    c = rs(e)
    if e.is_Number and c.startswith("(") and c.endswith(")") and not c.startswith("(-"):
        c = c[1:-1]
    return c


def emit_fn(name, doc, exprs, args="z: f64, t: f64", scalar=False, geometry_args=False):
    """With ``geometry_args`` the geometry values r, dr, d2r that the
    expressions use become arguments instead of calls of r0/dr0/d2r0."""
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("x"), optimizations="basic")
    lines = []
    for d in doc:
        lines.append("/// " + d if d else "///")
    lines.append("#[allow(clippy::all, unused_parens)]")
    lines.append("#[rustfmt::skip]")
    ret = "f64" if scalar else "[f64; %d]" % len(exprs)
    lines.append("pub fn %s(%s) -> %s {" % (name, args, ret))
    free = set().union(*[e.free_symbols for e in exprs])
    if geometry_args:
        used = [sym.name for sym, _ in GEOM_PRELUDE if sym in free]
        lines[-1] = "pub fn %s(%s) -> %s {" % (name, ", ".join([args] + ["%s: f64" % u for u in used]), ret)
    else:
        for sym, call in GEOM_PRELUDE:
            if sym in free:
                lines.append("    let %s = %s;" % (sym.name, call))
    for sym, val in repl:
        lines.append("    let %s = %s;" % (sym.name, top(val)))
    if scalar:
        lines.append("    " + top(reduced[0]))
    else:
        lines.append("    [")
        for r_ in reduced:
            lines.append("        " + top(r_) + ",")
        lines.append("    ]")
    lines.append("}")
    return "\n".join(lines), (repl, reduced)


HEADER = r'''//! Manufactured solution (MMS) for the 1D blood-flow equations, with exact
//! forcing terms.
//!
//! **GENERATED FILE — do not edit by hand.** Produced by the sympy script
//! `tests/common/mms_derivation.py` (run `python3 tests/common/mms_derivation.py
//! --check` from the crate root to regenerate and re-verify). All derivatives
//! are exact (symbolic); common subexpressions are eliminated with `sympy.cse`.
//!
//! PDE in physical variables, conservative form, `u = (A, Q)`:
//!
//! ```text
//!   d/dt u + d/dz F(u, z) = S(u, u_z, z) + f(z, t)
//! ```
//!
//! Constants: rho = 1, nu = 0.05, gamma = 9, alpha = (gamma+2)/(gamma+1),
//! G = 10 (wall stiffness), p_ext = 0, K_R = 2 pi (gamma+2) nu, s = gamma+2.
//!
//! Geometry on z in [0, 1]:
//! `R0(z) = 0.25 (1 - 0.3 exp(-(z-0.5)^2/0.02))`, `A0 = pi R0^2`,
//! `sqrtA0 = sqrt(pi) R0`.
//!
//! Classical model:
//!
//! ```text
//!   F = [ Q, alpha Q^2/A + G A^(3/2)/(3 rho) ]
//!   S = [ 0, -K_R Q/A + (G/rho) A d/dz(sqrtA0) ]
//! ```
//!
//! Extended model, `a(z) = alpha + alpha_c(z)`, `alpha_c = -(2/35) (R0')^2`:
//!
//! ```text
//!   F = [ Q, a(z) Q^2/A + G A^(3/2)/(3 rho) ]
//!   S = [ 0, -K_R Q/A + (G/rho) A d/dz(sqrtA0) + (Q^2/A) d/dz(alpha_c)
//!            - s nu ( (Q_z - (Q/A) A_z) d/dz(ln R0) + Q d2/dz2(ln R0) ) ]
//! ```
//!
//! Manufactured solution:
//!
//! ```text
//!   A(z,t) = A0(z) (1 + 0.1 sin(2 pi (z - t)))
//!   Q(z,t) = 0.05 + 0.02 cos(2 pi z) sin(2 pi t) + 0.01 sin(2 pi (z - 0.7 t))
//! ```
//!
//! Forcing `f = d/dt u + d/dz[F(u(z,t), z)] - S(u, u_z, z)`, where d/dz is the
//! total derivative (through u and through the explicit z-dependence of the
//! geometry). `f[0]` is the mass-equation forcing, `f[1]` the momentum one.
//!
//! The generated expressions use the `pub const`s below symbolically and call
//! `r0`/`dr0`/`d2r0`, so they stay consistent if a constant is changed (the
//! script's numerical cross-checks assume the values listed above). The
//! functions ending in `_at` are the same solution and forcing with the
//! geometry values `r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as arguments,
//! for any other geometry (the tests use a linear taper). Note that
//! in the extended model the `(Q^2/A) d/dz(alpha_c)` source term cancels the
//! `alpha_c'` part of `d/dz(a Q^2/A)` exactly, so `R0''` enters `f[1]` only
//! through the viscous `d2/dz2(ln R0)` term.
#![allow(dead_code)]

use std::f64::consts::PI;

/// Blood density.
pub const RHO: f64 = 1.0;
/// Kinematic viscosity.
pub const NU: f64 = 0.05;
/// Velocity-profile exponent.
pub const GAMMA: f64 = 9.0;
/// Wall stiffness `G` in `p = G (sqrt(A) - sqrt(A0))`-type laws.
pub const STIFFNESS_G: f64 = 10.0;
/// Vessel length.
pub const LENGTH: f64 = 1.0;
/// Unstenosed radius.
pub const RMAX: f64 = 0.25;
/// Stenosis severity (fractional radius reduction at the throat).
pub const SEVERITY: f64 = 0.3;
/// Stenosis centre.
pub const CENTER: f64 = 0.5;
/// Squared stenosis width in the Gaussian `exp(-(z - CENTER)^2 / WIDTH_SQ)`.
pub const WIDTH_SQ: f64 = 0.02;
'''


def generate():
    blocks = [HEADER]
    info = {}
    specs = [
        ("r0", ["Reference radius `R0(z)`."], [R0_explicit], "z: f64", True),
        ("dr0", ["Exact first derivative `R0'(z)`."], [dR0_explicit], "z: f64", True),
        ("d2r0", ["Exact second derivative `R0''(z)`."], [d2R0_explicit], "z: f64", True),
    ]
    for name, doc, exprs, args, scalar in specs:
        code, cse_out = emit_fn(name, doc, exprs, args, scalar)
        blocks.append(code)
        info[name] = (exprs, cse_out, scalar)
    # The solution and forcing for any geometry: the values r = R0(z),
    # dr = R0'(z), d2r = R0''(z) are arguments (the tests also use a linear
    # taper, whose R0' does not vanish at the ends); the functions without
    # `_at` evaluate them on the stenosis above.
    for name, doc, exprs, geo in [
        ("exact", ["Manufactured solution `[A, Q]` at `(z, t)`"], U_sym, ["r"]),
        ("forcing_classical", ["Exact forcing `[f_mass, f_momentum]` for the classical model"],
         f_cl, ["r", "dr"]),
        ("forcing_extended", ["Exact forcing `[f_mass, f_momentum]` for the extended model",
                              "(variable Coriolis coefficient + viscous taper terms)"],
         f_ex, ["r", "dr", "d2r"]),
    ]:
        code, cse_out = emit_fn(name + "_at", doc[:-1] + [doc[-1] + " for any geometry:",
                                "`r = R0(z)`, `dr = R0'(z)`, `d2r = R0''(z)` as they occur."],
                                exprs, "z: f64, t: f64", False, geometry_args=True)
        blocks.append(code)
        info[name + "_at"] = (exprs, cse_out, False)
        calls = {"r": "r0(z)", "dr": "dr0(z)", "d2r": "d2r0(z)"}
        wrapper = "\n".join(["/// " + d for d in doc[:-1]] + ["/// " + doc[-1] + " on the stenosis `r0`.",
                             "pub fn %s(z: f64, t: f64) -> [f64; 2] {" % name,
                             "    %s_at(z, t, %s)" % (name, ", ".join(calls[g] for g in geo)),
                             "}"])
        blocks.append(wrapper)
        info[name] = (exprs, None, False)
    src = "\n".join(blocks[:1]) + "\n" + "\n\n".join(blocks[1:]) + "\n"
    with open(OUT, "w") as fh:
        fh.write(src)
    return src, info


# ---------------------------------------------------------------------------
# Checks
# ---------------------------------------------------------------------------
def independent_reference(zv, tv, model, dps=50):
    """Forcing from an independent mpmath implementation + 8th-order central FD."""
    import mpmath as mp
    mp.mp.dps = dps
    rho, nu, gam, Gs = mp.mpf(1), mp.mpf("0.05"), mp.mpf(9), mp.mpf(10)
    al = (gam + 2) / (gam + 1)
    KR = 2 * mp.pi * (gam + 2) * nu
    s = gam + 2

    def r0(x):
        return mp.mpf("0.25") * (1 - mp.mpf("0.3") * mp.exp(-(x - mp.mpf("0.5")) ** 2 / mp.mpf("0.02")))

    h = mp.mpf("1e-6")
    # 8th-order central first-derivative weights
    W1 = [(1, mp.mpf(4) / 5), (2, -mp.mpf(1) / 5), (3, mp.mpf(4) / 105), (4, -mp.mpf(1) / 280)]

    def d1(fun, x):
        return sum(w * (fun(x + k * h) - fun(x - k * h)) for k, w in W1) / h

    def d2(fun, x):
        return d1(lambda y: d1(fun, y), x)

    def Aex(x, y):
        return mp.pi * r0(x) ** 2 * (1 + mp.mpf("0.1") * mp.sin(2 * mp.pi * (x - y)))

    def Qex(x, y):
        return (mp.mpf("0.05") + mp.mpf("0.02") * mp.cos(2 * mp.pi * x) * mp.sin(2 * mp.pi * y)
                + mp.mpf("0.01") * mp.sin(2 * mp.pi * (x - mp.mpf("0.7") * y)))

    dR0 = lambda x: d1(r0, x)
    alc = lambda x: -mp.mpf(2) / 35 * dR0(x) ** 2
    sqrtA0 = lambda x: mp.sqrt(mp.pi) * r0(x)
    lnR0 = lambda x: mp.log(r0(x))

    def coef(x):
        return al + (alc(x) if model == "extended" else 0)

    def F1(x, y):
        a, q = Aex(x, y), Qex(x, y)
        return coef(x) * q ** 2 / a + Gs * a ** mp.mpf(1.5) / (3 * rho)

    zv, tv = mp.mpf(str(zv)), mp.mpf(str(tv))
    a, q = Aex(zv, tv), Qex(zv, tv)
    Az = d1(lambda x: Aex(x, tv), zv)
    Qz = d1(lambda x: Qex(x, tv), zv)
    S1 = -KR * q / a + (Gs / rho) * a * d1(sqrtA0, zv)
    if model == "extended":
        # use a coarser step for the nested derivatives
        S1 += (q ** 2 / a) * d1(alc, zv)
        S1 -= s * nu * ((Qz - q / a * Az) * d1(lnR0, zv) + q * d2(lnR0, zv))
    f0 = d1(lambda y: Aex(zv, y), tv) + Qz
    f1 = d1(lambda y: Qex(zv, y), tv) + d1(lambda x: F1(x, tv), zv) - S1
    return [f0, f1]


class RF(float):
    """float with the Rust f64 methods used by the generated code."""

    def _w(v):
        return RF(v)

    def __add__(s, o): return RF(float(s) + float(o))
    def __radd__(s, o): return RF(float(o) + float(s))
    def __sub__(s, o): return RF(float(s) - float(o))
    def __rsub__(s, o): return RF(float(o) - float(s))
    def __mul__(s, o): return RF(float(s) * float(o))
    def __rmul__(s, o): return RF(float(o) * float(s))
    def __truediv__(s, o): return RF(float(s) / float(o))
    def __rtruediv__(s, o): return RF(float(o) / float(s))
    def __neg__(s): return RF(-float(s))

    def sin(s):
        import math; return RF(math.sin(s))

    def cos(s):
        import math; return RF(math.cos(s))

    def exp(s):
        import math; return RF(math.exp(s))

    def ln(s):
        import math; return RF(math.log(s))

    def sqrt(s):
        import math; return RF(math.sqrt(s))

    def recip(s): return RF(1.0 / float(s))

    def powi(s, n):
        assert isinstance(n, int)
        return RF(float(s) ** n)

    def powf(s, x): return RF(float(s) ** float(x))


def transcribe_rust(src):
    """Turn the generated Rust source back into Python functions (textually)."""
    import math
    ns = {"PI": RF(math.pi), "RF": RF}
    # constants
    for m in re.finditer(r"pub const (\w+): f64 = ([^;]+);", src):
        ns[m.group(1)] = RF(float(m.group(2)))
    py = []
    for m in re.finditer(r"pub fn (\w+)\(([^)]*)\) -> [^{]+\{\n(.*?)\n\}", src, re.S):
        name, args, body = m.groups()
        argn = [a.split(":")[0].strip() for a in args.split(",")]
        py.append("def %s(%s):" % (name, ", ".join(argn)))
        for a in argn:
            py.append("    %s = RF(%s)" % (a, a))
        lines = [l.strip() for l in body.split("\n")]
        expr_lines = []
        for l in lines:
            if l.startswith("let "):
                lhs, rhs = l[4:].rstrip(";").split(" = ", 1)
                py.append("    %s = %s" % (lhs, conv(rhs)))
            else:
                expr_lines.append(l)
        ret = " ".join(expr_lines)
        ret = ret.strip()
        if ret.startswith("["):
            inner = ret[1:-1].strip().rstrip(",")
            py.append("    return [%s]" % ", ".join(conv(x) for x in inner.split(",") if x.strip()))
        else:
            py.append("    return %s" % conv(ret))
    code = "\n".join(py)
    exec(code, ns)
    return ns, code


def conv(expr):
    # numeric literals (not part of identifiers) -> RF(...)
    expr = re.sub(r"(?<![\w.])(\d+\.\d+(?:e-?\d+)?)(?:_f64)?", r"RF(\1)", expr)
    # powi(RF(n.0)) must not happen: powi args are ints in Rust
    assert ".powi(RF" not in expr
    return expr


def sympy_numeric(exprs, zv, tv, dps=40):
    subs = dict(CONST_VALUES)
    exprs = [e.subs(GEOM_EXPLICIT) for e in exprs]
    subs[z] = sp.Rational(str(zv))  # decimal value, as in the mpmath reference
    subs[t] = sp.Rational(str(tv))
    return [sp.N(e.subs(subs), dps) for e in exprs]


def checks(src, info):
    import mpmath as mp
    ns, _ = transcribe_rust(src)
    pts = [(0.3, 0.2), (0.55, 0.4), (0.1, 0.77), (0.47, 0.05), (0.9, 1.3)]
    worst_fd = 0.0
    worst_tr = 0.0
    print("Check 1: symbolic forcing vs independent mpmath 8th-order central FD")
    for model, key in (("classical", "forcing_classical"), ("extended", "forcing_extended")):
        exprs = info[key][0]
        for (zv, tv) in pts:
            sym = sympy_numeric(exprs, zv, tv)
            ref = independent_reference(zv, tv, model)
            for i in range(2):
                scale = max(abs(ref[i]), mp.mpf(1e-300))
                rel = float(abs(sym[i] - ref[i]) / scale)
                worst_fd = max(worst_fd, rel)
                print("  %-9s z=%-5s t=%-5s f[%d] sym=% .15e fd=% .15e rel=%.2e"
                      % (model, zv, tv, i, float(sym[i]), float(ref[i]), rel))
    print("  worst relative deviation: %.3e" % worst_fd)

    print("Check 2: transcribed generated Rust (f64) vs sympy (40 digits)")
    for key, (exprs, _, scalar) in info.items():
        for (zv, tv) in pts:
            sym = sympy_numeric(exprs, zv, tv)
            if key in ("r0", "dr0", "d2r0"):
                val = [ns[key](zv)]
            elif key.endswith("_at"):
                free = set().union(*[e.free_symbols for e in exprs])
                geo = [float(GEOM_EXPLICIT[sym].subs(CONST_VALUES).subs(z, sp.Rational(str(zv))))
                       for sym, _ in GEOM_PRELUDE if sym in free]
                val = ns[key](zv, tv, *geo)
            else:
                val = ns[key](zv, tv)
            for i, (a, b) in enumerate(zip(val, sym)):
                rel = abs(float(a) - float(b)) / max(abs(float(b)), 1e-300)
                worst_tr = max(worst_tr, rel)
    print("  worst relative deviation over all generated functions: %.3e" % worst_tr)

    print("\nCross-check table (values from transcribed generated Rust, f64):")
    print("  %-10s %-10s %-28s %-28s" % ("model", "(z, t)", "f[0] (mass)", "f[1] (momentum)"))
    for key in ("forcing_classical", "forcing_extended"):
        for (zv, tv) in [(0.3, 0.2), (0.55, 0.4)]:
            v = ns[key](zv, tv)
            print("  %-10s %-10s % .17e  % .17e" % (key.split("_")[1], "(%g, %g)" % (zv, tv),
                                                    float(v[0]), float(v[1])))
    for (zv, tv) in [(0.3, 0.2), (0.55, 0.4)]:
        e = ns["exact"](zv, tv)
        print("  exact      %-10s A=% .17e  Q=% .17e" % ("(%g, %g)" % (zv, tv), float(e[0]), float(e[1])))
    for zv in (0.3, 0.55):
        print("  geometry   z=%-8g r0=% .17e dr0=% .17e d2r0=% .17e"
              % (zv, float(ns["r0"](zv)), float(ns["dr0"](zv)), float(ns["d2r0"](zv))))
    return worst_fd, worst_tr


if __name__ == "__main__":
    src, info = generate()
    print("wrote", OUT, "(%d lines)" % src.count("\n"))
    if "--check" in sys.argv:
        wf, wt = checks(src, info)
        ok = wf < 1e-20 and wt < 1e-12
        print("\nALL CHECKS", "PASSED" if ok else "FAILED")
        sys.exit(0 if ok else 1)
