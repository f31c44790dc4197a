"""C99 source of a compiled fuzzy system: the exact mode of
:func:`fuzzycoupling.fuzzy.kernel.infer_row`, statement for statement.

The generated evaluator reads the tables of the system's compiled spec
(``engine.spec.fspec`` / ``ispec``, the arrays the numba kernel runs) printed with
round-tripping literals, and follows the kernel's operation order everywhere: the
rule groups, the fired-rule list, the per-term merge of implied sets, the
breakpoints of the output range, the upper envelope of the implied lines, and the
centroid summed outward from 0.  So for the same inputs it computes the same doubles
(IEEE-754 binary64, round to nearest, no contraction: ``-ffp-contract=off``).

Exported: type-1 Mamdani systems whose output sets are triangles or trapezoids,
with ``max`` or ``sum`` aggregation and any defuzzifier (centroid, bisector,
mom/som/lom: all exact on linear pieces) or ``probor`` aggregation with the centroid
or bisector (polynomial pieces, the kernel's Gauss-Legendre rule and nodes); Sugeno
systems (wtaver, wtsum).  Input sets may have any shape (the smooth ones need
``exp``/``pow`` from libm).  Refused, with :class:`ExportError` naming what: smooth
Mamdani output sets (their centroid is adaptive Gauss-Kronrod quadrature in Python),
``probor`` with mom/som/lom (a numerical search of the maxima), and MATLAB mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fuzzycoupling.export.ctext import c_comment, c_doubles, c_ints
from fuzzycoupling.fuzzy import Engine
from fuzzycoupling.fuzzy import kernel as k
from fuzzycoupling.validate import invalid

__all__ = ["ExportError", "SpecTables", "fis_common_c", "fis_system_c", "spec_tables"]

_KIND_NAMES = {k.TRI: "TRI", k.TRAP: "TRAP", k.GAUSS: "GAUSS", k.GAUSS2: "GAUSS2",
               k.GBELL: "GBELL", k.SIG: "SIG", k.DSIG: "DSIG", k.PSIG: "PSIG",
               k.ZMF: "ZMF", k.SMF: "SMF", k.PIMF: "PIMF", k.CONST: "CONST",
               k.LINEAR: "LINEAR"}
_SMOOTH_NEEDS_LIBM = {k.GAUSS, k.GAUSS2, k.GBELL, k.SIG, k.DSIG, k.PSIG}


class ExportError(ValueError):
    """A system or scenario that the C exporter cannot reproduce exactly."""


@dataclass(frozen=True)
class SpecTables:
    """The tables of a compiled spec (``engine.spec``), cut out by the header offsets
    of :func:`fuzzycoupling.fuzzy.kernel.pack`."""

    n_in: int
    n_out: int
    tmax: int
    pmax: int
    n_rule: int
    kmax: int
    nbp: int
    npiece: int
    and_op: int
    or_op: int
    imp: int
    agg: int
    defuzz: int
    sugeno: bool
    clamp: bool
    matlab: bool
    var: np.ndarray      # (n_var, 3): lo, hi, default
    nterm: np.ndarray    # (n_var,)
    kind: np.ndarray     # (n_var, tmax)
    par: np.ndarray      # (n_var, tmax, pmax)
    rule: np.ndarray     # (n_rule, n_var)
    rule_w: np.ndarray   # (n_rule,)
    rule_or: np.ndarray  # (n_rule,)
    groups: np.ndarray   # (nterm[0] + 2,)
    rlist: np.ndarray    # (n_rule,)
    tcent: np.ndarray    # (n_out, tmax), NaN where none
    ruspini: bool        # the kernel's Ruspini path is on (header H_RUSPINI)
    rusp: np.ndarray     # (n_out, tmax + 1): flag, then each term's partition position
    ruspp: np.ndarray    # (n_out, tmax): each output's sorted peaks

    @property
    def n_var(self) -> int:
        """Inputs plus outputs."""
        return self.n_in + self.n_out


def spec_tables(fspec: np.ndarray, ispec: np.ndarray) -> SpecTables:
    """Cut the tables out of ``(fspec, ispec)`` (``engine.spec``)."""
    h = [int(v) for v in ispec[:k.HEADER]]
    n_in, n_out, nvar, tmax, pmax = (h[k.H_NIN], h[k.H_NOUT], h[k.H_NVAR], h[k.H_TMAX],
                                     h[k.H_PMAX])
    t0 = int(ispec[h[k.H_NTERM]])
    n_rule = int(ispec[h[k.H_RGRP] + t0 + 1])  # the rule groups end at the rule count

    def ints(off: int, n: int) -> np.ndarray:
        return np.asarray(ispec[off:off + n], dtype=np.int64)

    def floats(off: int, n: int) -> np.ndarray:
        return np.asarray(fspec[off:off + n], dtype=np.float64)

    return SpecTables(
        n_in=n_in, n_out=n_out, tmax=tmax, pmax=pmax, n_rule=n_rule, kmax=h[k.H_KMAX],
        nbp=h[k.H_NBP], npiece=k.piece_capacity(h[k.H_NBP], h[k.H_KMAX], h[k.H_AGG]),
        and_op=h[k.H_AND], or_op=h[k.H_OR],
        imp=h[k.H_IMP], agg=h[k.H_AGG], defuzz=h[k.H_DEFUZZ],
        sugeno=h[k.H_TYPE] == k.TYPE_SUGENO, clamp=h[k.H_CLAMP] != 0,
        matlab=h[k.H_MATLAB] != 0,
        var=floats(h[k.H_VAR], 3 * nvar).reshape(nvar, 3),
        nterm=ints(h[k.H_NTERM], nvar),
        kind=ints(h[k.H_KIND], nvar * tmax).reshape(nvar, tmax),
        par=floats(h[k.H_PAR], nvar * tmax * pmax).reshape(nvar, tmax, pmax),
        rule=ints(h[k.H_RULE], n_rule * nvar).reshape(n_rule, nvar),
        rule_w=floats(h[k.H_RULEW], n_rule), rule_or=ints(h[k.H_RULEOR], n_rule),
        groups=ints(h[k.H_RGRP], t0 + 2), rlist=ints(h[k.H_RLIST], n_rule),
        tcent=floats(h[k.H_TCENT], n_out * tmax).reshape(n_out, tmax),
        ruspini=h[k.H_RUSPINI] != 0,
        rusp=ints(h[k.H_RUSP], n_out * (tmax + 1)).reshape(n_out, tmax + 1),
        ruspp=floats(h[k.H_RUSPP], n_out * tmax).reshape(n_out, tmax))


def check_exportable(engine: Engine, tables: SpecTables) -> None:
    """Raise :class:`ExportError` for what the C evaluator does not reproduce."""
    where = f"fuzzy system {engine.name!r}"
    if tables.matlab:
        raise invalid(f"{where}: matlab", True, "False: only the exact mode is exported "
                      "(use engine.with_options(compat=\"exact\"))", ExportError)
    if tables.sugeno:
        return
    if tables.agg == k.AGG_PROBOR and tables.defuzz not in (k.DEF_CENTROID,
                                                            k.DEF_BISECTOR):
        raise invalid(f"{where}: defuzzifier", engine.defuzzifier, "'centroid' or "
                      "'bisector' with aggregation = 'probor' (with any other the maxima of "
                      "its polynomial pieces are searched numerically: not exported)",
                      ExportError)
    for o, var in enumerate(engine.outputs):
        for t, term in enumerate(var.terms):
            if int(tables.kind[tables.n_in + o, t]) not in (k.TRI, k.TRAP):
                raise ExportError(
                    f"{where}: output {var.name!r} set {term.name!r} is {term.mf_type}: "
                    "only piecewise-linear output sets (trimf, trapmf) are exported "
                    "(smooth sets are integrated by adaptive quadrature in Python)")


def needs_libm(tables: SpecTables) -> bool:
    """Whether the evaluator calls libm (exp/pow for smooth input sets, sqrt for the
    bisector)."""
    used = {int(v) for v in tables.kind[:tables.n_in].ravel()}
    return bool(used & _SMOOTH_NEEDS_LIBM) or (
        not tables.sugeno and tables.defuzz == k.DEF_BISECTOR)


def operation_bound(t: SpecTables) -> int:
    """Worst-case iterations of all loops of one evaluation (each iteration a few
    flops): memberships, rules, then per output the merge of implied sets, the
    breakpoints and their insertion sort, the pieces (under max aggregation the
    envelope walk: at most KMAX steps of 2·KMAX each per elementary interval) and
    the defuzzifier (Gauss-Legendre nodes times sets for probor, 200 bisection
    steps for its bisector)."""
    mu = t.n_in * t.tmax
    rules = t.n_rule * t.n_in
    if t.sugeno:
        return mu + rules + t.n_out * t.n_rule * (t.n_in + 1)
    km = t.kmax
    merge = t.n_rule * km
    sort = 6 * km + t.nbp * t.nbp // 2
    if t.agg == k.AGG_MAX:
        pieces = t.nbp * (3 * km + 2 * km * km)
    elif t.agg == k.AGG_SUM:
        pieces = t.nbp * 2 * km
    else:
        pieces = t.nbp
    gl = min(k.MAX_GL, (km + 3) // 2)
    if t.agg == k.AGG_PROBOR:
        defuzz = 2 * t.nbp * gl * km + (200 * gl * km if t.defuzz == k.DEF_BISECTOR else 0)
    else:
        defuzz = 3 * t.npiece
    return mu + rules + t.n_out * (merge + sort + pieces + defuzz)


# --------------------------------------------------------------------------- C text
_COMMON = r"""
/* ---- fuzzy inference, shared by every system of this file ------------------------
 * A port of fuzzycoupling.fuzzy.kernel (exact mode), same operation order. */
