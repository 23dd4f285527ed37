"""The whole aircraft: state derivative of the coupled rotor-fuselage system, and the integrator.

Each evaluation solves the body's six equations (fuselage rigid body about the aircraft CG O)
together with every blade's three hinge equations: blade accelerations are affine in the body
accelerations x = [a_O; alpha] (see rotor.py), so the blade inertial loads are condensed into a
6x6 system, solved, and back-substituted; the blades' summed affine loads on the hub, taken at
the solved accelerations, are the hub force and moment (outputs O_HUB_*, shaft axes) from which
component_loads.py takes the shaft bending. Integration is fixed-step RK4 with the controls held
over a frame; the dynamic-stall lags advance once per substep with the exact exponential.

Model bundle ``mdl`` (all numpy arrays, built by rtsim.aircraft.model):
    (p, stn, afg, af, clalpha, fus_a, fus_b, fus, st_tab, fin_tab, sched, elastic,
     itf_tables, stabilator_flow, tail_flow)
with ``elastic`` the packed fixed-interface modes of rtsim/aircraft/elastic.py (no rows for
rigid blades).
Workspace bundle ``ws``: (blade_aff, m6, r6, k1, k2, k3, k4, xtmp, alpha_st, speed_st,
modal_forces[nb, NE], station_scratch[nb, 3 NST])

Elastic blades: each blade's modal equations join its hinge equations before the condensation
(``_elastic_condense``), so the blade's hinge accelerations stay affine in the body
accelerations and the 6x6 body solve is unchanged; the modal accelerations follow by
back-substitution. The elastic modes' own inertial loads on the hub (their shear) and their
forcing by the hub's acceleration and gravity are not modelled (see docs/elastic-blades.md).

References: Featherstone, R. (2008), Rigid Body Dynamics Algorithms (condensation of attached
bodies onto a base); Stevens, B. L. & Lewis, F. L. (2003), Aircraft Control and Simulation,
ch. 1 (quaternion kinematics); Press et al., Numerical Recipes (RK4).
"""

from __future__ import annotations

import math

from numba import njit

from rtsim.physics import layout as L
from rtsim.physics import vec as V
from rtsim.physics.airfoil import (
    DS_AE,
    DS_AF,
    DS_AM,
    DS_CNV,
    DS_TAU,
    airfoil_grid,
    semichords,
    stall_advance,
    stall_lags,
)
from rtsim.physics.airframe import (
    _at,
    _bracket,
    downwash_fade,
    fuselage,
    interference_factor,
    stabilator_incidence,
    surface_axes,
    surface_loads,
    surface_normal0,
)
from rtsim.physics.atmosphere import RHO0_KG_M3, isa
from rtsim.physics.component_loads import substep_component_loads
from rtsim.physics.inflow import pitt_peters
from rtsim.physics.rotor import (
    EL_DAMP,
    EL_KER,
    EL_MER,
    EL_OMEGA,
    EL_ROOT,
    blade_airloads,
    blade_azimuth,
    blade_inertia,
    blade_span_frames,
    elastic_root,
    lag_damper,
    shaft_to_body,
    swash_pitch_cs,
)
from rtsim.physics.tail_rotor import tail_rotor, thrust_axis
from rtsim.physics.vec import JIT_INLINE
from rtsim.physics.vec import KERNEL_JIT as JIT

IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
QUAT_GAIN = 1.0  # 1/s, pulls |q| back to 1 without touching the motion
MS_TO_KT = 1.0 / 0.514444
# per-blade affine record in ws[0][b]: shaft torque tau0, tau_x[6] (7 numbers), then
# q_dd = g0 + Ga a + Galpha alpha: g0[3], Ga[9], Gal[9]
AFF_TAU, AFF_G0, AFF_GA, AFF_GAL, AFF_N = 0, 7, 10, 19, 28


@njit(**JIT)
def quat_dcm(q0, q1, q2, q3):
    """Body-to-NED rotation matrix (9-tuple) of a unit quaternion (w, x, y, z)."""
    return (
        q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
        2.0 * (q1 * q2 - q0 * q3),
        2.0 * (q1 * q3 + q0 * q2),
        2.0 * (q1 * q2 + q0 * q3),
        q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
        2.0 * (q2 * q3 - q0 * q1),
        2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q2 * q3 + q0 * q1),
        q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
    )


@njit(**JIT)
def _add_vec(r6, r0, v, s):
    for i in range(3):
        r6[r0 + i] += s * v[i]


@njit(**JIT)
def _solve6(m, r):
    """Solve m y = r in place (r becomes y); Gaussian elimination with partial pivoting."""
    n = 6
    for k in range(n):
        piv = k
        big = abs(m[k, k])
        for i in range(k + 1, n):
            if abs(m[i, k]) > big:
                big = abs(m[i, k])
                piv = i
        if piv != k:
            for j in range(n):
                tmp = m[k, j]
                m[k, j] = m[piv, j]
                m[piv, j] = tmp
            tmp = r[k]
            r[k] = r[piv]
            r[piv] = tmp
        inv = 1.0 / m[k, k]
        for i in range(k + 1, n):
            f = m[i, k] * inv
            if f != 0.0:
                for j in range(k, n):
                    m[i, j] -= f * m[k, j]
                r[i] -= f * r[k]
    for k in range(n - 1, -1, -1):
        acc = r[k]
        for j in range(k + 1, n):
            acc -= m[k, j] * r[j]
        r[k] = acc / m[k, k]


@njit(**JIT)
def _mat_scale(a, s):
    return (
        a[0] * s,
        a[1] * s,
        a[2] * s,
        a[3] * s,
        a[4] * s,
        a[5] * s,
        a[6] * s,
        a[7] * s,
        a[8] * s,
    )


@njit(**JIT)
def _mat_add(a, b):
    return (
        a[0] + b[0],
        a[1] + b[1],
        a[2] + b[2],
        a[3] + b[3],
        a[4] + b[4],
        a[5] + b[5],
        a[6] + b[6],
        a[7] + b[7],
        a[8] + b[8],
    )


@njit(**JIT)
def _eye_plus(a):
    """I + a (9-tuple), the identity's zeros not added."""
    return (1.0 + a[0], a[1], a[2], a[3], 1.0 + a[4], a[5], a[6], a[7], 1.0 + a[8])


