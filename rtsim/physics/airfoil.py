"""Section aerodynamics: table lookup over -180..180 deg and Mach, with dynamic stall.

Dynamic stall is a Leishman-Beddoes-type model reduced to five states per station. The angle of
attack goes through a pressure lag (T_p) to an effective angle alpha_e, then through a
separation lag (T_f) to alpha_f and a moment lag (T_f + T_m) to alpha_m, all in semichords of
travel s = 2 U t / c. Lift is the static table at the separation-lagged angle plus the
attached-flow slope times (alpha_e - alpha_f), drag the table at alpha_f, the pitching moment
the table at alpha_e (attached) or alpha_m (separated). When alpha_e exceeds the static stall
angle a leading-edge vortex builds up lift while the excess of attached over separated lift
grows (decaying over T_v) and, travelling aft over T_vl semichords, moves its centre of pressure
to the trailing edge: the nose-down moment stall. In slow changes everything reduces to the
static tables; in a fast pitch-up the lift overshoots the static maximum, moment stall comes
late and deep, and reattachment lags on the way down.

References: Leishman, J. G. & Beddoes, T. S. (1989), "A semi-empirical model for dynamic
stall", J. AHS 34(3), 3-17 (structure and NACA 0012 time constants T_p 1.7, T_f 3.0, T_v 6,
T_vl 7 semichords; the vortex-lift recursion); Beddoes, T. S. (1978), 34th AHS Forum
(time-delay stall onset); Theodorsen, T. (1935), "General theory of aerodynamic instability and
the mechanism of flutter", NACA Report 496 (the pitch damping).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from rtsim.physics.vec import JIT_INLINE, wrap_pi
from rtsim.physics.vec import KERNEL_JIT as JIT

DS_ALPHA_MAX = math.radians(35.0)  # beyond this the flow is fully separated or reversed
DS_FADE = math.radians(10.0)  # the dynamic part fades out over the last 10 deg
STALL_BLEND = math.radians(2.0)  # width of the blend into the delayed (separated) moment
# quarter-chord pitch damping of thin-airfoil theory, cm = -PITCH_DAMPING q_hat with
# q_hat = theta_dot c / (2 U): Theodorsen's (1935, NACA Report 496) non-circulatory moment about
# the quarter chord of a section pitching about it (a = -1/2), -pi rho b^3 U theta_dot, over
# 1/2 rho U^2 c^2 (b = c / 2) is -(pi / 2) q_hat; Leishman (2006, Principles of Helicopter
# Aerodynamics, ch. 8) writes the same -(pi / 4) q with his q = theta_dot c / U
PITCH_DAMPING = 0.5 * math.pi
# dynamic-stall state row of a station (layout.DS_STATES)
DS_AE, DS_AF, DS_AM, DS_CNV, DS_TAU = 0, 1, 2, 3, 4
# airfoil grid descriptor `afg`: alpha_min (rad), 1/dalpha (1/rad), n_alpha, mach_min, 1/dmach,
# n_mach
AFG_A0, AFG_DA, AFG_NA, AFG_M0, AFG_DM, AFG_NM = 0, 1, 2, 3, 4, 5


@njit(**JIT)
def grid_index(x, x0, inv_dx, n):
    """Cell index and fraction of x on a uniform grid of n nodes, spacing 1/inv_dx (clamped)."""
    s = (x - x0) * inv_dx
    if not s > 0.0:  # also NaN: cell 0 rather than an undefined integer index
        return 0, 0.0
    if s >= n - 1:
        return n - 2, 1.0
    i = int(s)
    return i, s - i


@njit(**JIT_INLINE)
def airfoil_grid(afg):
    """The grid descriptor afg's numbers as a tuple indexed as afg is (AFG_*), the counts as
    integers, for the station loops: read from the array at each station otherwise (the loops'
    stores might alias it, as far as the compiler knows) and converted to integers again."""
    return (afg[AFG_A0], afg[AFG_DA], int(afg[AFG_NA]), afg[AFG_M0], afg[AFG_DM], int(afg[AFG_NM]))


@njit(**JIT_INLINE)
def mach_cell(mach, grid):
    """The Mach cell at Mach number mach (the raveled table af, airfoil.lookup3, and clalpha):
    the offsets in af of its lower and upper Mach rows, the fraction fm, and the indices of its
    rows (as clalpha's columns). The tables have two Mach rows or more
    (rtsim.aircraft.model.resample_airfoil), so both rows exist.

    Offsets and indices are unsigned: numba wraps a negative signed index around the array (a
    compare and a conditional add at every access, twelve per lookup3), an unsigned one not.
    """
    im, fm = grid_index(mach, grid[AFG_M0], grid[AFG_DM], grid[AFG_NM])
    row = np.uint64(3 * grid[AFG_NA])
    lo_u, up_u = np.uint64(im), np.uint64(im + 1)
    return lo_u * row, up_u * row, fm, lo_u, up_u


@njit(**JIT_INLINE)
def stall_angle(clalpha, cell):
    """The static stall angle (rad) in a Mach cell (mach_cell)."""
    fm, lo, up = cell[2], cell[3], cell[4]
    return clalpha[1, lo] + fm * (clalpha[1, up] - clalpha[1, lo])


@njit(**JIT_INLINE)
def lift_slope(clalpha, cell):
    """The attached lift-curve slope (1/rad) in a Mach cell (mach_cell)."""
    fm, lo, up = cell[2], cell[3], cell[4]
    return clalpha[0, lo] + fm * (clalpha[0, up] - clalpha[0, lo])


@njit(**JIT_INLINE)
def _alpha_cell(alpha, grid):
    """Cell of alpha (rad) on the table's alpha grid: its offset in a Mach row (unsigned, see
    mach_cell) and fraction."""
    ia, fa = grid_index(alpha, grid[AFG_A0], grid[AFG_DA], grid[AFG_NA])
    return np.uint64(3 * ia), fa


@njit(**JIT_INLINE)
def lookup(af, k, alpha, cell, grid):
    """Bilinear value of coefficient k (0 cl, 1 cd, 2 cm) at alpha (rad) in a Mach cell
    (mach_cell).

    af is the table raveled from [mach, alpha, coefficient], so the four corners of a cell sit
    at fixed offsets from one base index (no per-access multi-dimensional index arithmetic).
    """
    ia, fa = _alpha_cell(alpha, grid)
    fm = cell[2]
    lo0 = cell[0] + ia + np.uint64(k)
    hi0 = cell[1] + ia + np.uint64(k)
    lo = af[lo0] + fa * (af[lo0 + np.uint64(3)] - af[lo0])
    hi = af[hi0] + fa * (af[hi0 + np.uint64(3)] - af[hi0])
    return lo + fm * (hi - lo)


@njit(**JIT_INLINE)
def lookup3(af, alpha, cell, grid):
    """(cl, cd, cm) at alpha (rad) in a Mach cell (mach_cell), sharing one index computation."""
    ia, fa = _alpha_cell(alpha, grid)
    fm = cell[2]
    b0 = cell[0] + ia
    b1 = cell[1] + ia
    ga, gm = 1.0 - fa, 1.0 - fm
    w00, w01, w10, w11 = gm * ga, gm * fa, fm * ga, fm * fa
    u1, u2, u3, u4, u5 = np.uint64(1), np.uint64(2), np.uint64(3), np.uint64(4), np.uint64(5)
    return (
        w00 * af[b0] + w01 * af[b0 + u3] + w10 * af[b1] + w11 * af[b1 + u3],
        w00 * af[b0 + u1] + w01 * af[b0 + u4] + w10 * af[b1 + u1] + w11 * af[b1 + u4],
        w00 * af[b0 + u2] + w01 * af[b0 + u5] + w10 * af[b1 + u2] + w11 * af[b1 + u5],
    )


@njit(**JIT_INLINE)
def section_coefficients(alpha, mach, ds_rows, j, ds_on, pitch_rate_hat, afg, af, clalpha, tvl):
    """section_coefficients_grid with the grid descriptor afg."""
    return section_coefficients_grid(
        alpha, mach, ds_rows, j, ds_on, pitch_rate_hat, airfoil_grid(afg), af, clalpha, tvl
    )


@njit(**JIT_INLINE)
def section_coefficients_grid(
    alpha, mach, ds_rows, j, ds_on, pitch_rate_hat, grid, af, clalpha, tvl
):
    """(cl, cd, cm) of a section at angle alpha (rad, wrapped) and Mach number.

    ds_rows[j] holds the station's dynamic-stall states (layout.DS_*), indexed element by element
    (a row view would cost an atomic reference count per station); ds_on 0 gives the static
    tables. pitch_rate_hat = theta_dot c / (2 U) adds the quasi-steady pitch damping of
    thin-airfoil theory about the quarter chord, cm = -(pi/2) q_hat (PITCH_DAMPING: Theodorsen
    1935; Leishman 2006, ch. 8, writes it -(pi/4) theta_dot c / U). The leading-edge vortex
    adds its lift and, as it travels aft over T_vl semichords, a nose-down moment -cp(tau) cn_v
    with the centre-of-pressure travel cp = 0.25 (1 - cos(pi tau / T_vl)) (Leishman & Beddoes
    1989). All dynamic parts fade out between 25 and 35 deg so that deep stall and reverse flow
    use the static tables smoothly.
    """
    # the kernels keep no reference counts (vec.KERNEL_JIT), so a table lookup a branch does
    # not need is skipped: the lagged angles' lookups with dynamic stall on only, the separated
    # moment's past stall only (most stations' flow is attached)
    cell = mach_cell(mach, grid)
    cl, cd, cm = lookup3(af, alpha, cell, grid)
    a_abs = abs(alpha)
    w = min(1.0, max(0.0, (DS_ALPHA_MAX - a_abs) / DS_FADE))
    if w == 0.0 or ds_on == 0.0:
        return cl, cd, cm - w * PITCH_DAMPING * pitch_rate_hat
    ae, af_lag, am = ds_rows[j, DS_AE], ds_rows[j, DS_AF], ds_rows[j, DS_AM]
    cnv, tau = ds_rows[j, DS_CNV], ds_rows[j, DS_TAU]
    slope = lift_slope(clalpha, cell)
    stall = stall_angle(clalpha, cell)
    clf, cdf, _ = lookup3(af, af_lag, cell, grid)
    cm_att = lookup(af, 2, ae, cell, grid)
    cl_d = clf + slope * wrap_pi(ae - af_lag) + cnv
    # moment: attached flow follows the pressure-lagged angle; past stall (either angle beyond
    # the static stall angle) the separated-flow moment follows the lagged angle
    beyond = max(abs(ae), abs(am)) - stall
    sep = min(1.0, max(0.0, beyond / STALL_BLEND + 0.5))
    cm_d = cm_att
    if sep != 0.0:
        cm_d = cm_att + sep * (lookup(af, 2, am, cell, grid) - cm_att)
    if tau >= 0.0:
        cp = 0.25 * (1.0 - math.cos(math.pi * min(tau, 2.0 * tvl) / tvl))
        cm_d -= cp * cnv
    cm_d -= PITCH_DAMPING * pitch_rate_hat
    if w == 1.0:
        return cl_d, cdf, cm_d
    return cl + w * (cl_d - cl), cd + w * (cdf - cd), cm + w * (cm_d - cm)


@njit(**JIT)  # not inlined: called past stall only, and inlining it slowed the rigid kernel 40 %
def _vortex_excess(ae, af_lag, slope, cell, grid, af):
    """C_v of Leishman & Beddoes (1989): the attached lift at the pressure-lagged angle minus
    the separated (table) lift at the separation-lagged one, kept only with the sign of alpha
    (beyond stall the separated lift is the smaller)."""
    excess = slope * math.sin(ae) - lookup(af, 0, af_lag, cell, grid)
    return excess if excess * ae > 0.0 else 0.0


@njit(**JIT_INLINE)
def update_stall(ds_rows, j, alpha, speed, mach, chord, dt, tp, tf, tm, tv, tvl, afg, af, clalpha):
    """Advance the dynamic-stall states ds_rows[j] of a station over dt at a held angle alpha
    (in place): stall_step on the row."""
    ae, af_lag, am, cnv, tau = stall_step(
        ds_rows[j, DS_AE], ds_rows[j, DS_AF], ds_rows[j, DS_AM], ds_rows[j, DS_CNV],
        ds_rows[j, DS_TAU], alpha, speed, mach, chord, dt, tp, tf, tm, tv, tvl, afg, af, clalpha,
    )  # fmt: skip
    ds_rows[j, DS_AE] = ae
    ds_rows[j, DS_AF] = af_lag
    ds_rows[j, DS_AM] = am
    ds_rows[j, DS_CNV] = cnv
    ds_rows[j, DS_TAU] = tau


@njit(**JIT_INLINE)
def stall_step(
    ae_prev, af_prev, am_prev, cnv, tau, alpha, speed, mach, chord, dt, tp, tf, tm, tv, tvl,
    afg, af, clalpha,
):  # fmt: skip
    """A station's dynamic-stall states (layout.DS_*) advanced over dt at a held angle alpha:
    returns the new (alpha_e, alpha_f, alpha_m, vortex lift, vortex position).

    The three lagged angles follow exact first-order responses (differences on the circle, so
    reverse flow passes without a jump). Once the pressure-lagged angle exceeds the static stall
    angle a leading-edge vortex forms and travels aft (tau, semichords). Its lift is fed by the
    growth of C_v, the excess of the attached lift over the separated (table) lift, and decays
    over T_v: C_N^v(n) = C_N^v(n-1) E + [C_v(n) - C_v(n-1)] E^(1/2), E = exp(-ds / T_v)
    (Leishman & Beddoes 1989; the same recursion is OpenFAST AeroDyn's UnsteadyAero, Get_Cn_v
    in github OpenFAST/openfast modules/aerodyn/src/UnsteadyAero.f90). The vortex is the
    vorticity shed while the excess grows: a steady excess sheds none, and a shrinking one
    sheds no opposite vortex (fed only while C_v grows in the sense of alpha). Past T_vl it has
    left the chord and its lift decays twice as fast; back below stall the vortex is gone.
    References: Leishman, J. G. & Beddoes, T. S. (1989), J. AHS 34(3), eq. for C_v and C_N^v.
    """
    # the states come in and go out as numbers (the caller reads and writes its own array)
    s, ep, ef, em = stall_lags(speed, chord, dt, tp, tf, tm)
    return stall_advance(
        ae_prev, af_prev, am_prev, cnv, tau, alpha, s, ep, ef, em, mach, tv, tvl,
        airfoil_grid(afg), af, clalpha,
    )  # fmt: skip


@njit(**JIT_INLINE)
def semichords(speed, chord, dt):
    """Semichords travelled at speed (m/s) over dt (s): 2 U dt / c."""
    return 2.0 * speed * dt / chord


@njit(**JIT_INLINE)
def stall_lags(speed, chord, dt, tp, tf, tm):
    """Semichords travelled at speed (m/s) over dt (s) and the pressure, separation and moment
    lags' decay factors over them: (s, E_p, E_f, E_m), E = exp(-s / T)."""
    s = semichords(speed, chord, dt)
    ep = math.exp(-s / tp)
    ef = math.exp(-s / tf)
    em = ef if tm == 0.0 else math.exp(-s / (tf + tm))
    return s, ep, ef, em