/* shape codes (MATLAB: trimf, trapmf, gaussmf, ...) and operator codes */
#define @P@TRI 1
#define @P@TRAP 2
#define @P@GAUSS 3
#define @P@GAUSS2 4
#define @P@GBELL 5
#define @P@SIG 6
#define @P@DSIG 7
#define @P@PSIG 8
#define @P@ZMF 9
#define @P@SMF 10
#define @P@PIMF 11
#define @P@CONST 20
#define @P@LINEAR 21
#define @P@AND_MIN 0
#define @P@AND_PROD 1
#define @P@OR_MAX 0
#define @P@OR_PROBOR 1
#define @P@IMP_MIN 0
#define @P@IMP_PROD 1
#define @P@AGG_MAX 0
#define @P@AGG_SUM 1
#define @P@AGG_PROBOR 2
#define @P@DEF_CENTROID 0
#define @P@DEF_BISECTOR 1
#define @P@DEF_MOM 2
#define @P@DEF_SOM 3
#define @P@DEF_LOM 4
#define @P@DEF_WTAVER 5
#define @P@DEF_WTSUM 6

@SMOOTH@
/* membership degree at x (MATLAB parameter order and boundary conventions) */
static inline double @P@mf_value(int kind, double p0, double p1, double p2, double p3, double x)
{
    if (kind == @P@TRI) {
        if (x == p1) return 1.0;
        if (p0 < x && x < p1) return (x - p0) / (p1 - p0);
        if (p1 < x && x < p2) return (p2 - x) / (p2 - p1);
        return 0.0;
    }
    if (kind == @P@TRAP) {
        double y1, y2;
        if (x < p0 || x > p3) return 0.0;
        y1 = x >= p1 ? 1.0 : (x - p0) / (p1 - p0);
        y2 = x <= p2 ? 1.0 : (p3 - x) / (p3 - p2);
        return y1 < y2 ? y1 : y2;
    }
@SMOOTH_CASES@
    return 0.0;
}

/* value at x of the linear piece of a triangle/trapezoid that contains m */
static inline double @P@pl_piece(int kind, double p0, double p1, double p2, double p3, double x,
                          double m)
{
    if (kind == @P@TRI) {
        if (m <= p0 || m >= p2) return 0.0;
        if (m < p1) return (x - p0) / (p1 - p0);
        return (p2 - x) / (p2 - p1);
    }
    if (m <= p0 || m >= p3) return 0.0;
    if (m < p1) return (x - p0) / (p1 - p0);
    if (m <= p2) return 1.0;
    return (p3 - x) / (p3 - p2);
}

/* the implied set j (term, NOT flag, firing level alpha) at x, on the piece of m */
static inline double @P@set_pl(int kind, const double *p, int neg, double alpha, int imp,
                        double x, double m)
{
    double s = @P@pl_piece(kind, p[0], p[1], p[2], p[3], x, m);
    if (neg) s = 1.0 - s;
    if (imp == @P@IMP_MIN) return s > alpha ? alpha : s;
    return alpha * s;
}

/* the implied set at both ends u, v of an elementary interval with midpoint m: the
 * same two values as set_pl(u, m) and set_pl(v, m), with the linear piece found once.
 * *seg / *s_end carry the piece and its value at the end shared with the next
 * interval visited (v when dir > 0, u when dir < 0): on the same piece that value is
 * the same expression of the same doubles, so it is reused, not recomputed. */
static inline void @P@set_pl2(int kind, const double *p, int neg, double alpha, int imp,
                              double u, double v, double m, int dir, int *seg,
                              double *s_end, double *fu, double *fv)
{
    double su, sv;
    const double p3 = kind == @P@TRI ? p[2] : p[3];
    int g;
    if (m <= p[0] || m >= p3) {
        *seg = 0;
        su = 0.0;
        sv = 0.0;
    } else if (kind == @P@TRAP && m >= p[1] && m <= p[2]) {
        *seg = 0;
        su = 1.0;
        sv = 1.0;
    } else {
        /* rising (x - a) / (b - a), a = p0, b = p1; falling (a - x) / (a - b), a the
         * right foot, b the right shoulder */
        const int rising = m < p[1];
        const double fa = rising ? p[0] : p3;
        const double fb = rising ? p[1] : (kind == @P@TRI ? p[1] : p[2]);
        g = rising ? 1 : 2;
        if (dir > 0) {
            su = *seg == g ? *s_end : (rising ? (u - fa) / (fb - fa) : (fa - u) / (fa - fb));
            sv = rising ? (v - fa) / (fb - fa) : (fa - v) / (fa - fb);
            *s_end = sv;
        } else {
            sv = *seg == g ? *s_end : (rising ? (v - fa) / (fb - fa) : (fa - v) / (fa - fb));
            su = rising ? (u - fa) / (fb - fa) : (fa - u) / (fa - fb);
            *s_end = su;
        }
        *seg = g;
    }
    if (neg) {
        su = 1.0 - su;
        sv = 1.0 - sv;
    }
    if (imp == @P@IMP_MIN) {
        *fu = su > alpha ? alpha : su;
        *fv = sv > alpha ? alpha : sv;
    } else {
        *fu = alpha * su;
        *fv = alpha * sv;
    }
}