@njit(**JIT)
def _plus_skew(a, s):
    """a + s for a cross-product matrix s (9-tuples), its zero diagonal not added."""
    return (
        a[0], a[1] + s[1], a[2] + s[2],
        a[3] + s[3], a[4], a[5] + s[5],
        a[6] + s[6], a[7] + s[7], a[8],
    )  # fmt: skip


@njit(**JIT)
def _skew_vec(s, v):
    """s v for a cross-product matrix s (9-tuple), its zero diagonal not multiplied."""
    return (s[1] * v[1] + s[2] * v[2], s[3] * v[0] + s[5] * v[2], s[6] * v[0] + s[7] * v[1])


@njit(**JIT)
def _mat9(aff, b, start):
    """The 3x3 matrix (9-tuple) stored at aff[b, start:start + 9]."""
    return (
        aff[b, start], aff[b, start + 1], aff[b, start + 2],
        aff[b, start + 3], aff[b, start + 4], aff[b, start + 5],
        aff[b, start + 6], aff[b, start + 7], aff[b, start + 8],
    )  # fmt: skip


@njit(**JIT)
def _row_times_mat(v, a):
    """v^T a (3-vector)."""
    return V.matTvec(a, v)


@njit(**JIT)
def _elastic_mass(el, ne, m_rr):
    """The hinge mass matrix m_rr (9-tuple) condensed with blade's elastic modes,
    M_rr - M_er^T M_er (_elastic_condense; it needs no airload, so the blade's inertia is
    condensed before its airloads are summed)."""
    s00 = s01 = s02 = s11 = s12 = s22 = 0.0  # sum over modes of M_er^T M_er
    for k in range(ne):
        me0, me1, me2 = el[k, EL_MER], el[k, EL_MER + 1], el[k, EL_MER + 2]
        s00 += me0 * me0
        s01 += me0 * me1
        s02 += me0 * me2
        s11 += me1 * me1
        s12 += me1 * me2
        s22 += me2 * me2
    return (
        m_rr[0] - s00, m_rr[1] - s01, m_rr[2] - s02,
        m_rr[3] - s01, m_rr[4] - s11, m_rr[5] - s12,
        m_rr[6] - s02, m_rr[7] - s12, m_rr[8] - s22,
    )  # fmt: skip


@njit(**JIT)
def _elastic_condense(el, x, xo, ne, q_r, gq, b, tau):
    """Eliminate blade b's elastic accelerations from its hinge moments.

    tau: the hinge spring, damper and pitch-link moments (N m, of the total hinge angles); each
    mode takes its share through its root angles. The modal equations
    q_e'' + C q_e' + W^2 q_e + M_er q_r'' + K_er q_r = Q (rtsim/aircraft/elastic.py) give
    q_e'' = F_e - M_er q_r'' with F_e the known part; the hinge equations gain
    -M_er^T q_e'' - K_er^T q_e. Returns the condensed moments tau - K_er^T q_e - M_er^T F_e
    (the mass matrix's part, M_rr - M_er^T M_er, is _elastic_mass) and leaves F_e in gq[b]
    (the modal forces of the blade's airloads on entry) for the back-substitution once q_r''
    is known (assembly.derivative). M_er is zero for the mass-orthogonal modes the model
    builds; it is kept for generality.
    """
    t0, t1, t2 = tau[0], tau[1], tau[2]
    for k in range(ne):
        q = x[xo + k]
        qd = x[xo + ne + k]
        om = el[k, EL_OMEGA]
        me0, me1, me2 = el[k, EL_MER], el[k, EL_MER + 1], el[k, EL_MER + 2]
        ke0, ke1, ke2 = el[k, EL_KER], el[k, EL_KER + 1], el[k, EL_KER + 2]
        f_e = gq[b, k] - el[k, EL_DAMP] * qd - om * om * q
        f_e -= ke0 * q_r[0] + ke1 * q_r[1] + ke2 * q_r[2]
        f_e += el[k, EL_ROOT] * tau[0] + el[k, EL_ROOT + 1] * tau[1] + el[k, EL_ROOT + 2] * tau[2]
        gq[b, k] = f_e
        t0 -= ke0 * q + me0 * f_e
        t1 -= ke1 * q + me1 * f_e
        t2 -= ke2 * q + me2 * f_e
    return t0, t1, t2


@njit(**JIT_INLINE)
def _hub_frame(p, w):
    """What every blade of one evaluation shares, computed once for all of them: the
    shaft-to-body matrix tsb, the shaft axis up and the lag axis kz (body axes), the hub's
    rotation om_vec (rad/s) and its unit vector om_hat, the hub's angular velocity
    w_hub = w + om_vec (w: the body's, rad/s) and the velocity products w x om_vec and
    w_hub x kz (rad/s^2 per unit lag rate) of the blades' angular acceleration."""
    tsb = shaft_to_body(p)
    sgn = p[L.P_SGN]
    up = V.matvec(tsb, (0.0, 0.0, -1.0))
    kz = V.scale(up, -sgn)
    om_vec = V.scale(up, sgn * p[L.P_OMEGA])
    w_hub = V.add(w, om_vec)
    return tsb, up, kz, om_vec, V.scale(up, sgn), w_hub, V.cross(w, om_vec), V.cross(w_hub, kz)


