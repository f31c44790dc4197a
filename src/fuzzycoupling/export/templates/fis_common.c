// fis_common.c: the membership functions and helpers every exported fuzzy system of one
// C file shares (fis_c.fis_common_c).  tpl_ becomes the export's prefix; the smooth
// input shapes the systems use are pasted from fis_smooth.c at the two markers.

/* ---- fuzzy inference, shared by every system of this file ------------------------
 * A port of fuzzycoupling.fuzzy.kernel (exact mode), same operation order. */
/* shape codes (MATLAB: trimf, trapmf, gaussmf, ...) and operator codes */
#define tpl_TRI 1
#define tpl_TRAP 2
#define tpl_GAUSS 3
#define tpl_GAUSS2 4
#define tpl_GBELL 5
#define tpl_SIG 6
#define tpl_DSIG 7
#define tpl_PSIG 8
#define tpl_ZMF 9
#define tpl_SMF 10
#define tpl_PIMF 11
#define tpl_CONST 20
#define tpl_LINEAR 21
#define tpl_AND_MIN 0
#define tpl_AND_PROD 1
#define tpl_OR_MAX 0
#define tpl_OR_PROBOR 1
#define tpl_IMP_MIN 0
#define tpl_IMP_PROD 1
#define tpl_AGG_MAX 0
#define tpl_AGG_SUM 1
#define tpl_AGG_PROBOR 2
#define tpl_DEF_CENTROID 0
#define tpl_DEF_BISECTOR 1
#define tpl_DEF_MOM 2
#define tpl_DEF_SOM 3
#define tpl_DEF_LOM 4
#define tpl_DEF_WTAVER 5
#define tpl_DEF_WTSUM 6

/*@ smooth_functions @*/

/* membership degree at x (MATLAB parameter order and boundary conventions) */
static inline double tpl_mf_value(int kind, double p0, double p1, double p2, double p3, double x)
{
    if (kind == tpl_TRI) {
        if (x == p1) return 1.0;
        if (p0 < x && x < p1) return (x - p0) / (p1 - p0);
        if (p1 < x && x < p2) return (p2 - x) / (p2 - p1);
        return 0.0;
    }
    if (kind == tpl_TRAP) {
        double y1, y2;
        if (x < p0 || x > p3) return 0.0;
        y1 = x >= p1 ? 1.0 : (x - p0) / (p1 - p0);
        y2 = x <= p2 ? 1.0 : (p3 - x) / (p3 - p2);
        return y1 < y2 ? y1 : y2;
    }
/*@ smooth_cases @*/
    return 0.0;
}

/* value at x of the linear piece of a triangle/trapezoid that contains m */
static inline double tpl_pl_piece(int kind, double p0, double p1, double p2, double p3, double x,
                          double m)
{
    if (kind == tpl_TRI) {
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
static inline double tpl_set_pl(int kind, const double *p, int neg, double alpha, int imp,
                        double x, double m)
{
    double s = tpl_pl_piece(kind, p[0], p[1], p[2], p[3], x, m);
    if (neg) s = 1.0 - s;
    if (imp == tpl_IMP_MIN) return s > alpha ? alpha : s;
    return alpha * s;
}

/* the implied set at both ends u, v of an elementary interval with midpoint m: the
 * same two values as set_pl(u, m) and set_pl(v, m), with the linear piece found once.
 * *seg / *s_end carry the piece and its value at the end shared with the next
 * interval visited (v when dir > 0, u when dir < 0): on the same piece that value is
 * the same expression of the same doubles, so it is reused, not recomputed. */
static inline void tpl_set_pl2(int kind, const double *p, int neg, double alpha, int imp,
                              double u, double v, double m, int dir, int *seg,
                              double *s_end, double *fu, double *fv)
{
    double su, sv;
    const double p3 = kind == tpl_TRI ? p[2] : p[3];
    int g;
    if (m <= p[0] || m >= p3) {
        *seg = 0;
        su = 0.0;
        sv = 0.0;
    } else if (kind == tpl_TRAP && m >= p[1] && m <= p[2]) {
        *seg = 0;
        su = 1.0;
        sv = 1.0;
    } else {
        /* rising (x - a) / (b - a), a = p0, b = p1; falling (a - x) / (a - b), a the
         * right foot, b the right shoulder */
        const int rising = m < p[1];
        const double fa = rising ? p[0] : p3;
        const double fb = rising ? p[1] : (kind == tpl_TRI ? p[1] : p[2]);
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
    if (imp == tpl_IMP_MIN) {
        *fu = su > alpha ? alpha : su;
        *fv = sv > alpha ? alpha : sv;
    } else {
        *fu = alpha * su;
        *fv = alpha * sv;
    }
}

/* aggregated membership at x using the linear pieces that contain m */
static inline double tpl_agg_piece(double x, double m, int nset, int imp, int agg,
                           const double *alpha, const double (*spar)[4], const int *kind,
                           const int *neg)
{
    double acc = 0.0;
    int j;
    for (j = 0; j < nset; ++j) {
        double v = tpl_set_pl(kind[j], spar[j], neg[j], alpha[j], imp, x, m);
        if (agg == tpl_AGG_MAX) {
            if (v > acc) acc = v;
        } else if (agg == tpl_AGG_SUM) {
            acc += v;
        } else {
            acc = acc + v - acc * v;
        }
    }
    return acc;
}

/* insertion sort of a[0..n-1] (short, nearly sorted runs); at most n*n/2 moves */
static inline void tpl_sort(double *a, int n)
{
    int i, j;
    for (i = 1; i < n; ++i) {
        double v = a[i];
        for (j = i - 1; j >= 0 && a[j] > v; --j) a[j + 1] = a[j];
        a[j + 1] = v;
    }
}

/* add [u, v] to a running length-weighted mean of midpoints */
static inline void tpl_plateau_add(double *total, double *mean, double u, double v)
{
    double w = v - u, mid;
    if (!(w > 0.0)) return;
    *total += w;
    mid = 0.5 * u + 0.5 * v;
    *mean = *mean + (mid - *mean) * (w / *total);
}