/* aggregated membership at x using the linear pieces that contain m */
static inline double @P@agg_piece(double x, double m, int nset, int imp, int agg,
                           const double *alpha, const double (*spar)[4], const int *kind,
                           const int *neg)
{
    double acc = 0.0;
    int j;
    for (j = 0; j < nset; ++j) {
        double v = @P@set_pl(kind[j], spar[j], neg[j], alpha[j], imp, x, m);
        if (agg == @P@AGG_MAX) {
            if (v > acc) acc = v;
        } else if (agg == @P@AGG_SUM) {
            acc += v;
        } else {
            acc = acc + v - acc * v;
        }
    }
    return acc;
}

/* insertion sort of a[0..n-1] (short, nearly sorted runs); at most n*n/2 moves */
static inline void @P@sort(double *a, int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        double v = a[i];
        for (j = i - 1; j >= 0 && a[j] > v; --j) a[j + 1] = a[j];
        a[j + 1] = v;
    }
}

/* add [u, v] to a running length-weighted mean of midpoints */
static inline void @P@plateau_add(double *total, double *mean, double u, double v)
{
    double w = v - u, mid;
    if (!(w > 0.0)) return;
    *total += w;
    mid = 0.5 * u + 0.5 * v;
    *mean = *mean + (mid - *mean) * (w / *total);
}
"""

_SMOOTH_FUNCS = r"""
static inline double @P@sig(double a, double c, double x)
{
    return 1.0 / (1.0 + exp(-a * (x - c)));
}
"""
_ZS_FUNCS = r"""
static inline double @P@zmf(double a, double b, double x)
{
    double t;
    if (a >= b) return x < 0.5 * (a + b) ? 1.0 : 0.0;
    if (x <= a) return 1.0;
    /* the clamps act only where the midpoint rounds past an end (b - a subnormal) */
    if (x <= 0.5 * (a + b)) {
        t = (x - a) / (b - a);
        t = 1.0 - 2.0 * t * t;
        return t > 0.0 ? t : 0.0;
    }
    if (x <= b) { t = (b - x) / (b - a); t = 2.0 * t * t; return t < 1.0 ? t : 1.0; }
    return 0.0;
}

static inline double @P@smf(double a, double b, double x)
{
    double t;
    if (a >= b) return x >= 0.5 * (a + b) ? 1.0 : 0.0;
    if (x <= a) return 0.0;
    if (x <= 0.5 * (a + b)) { t = (x - a) / (b - a); t = 2.0 * t * t; return t < 1.0 ? t : 1.0; }
    if (x <= b) { t = (x - b) / (b - a); t = 1.0 - 2.0 * t * t; return t > 0.0 ? t : 0.0; }
    return 1.0;
}
"""
_CASES = {
    k.GAUSS: "    if (kind == @P@GAUSS) { double z = (x - p1) / p0; return exp(-0.5 * z * z); }",
    k.GAUSS2: """    if (kind == @P@GAUSS2) {
        double y1 = 1.0, y2 = 1.0, z;
        if (x <= p1) { z = (x - p1) / p0; y1 = exp(-0.5 * z * z); }
        if (x >= p3) { z = (x - p3) / p2; y2 = exp(-0.5 * z * z); }
        return y1 * y2;
    }""",
    k.GBELL: """    if (kind == @P@GBELL) {
        double z = fabs((x - p2) / p0);
        return 1.0 / (1.0 + pow(z, 2.0 * p1));
    }""",
    k.SIG: "    if (kind == @P@SIG) return @P@sig(p0, p1, x);",
    k.DSIG: "    if (kind == @P@DSIG) return fabs(@P@sig(p0, p1, x) - @P@sig(p2, p3, x));",
    k.PSIG: "    if (kind == @P@PSIG) return @P@sig(p0, p1, x) * @P@sig(p2, p3, x);",
    k.ZMF: "    if (kind == @P@ZMF) return @P@zmf(p0, p1, x);",
    k.SMF: "    if (kind == @P@SMF) return @P@smf(p0, p1, x);",
    k.PIMF: "    if (kind == @P@PIMF) return @P@smf(p0, p1, x) * @P@zmf(p2, p3, x);",
}


def fis_common_c(prefix: str, kinds: set[int]) -> str:
    """The helpers every exported system of one file shares, for input shapes
    ``kinds`` (codes of :mod:`fuzzycoupling.fuzzy.kernel`)."""
    smooth = ""
    if kinds & {k.SIG, k.DSIG, k.PSIG}:
        smooth += _SMOOTH_FUNCS
    if kinds & {k.ZMF, k.SMF, k.PIMF}:
        smooth += _ZS_FUNCS
    cases = "\n".join(_CASES[c] for c in sorted(kinds) if c in _CASES)
    text = _COMMON.replace("@SMOOTH@", smooth).replace("@SMOOTH_CASES@", cases)
    return text.replace("@P@", prefix + "_")

_SYS_HEAD = r"""
/* ---- fuzzy system @NAME@ -------------------------------------------------------
 * @DESC@
 * Worst case of one evaluation: @OPS@ loop iterations (a few flops each); every
 * loop runs at most one of the constants below times.  The scratch space lives on
 * the caller's stack (@STACK@ bytes). */
enum {
    @S@N_IN = @N_IN@, @S@N_OUT = @N_OUT@, @S@N_VAR = @N_VAR@, @S@TMAX = @TMAX@,
    @S@PMAX = @PMAX@, @S@N_RULE = @N_RULE@, @S@RULE_ROWS = @RULE_ROWS@,
    @S@KMAX = @KMAX@, @S@NBP = @NBP@, @S@NPIECE = @NPIECE@, @S@T0 = @T0@
};
#define @S@AND @AND@        /* AND: @ANDNAME@ */
#define @S@OR @OR@         /* OR: @ORNAME@ */
#define @S@IMP @IMP@        /* implication: @IMPNAME@ */
#define @S@AGG @AGG@        /* aggregation: @AGGNAME@ */
#define @S@DEFUZZ @DEFUZZ@     /* defuzzifier: @DEFNAME@ */
#define @S@CLAMP @CLAMP@      /* 1: inputs are clamped to their ranges */

/* per variable (inputs, then outputs): lo, hi, default */
static const double @S@VAR[@S@N_VAR][3] = {
@VAR@
};
static const int @S@NTERM[@S@N_VAR] = { @NTERM@ };
/* shape of each term (@P@TRI, @P@TRAP, ...), and its parameters in MATLAB order */
static const int @S@KIND[@S@N_VAR][@S@TMAX] = {
@KIND@
};
static const double @S@PAR[@S@N_VAR][@S@TMAX][@S@PMAX] = {
@PAR@
};
/* rules in MATLAB index form (1-based term, 0 don't care, negative NOT), weights,
 * OR flags; rule groups by the first input's term (last group: always visited) */