@njit(**JIT_INLINE)
def _blade(t, x, ds, u, mdl, ws, b, cps, sps, cph, sph, v_o, w, g_b, lam, rho_air, a_snd, hub_fr):
    """Blade b's condensed inertia and loads; store its affine record (the caller adds the
    blades' summed hub loads to the body system, _hub_blocks).

    cps, sps: cos and sin of the blade's azimuth at t (blade_azimuth); cph, sph: those of the
    swashplate phase (the caller rotates one pair per blade instead of evaluating them);
    hub_fr: _hub_frame(p, w).

    Returns the blade's aerodynamic thrust along the shaft and its sin/cos first moments (N,
    N m-like sums used for the inflow), and the affine record of the loads it puts on the hub,
    (f0, fa, fal, mh0, mha, mhal) in body axes: force F = f0 + fa a + fal alpha (N) and
    moment about the hub centre M = mh0 + mha a + mhal alpha (N m).
    """
    p, stn, afg, af, clalpha, el = mdl[0], mdl[1], mdl[2], mdl[3], mdl[4], mdl[11]
    aff, alpha_st, speed_st, gq = ws[0], ws[8], ws[9], ws[10]
    ne = el.shape[0]
    xo = L.X_BLADES + L.BLADE_STATES * int(p[L.P_NB]) + 4 + 2 * ne * b
    tsb, up, kz, om_vec, om_hat, w_hub, c_w, c_kz = hub_fr
    er, d, n, et1, kb = blade_span_frames(tsb, p[L.P_SGN], up, x, b, cps, sps)
    o = L.X_BLADES + L.BLADE_STATES * b
    zeta, beta, phi = x[o], x[o + 1], x[o + 2]
    zd, bd, phid = x[o + 3], x[o + 4], x[o + 5]
    # cos and sin of psi - swash_phase by the angle-difference identities
    thc, thcd, thcdd = swash_pitch_cs(u, p, cps * cph + sps * sph, sps * cph - cps * sph)
    theta = thc + phi
    thetad = thcd + phid
    ct, st = math.cos(theta), math.sin(theta)
    l_chord = V.add(V.scale(et1, ct), V.scale(n, st))
    n_p = V.sub(V.scale(n, ct), V.scale(et1, st))
    kt = V.cross(et1, n)
    w_lag = V.axpy(zd, kz, w_hub)
    w_flap = V.axpy(bd, kb, w_lag)
    w_b = V.axpy(thetad, kt, w_flap)
    # velocity-product part of the blade's angular acceleration
    c_b = V.add(c_w, V.scale(c_kz, zd))
    c_b = V.add(c_b, V.scale(V.cross(w_lag, kb), bd))
    c_b = V.add(c_b, V.scale(V.cross(w_flap, kt), thetad))
    c_b = V.axpy(thcdd, kt, c_b)
    hub = (p[L.P_HUB_X], p[L.P_HUB_Y], p[L.P_HUB_Z])
    e_arm = V.scale(er, p[L.P_HINGE])
    r_h = V.add(hub, e_arm)
    v_hrel = V.cross(om_vec, e_arm)
    a_hrel = V.cross(om_vec, v_hrel)
    c_h = V.add(V.add(V.cross(w, V.cross(w, r_h)), V.scale(V.cross(w, v_hrel), 2.0)), a_hrel)
    v_hinge = V.add(V.add(v_o, V.cross(w, r_h)), v_hrel)
    # the inertial condensation first: it needs no airload, and with its records stored or
    # returned before the station loops fewer values are kept across them
    mass = p[L.P_B_MASS]
    ih, rho = blade_inertia(p, d, l_chord, n_p)
    z_e = b_e = p_e = 0.0
    if ne > 0:  # the hinge springs and the pitch link see the modes' root angles too; the lag
        # damper acts on the rigid lag rate only (docs/elastic-blades.md)
        z_e, b_e, p_e, _, _, pd_e = elastic_root(el, x, xo, ne)
        tau = (
            -p[L.P_B_KZ] * (zeta + z_e - p[L.P_B_Z0]) - p[L.P_B_CZ] * zd,
            -p[L.P_B_KB] * (beta + b_e),
            -p[L.P_B_KPHI] * (phi + p_e) - p[L.P_B_CPHI] * (phid + pd_e),
        )
    else:
        tau = (
            -p[L.P_B_KZ] * (zeta - p[L.P_B_Z0]) - p[L.P_B_CZ] * zd,
            -p[L.P_B_KB] * beta,
            -p[L.P_B_KPHI] * phi - p[L.P_B_CPHI] * phid,
        )
    if p[L.P_LD_ON] != 0.0:
        # the damper through its geometry: placed by the total root angles, stroked by the
        # rigid hinge rates (as the equivalent damper: docs/elastic-blades.md); its feathering
        # moment loads the pitch link through phi
        m_z, m_b, m_t, _, _, _ = lag_damper(p, zeta + z_e, beta + b_e, theta + p_e, zd, bd, thetad)
        tau = (tau[0] + m_z, tau[1] + m_b, tau[2] + m_t)
    kmat = V.cols(kz, kb, kt)
    kmt = V.transpose(kmat)
    m_rr = V.matmul(kmt, V.matmul(ih, kmat))
    if ne > 0:
        m_rr = _elastic_mass(el, ne, m_rr)
    mbi = V.inv3(m_rr)
    # products with a cross-product matrix [v]x are taken as cross products (vec.skew_mat,
    # mat_skew, skew_skew), which skips the multiplications by its zeros; sums with it or with
    # the identity skip the additions of their zeros (_skew_vec, _plus_skew, _eye_plus): x + 0
    # is x (but for the sign of an exact zero), so only the work goes
    s_rho = _mat_scale(V.skew(rho), mass)  # m [rho]x
    s_rho_rh = _mat_scale(V.skew_skew(rho, r_h), mass)  # m [rho]x [r_H]x
    neg_pk = _mat_scale(V.matmul(mbi, kmt), -1.0)  # -(K^T I K)^-1 K^T
    ga = _mat_scale(V.mat_skew(neg_pk, rho), mass)
    gal = V.matmul(neg_pk, _mat_add(ih, _mat_scale(s_rho_rh, -1.0)))
    for k in range(9):  # each part of the record stored as soon as it is known
        aff[b, AFF_GA + k] = ga[k]
        aff[b, AFF_GAL + k] = gal[k]
    kga = V.matmul(kmat, ga)
    kgal_i = _eye_plus(V.matmul(kmat, gal))  # d(alpha_B)/d(alpha)
    acg_a = _eye_plus(_mat_scale(V.skew_mat(rho, kga), -1.0))
    acg_al = _mat_scale(_plus_skew(V.skew_mat(rho, kgal_i), V.skew(r_h)), -1.0)
    fa = _mat_scale(acg_a, -mass)
    fal = _mat_scale(acg_al, -mass)
    ea = _plus_skew(V.matmul(ih, kga), s_rho)
    eal = _mat_add(V.matmul(ih, kgal_i), _mat_scale(s_rho_rh, -1.0))
    # moment about the hub centre of the loads the blade puts on the hub, [e]x F - E (affine
    # in x), and its part about the rotation vector: the shaft torque. Their moments about O,
    # [r_H]x F - E with r_H = hub + e, enter the body system summed over the blades
    # (_hub_blocks): the hub's arm is common to all of them
    mha = _mat_add(V.skew_mat(e_arm, fa), _mat_scale(ea, -1.0))
    mhal = _mat_add(V.skew_mat(e_arm, fal), _mat_scale(eal, -1.0))
    tau_a = _row_times_mat(om_hat, mha)
    tau_al = _row_times_mat(om_hat, mhal)
    for i in range(3):
        aff[b, AFF_TAU + 1 + i] = tau_a[i]
        aff[b, AFF_TAU + 4 + i] = tau_al[i]
    # then the airloads and the parts of the record they enter
    f_aero, m_aero, thrust, t_sin, t_cos = blade_airloads(
        p,
        stn,
        afg,
        af,
        clalpha,
        ds,
        b,
        cps,
        sps,
        theta,
        thetad,
        up,
        d,
        n,
        et1,
        kt,
        l_chord,
        v_hinge,
        w_b,
        lam,
        rho_air,
        a_snd,
        alpha_st,
        speed_st,
        el,
        x,
        xo,
        gq,
        ws[11],
    )
    m_ext = V.add(m_aero, V.cross(rho, V.scale(g_b, mass)))
    h0 = V.add(V.matvec(ih, c_b), V.cross(w_b, V.matvec(ih, w_b)))
    h0 = V.sub(V.add(h0, V.scale(V.cross(rho, c_h), mass)), m_ext)
    if ne > 0:
        tau = _elastic_condense(el, x, xo, ne, (zeta, beta, phi), gq, b, tau)
    g0 = V.matvec(mbi, V.sub(tau, V.matvec(kmt, h0)))
    for i in range(3):
        aff[b, AFF_G0 + i] = g0[i]
    ab0 = V.add(c_b, V.matvec(kmat, g0))
    acg0 = V.add(V.sub(c_h, V.cross(rho, ab0)), V.cross(w_b, V.cross(w_b, rho)))
    f0 = V.sub(V.add(f_aero, V.scale(g_b, mass)), V.scale(acg0, mass))
    e0 = V.add(V.add(V.matvec(ih, ab0), V.cross(w_b, V.matvec(ih, w_b))), _skew_vec(s_rho, c_h))
    e0 = V.sub(e0, m_ext)
    mh0 = V.sub(V.cross(e_arm, f0), e0)
    aff[b, AFF_TAU] = V.dot(om_hat, mh0)
    return thrust, t_sin, t_cos, (f0, fa, fal, mh0, mha, mhal)


