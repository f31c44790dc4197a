"""Absolute stability of the haptic two-port (Llewellyn's criterion; Adams & Hannaford,
1999).

A linear two-port with immittance parameters p (impedance z, hybrid h, inverse hybrid
g, ...) is absolutely stable, i.e. stable for every passive operator and every passive
VE, iff at every frequency up to Nyquist::

    Re p11 >= 0,   Re p22 >= 0,   2 Re p11 Re p22 >= |p12 p21| + Re(p12 p21).

Whether a network is absolutely stable does not depend on the form chosen, only the
slack's units do; each causality below uses the form whose inputs are what its ports
are driven by.

Ports and the sampled coupling
------------------------------
Port 1 is the operator (force F_h, velocity V_h), port 2 the VE (force F_e, velocity
V_e; power into the network −F_e V_e).  The device is continuous,
``Z_d(jω) = jωM + b + k/(jω)``.  The coupling's eq. (3), ``C(z)`` (force per
displacement error), sees the two positions differently:

* the device's angle is sampled and the force held, so from the device it is the
  sampled impedance ``Z_c = C(z)·T/(z − 1)``, whose real part is Colgate & Schenkel's
  (1997) passivity term; for a spring-damper ``C = K + B(1 − z⁻¹)/T``,
  ``Re Z_c = −K·T/2 + B cos ωT``;
* the VE is discrete; its port velocity is the backward difference of its position,
  ``V_e = (1 − z⁻¹)/T · X_e`` (the difference eq. (3) uses), so from the VE it is
  ``Z_e = C(z)·T z/(z − 1) = z Z_c``; for a spring-damper ``Re Z_e = K·T/2 + B``.
  A *passive VE* is one with ``Re[V_e/F_e](e^{jωT}) >= 0`` in this pairing (e.g. a
  backward-Euler virtual mass).

Impedance causality (the coupling's force acts on the device and, reversed, on the
VE, which returns its motion): ``F_h = Z_d V_h + F_e``, ``F_e = Z_c V_h − Z_e V_e``.
Hybrid parameters, inputs (V_h, F_e), outputs (F_h, −V_e)::

    h = [[Z_d, 1], [−z⁻¹, 1/Z_e]],   h12 h21 = −e^{−jωT}

so the slack is ``2 b Re Z_e / |Z_e|² − (1 − cos ωT)``; for a spring-damper it is
>= 0 at every ω below Nyquist iff ``b >= K·T/2 + B``: the coupling must be a
passive wall on the device (tests derive this by hand).

Admittance causality (the paper's Fig. 1-2: the measured force goes to the VE,
``f_r = f_h``, and the coupling drives the device toward the VE's motion).  The force
reaches the VE through the VE's own dynamics, a mass-damper ``Z_p = m_p(z − 1)/T +
b_p`` integrated as the simulator integrates ``Wall``/``FreeMass`` (Adams & Hannaford's
admittance-display coupling; port 2 is then the contact of that proxy with the rest
of the VE): ``Z_p V_e = F_h − F_e``, ``(Z_d + Z_c) V_h = F_h + Z_e V_e``.  Inverse
hybrid parameters, inputs (F_h, −V_e), outputs (V_h, F_e)::

    g = [[1/(Z_d + Z_c), −Z_e/(Z_d + Z_c)], [1, Z_p]]

``Re g11 >= 0`` is Colgate's condition again (the device held at the reference);
``Re g22 = b_p − m_p(1 − cos ωT)/T``; and a large enough proxy damping makes the
third condition hold.  With no proxy (``m_p = b_p = 0``, the measured force fed
straight to a VE port) ``g22 = 0`` and the network is at best marginally absolutely
stable: a lossless operator and a lossless VE can always be found that put a pole on
the unit circle, whatever the coupling's gains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fuzzycoupling.coupling import PIDCoupling, VirtualCouplingDesign, adams_hannaford_design
from fuzzycoupling.models import CAUSALITIES, LinearPlant
from fuzzycoupling.validate import check_choice, check_real, invalid

__all__ = ["ImmittanceMatrix", "LlewellynResult", "adams_hannaford_admittance",
           "haptic_two_port", "llewellyn", "nyquist_grid", "plot_llewellyn"]

Complex = NDArray[np.complex128]
Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class ImmittanceMatrix:
    """Frequency responses of a two-port's immittance parameters at ``omega`` (rad/s);
    ``kind`` names the form ("z", "h", "g", ...)."""

    omega: Array
    p11: Complex
    p12: Complex
    p21: Complex
    p22: Complex
    kind: str = "z"


@dataclass(frozen=True, eq=False)
class LlewellynResult:
    """Llewellyn's criterion over frequency.

    ``margin`` is the worst-case slack of the third condition,
    ``min_ω [2 Re p11 Re p22 − |p12 p21| − Re(p12 p21)]`` (units of p²), at
    ``omega_worst``; ``min_re_p11`` / ``min_re_p22`` the worst real parts and where
    they occur.  ``absolutely_stable`` iff all three are >= ``−tolerance``.
    """

    absolutely_stable: bool
    margin: float
    omega_worst: float
    min_re_p11: float
    omega_p11: float
    min_re_p22: float
    omega_p22: float
    omega: Array
    slack: Array
    matrix: ImmittanceMatrix


def llewellyn(p: ImmittanceMatrix, *, tolerance: float = 1e-12) -> LlewellynResult:
    """Apply Llewellyn's absolute-stability criterion to ``p``.

    ``tolerance`` absorbs round-off on a network that sits exactly on a boundary
    (relative to the largest |p| seen).
    """
    r11, r22 = p.p11.real, p.p22.real
    prod = p.p12 * p.p21
    slack = 2.0 * r11 * r22 - np.abs(prod) - prod.real
    scale = max(1.0, float(np.max(np.abs(np.concatenate([p.p11, p.p22, prod])))))
    i, j, k = int(np.argmin(slack)), int(np.argmin(r11)), int(np.argmin(r22))
    tol = tolerance * scale  # real parts; the slack is in units of p², tol·scale
    ok = bool(slack[i] >= -tol * scale and r11[j] >= -tol and r22[k] >= -tol)
    return LlewellynResult(absolutely_stable=ok, margin=float(slack[i]),
                           omega_worst=float(p.omega[i]), min_re_p11=float(r11[j]),
                           omega_p11=float(p.omega[j]), min_re_p22=float(r22[k]),
                           omega_p22=float(p.omega[k]), omega=p.omega, slack=slack,
                           matrix=p)


def _fresp(sys: object, omega: Array) -> Complex:
    import control

    resp = control.frequency_response(sys, omega)
    out: Complex = np.asarray(resp.complex, dtype=np.complex128).reshape(-1)
    return out


def nyquist_grid(period: float, n: int = 2000) -> Array:
    """Log-spaced frequencies (rad/s) from 1e-3 of Nyquist up to just below it."""
    wn = np.pi / period
    out: Array = np.geomspace(1e-3 * wn, wn * (1.0 - 1e-9), n)
    return out


def haptic_two_port(plant: LinearPlant, coupling: PIDCoupling, *,
                    causality: str = "impedance", proxy_mass: float = 0.0,
                    proxy_damping: float = 0.0,
                    omega: Array | None = None) -> ImmittanceMatrix:
    """The device-plus-coupling two-port (see the module docstring for the model).

    Parameters
    ----------
    plant
        The device's linear part (``Device.plant(...)``), M (kg·m²), b (N·m·s/rad),
        k (N·m/rad).
    coupling
        Eq. (3) of the paper (a spring-damper is ``PIDCoupling(K, B, 0, T)``).
    causality
        ``"impedance"`` (h-parameters) or ``"admittance"`` (g-parameters).
    proxy_mass, proxy_damping
        Admittance causality only: the VE's own mass m_p (kg·m²) and damping b_p
        (N·m·s/rad) through which the measured force acts (0, 0: fed straight to the
        VE port).
    omega
        Frequencies (rad/s), default :func:`nyquist_grid` of the coupling's period.
    """
    import control

    kind = check_choice("causality", causality, CAUSALITIES)
    check_real("inertia", plant.inertia, positive=True)
    m_p = check_real("proxy_mass", proxy_mass, nonnegative=True)
    b_p = check_real("proxy_damping", proxy_damping, nonnegative=True)
    if kind == "impedance" and (m_p or b_p):
        raise invalid("(proxy_mass, proxy_damping)", (proxy_mass, proxy_damping),
                      "(0, 0) unless causality='admittance'")
    T = coupling.T
    w = nyquist_grid(T) if omega is None else np.asarray(omega, dtype=float)
    jw = (1j * w).astype(np.complex128)
    with np.errstate(divide="ignore"):
        Zd: Complex = jw * plant.inertia + plant.damping
        if plant.stiffness:
            Zd = Zd + plant.stiffness / jw
    C = _fresp(coupling.to_transfer_function(), w)
    z: Complex = np.exp(1j * w * T)
    Zc: Complex = C * _fresp(control.tf([T], [1.0, -1.0], dt=T), w)      # C·T/(z − 1)
    Ze: Complex = C * _fresp(control.tf([T, 0.0], [1.0, -1.0], dt=T), w)  # C·T z/(z − 1)
    if kind == "impedance":
        h12: Complex = np.ones_like(Zd)
        h21: Complex = -1.0 / z
        h22: Complex = 1.0 / Ze
        return ImmittanceMatrix(w, Zd, h12, h21, h22, kind="h")
    Zs: Complex = Zd + Zc
    Zp: Complex = m_p * (z - 1.0) / T + b_p + 0j
    g11: Complex = 1.0 / Zs
    g12: Complex = -Ze / Zs
    return ImmittanceMatrix(w, g11, g12, np.ones_like(Zs), Zp, kind="g")


def adams_hannaford_admittance(plant: LinearPlant, T: float, *, margin: float = 0.9,
                               proxy_mass: float | None = None,
                               rtol: float = 1e-3) -> VirtualCouplingDesign:
    """Adams and Hannaford's admittance-display design: the coupling of
    :func:`~fuzzycoupling.coupling.adams_hannaford_design` and the proxy (VE mass
    ``m_p``, default the device's mass M, and damping ``b_p``) through which the
    measured force acts, with ``b_p`` the smallest damping (to ``rtol``, rounded up)
    that makes the whole two-port absolutely stable by Llewellyn's criterion on the
    :func:`nyquist_grid` (bisection on a log scale; Re g₂₂ >= 0 alone needs
    b_p >= 2·m_p/T, the search starts there).  Raises ValueError if no b_p up to
    10⁶·(2·m_p/T) does.
    """
    d = adams_hannaford_design(plant.inertia, plant.damping, T, margin=margin)
    m_p = plant.inertia if proxy_mass is None else check_real("proxy_mass", proxy_mass,
                                                              positive=True)
    coupling = PIDCoupling(d.K, d.B, 0.0, T)

    def stable(b_p: float) -> bool:
        net = haptic_two_port(plant, coupling, causality="admittance", proxy_mass=m_p,
                              proxy_damping=b_p)
        return llewellyn(net).absolutely_stable

    lo = 2.0 * m_p / T
    if stable(lo):
        hi = lo
    else:
        hi = lo
        while not stable(hi):
            hi *= 10.0
            if hi > 1e6 * lo:
                raise ValueError(f"adams_hannaford_admittance: no proxy damping up to "
                                 f"{hi:.3g} N·m·s/rad makes the two-port absolutely stable")
        lo = hi / 10.0
        while hi / lo > 1.0 + rtol:
            mid = math.sqrt(lo * hi)
            lo, hi = (lo, mid) if stable(mid) else (mid, hi)
    return VirtualCouplingDesign(d.K, d.B, m_p, hi, margin,
                                 d.rule + "; admittance proxy m_p, smallest b_p that is "
                                 "absolutely stable (Llewellyn, bisection)")


def plot_llewellyn(result: LlewellynResult, path: str | None = None) -> object:
    """Plot Re p11, Re p22 and the slack of the third condition against frequency;
    saves a PNG to ``path`` if given; returns the matplotlib figure (Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = result.matrix
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(6.4, 6.4))
    rows = ((p.p11.real, f"Re {p.kind}11"), (p.p22.real, f"Re {p.kind}22"),
            (result.slack, "2Re p11 Re p22 − |p12p21| − Re p12p21"))
    for ax, (y, label) in zip(axes, rows, strict=True):
        ax.semilogx(p.omega, y)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel(label, fontsize=8)
    axes[2].axvline(result.omega_worst, color="r", ls="--", lw=0.8)
    axes[2].set_xlabel("ω (rad/s)")
    verdict = "absolutely stable" if result.absolutely_stable else "not absolutely stable"
    axes[0].set_title(f"Llewellyn ({p.kind}): {verdict}; worst margin {result.margin:.3g} "
                      f"at ω = {result.omega_worst:.3g} rad/s", fontsize=9)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=100)
    return fig