@njit(**JIT_INLINE)
def stall_advance(
    ae_prev, af_prev, am_prev, cnv, tau, alpha, s, ep, ef, em, mach, tv, tvl, grid, af, clalpha
):
    """stall_step from the semichords s and the lag factors of stall_lags (grid:
    airfoil_grid)."""
    ae = wrap_pi(alpha + wrap_pi(ae_prev - alpha) * ep)
    af_lag = wrap_pi(ae + wrap_pi(af_prev - ae) * ef)
    am = wrap_pi(ae + wrap_pi(am_prev - ae) * em)
    cell = mach_cell(mach, grid)
    stall = stall_angle(clalpha, cell)
    if abs(ae) > stall and abs(alpha) < DS_ALPHA_MAX:
        tau = s if tau < 0.0 else tau + s
        slope = lift_slope(clalpha, cell)
        growth = _vortex_excess(ae, af_lag, slope, cell, grid, af) - _vortex_excess(
            ae_prev, af_prev, slope, cell, grid, af
        )
        if tau <= tvl:
            ev = math.exp(-s / tv)
            cnv *= ev
            if growth * ae > 0.0:
                cnv += growth * math.sqrt(ev)
        else:
            cnv *= math.exp(-2.0 * s / tv)
    else:
        tau = -1.0
        if cnv != 0.0:
            cnv *= math.exp(-2.0 * s / tv)
            if abs(cnv) < 1e-12:
                cnv = 0.0  # gone: stop decaying a denormal
    return ae, af_lag, am, cnv, tau