@njit(**JIT_INLINE)
def _hub_sum(acc, blade):
    """acc + blade, term by term: the affine hub-load records (f0, fa, fal, m0, ma, mal)."""
    return (
        V.add(acc[0], blade[0]),
        _mat_add(acc[1], blade[1]),
        _mat_add(acc[2], blade[2]),
        V.add(acc[3], blade[3]),
        _mat_add(acc[4], blade[4]),
        _mat_add(acc[5], blade[5]),
    )


@njit(**JIT)
def _set_block(m6, r0, c0, a, s):
    """m6[r0:r0+3, c0:c0+3] = s * a (a a 9-tuple)."""
    for i in range(3):
        for j in range(3):
            m6[r0 + i, c0 + j] = s * a[3 * i + j]


@njit(**JIT)
def _hub_blocks(m6, r6, hub_aff, hub):
    """Write the blades' summed affine hub loads (f0, fa, fal, mh0, mha, mhal; moments about
    the hub centre) as the body system (every entry of m6 and r6; the fuselage's blocks are
    added after, _add_fuselage): the force rows take -fa a - fal alpha + f0, the moment rows
    the moments about O, [hub]x F + M_hub (hub: the hub centre from O, m)."""
    f0, fa, fal, mh0, mha, mhal = hub_aff
    _set_block(m6, 0, 0, fa, -1.0)
    _set_block(m6, 0, 3, fal, -1.0)
    _set_block(m6, 3, 0, _mat_add(V.skew_mat(hub, fa), mha), -1.0)
    _set_block(m6, 3, 3, _mat_add(V.skew_mat(hub, fal), mhal), -1.0)
    m_hub = V.add(V.cross(hub, f0), mh0)
    for i in range(3):
        r6[i] = f0[i]
        r6[3 + i] = m_hub[i]


@njit(**JIT)
def _fuselage_inertia(p):
    """The fuselage's mass (kg), CG from O (m) and inertia about its CG (9-tuple, kg m^2)."""
    i_f = (
        p[L.P_IF_XX], 0.0, -p[L.P_IF_XZ],
        0.0, p[L.P_IF_YY], 0.0,
        -p[L.P_IF_XZ], 0.0, p[L.P_IF_ZZ],
    )  # fmt: skip
    return p[L.P_M_F], (p[L.P_RF_X], p[L.P_RF_Y], p[L.P_RF_Z]), i_f


@njit(**JIT)
def _add_fuselage(m6, m_f, r_f, i_f):
    """Add the fuselage's rigid-body blocks about O, [m_f I, -m_f [r_f]x; m_f [r_f]x, I_f]
    (_fuselage_inertia), to m6. Only their non-zero entries are added: every entry of m6
    already holds the blades' part (_hub_blocks), and x + 0 is x but for an exact zero's sign.
    """
    s_rf = V.skew(r_f)
    for i in range(3):
        m6[i, i] += m_f
        for j in range(3):
            if i != j:
                m6[i, 3 + j] += -m_f * s_rf[3 * i + j]
                m6[3 + i, j] += m_f * s_rf[3 * i + j]
    m6[3, 3] += i_f[0]
    m6[3, 5] += i_f[2]
    m6[4, 4] += i_f[4]
    m6[5, 3] += i_f[6]
    m6[5, 5] += i_f[8]