static const int @S@RULE[@S@RULE_ROWS][@S@N_VAR] = {
@RULE@
};
static const double @S@RULEW[@S@RULE_ROWS] = { @RULEW@ };
static const int @S@RULEOR[@S@RULE_ROWS] = { @RULEOR@ };
static const int @S@GROUP[@S@T0 + 2] = { @GROUP@ };
static const int @S@RLIST[@S@RULE_ROWS] = { @RLIST@ };
"""

_SYS_TCENT = r"""/* centroid of each full output term over its range (has: 0 where none) */
static const double @S@TCENT[@S@N_OUT][@S@TMAX] = {
@TCENT@
};
static const int @S@TCENT_HAS[@S@N_OUT][@S@TMAX] = {
@TCENT_HAS@
};

"""

_SYS_WORK = r"""typedef struct @S@work {
    double alpha[@S@KMAX];       /* firing level of each implied set */
    double spar[@S@KMAX][4];     /* its term's parameters */
    int kind[@S@KMAX], neg[@S@KMAX], term[@S@KMAX];
    double fu[@S@KMAX], fv[@S@KMAX];
    int seg[@S@KMAX];            /* envelope: each set's piece on the last interval */
    double s_prev[@S@KMAX];      /* and its membership at that interval's end */
    double bp[@S@NBP];           /* breakpoints of the output range */
#if @S@STORE_PIECES
    double pc[@S@NPIECE][4];     /* linear pieces: u, v, mu(u), mu(v) */
#endif
    double mu[@S@N_IN][@S@TMAX]; /* input memberships */
    double xin[@S@N_IN];         /* inputs after clamping */
    double fired[@S@RULE_ROWS];  /* strengths of the rules that fire */
    int ifired[@S@RULE_ROWS];
    int nset;                    /* implied sets of the output being defuzzified */
} @S@work;

"""

_SYS_PIECES = r"""static int @S@envelope(@S@work *w, int nset, double u, double v, double m,
                         int dir, double (*out)[4]);

static int @S@add_bp(@S@work *w, int nb, double x, double lo, double hi)
{
    if (lo < x && x < hi && nb < @S@NBP) w->bp[nb++] = x;
    return nb;
}

/* the sorted breakpoints of [lo, hi] (the kernel's build_pieces): lo, hi, 0, every
 * vertex and clip point of the implied sets; returns their number.  The points are
 * generated nearly in order (sets by left foot, each set's points left to right) so
 * that the insertion sort has little to move; the sorted array does not depend on
 * the order they were generated in (equal doubles are interchangeable). */
static int @S@breakpoints(@S@work *w, int nset, double lo, double hi)
{
    int nb = 0, j, q, order[@S@KMAX];
    for (j = 0; j < nset; ++j) {   /* set indices by left foot (insertion) */
        for (q = j; q > 0 && w->spar[order[q - 1]][0] > w->spar[j][0]; --q)
            order[q] = order[q - 1];
        order[q] = j;
    }
    w->bp[nb++] = lo;
    if (lo < 0.0 && 0.0 < hi) w->bp[nb++] = 0.0;
    for (q = 0; q < nset; ++q) {
        const double *p;
        double level, rise = 0.0, fall = 0.0;
        int tri, clip_rise = 0, clip_fall = 0;
        j = order[q];
        p = w->spar[j];
        tri = w->kind[j] == @P@TRI;
        level = w->neg[j] ? 1.0 - w->alpha[j] : w->alpha[j];
        if (@S@IMP == @P@IMP_MIN && 0.0 < level && level < 1.0) {
            double fb = tri ? p[1] : p[2], fc = tri ? p[2] : p[3];
            clip_rise = p[1] > p[0];
            clip_fall = fc > fb;
            if (clip_rise) rise = p[0] + level * (p[1] - p[0]);
            if (clip_fall) fall = fc - level * (fc - fb);
        }
        nb = @S@add_bp(w, nb, p[0], lo, hi);
        if (clip_rise) nb = @S@add_bp(w, nb, rise, lo, hi);
        nb = @S@add_bp(w, nb, p[1], lo, hi);
        if (!tri) nb = @S@add_bp(w, nb, p[2], lo, hi);
        if (clip_fall) nb = @S@add_bp(w, nb, fall, lo, hi);
        nb = @S@add_bp(w, nb, tri ? p[2] : p[3], lo, hi);
    }
    w->bp[nb++] = hi;
    @P@sort(w->bp, nb);
    return nb;
}

/* the pieces of the elementary interval [u, v] (u < v) on which the aggregated set is
 * linear, left to right, into out (at most KMAX); dir: the direction the intervals
 * are visited in (+1 left to right, -1 right to left), for the envelope's reuse of
 * values at shared ends */
static int @S@interval(@S@work *w, int nset, double u, double v, int dir, double (*out)[4])
{
    const double m = 0.5 * (u + v);
    if (@S@AGG == @P@AGG_PROBOR) {   /* a polynomial piece, integrated by Gauss-Legendre */
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = 0.0;
        out[0][3] = 0.0;
        return 1;
    }
    if (@S@AGG == @P@AGG_SUM) {
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = @P@agg_piece(u, m, nset, @S@IMP, @S@AGG, w->alpha,
                                 (const double (*)[4])w->spar, w->kind, w->neg);
        out[0][3] = @P@agg_piece(v, m, nset, @S@IMP, @S@AGG, w->alpha,
                                 (const double (*)[4])w->spar, w->kind, w->neg);
        return 1;
    }
    return @S@envelope(w, nset, u, v, m, dir, out);
}
"""

_SYS_STORED = r"""
/* all pieces of [lo, hi], left to right, into w->pc (for the bisector, the maxima and
 * probor); returns their number */
static int @S@pieces(@S@work *w, int nset, double lo, double hi)
{
    int nb = @S@breakpoints(w, nset, lo, hi), npc = 0, i, j;
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = 0; i + 1 < nb; ++i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        npc += @S@interval(w, nset, u, v, 1, &w->pc[npc]);
    }
    return npc;
}
"""

_CENTROID_DIRECT = r"""
/* centroid without storing the pieces: area and moment summed outward from 0 as the
 * kernel's _centroid does (right half left to right; left half right to left, the
 * pieces of each interval reversed), exactly mirror-symmetric; 0 on no area */
static int @S@centroid(@S@work *w, int nset, double lo, double hi, double *c)
{
    double buf[@S@KMAX][4], ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0, area, moment;
    int nb = @S@breakpoints(w, nset, lo, hi), z = nb - 1, i, j, n, q;
    for (i = 0; i + 1 < nb; ++i) {
        if (w->bp[i] >= 0.0) { z = i; break; }
    }
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = z; i + 1 < nb; ++i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        n = @S@interval(w, nset, u, v, 1, buf);
        for (q = 0; q < n; ++q) {
            double pu = buf[q][0], pv = buf[q][1], gu = buf[q][2], gv = buf[q][3];
            double h = pv - pu;
            ar += 0.5 * h * (gu + gv);
            mr += h / 6.0 * (gu * (2.0 * pu + pv) + gv * (pu + 2.0 * pv));
        }
    }
    for (j = 0; j < nset; ++j) w->seg[j] = 0;
    for (i = z - 1; i >= 0; --i) {
        double u = w->bp[i], v = w->bp[i + 1];
        if (!(v > u)) continue;
        n = @S@interval(w, nset, u, v, -1, buf);
        for (q = n - 1; q >= 0; --q) {
            double pu = buf[q][0], pv = buf[q][1], gu = buf[q][2], gv = buf[q][3];
            double h = pv - pu;
            al += 0.5 * h * (gu + gv);
            ml += h / 6.0 * (gu * (2.0 * pu + pv) + gv * (pu + 2.0 * pv));
        }
    }
    area = al + ar;
    moment = ml + mr;
    if (!(area > 0.0)) return 0;
    *c = moment / area;
    return 1;
}
"""

_ENVELOPE = r"""
/* max aggregation on [u, v]: the upper envelope of nset lines, left to right into
 * out (at most nset pieces: each line is on top over one stretch); returns their number */
