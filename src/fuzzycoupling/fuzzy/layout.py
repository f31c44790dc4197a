"""The numbers a compiled system is written in: shape, operator and piece codes, and
the slots of the ``ispec`` header (``docs/kernel.md`` describes the layout)."""

from __future__ import annotations

# Membership shape codes (MATLAB names in comments).
TRI = 1  # trimf
TRAP = 2  # trapmf
GAUSS = 3  # gaussmf
GAUSS2 = 4  # gauss2mf
GBELL = 5  # gbellmf
SIG = 6  # sigmf
DSIG = 7  # dsigmf
PSIG = 8  # psigmf
ZMF = 9  # zmf
SMF = 10  # smf
PIMF = 11  # pimf
CONST = 20  # Sugeno constant
LINEAR = 21  # Sugeno linear

# Operator codes.
AND_MIN, AND_PROD = 0, 1
OR_MAX, OR_PROBOR = 0, 1
IMP_MIN, IMP_PROD = 0, 1
AGG_MAX, AGG_SUM, AGG_PROBOR = 0, 1, 2
DEF_CENTROID, DEF_BISECTOR, DEF_MOM, DEF_SOM, DEF_LOM, DEF_WTAVER, DEF_WTSUM = range(7)
TYPE_MAMDANI, TYPE_SUGENO = 0, 1

# ``ispec`` header layout (int64).  A compiled system is two flat arrays, ``fspec``
# (float64) and ``ispec`` (int64), and its scratch space two more, ``fwork`` and
# ``iwork``: numba reference-counts every array argument of every call, so the kernel
# takes four arrays, not one per table.
H_NIN, H_NOUT, H_NVAR, H_TMAX, H_PMAX, H_KMAX = range(6)
H_AND, H_OR, H_IMP, H_AGG, H_DEFUZZ, H_TYPE, H_MATLAB, H_NSAMP, H_CLAMP = range(6, 15)
H_ONEPASS = 15  # 1: the one-pass centroid where it applies; 0: always the general path
# offsets of the tables in ispec / fspec
H_NTERM, H_KIND, H_RULE, H_RULEOR = 16, 17, 18, 19
H_VAR, H_PAR, H_RULEW = 20, 21, 22
# rule groups by the first input's term (for skipping rules that cannot fire), each
# output term's full-set centroid, and each AND rule's membership columns
H_RGRP, H_RLIST, H_TCENT, H_RCOL = 23, 24, 25, 26
# work layout: offsets in fwork / iwork, and their sizes
H_NBP = 27
H_WSPAR, H_WFU, H_WFV, H_WBP, H_WPC, H_WMU, H_WXIN, H_WFIRED = range(28, 36)
H_IFIRED, H_FWORK, H_IWORK = 36, 37, 38
# one-pass work: each set's breakpoints (6 per set), its cached end value, the
# pieces of one interval; iwork: each set's breakpoint count, merge cursor, linear
# piece on the last interval, and the list of sets on an interval (the general
# path's envelope uses it too)
H_WPTS, H_WSC, H_WBUF, H_INPTS, H_ICUR, H_ISEG, H_IACT = range(39, 46)
# Ruspini path (:func:`ruspini_centroid`): 1 where it applies and is switched on; the
# ispec table of each output's flag (0: not on the path; else 1 + the index of its
# first peak >= 0) and each term's position in its partition, the
# fspec table of each output's sorted peaks, and the fwork levels of one output
H_RUSPINI, H_RUSP, H_RUSPP, H_WRUSP = range(46, 50)
# fused grid front end (:func:`_fire_grid`): 1 where it applies and is switched on; the
# ispec table (per input its term count and its terms in support order, then the rule
# of each pair of terms) and the fspec table (per input its terms' support starts)
H_GRID, H_GRIDI, H_GRIDF = range(50, 53)
HEADER = 53

# Piece kinds: a row ``(u, v, f(u), f(v), kind)`` of the general path's pieces.
PIECE_LINEAR, PIECE_POLY, PIECE_SMOOTH = 0, 1, 2