@njit(**JIT)
def _hub_loads_out(hub, ab, alb, tsb, out):
    """Evaluate the summed affine hub loads at the solved body accelerations (ab, alb) and
    write them to out in shaft axes (layout O_HUB_*): force (N), moment about the hub centre
    (N m). These are the loads the blades put on the hub, inertial and aerodynamic."""
    f = V.add(V.add(hub[0], V.matvec(hub[1], ab)), V.matvec(hub[2], alb))
    m = V.add(V.add(hub[3], V.matvec(hub[4], ab)), V.matvec(hub[5], alb))
    f_s = V.matTvec(tsb, f)
    m_s = V.matTvec(tsb, m)
    for k in range(3):
        out[L.O_HUB_FX + k] = f_s[k]
        out[L.O_HUB_MX + k] = m_s[k]


@njit(**JIT)
def _elastic_rates(el, x, xo, ne, qdd, fe, b, xdot):
    """Modal accelerations q_e'' = F_e - M_er q_r'' of blade b into xdot."""
    for k in range(ne):
        acc = fe[b, k]
        for j in range(3):
            acc -= el[k, EL_MER + j] * qdd[j]
        xdot[xo + k] = x[xo + ne + k]
        xdot[xo + ne + k] = acc


@njit(**JIT)
def flap_1c(x, p, t, nb):
    """Longitudinal flapping beta_1c (rad) of the blades' hinge flap: beta = beta_0 +
    beta_1c cos psi + ..., psi from the blade over the tail (positive: disc tilted forward)."""
    acc = 0.0
    for b in range(nb):
        acc += x[L.X_BLADES + L.BLADE_STATES * b + 1] * math.cos(blade_azimuth(p, t, b))
    return 2.0 * acc / nb


@njit(**JIT)
def stabilator_free_stream(tab, v_o):
    """The body velocity (m/s) the stabilator sees before the wake and rotation are added:
    GENHEL's dynamic-pressure loss and fuselage downwash against the fuselage angle of attack
    atan(w / |u|) (tab: rtsim.aircraft.model.stabilator_flow_table; GenHel.jl uHT, wHT), and
    that downwash angle (rad; the tail rotor sees it too, tail_free_streams)."""
    u, v, w = v_o
    alpha = math.atan2(w, abs(u))
    i, f = _bracket(tab[0], alpha)  # one search for both rows
    root_q = math.sqrt(_at(tab[1], i, f))
    eps = _at(tab[2], i, f)
    return (u * root_q, v, (w - u * eps) * root_q), eps


@njit(**JIT)
def tail_free_streams(mdl, v_o, air_fus, eps):
    """The body velocities (m/s) the fin and the tail rotor see before rotation and the tail
    wake are added: with GENHEL's tables, their dynamic-pressure loss and the fuselage's sidewash
    against the sideslip psi = -beta, and for the tail rotor also the fuselage's downwash angle
    eps (rad, the stabilator's: stabilator_free_stream) and the wake at the fuselage air_fus
    (GenHel.jl: the vertical tail's uHT, vHT, wHT and the tail rotor's ublocal, vblocal,
    wblocal). Without tables both are v_o."""
    if mdl[0][L.P_ITF_ON] == 0.0:
        return v_o, v_o
    u, v, w = v_o
    tab = mdl[14]
    i, f = _bracket(tab[0], -math.atan2(v, math.sqrt(u * u + w * w)))
    root_q = math.sqrt(_at(tab[1], i, f))
    sidewash = _at(tab[2], i, f)
    fin = (u * root_q, v - u * sidewash, w * root_q)
    tr = (
        u * root_q - air_fus[0],
        (v - u * sidewash) * root_q - air_fus[1],
        (w - u * eps) * root_q - air_fus[2],
    )
    return fin, tr


@njit(**JIT)
def _wake_at_airframe(mdl, beta_1c, nu0, chi):
    """The main-rotor wake's velocity (m/s, body axes) at the fuselage and at the tail, from the
    rotor's mean induced velocity nu0 (m/s) and wake skew chi (rad): GENHEL's factors against
    chi + A1F and A1F = -beta_1c (the tables; beta_1c as flap_1c, rad), or constant downwash
    faded out with skew."""
    p = mdl[0]
    if p[L.P_ITF_ON] == 0.0:
        fade = downwash_fade(chi, p[L.P_TAIL_SKEW_LIM])
        return (0.0, 0.0, p[L.P_K_FUS_DW] * nu0 * fade), (0.0, 0.0, p[L.P_K_TAIL_DW] * nu0 * fade)
    itf = mdl[12]
    a1f = -beta_1c
    chi_g = chi + a1f  # GENHEL: an aft-tilted disc skews the wake further aft
    fus = (
        -interference_factor(itf, L.ITF_FUS_X, chi_g, a1f, p) * nu0,
        0.0,
        interference_factor(itf, L.ITF_FUS_Z, chi_g, a1f, p) * nu0,
    )
    tail = (
        -interference_factor(itf, L.ITF_TAIL_X, chi_g, a1f, p) * nu0,
        0.0,
        interference_factor(itf, L.ITF_TAIL_Z, chi_g, a1f, p) * nu0,
    )
    return fus, tail


@njit(**JIT)
def model_constants(p):
    """The numbers of an evaluation that depend on the model's parameters p alone, computed
    once per run of substeps (run_steps) rather than in every evaluation: cos and sin of the
    blade spacing 2 pi / NB and of the swashplate phase, the stabilator's normal before its
    incidence, the fin's chord and normal (airframe.surface_axes) and the tail rotor's thrust
    axis (tail_rotor.thrust_axis)."""
    step = 2.0 * math.pi / int(p[L.P_NB])
    ph = p[L.P_SWASH_PHASE]
    fin_chord, fin_normal = surface_axes(surface_normal0(p[L.P_FIN_CANT]), p[L.P_FIN_INC])
    return (
        math.cos(step),
        math.sin(step),
        math.cos(ph),
        math.sin(ph),
        surface_normal0(p[L.P_ST_CANT]),
        fin_chord,
        fin_normal,
        thrust_axis(p),
    )


@njit(**JIT)
def derivative(t, x, ds, u, mdl, ws, hold, xdot, out):
    """Write dx/dt into xdot and the evaluation's outputs into out (see layout.OUT_NAMES).

    hold != 0 holds the fuselage (trim): body states do not move and the blades see zero body
    acceleration; out still reports the accelerations the free aircraft would have.
    """
    derivative_mc(t, x, ds, u, mdl, ws, hold, xdot, out, model_constants(mdl[0]), 1)