static int @S@envelope(@S@work *w, int nset, double u, double v, double m, int dir,
                       double (*out)[4])
{
    int npc = 0;
    const double (*sp)[4] = (const double (*)[4])w->spar;
    int j, q, ju = 0, dominated = 1, walk;
    double x0, g0, gv;
    for (j = 0; j < nset; ++j) {
        const double *p = w->spar[j];
        double right = w->kind[j] == @P@TRI ? p[2] : p[3], fu, fv;
        if (!w->neg[j] && (v <= p[0] || u >= right)) {
            fu = 0.0;
            fv = 0.0;
            w->seg[j] = 0;
        } else {
            @P@set_pl2(w->kind[j], p, w->neg[j], w->alpha[j], @S@IMP, u, v, m, dir,
                       &w->seg[j], &w->s_prev[j], &fu, &fv);
        }
        w->fu[j] = fu;
        w->fv[j] = fv;
        if (fu > w->fu[ju] || (fu == w->fu[ju] && fv > w->fv[ju])) ju = j;
    }
    for (j = 0; j < nset; ++j) {
        if (w->fv[j] > w->fv[ju]) { dominated = 0; break; }
    }
    if (dominated) {
        out[0][0] = u;
        out[0][1] = v;
        out[0][2] = w->fu[ju] > 0.0 ? w->fu[ju] : 0.0;
        out[0][3] = w->fv[ju] > 0.0 ? w->fv[ju] : 0.0;
        return 1;
    }
    /* walk the envelope: from the top line at u, jump to the earliest line that
     * overtakes it (mirror-exact crossing formula on [u, v]) */
    j = ju;
    x0 = u;
    /* the aggregate at u and at v is the largest of the values just computed there
     * (agg_piece would recompute each, to the same doubles) */
    g0 = 0.0;
    gv = 0.0;
    for (q = 0; q < nset; ++q) {
        if (w->fu[q] > g0) g0 = w->fu[q];
        if (w->fv[q] > gv) gv = w->fv[q];
    }
    for (walk = 0; walk < nset; ++walk) {
        double bx = v, g1;
        int bq = -1;
        for (q = 0; q < nset; ++q) {
            double du, dv;
            if (q == j) continue;
            du = w->fu[j] - w->fu[q];
            dv = w->fv[j] - w->fv[q];
            if ((dv < 0.0 && 0.0 < du) || (du == 0.0 && dv < 0.0 && x0 == u)) {
                double x = (u * dv - v * du) / (dv - du);
                if ((x0 <= x && x < bx) || (x == bx && bq >= 0 && w->fv[q] > w->fv[bq])) {
                    bx = x;
                    bq = q;
                }
            }
        }
        g1 = bx == v ? gv
                     : @P@agg_piece(bx, m, nset, @S@IMP, @S@AGG, w->alpha, sp, w->kind, w->neg);
        if (bx > x0 && npc < @S@KMAX) {
            out[npc][0] = x0;
            out[npc][1] = bx;
            out[npc][2] = g0;
            out[npc][3] = g1;
            ++npc;
        }
        if (bq < 0) break;
        x0 = bx;
        g0 = g1;
        j = bq;
    }
    return npc;
}
"""

_DEFUZZ = r"""
/* integrals of mu and y*mu over [u, c] of piece i (c = its end, or inside it for the
 * bisection): closed form on a linear piece, Gauss-Legendre with (nset + 3) / 2 nodes
 * (exact for the polynomial pieces of probor aggregation) */
static void @S@piece_integrals(const @S@work *w, int i, double c, double *a0, double *a1)
{
    double u = w->pc[i][0];
#if @S@AGG == @P@AGG_PROBOR
    const double (*sp)[4] = (const double (*)[4])w->spar;
    double mid = 0.5 * (u + c), half = 0.5 * (c - u), s0 = 0.0, s1 = 0.0;
    int n = (w->nset + 3) / 2, q;
    if (n > @S@GLMAX) n = @S@GLMAX;
    for (q = 0; q < n; ++q) {
        double x = mid + half * @S@GLX[n][q];
        double g = @P@agg_piece(x, mid, w->nset, @S@IMP, @S@AGG, w->alpha, sp, w->kind,
                                w->neg);
        s0 += @S@GLW[n][q] * g;
        s1 += @S@GLW[n][q] * g * x;
    }
    *a0 = half * s0;
    *a1 = half * s1;
#else
    double v = c, gu = w->pc[i][2], gv = w->pc[i][3], h = v - u;
    *a0 = 0.5 * h * (gu + gv);
    *a1 = h / 6.0 * (gu * (2.0 * u + v) + gv * (u + 2.0 * v));
#endif
}

/* centroid: area and moment of the pieces summed outward from 0 (right half left to
 * right, left half right to left), exactly mirror-symmetric */
