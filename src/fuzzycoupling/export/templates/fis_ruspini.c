// fis_ruspini.c: the closed-form centroid of a Ruspini partition of triangles
// (kernel.ruspini_interval / ruspini_centroid).

/* area and first moment in s of max(A, B): A the inner set (level a), B the outer (b);
 * four pieces (0, k), (k, c), (c, e), (e, 1), some of zero width, no branch on data */
static void tpl_sys_rusp_interval(double a, double b, double *area, double *mom)
{
    double c, gc, k, e, h1, h2, h3;
    int case1, case2;
    if (tpl_sys_IMP == tpl_IMP_PROD) {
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
static void tpl_sys_rusp_centroid(const tpl_sys_work *w, int nset, int o, double *area, double *moment)
{
    const int n = tpl_sys_NTERM[tpl_sys_N_IN + o], iz = tpl_sys_RUSP[o][0] - 1;
    const double *pk = tpl_sys_RUSPP[o];
    double lv[tpl_sys_TMAX], ar = 0.0, mr = 0.0, al = 0.0, ml = 0.0, a0, m0;
    int j, kk, k0, k1, kmin = n, kmax = -1;
    for (kk = 0; kk < n; ++kk) lv[kk] = 0.0;
    for (j = 0; j < nset; ++j) {
        kk = tpl_sys_RUSP[o][1 + w->term[j]];
        lv[kk] = w->alpha[j];
        kmin = kk < kmin ? kk : kmin;
        kmax = kk > kmax ? kk : kmax;
    }
    k0 = kmin - 1 > iz ? kmin - 1 : iz;
    k1 = kmax + 1 < n - 1 ? kmax + 1 : n - 1;
    for (kk = k0; kk < k1; ++kk) {
        double u = pk[kk], wd = pk[kk + 1] - u;
        tpl_sys_rusp_interval(lv[kk], lv[kk + 1], &a0, &m0);
        ar += wd * a0;
        mr += wd * (u * a0 + wd * m0);
    }
    k0 = kmax + 1 < iz ? kmax + 1 : iz;
    k1 = kmin - 1 > 0 ? kmin - 1 : 0;
    for (kk = k0; kk > k1; --kk) {
        double u = pk[kk], wd = u - pk[kk - 1];
        tpl_sys_rusp_interval(lv[kk], lv[kk - 1], &a0, &m0);
        al += wd * a0;
        ml -= wd * (-u * a0 + wd * m0);
    }
    *area = al + ar;
    *moment = ml + mr;
}