@njit(**JIT)
def derivative_mc(t, x, ds, u, mdl, ws, hold, xdot, out, mc, angles):
    """derivative with the model's constants mc = model_constants(mdl[0]) given; angles 0
    leaves the flow angles O_ALPHA and O_BETA (an atan2 and an asin) unwritten: rk4_substep's
    first three stages, whose outputs its fourth overwrites (only their accelerations and the
    first stage's hub loads are read), skip them."""
    p = mdl[0]
    fus_a, fus_b, fus, st_tab, fin_tab, sched = mdl[5], mdl[6], mdl[7], mdl[8], mdl[9], mdl[10]
    m6, r6 = ws[1], ws[2]
    aff = ws[0]
    nb = int(p[L.P_NB])
    el = mdl[11]
    ne = el.shape[0]
    v_o = (x[L.X_VEL], x[L.X_VEL + 1], x[L.X_VEL + 2])
    q0, q1, q2, q3 = x[L.X_QUAT], x[L.X_QUAT + 1], x[L.X_QUAT + 2], x[L.X_QUAT + 3]
    w = (x[L.X_OMEGA], x[L.X_OMEGA + 1], x[L.X_OMEGA + 2])
    dcm = quat_dcm(q0, q1, q2, q3)
    g_b = V.matTvec(dcm, (0.0, 0.0, p[L.P_G0]))
    rho_air, a_snd, _, _ = isa(-x[L.X_POS + 2])
    ii = L.X_BLADES + L.BLADE_STATES * nb
    lam = (x[ii], x[ii + 1], x[ii + 2])
    thrust = 0.0
    t_sin = 0.0
    t_cos = 0.0
    zero9 = _mat_scale(IDENTITY, 0.0)
    zero3 = (0.0, 0.0, 0.0)
    hub_aff = (zero3, zero9, zero9, zero3, zero9, zero9)
    # the blades' azimuths are equally spaced: cos and sin of blade 0's, rotated blade by blade
    psi0 = blade_azimuth(p, t, 0)
    cps, sps = math.cos(psi0), math.sin(psi0)
    c_step, s_step, cph, sph, st_n0, fin_chord, fin_normal, n_tr = mc
    flap_cos = 0.0
    hub_fr = _hub_frame(p, w)
    for b in range(nb):
        th, ts, tc, bl_hub = _blade(
            t, x, ds, u, mdl, ws, b, cps, sps, cph, sph, v_o, w, g_b, lam, rho_air, a_snd, hub_fr
        )
        flap_cos += x[L.X_BLADES + L.BLADE_STATES * b + 1] * cps  # for beta_1c (flap_1c)
        cps, sps = cps * c_step - sps * s_step, sps * c_step + cps * s_step
        thrust += th
        t_sin += ts
        t_cos += tc
        if b == 0:  # the sum starts at blade 0's record, not at zero plus it
            hub_aff = bl_hub
        else:
            hub_aff = _hub_sum(hub_aff, bl_hub)
    hub = (p[L.P_HUB_X], p[L.P_HUB_Y], p[L.P_HUB_Z])
    _hub_blocks(m6, r6, hub_aff, hub)
    # inflow
    radius = p[L.P_RADIUS]
    omr = p[L.P_OMEGA] * radius
    area_q = rho_air * math.pi * radius * radius * omr * omr
    tsb = hub_fr[0]
    v_hub = V.add(v_o, V.cross(w, hub))
    mu_x = V.dot(v_hub, (tsb[0], tsb[3], tsb[6])) / omr
    mu_y = p[L.P_SGN] * V.dot(v_hub, (tsb[1], tsb[4], tsb[7])) / omr
    mu_z = V.dot(v_hub, (tsb[2], tsb[5], tsb[8])) / omr
    ct = thrust / area_q
    c1s = t_sin / (area_q * radius)
    c1c = t_cos / (area_q * radius)
    dl0, dls, dlc, lam_tot, chi = pitt_peters(
        lam[0], lam[1], lam[2], ct, c1s, c1c, mu_x, mu_y, mu_z, p[L.P_OMEGA]
    )
    # tail rotor, fuselage, empennage
    air_fus, tail_dw = _wake_at_airframe(mdl, 2.0 * flap_cos / nb, lam[0] * omr, chi)
    st_stream, eps = stabilator_free_stream(mdl[13], v_o)
    fin_stream, tr_stream = tail_free_streams(mdl, v_o, air_fus, eps)
    f_tr, pos_tr, power_tr, dltr, thrust_tr = tail_rotor(
        p, n_tr, u[L.U_THETA_TR], x[ii + 3], v_o, tr_stream, w, rho_air
    )
    f_fus, m_fus = fuselage(p, fus_a, fus_b, fus, v_o, w, air_fus, rho_air)
    airspeed = V.norm(v_o)
    # GENHEL schedules on equivalent airspeed and the collective stick, and senses the lateral
    # specific force; here its steady part (r u - p w - g_y) / g0: the accelerations are solved
    # after the stabilator's load (J-GenHel adds the derivative array's previous entry instead)
    st_inc = stabilator_incidence(
        sched,
        p,
        airspeed * math.sqrt(rho_air / RHO0_KG_M3) * MS_TO_KT,
        (u[L.U_THETA0] - p[L.P_ST_COL_TH0]) * p[L.P_ST_COL_PER_RAD],
        w[1],
        (w[2] * v_o[0] - w[0] * v_o[2] - g_b[1]) / p[L.P_G0],
    )
    st_chord, st_normal = surface_axes(st_n0, st_inc)
    f_st, m_st = surface_loads(
        (p[L.P_ST_X], p[L.P_ST_Y], p[L.P_ST_Z]),
        p[L.P_ST_AREA],
        st_chord,
        st_normal,
        st_tab,
        st_stream,
        w,
        tail_dw,
        rho_air,
    )
    f_fin, m_fin = surface_loads(
        (p[L.P_FIN_X], p[L.P_FIN_Y], p[L.P_FIN_Z]),
        p[L.P_FIN_AREA],
        fin_chord,
        fin_normal,
        fin_tab,
        fin_stream,
        w,
        tail_dw,
        rho_air,
    )
    f_other = V.add(V.add(f_tr, f_fus), V.add(f_st, f_fin))
    m_other = V.add(V.add(V.cross(pos_tr, f_tr), m_fus), V.add(m_st, m_fin))
    # fuselage rigid body about O
    m_f, r_f, i_f = _fuselage_inertia(p)
    _add_fuselage(m6, m_f, r_f, i_f)
    f_rhs = V.add(f_other, V.scale(V.sub(g_b, V.cross(w, V.cross(w, r_f))), m_f))
    # I_f w without the products by I_f's zeros (i_f[1], i_f[3], i_f[5], i_f[7])
    i_w = (i_f[0] * w[0] + i_f[2] * w[2], i_f[4] * w[1], i_f[6] * w[0] + i_f[8] * w[2])
    m_rhs = V.add(m_other, V.sub(V.cross(r_f, V.scale(g_b, m_f)), V.cross(w, i_w)))
    _add_vec(r6, 0, f_rhs, 1.0)
    _add_vec(r6, 3, m_rhs, 1.0)
    _solve6(m6, r6)
    acc = (r6[0], r6[1], r6[2])
    alp = (r6[3], r6[4], r6[5])
    if hold != 0:
        ab = (0.0, 0.0, 0.0)
        alb = (0.0, 0.0, 0.0)
    else:
        ab = acc
        alb = alp
    # blades: q_dd = g0 + Ga a + Gal alpha; shaft power from the hub torque
    torque = 0.0
    for b in range(nb):
        o = L.X_BLADES + L.BLADE_STATES * b
        ga = _mat9(aff, b, AFF_GA)
        gal = _mat9(aff, b, AFF_GAL)
        qdd = V.add(
            V.add((aff[b, AFF_G0], aff[b, AFF_G0 + 1], aff[b, AFF_G0 + 2]), V.matvec(ga, ab)),
            V.matvec(gal, alb),
        )
        for k in range(3):
            xdot[o + k] = x[o + 3 + k]
            xdot[o + 3 + k] = qdd[k]
        if ne > 0:
            _elastic_rates(el, x, ii + 4 + 2 * ne * b, ne, qdd, ws[10], b, xdot)
        tq = aff[b, AFF_TAU]
        for k in range(3):
            tq += aff[b, AFF_TAU + 1 + k] * ab[k] + aff[b, AFF_TAU + 4 + k] * alb[k]
        torque += tq
    _hub_loads_out(hub_aff, ab, alb, tsb, out)
    xdot[ii] = dl0
    xdot[ii + 1] = dls
    xdot[ii + 2] = dlc
    xdot[ii + 3] = dltr
    # rigid body
    pd = V.matvec(dcm, v_o)
    for k in range(3):
        xdot[L.X_POS + k] = pd[k]
    if hold != 0:
        for k in range(3, 13):
            xdot[k] = 0.0
    else:
        vd = V.sub(acc, V.cross(w, v_o))
        nq = 1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
        xdot[L.X_VEL] = vd[0]
        xdot[L.X_VEL + 1] = vd[1]
        xdot[L.X_VEL + 2] = vd[2]
        xdot[L.X_QUAT] = 0.5 * (-q1 * w[0] - q2 * w[1] - q3 * w[2]) + QUAT_GAIN * nq * q0
        xdot[L.X_QUAT + 1] = 0.5 * (q0 * w[0] + q2 * w[2] - q3 * w[1]) + QUAT_GAIN * nq * q1
        xdot[L.X_QUAT + 2] = 0.5 * (q0 * w[1] + q3 * w[0] - q1 * w[2]) + QUAT_GAIN * nq * q2
        xdot[L.X_QUAT + 3] = 0.5 * (q0 * w[2] + q1 * w[1] - q2 * w[0]) + QUAT_GAIN * nq * q3
        xdot[L.X_OMEGA] = alp[0]
        xdot[L.X_OMEGA + 1] = alp[1]
        xdot[L.X_OMEGA + 2] = alp[2]
    sf = V.sub(acc, g_b)
    out[L.O_AX] = acc[0]
    out[L.O_AY] = acc[1]
    out[L.O_AZ] = acc[2]
    out[L.O_ALX] = alp[0]
    out[L.O_ALY] = alp[1]
    out[L.O_ALZ] = alp[2]
    out[L.O_SFX] = sf[0]
    out[L.O_SFY] = sf[1]
    out[L.O_SFZ] = sf[2]
    out[L.O_POWER_MR] = -p[L.P_OMEGA] * torque
    out[L.O_POWER_TR] = power_tr
    out[L.O_THRUST_MR] = thrust
    out[L.O_CT] = ct
    out[L.O_C1S] = c1s
    out[L.O_C1C] = c1c
    out[L.O_TORQUE_MR] = -torque
    out[L.O_THRUST_TR] = thrust_tr
    out[L.O_MU] = math.sqrt(mu_x * mu_x + mu_y * mu_y)
    out[L.O_LAM_TOT] = lam_tot
    out[L.O_CHI] = chi
    out[L.O_AIRSPEED] = airspeed
    if angles != 0:
        out[L.O_ALPHA] = math.atan2(v_o[2], v_o[0]) if airspeed > 1e-3 else 0.0
        out[L.O_BETA] = (
            math.asin(min(1.0, max(-1.0, v_o[1] / airspeed))) if airspeed > 1e-3 else 0.0
        )
    out[L.O_RHO] = rho_air
    out[L.O_A_SND] = a_snd


