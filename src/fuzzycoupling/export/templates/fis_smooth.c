// fis_smooth.c: smooth input membership shapes, pasted into fis_common.c only when a
// system uses them.  Sections: sig (sigmf, dsigmf, psigmf), zs (zmf, smf, pimf), and one
// case of tpl_mf_value per shape; the function around the cases exists only here, so
// that a compiler checks them in this file (tests/export/test_c_templates.py).
/*@ section sig @*/

static inline double tpl_sig(double a, double c, double x)
{
    return 1.0 / (1.0 + exp(-a * (x - c)));
}
/*@ section zs @*/

static inline double tpl_zmf(double a, double b, double x)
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

static inline double tpl_smf(double a, double b, double x)
{
    double t;
    if (a >= b) return x >= 0.5 * (a + b) ? 1.0 : 0.0;
    if (x <= a) return 0.0;
    if (x <= 0.5 * (a + b)) { t = (x - a) / (b - a); t = 2.0 * t * t; return t < 1.0 ? t : 1.0; }
    if (x <= b) { t = (x - b) / (b - a); t = 1.0 - 2.0 * t * t; return t > 0.0 ? t : 0.0; }
    return 1.0;
}
/*@ end @*/

static inline double tpl_mf_smooth(int kind, double p0, double p1, double p2, double p3,
                                   double x)
{
/*@ section GAUSS @*/
    if (kind == tpl_GAUSS) { double z = (x - p1) / p0; return exp(-0.5 * z * z); }
/*@ section GAUSS2 @*/
    if (kind == tpl_GAUSS2) {
        double y1 = 1.0, y2 = 1.0, z;
        if (x <= p1) { z = (x - p1) / p0; y1 = exp(-0.5 * z * z); }
        if (x >= p3) { z = (x - p3) / p2; y2 = exp(-0.5 * z * z); }
        return y1 * y2;
    }
/*@ section GBELL @*/
    if (kind == tpl_GBELL) {
        double z = fabs((x - p2) / p0);
        return 1.0 / (1.0 + pow(z, 2.0 * p1));
    }
/*@ section SIG @*/
    if (kind == tpl_SIG) return tpl_sig(p0, p1, x);
/*@ section DSIG @*/
    if (kind == tpl_DSIG) return fabs(tpl_sig(p0, p1, x) - tpl_sig(p2, p3, x));
/*@ section PSIG @*/
    if (kind == tpl_PSIG) return tpl_sig(p0, p1, x) * tpl_sig(p2, p3, x);
/*@ section ZMF @*/
    if (kind == tpl_ZMF) return tpl_zmf(p0, p1, x);
/*@ section SMF @*/
    if (kind == tpl_SMF) return tpl_smf(p0, p1, x);
/*@ section PIMF @*/
    if (kind == tpl_PIMF) return tpl_smf(p0, p1, x) * tpl_zmf(p2, p3, x);
/*@ end @*/
    return 0.0;
}