static void @S@area_moment(const @S@work *w, int npc, double *area, double *moment)
{
    int z = npc, i;
    double ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0;
    for (i = 0; i < npc; ++i) {
        if (w->pc[i][0] >= 0.0) { z = i; break; }
    }
    for (i = z; i < npc; ++i) {
        double a0, a1;
        @S@piece_integrals(w, i, w->pc[i][1], &a0, &a1);
        ar += a0;
        mr += a1;
    }
    for (i = z - 1; i >= 0; --i) {
        double a0, a1;
        @S@piece_integrals(w, i, w->pc[i][1], &a0, &a1);
        al += a0;
        ml += a1;
    }
    *area = al + ar;
    *moment = ml + mr;
}
"""

_BISECTOR = r"""
/* bisector: the point splitting the area in halves (stable root on a linear piece) */
static double @S@bisector(const @S@work *w, int npc, double total, double lo, double hi)
{
    double half_area = 0.5 * total, cum = 0.0;
    int i;
    for (i = 0; i < npc; ++i) {
        double u = w->pc[i][0], v = w->pc[i][1], gu = w->pc[i][2], gv = w->pc[i][3];
        double a0, a1, need, s, disc, den, t, x;
        @S@piece_integrals(w, i, v, &a0, &a1);
        if (cum + a0 < half_area || a0 <= 0.0) { cum += a0; continue; }
        need = half_area - cum;
        if (@S@AGG == @P@AGG_PROBOR) {   /* bisection inside the polynomial piece */
            double a = u, b = v;
            int it;
            for (it = 0; it < 200; ++it) {
                double c = 0.5 * (a + b), p0, p1;
                if (c <= a || c >= b) break;
                @S@piece_integrals(w, i, c, &p0, &p1);
                if (p0 < need) a = c;
                else b = c;
            }
            return 0.5 * (a + b);
        }
        s = (gv - gu) / (v - u);
        disc = gu * gu + 2.0 * s * need;
        disc = disc > 0.0 ? disc : 0.0;
        den = gu + sqrt(disc);
        t = den > 0.0 ? 2.0 * need / den : 0.0;
        x = u + t;
        x = x > u ? x : u;   /* min(max(x, u), v) */
        return x < v ? x : v;
    }
    return npc > 0 ? w->pc[npc - 1][1] : 0.5 * (lo + hi);
}
"""

_MAXIMA = r"""
/* mean, smallest or largest of the maximal set (exact at linear piece ends) */
static double @S@maxima(const @S@work *w, int npc)
{
    double best = -1.0, tol, lo_pt = 1e308, hi_pt = -1e308, plate_len = 0.0;
    double plate_mean = 0.0, pt_sum = 0.0, last_pt = -1e308;
    int pt_n = 0, i, seen_last = 0;
    for (i = 0; i < npc; ++i) {
        double a = w->pc[i][2], b = w->pc[i][3];
        double mx = best > a ? best : a;
        best = mx > b ? mx : b;
    }
    tol = 8.0 * 2.220446049250313e-16 * (best > 1e-300 ? best : 1e-300);
    for (i = 0; i < npc; ++i) {
        double u = w->pc[i][0], v = w->pc[i][1];
        int atu = w->pc[i][2] >= best - tol, atv = w->pc[i][3] >= best - tol;
        if (atu && atv) {
            @P@plateau_add(&plate_len, &plate_mean, u, v);
            if (u < lo_pt) lo_pt = u;
            if (v > hi_pt) hi_pt = v;
            continue;
        }
        if (atu) {
            if (u < lo_pt) lo_pt = u;
            if (u > hi_pt) hi_pt = u;
            if (!seen_last || u != last_pt) { pt_sum += u; ++pt_n; last_pt = u; seen_last = 1; }
        }
        if (atv) {
            if (v < lo_pt) lo_pt = v;
            if (v > hi_pt) hi_pt = v;
            if (!seen_last || v != last_pt) { pt_sum += v; ++pt_n; last_pt = v; seen_last = 1; }
        }
    }
    if (@S@DEFUZZ == @P@DEF_SOM) return lo_pt;
    if (@S@DEFUZZ == @P@DEF_LOM) return hi_pt;
    if (plate_len > 0.0) return plate_mean;
    if (pt_n > 0) return pt_sum / pt_n;
    return 0.5 * (lo_pt + hi_pt);
}
"""

_INFER = r"""
/* infer_row of the kernel, exact mode: inputs x[0..N_IN-1] (a NaN input gives every
 * output its default; out-of-range inputs are clamped when CLAMP), outputs y */
static void @S@infer(const double *x, double *y)
{
    @S@work w;
    int i, t, g, qq, o, nfired = 0;
    for (i = 0; i < @S@N_IN; ++i) {
        double xi = x[i];
        if (xi != xi) {
            for (o = 0; o < @S@N_OUT; ++o) y[o] = @S@VAR[@S@N_IN + o][2];
            return;
        }
        if (@S@CLAMP) {
            if (xi < @S@VAR[i][0]) xi = @S@VAR[i][0];
            else if (xi > @S@VAR[i][1]) xi = @S@VAR[i][1];
        }
        w.xin[i] = xi;
        for (t = 0; t < @S@NTERM[i]; ++t) {
            const double *p = @S@PAR[i][t];
            w.mu[i][t] = @P@mf_value(@S@KIND[i][t], p[0], p[1], p[2], p[@P3@], xi);
        }
    }
    /* firing strengths (eq. of the rule base: AND = @ANDNAME@, OR = @ORNAME@) */
    for (g = 0; g < @S@T0 + 1; ++g) {
        if (g < @S@T0 && !(w.mu[0][g] > 0.0)) continue;
        for (qq = @S@GROUP[g]; qq < @S@GROUP[g + 1]; ++qq) {
            int r = @S@RLIST[qq], is_or = @S@RULEOR[r] != 0;
            double acc = is_or ? 0.0 : 1.0, a;
            for (i = 0; i < @S@N_IN; ++i) {
                int idx = @S@RULE[r][i];
                double m;
                if (idx == 0) continue;
                m = idx > 0 ? w.mu[i][idx - 1] : 1.0 - w.mu[i][-idx - 1];
                if (is_or) {
                    acc = @S@OR == @P@OR_MAX ? (acc > m ? acc : m) : acc + m - acc * m;
                    if (acc == 1.0) break;
                } else {
                    acc = @S@AND == @P@AND_MIN ? (acc < m ? acc : m) : acc * m;
                    if (acc == 0.0) break;
                }
            }
            a = acc * @S@RULEW[r];
            if (a > 0.0) {
                w.ifired[nfired] = r;
                w.fired[nfired] = a;
                ++nfired;
            }
        }
    }
    for (o = 0; o < @S@N_OUT; ++o) {
        y[o] = @S@output(&w, nfired, o);
    }
}
"""

_OUTPUT_SUGENO = r"""
/* Sugeno output o: weighted average (or sum) of the fired rules' consequents */
static double @S@output(@S@work *w, int nfired, int o)
{
    int vo = @S@N_IN + o, qq, i;
    double num = 0.0, den = 0.0;
    for (qq = 0; qq < nfired; ++qq) {
        int r = w->ifired[qq], idx = @S@RULE[r][vo], t;
        double a = w->fired[qq], z;
        const double *p;
        if (idx == 0) continue;
        t = idx > 0 ? idx - 1 : -idx - 1;
        p = @S@PAR[vo][t];
        if (@S@KIND[vo][t] == @P@CONST) {
            z = p[0];
        } else {
            z = p[@S@N_IN];
            for (i = 0; i < @S@N_IN; ++i) z += p[i] * w->xin[i];
        }
        num += a * z;
        den += a;
    }
    if (den == 0.0) return @S@VAR[vo][2];
    if (@S@DEFUZZ == @P@DEF_WTSUM) return num;
    return num / den;
}
"""

_OUTPUT_MAMDANI = r"""
/* Mamdani output o: implied sets merged per term, then exact defuzzification */
static double @S@output(@S@work *w, int nfired, int o)
{
    int vo = @S@N_IN + o, nset = 0, qq, j, npc = 0;
    double lo = @S@VAR[vo][0], hi = @S@VAR[vo][1], dflt = @S@VAR[vo][2];
    const int merge = @S@AGG == @P@AGG_MAX || (@S@AGG == @P@AGG_SUM && @S@IMP == @P@IMP_PROD);
    for (qq = 0; qq < nfired; ++qq) {
        int r = w->ifired[qq], idx = @S@RULE[r][vo], t, ng, merged = 0, pi;
        double a = w->fired[qq];
        if (idx == 0) continue;
        t = idx > 0 ? idx - 1 : -idx - 1;
        ng = idx < 0 ? 1 : 0;
        if (merge) {
            for (j = 0; j < nset; ++j) {
                if (w->term[j] == t && w->neg[j] == ng) {
                    if (@S@AGG == @P@AGG_MAX) {
                        if (a > w->alpha[j]) w->alpha[j] = a;
                    } else {
                        w->alpha[j] += a;
                    }
                    merged = 1;
                    break;
                }
            }
        }
        if (!merged && nset < @S@KMAX) {
            w->kind[nset] = @S@KIND[vo][t];
            w->neg[nset] = ng;
            w->term[nset] = t;
            w->alpha[nset] = a;
            for (pi = 0; pi < 4; ++pi) w->spar[nset][pi] = @S@PAR[vo][t][pi];
            ++nset;
        }
    }
    if (nset == 0) return dflt;
    if (@S@DEFUZZ == @P@DEF_CENTROID && nset == 1 && w->neg[0] == 0
        && (@S@IMP == @P@IMP_MIN ? w->alpha[0] >= 1.0 : w->alpha[0] == 1.0)
        && @S@TCENT_HAS[o][w->term[0]]) {
        /* one full, unclipped set: its centroid, computed when the system was built */
        return @S@TCENT[o][w->term[0]];
    }
    w->nset = nset;
@RUSPINI_CALL@@DEFUZZ_CALL@
}
"""

_RUSPINI = r"""
/* Ruspini path (kernel.ruspini_interval / ruspini_centroid): output sets forming a
 * Ruspini partition of triangles over the sorted peaks RUSPP; on each interval between
 * two peaks only its two end sets are nonzero, and their max is integrated in closed
 * form in the coordinate s in [0, 1] from the interval's inner end (nearer 0) */