@njit(**JIT)
def _update_stall(mdl, ds, alpha_st, speed_st, a_snd, dt, lag):
    """Advance every station's dynamic-stall states over dt at its angle of attack and speed
    (alpha_st, speed_st: the last evaluation's); lag[b] (3 NST) is scratch for the lag factors,
    station i's three at lag[b, 3 i:3 i + 3] (one pointer for the three).
    """
    p = mdl[0]
    if p[L.P_DS_ON] == 0.0:
        return
    nb = int(p[L.P_NB])
    nst = int(p[L.P_N_ST])
    chord = p[L.P_CHORD]
    tp, tf, tm = p[L.P_DS_TP], p[L.P_DS_TF], p[L.P_DS_TM]
    tv, tvl = p[L.P_DS_TV], p[L.P_DS_TVL]
    grid, af, clalpha = airfoil_grid(mdl[2]), mdl[3], mdl[4]
    inv_a = 1.0 / a_snd
    for b in range(nb):
        # two passes, as airfoil.stall_step in two parts: the stations' exponentials first,
        # then their states. A station's chain (exponentials, then three wrapped lags) is
        # long; with the library calls out of the second pass, the next stations' chains
        # overlap it in the processor
        for i in range(nst):
            _, ep, ef, em = stall_lags(speed_st[b, i], chord, dt, tp, tf, tm)
            lag[b, 3 * i] = ep
            lag[b, 3 * i + 1] = ef
            lag[b, 3 * i + 2] = em
        for i in range(nst):
            speed = speed_st[b, i]
            ae, af_lag, am, cnv, tau = stall_advance(
                ds[b, i, DS_AE], ds[b, i, DS_AF], ds[b, i, DS_AM], ds[b, i, DS_CNV],
                ds[b, i, DS_TAU], alpha_st[b, i], semichords(speed, chord, dt), lag[b, 3 * i],
                lag[b, 3 * i + 1], lag[b, 3 * i + 2], speed * inv_a, tv, tvl, grid, af, clalpha,
            )  # fmt: skip
            ds[b, i, DS_AE] = ae
            ds[b, i, DS_AF] = af_lag
            ds[b, i, DS_AM] = am
            ds[b, i, DS_CNV] = cnv
            ds[b, i, DS_TAU] = tau


@njit(**JIT)
def rk4_substep(t, dt, x, ds, u, mdl, ws, hold, out, acc_sum, hub_start, mc):
    """One RK4 step of dt from t; dynamic-stall lags advanced after it (mc:
    model_constants(mdl[0])).

    acc_sum (6) receives the RK4-weighted mean of the free body accelerations over the step;
    hub_start (6) the hub force and moment (outputs O_HUB_*) of the first stage, i.e. of the
    state x at t itself, where the coupled solve is exact.
    """
    k1, k2, k3, k4, xt = ws[3], ws[4], ws[5], ws[6], ws[7]
    n = x.shape[0]
    derivative_mc(t, x, ds, u, mdl, ws, hold, k1, out, mc, 0)
    for j in range(6):
        acc_sum[j] = out[L.O_AX + j] / 6.0
        hub_start[j] = out[L.O_HUB_FX + j]
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    derivative_mc(t + 0.5 * dt, xt, ds, u, mdl, ws, hold, k2, out, mc, 0)
    for j in range(6):
        acc_sum[j] += out[L.O_AX + j] / 3.0
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    derivative_mc(t + 0.5 * dt, xt, ds, u, mdl, ws, hold, k3, out, mc, 0)
    for j in range(6):
        acc_sum[j] += out[L.O_AX + j] / 3.0
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    derivative_mc(t + dt, xt, ds, u, mdl, ws, hold, k4, out, mc, 1)
    for j in range(6):
        acc_sum[j] += out[L.O_AX + j] / 6.0
    for i in range(n):
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    _update_stall(mdl, ds, ws[8], ws[9], out[L.O_A_SND], dt, ws[11])


@njit(**JIT)
def root_feathering(mdl, x, b):
    """Elastic rotation of blade b at the pitch horn (rad, nose up): the rigid feathering phi
    plus, for elastic blades, the modes' twist at the root. The pitch-link load is
    k_pl arm times it (the spring's reaction at the horn)."""
    return _root_feathering(mdl[0], mdl[11], x, b)


@njit(**JIT)
def _root_feathering(p, el, x, b):
    """root_feathering from the parameters p and the packed modes el (a call with the whole
    model bundle would count a reference to each of its arrays)."""
    nb = int(p[L.P_NB])
    phi = x[L.X_BLADES + L.BLADE_STATES * b + 2]
    ne = el.shape[0]
    if ne > 0:
        xo = L.X_BLADES + L.BLADE_STATES * nb + 4 + 2 * ne * b
        for k in range(ne):
            phi += el[k, EL_ROOT + 2] * x[xo + k]
    return phi


@njit(**JIT)
def run_steps(
    step0,
    t_offset,
    nsteps,
    dt,
    x,
    ds,
    u,
    mdl,
    ws,
    hold,
    out,
    acc_sum,
    acc_steps,
    sub_pl,
    sub_psi,
    sub_loads,
):
    """Advance nsteps substeps from substep index step0 (t = t_offset + step * dt: integer
    time; t_offset only sets the rotor azimuth at step 0, the rest of the model is autonomous).

    Per substep records: acc_steps[k, 0:6] RK4-mean free accelerations, sub_pl[b, k] pitch-link
    load (N, tension +) and sub_psi[b, k] blade azimuth (rad, wrapped to [0, 2 pi)) at the end of
    the substep; sub_loads[:, k] the component loads (layout SUB_LOAD_NAMES,
    component_loads.py) at the START of the substep, from the hub loads of its RK4 first stage:
    that stage is the state itself (exact, and free), where the end-of-substep value would take
    a fifth evaluation. acc_steps/sub_pl/sub_psi/sub_loads must hold at least nsteps
    columns/rows.
    """
    p = mdl[0]
    nb = int(p[L.P_NB])
    link = p[L.P_PL_K] * p[L.P_PL_ARM]
    hub_start = sub_loads[L.C_HUB_FX : L.C_HUB_FX + 6]
    el = mdl[11]
    for b in range(nb):  # the links at the start, read by the component loads of substep 0
        sub_pl[b, 0] = link * _root_feathering(p, el, x, b)
    mc = model_constants(p)
    for k in range(nsteps):
        t = t_offset + (step0 + k) * dt
        rk4_substep(t, dt, x, ds, u, mdl, ws, hold, out, acc_sum, hub_start[:, k], mc)
        for j in range(6):
            acc_steps[k, j] = acc_sum[j]
        # the links at the substep's start: the end of the one before (column 0 pre-filled)
        substep_component_loads(p, u, t, sub_pl, max(k - 1, 0), k, sub_loads)
        t_end = t_offset + (step0 + k + 1) * dt
        for b in range(nb):
            sub_pl[b, k] = link * _root_feathering(p, el, x, b)
            sub_psi[b, k] = V.wrap_2pi(blade_azimuth(p, t_end, b))