static const int @S@RUSP[@S@N_OUT][@S@TMAX + 1] = {
@RUSP@
};
static const double @S@RUSPP[@S@N_OUT][@S@TMAX] = {
@RUSPP@
};

/* area and first moment in s of max(A, B): A the inner set (level a), B the outer (b);
 * four pieces (0, k), (k, c), (c, e), (e, 1), some of zero width, no branch on data */
static void @S@rusp_interval(double a, double b, double *area, double *mom)
{
    double c, gc, k, e, h1, h2, h3;
    int case1, case2;
    if (@S@IMP == @P@IMP_PROD) {
        if (!(a + b > 0.0)) { *area = 0.0; *mom = 0.0; return; }
        c = a / (a + b);
        gc = a * (1.0 - c);
        *area = 0.5 * (c * (a + gc) + (1.0 - c) * (gc + b));
        *mom = (c * (a * c + gc * (2.0 * c)) + (1.0 - c) * (gc * (2.0 * c + 1.0)
                                                            + b * (c + 2.0))) / 6.0;
        return;
    }
    a = a < 1.0 ? a : 1.0;
    b = b < 1.0 ? b : 1.0;
    case1 = a <= b && a <= 0.5;
    case2 = b < a && b <= 0.5;
    c = case1 ? a : (case2 ? 1.0 - b : 0.5);
    gc = case1 ? a : (case2 ? b : 0.5);
    k = 1.0 - a;
    k = k < c ? k : c;
    e = b > c ? b : c;
    h1 = c - k;
    h2 = e - c;
    h3 = 1.0 - e;
    *area = 0.5 * (k * (a + a) + h1 * (a + gc) + h2 * (gc + b) + h3 * (b + b));
    *mom = (k * (a * k + a * (2.0 * k)) + h1 * (a * (2.0 * k + c) + gc * (k + 2.0 * c))
            + h2 * (gc * (2.0 * c + e) + b * (c + 2.0 * e)) + h3 * (b * (2.0 * e + 1.0)
                                                                    + b * (e + 2.0))) / 6.0;
}

/* area and moment summed outward from 0, right half and left half apart, over the
 * intervals touching a nonzero level */
static void @S@rusp_centroid(const @S@work *w, int nset, int o, double *area, double *moment)
{
    const int n = @S@NTERM[@S@N_IN + o], iz = @S@RUSP[o][0] - 1;
    const double *pk = @S@RUSPP[o];
    double lv[@S@TMAX], ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0, a0, m0;
    int j, kk, k0, k1, kmin = n, kmax = -1;
    for (kk = 0; kk < n; ++kk) lv[kk] = 0.0;
    for (j = 0; j < nset; ++j) {
        kk = @S@RUSP[o][1 + w->term[j]];
        lv[kk] = w->alpha[j];
        kmin = kk < kmin ? kk : kmin;
        kmax = kk > kmax ? kk : kmax;
    }
    k0 = kmin - 1 > iz ? kmin - 1 : iz;
    k1 = kmax + 1 < n - 1 ? kmax + 1 : n - 1;
    for (kk = k0; kk < k1; ++kk) {
        double u = pk[kk], wd = pk[kk + 1] - u;
        @S@rusp_interval(lv[kk], lv[kk + 1], &a0, &m0);
        ar += wd * a0;
        mr += wd * (u * a0 + wd * m0);
    }
    k0 = kmax + 1 < iz ? kmax + 1 : iz;
    k1 = kmin - 1 > 0 ? kmin - 1 : 0;
    for (kk = k0; kk > k1; --kk) {
        double u = pk[kk], wd = u - pk[kk - 1];
        @S@rusp_interval(lv[kk], lv[kk - 1], &a0, &m0);
        al += wd * a0;
        ml -= wd * (-u * a0 + wd * m0);
    }
    *area = al + ar;
    *moment = ml + mr;
}
"""

_CALL_RUSPINI = """    if (@S@RUSP[o][0]) {
        double area, moment, c;
        @S@rusp_centroid(w, nset, o, &area, &moment);
        if (!(area > 0.0)) return dflt;
        c = moment / area;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }
"""

_CALL_CENTROID = """    {
        double c;
        (void)npc;
        if (!@S@centroid(w, nset, lo, hi, &c)) return dflt;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }"""
_CALL_CENTROID_STORED = """    {
        double area, moment, c;
        npc = @S@pieces(w, nset, lo, hi);
        @S@area_moment(w, npc, &area, &moment);
        if (!(area > 0.0)) return dflt;
        c = moment / area;
        c = c > lo ? c : lo;   /* min(max(c, lo), hi) */
        return c < hi ? c : hi;
    }"""
_CALL_BISECTOR = """    {
        double area, moment;
        npc = @S@pieces(w, nset, lo, hi);
        @S@area_moment(w, npc, &area, &moment);
        if (!(area > 0.0)) return dflt;
        return @S@bisector(w, npc, area, lo, hi);
    }"""
_CALL_MAXIMA = """    npc = @S@pieces(w, nset, lo, hi);
    return @S@maxima(w, npc);"""

_OP_NAMES = {
    "and": {k.AND_MIN: "min", k.AND_PROD: "prod"},
    "or": {k.OR_MAX: "max", k.OR_PROBOR: "probor"},
}


def _gl_tables(kmax: int) -> str:
    """Gauss-Legendre nodes and weights of the kernel (``GL_X``/``GL_W``, rows 1..n
    for the node counts (nset + 3) / 2 that can occur)."""
    n = min(k.MAX_GL, (kmax + 3) // 2)
    gx = _table(np.ascontiguousarray(k.GL_X[:n + 1, :n]), "d")
    gw = _table(np.ascontiguousarray(k.GL_W[:n + 1, :n]), "d")
    return (f"\n#define @S@GLMAX {n}\n/* Gauss-Legendre nodes on [-1, 1] and weights, row "
            "n = n nodes (numpy.polynomial.legendre.leggauss, as the kernel) */\n"
            f"static const double @S@GLX[@S@GLMAX + 1][@S@GLMAX] = {{\n{gx}\n}};\n"
            f"static const double @S@GLW[@S@GLMAX + 1][@S@GLMAX] = {{\n{gw}\n}};\n")


def _rows(a: np.ndarray, fmt: str) -> str:
    """Nested initializer of a 2-D or 3-D table."""
    if a.ndim == 1:
        return "{ " + (c_doubles(a) if fmt == "d" else c_ints(a)) + " }"
    return "{ " + ", ".join(_rows(r, fmt) for r in a) + " }"


def _table(a: np.ndarray, fmt: str, comments: list[str] | None = None) -> str:
    lines = []
    for i, row in enumerate(a):
        c = f"  /* {c_comment(comments[i])} */" if comments else ""
        lines.append("    " + _rows(row, fmt) + ("," if i + 1 < len(a) else "") + c)
    return "\n".join(lines)


def _rule_text(engine: Engine) -> list[str]:
    """One comment per rule: ``e is NB and de is not Z -> f is NVB (weight)``."""
    variables = engine.inputs + engine.outputs
    n_in = len(engine.inputs)

    def clause(vi: int, idx: int) -> str:
        v = variables[vi]
        return f"{v.name} is {'not ' if idx < 0 else ''}{v.terms[abs(idx) - 1].name}"

    out = []
    for rule in engine.rules:
        ante = f" {rule.connective} ".join(clause(i, x) for i, x in enumerate(rule.antecedent)
                                           if x)
        cons = ", ".join(clause(n_in + o, x) for o, x in enumerate(rule.consequent) if x)
        out.append(f"{ante or 'always'} -> {cons or 'nothing'}"
                   + ("" if rule.weight == 1.0 else f" (weight {rule.weight!r})"))
    return out


def _describe(engine: Engine) -> list[str]:
    """One comment per variable: name, range and terms."""
    out = []
    for v in engine.inputs + engine.outputs:
        terms = ", ".join(f"{t.name} = {t.mf_type} {list(t.params)}" for t in v.terms)
        out.append(f"{v.name} [{v.range[0]!r}, {v.range[1]!r}]: {terms}")
    return out


def fis_system_c(engine: Engine, fspec: np.ndarray, ispec: np.ndarray, prefix: str,
                 system: str, label: str) -> str:
    """C text of one system: its tables and ``static void {prefix}_{system}_infer(const
    double *x, double *y)``.  ``fspec``/``ispec`` are the compiled arrays the kernel
    runs (``engine.spec``, or a coupling's ``engine_arrays``)."""
    t = spec_tables(fspec, ispec)
    check_exportable(engine, t)
    rows = max(t.n_rule, 1)
    rule = t.rule if t.n_rule else np.zeros((1, t.n_var), dtype=np.int64)
    tc_has = np.isfinite(t.tcent).astype(np.int64)
    tcent = np.where(np.isfinite(t.tcent), t.tcent, 0.0)
    names = _describe(engine)
    parts = [_SYS_HEAD]
    stored = t.defuzz != k.DEF_CENTROID or t.agg == k.AGG_PROBOR
    if not t.sugeno:
        parts += [_SYS_TCENT, f"#define @S@STORE_PIECES {int(stored)}\n", _SYS_WORK,
                  _SYS_PIECES, _ENVELOPE]
        if stored:
            parts.append(_SYS_STORED)
            if t.agg == k.AGG_PROBOR:
                parts.append(_gl_tables(t.kmax))
            if t.defuzz in (k.DEF_CENTROID, k.DEF_BISECTOR):
                parts.append(_DEFUZZ)
        else:
            parts.append(_CENTROID_DIRECT)
        if t.defuzz == k.DEF_BISECTOR:
            parts.append(_BISECTOR)
        if t.defuzz in (k.DEF_MOM, k.DEF_SOM, k.DEF_LOM):
            parts.append(_MAXIMA)
        call = {k.DEF_CENTROID: _CALL_CENTROID_STORED if stored else _CALL_CENTROID,
                k.DEF_BISECTOR: _CALL_BISECTOR}.get(t.defuzz, _CALL_MAXIMA)
        if t.ruspini:
            parts.append(_RUSPINI)
        parts.append(_OUTPUT_MAMDANI.replace("@DEFUZZ_CALL@", call).replace(
            "@RUSPINI_CALL@", _CALL_RUSPINI if t.ruspini else ""))
    else:
        parts += ["#define @S@STORE_PIECES 0\n", _SYS_WORK, _OUTPUT_SUGENO]
    parts.append(_INFER)
    text = "".join(parts)
    desc = (f"{engine.type}, and = {engine.and_method}, or = {engine.or_method}, "
            f"implication = {engine.implication}, aggregation = {engine.aggregation}, "
            f"defuzzifier = {engine.defuzzifier}, {t.n_rule} rules; {label}")
    stack = stack_bytes(t)
    subs = {
        "@NAME@": c_comment(repr(engine.name)), "@DESC@": c_comment(desc),
        "@OPS@": str(operation_bound(t)), "@STACK@": str(stack),
        "@N_IN@": str(t.n_in), "@N_OUT@": str(t.n_out), "@N_VAR@": str(t.n_var),
        "@TMAX@": str(t.tmax), "@PMAX@": str(t.pmax), "@N_RULE@": str(t.n_rule),
        "@RULE_ROWS@": str(rows), "@KMAX@": str(t.kmax), "@NBP@": str(t.nbp),
        "@NPIECE@": str(t.npiece), "@T0@": str(int(t.nterm[0])),
        "@AND@": str(t.and_op), "@OR@": str(t.or_op), "@IMP@": str(t.imp),
        "@AGG@": str(t.agg), "@DEFUZZ@": str(t.defuzz), "@SUGENO@": str(int(t.sugeno)),
        "@CLAMP@": str(int(t.clamp)),
        "@VAR@": _table(t.var, "d", names), "@NTERM@": c_ints(t.nterm),
        "@KIND@": _table(t.kind, "i"), "@PAR@": _table(t.par, "d"),
        "@RULE@": _table(rule, "i", _rule_text(engine) if t.n_rule else None),
        "@RULEW@": c_doubles(t.rule_w if t.n_rule else [0.0]),
        "@RULEOR@": c_ints(t.rule_or if t.n_rule else [0]),
        "@GROUP@": c_ints(t.groups), "@RLIST@": c_ints(t.rlist if t.n_rule else [0]),
        "@TCENT@": _table(tcent, "d"), "@TCENT_HAS@": _table(tc_has, "i"),
        "@RUSP@": _table(t.rusp, "i"), "@RUSPP@": _table(t.ruspp, "d"),
        "@ANDNAME@": _OP_NAMES["and"][t.and_op], "@ORNAME@": _OP_NAMES["or"][t.or_op],
        "@P3@": "3",
        "@IMPNAME@": engine.implication, "@AGGNAME@": engine.aggregation,
        "@DEFNAME@": engine.defuzzifier,
    }
    for key, val in subs.items():
        text = text.replace(key, val)
    return text.replace("@S@", f"{prefix}_{system}_").replace("@P@", prefix + "_")


def stack_bytes(t: SpecTables) -> int:
    """Size of the evaluator's scratch struct on the stack (bytes, x86-64 C)."""
    rows = max(t.n_rule, 1)
    stored = not t.sugeno and (t.defuzz != k.DEF_CENTROID or t.agg == k.AGG_PROBOR)
    doubles = t.kmax * 8 + t.nbp + t.n_in * (t.tmax + 1) + rows + 4 * (
        t.npiece if stored else t.kmax)
    return 8 * doubles + 4 * (4 * t.kmax + rows + 1)


def input_kinds(tables: SpecTables) -> set[int]:
    """Shape codes used by the inputs."""
    return {int(v) for v in tables.kind[:tables.n_in].ravel() if v}


def is_finite_table(a: np.ndarray) -> bool:
    """Whether every entry is finite (C tables hold finite doubles only)."""
    return bool(np.all(np.isfinite(a)))



