"""Main rotor, blade by blade: kinematics, blade-element airloads and rigid-blade inertia.

Each blade is a rigid body joined to the hub by coincident lag, flap and feathering hinges at
the hinge offset e (articulated rotor). Its three degrees of freedom are lag zeta (+ lagging),
flap beta (+ up) and the elastic torsion phi (+ nose up) about the feathering axis, restrained
by the pitch link of axial stiffness k_pl at the horn arm d: restoring moment -k_pl d^2 phi, and
pitch-link load F = k_pl d phi (tension +, leading pitch horn). The feathering angle is
theta = theta_c(psi) + phi with the swashplate command
theta_c = theta0 - A1 cos(psi - dpsi) - B1 sin(psi - dpsi), psi from the tail in the sense of
rotation.

The equations of a blade are Euler's equations about its (moving) hinge point projected on the
joint axes (Kane's method for a chain of concentric hinges):

    K^T [I_H alpha_B + w_B x I_H w_B + m rho x a_H - M_ext] = tau

with K the joint axes, I_H the inertia about the hinge, rho the CG offset, a_H the hinge
acceleration and tau the hinge spring/damper moments. They are linear in the body's linear and
angular accelerations (a, alpha): this module returns, per blade, q_dd = g0 + G [a; alpha] and
the affine hub force and moment, which the assembly adds to the body's 6x6 equations, so rotor
and fuselage are solved together each evaluation.

Blade-element loads at each station use the local velocity of the section relative to the air
(body motion, hub rotation, blade rates, Pitt-Peters induced velocity), lift and drag in the
plane normal to the span, and the quarter-chord moment about the feathering axis.

Elastic blades (``blades = "elastic"``) keep these three hinge motions and add each blade's
modal coordinates (rtsim/aircraft/elastic.py): the stations see the elastic velocity, slope and
twist, the station loads are projected on the modes, and the hinge springs and pitch link act on
the hinge angles plus the modes' root angles (assembly._elastic_condense, docs/elastic-blades.md).

References: Johnson, W. (1980/1994), Helicopter Theory, ch. 5 and 11 (blade motion, hinge
moments); Kane, T. R. & Levinson, D. A. (1985), Dynamics: Theory and Applications (generalised
forces of a joint chain); Howlett, J. J. (1981), UH-60A Black Hawk Engineering Simulation
Program, NASA CR-166309 (blade-element rotor with articulated blades).
"""

from __future__ import annotations

import math

from numba import njit

from rtsim.physics import layout as L
from rtsim.physics import vec as V
from rtsim.physics.airfoil import airfoil_grid, section_coefficients_grid
from rtsim.physics.vec import JIT_INLINE
from rtsim.physics.vec import KERNEL_JIT as JIT

# packed elastic-mode columns (rtsim/aircraft/elastic.py ElasticBlade.packed)
EL_OMEGA, EL_DAMP, EL_MER, EL_KER, EL_ROOT, EL_SHAPES = 0, 1, 2, 5, 8, 11

# station table rows (stn[k, i]); ST_XAC: the station's aerodynamic centre ahead of the blade's
# b_xac (m), from the aircraft file's quarter_chord_line (a swept tip), 0 without one
ST_R, ST_DR, ST_TIPW, ST_TWIST, ST_XAC = 0, 1, 2, 3, 4


@njit(**JIT)
def shaft_to_body(p):
    return (
        p[L.P_T00],
        p[L.P_T01],
        p[L.P_T02],
        p[L.P_T10],
        p[L.P_T11],
        p[L.P_T12],
        p[L.P_T20],
        p[L.P_T21],
        p[L.P_T22],
    )


@njit(**JIT)
def blade_azimuth(p, t, b):
    """Azimuth of blade b at time t (rad, from the tail, in the sense of rotation)."""
    return p[L.P_OMEGA] * t + 2.0 * math.pi * b / p[L.P_NB]


@njit(**JIT)
def swash_pitch(u, p, psi):
    """Swashplate pitch command and its first two time derivatives at azimuth psi."""
    ps = psi - p[L.P_SWASH_PHASE]
    return swash_pitch_cs(u, p, math.cos(ps), math.sin(ps))


@njit(**JIT)
def swash_pitch_cs(u, p, c, s):
    """swash_pitch from c, s = cos, sin of (psi - swash_phase)."""
    a1, b1 = u[L.U_A1], u[L.U_B1]
    om = p[L.P_OMEGA]
    th = u[L.U_THETA0] - a1 * c - b1 * s
    thd = om * (a1 * s - b1 * c)
    thdd = om * om * (a1 * c + b1 * s)
    return th, thd, thdd


@njit(**JIT)
def blade_frames(p, x, b, psi):
    """Unit vectors of blade b in body axes: radial/tangential/up of the hub, the lagged and
    flapped span d, normal n, lead direction et1, and the joint axes kz, kb (kt = et1 x n)."""
    return blade_frames_cs(p, x, b, math.cos(psi), math.sin(psi))


@njit(**JIT)
def blade_frames_cs(p, x, b, cp, sp):
    """blade_frames from cp, sp = cos, sin of the azimuth."""
    tsb = shaft_to_body(p)
    sgn = p[L.P_SGN]
    up = V.matvec(tsb, (0.0, 0.0, -1.0))
    er, d, n, et1, kb = blade_span_frames(tsb, sgn, up, x, b, cp, sp)
    return er, up, d, n, et1, V.scale(up, -sgn), kb


@njit(**JIT_INLINE)
def blade_span_frames(tsb, sgn, up, x, b, cp, sp):
    """The per-blade part of blade_frames_cs: er, d, n, et1, kb from the shaft-to-body matrix
    tsb, the rotation sense sgn and the shaft axis up (the same for every blade: the assembly
    takes them once per evaluation)."""
    er = V.matvec(tsb, (-cp, sgn * sp, 0.0))
    et = V.matvec(tsb, (sp, sgn * cp, 0.0))
    o = L.X_BLADES + L.BLADE_STATES * b
    zeta, beta = x[o], x[o + 1]
    cz, sz = math.cos(zeta), math.sin(zeta)
    er1 = V.sub(V.scale(er, cz), V.scale(et, sz))
    et1 = V.add(V.scale(er, sz), V.scale(et, cz))
    cb, sb = math.cos(beta), math.sin(beta)
    d = V.add(V.scale(er1, cb), V.scale(up, sb))
    n = V.sub(V.scale(up, cb), V.scale(er1, sb))
    kb = V.cross(er1, up)
    return er, d, n, et1, kb


@njit(**JIT)
def blade_inertia(p, d, l_chord, n_p):
    """Blade inertia about the hinge in body axes (9-tuple) and CG offset from the hinge."""
    m = p[L.P_B_MASS]
    s_span = p[L.P_B_S]
    xc = p[L.P_B_XC]
    jdd, jll, jnn = p[L.P_B_IFEATHER], p[L.P_B_IFLAP], p[L.P_B_ILAG]
    jdl = -xc * s_span  # product of inertia of the chordwise CG offset
    # R J R^T with R = [d l n_p] and J = [[jdd, jdl, 0], [jdl, jll, 0], [0, 0, jnn]], summed
    # as its four dyads (symmetric: six distinct entries)
    ld = l_chord

    def _ij(i, k):
        return (
            jdd * d[i] * d[k]
            + jdl * (d[i] * ld[k] + ld[i] * d[k])
            + jll * ld[i] * ld[k]
            + jnn * n_p[i] * n_p[k]
        )

    i00, i01, i02 = _ij(0, 0), _ij(0, 1), _ij(0, 2)
    i11, i12, i22 = _ij(1, 1), _ij(1, 2), _ij(2, 2)
    ih = (i00, i01, i02, i01, i11, i12, i02, i12, i22)
    rho = V.add(V.scale(d, s_span / m), V.scale(l_chord, xc))
    return ih, rho


@njit(**JIT)
def elastic_root(el, x, xo, ne):
    """Hinge lag, flap and twist angles (rad) and their rates added by the elastic modes."""
    z = b_ = ph = zd = bd = phd = 0.0
    for k in range(ne):
        q = x[xo + k]
        qd = x[xo + ne + k]
        z += el[k, EL_ROOT] * q
        b_ += el[k, EL_ROOT + 1] * q
        ph += el[k, EL_ROOT + 2] * q
        zd += el[k, EL_ROOT] * qd
        bd += el[k, EL_ROOT + 1] * qd
        phd += el[k, EL_ROOT + 2] * qd
    return z, b_, ph, zd, bd, phd


@njit(**JIT)
def lag_damper_force(p, rate):
    """Axial force of the geometric lag damper (N, + in extension) at stroke rate ``rate``
    (m/s, + extending): the file's table, linear between its points, sign-symmetric, held at
    its last force beyond its last rate."""
    n = int(p[L.P_LD_N])
    a = abs(rate)
    f = p[L.P_LD_F0 + n - 1]
    for i in range(1, n):
        v1 = p[L.P_LD_V0 + i]
        if a <= v1:
            v0, f0 = p[L.P_LD_V0 + i - 1], p[L.P_LD_F0 + i - 1]
            f = f0 + (p[L.P_LD_F0 + i] - f0) * (a - v0) / (v1 - v0)
            break
    return f if rate >= 0.0 else -f


@njit(**JIT)
def lag_damper(p, zeta, beta, theta, zd, bd, thd):
    """The geometric lag damper on blade angles lag zeta (+ lagging), flap beta (+ up) and
    feathering theta (+ nose up) and their rates (rad, rad/s).

    In the hub frame of the unlagged blade (x radial, y lead, z up, origin at the coincident
    hinges) the blade-side point is r_b = C x_s - R (cos t y_s + sin t z_s), t = theta -
    pitch reference, with x_s, y_s, z_s the lagged-and-flapped span, lead and normal; the hub
    point h is fixed (rtsim.aircraft.model.put_lag_damper). Length L = |r_b - h|; each
    coordinate q turns r_b about its axis k_q, so dL/dq = u . (k_q x r_b) = k_q . (r_b x u)
    (u the unit damper axis), the stroke rate is sum dL/dq q', and the force -F u on the
    blade at r_b has the moment -F r_b x u about the hinge: -F dL/dq on each axis (virtual
    work). Axes: lag k_z = -z (lagging), flap k_b = -y_s, feathering k_t = x_s.

    Returns the moments about the lag, flap and feathering axes (N m), the length (m), the
    stroke rate (m/s) and the axial force (N, + in extension).
    """
    cl, sl = math.cos(zeta), -math.sin(zeta)  # the lead angle -zeta
    cb, sb = math.cos(beta), math.sin(beta)
    t = theta - p[L.P_LD_TH_REF]
    ct, st = math.cos(t), math.sin(t)
    xs = (cl * cb, sl * cb, sb)
    ys = (-sl, cl, 0.0)
    zs = (-cl * sb, -sl * sb, cb)
    c_span, arm = p[L.P_LD_SPAN], p[L.P_LD_ARM]
    r_b = V.sub(V.scale(xs, c_span), V.add(V.scale(ys, arm * ct), V.scale(zs, arm * st)))
    v = V.sub(r_b, (p[L.P_LD_HUB_X], p[L.P_LD_HUB_Y], p[L.P_LD_HUB_Z]))
    length = V.norm(v)
    m = V.cross(r_b, V.scale(v, 1.0 / length))
    dl_z = -m[2]
    dl_b = -V.dot(m, ys)
    dl_t = V.dot(m, xs)
    rate = dl_z * zd + dl_b * bd + dl_t * thd
    f = lag_damper_force(p, rate)
    return -f * dl_z, -f * dl_b, -f * dl_t, length, rate, f


@njit(**JIT_INLINE)
def blade_airloads(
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
    up_shaft,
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
    alpha_out,
    speed_out,
    el,
    x,
    xo,
    gq,
    sv,
):
    """Sum of blade-element airloads of blade b at azimuth psi (cps, sps = cos, sin psi).

    Each station's loads act at its aerodynamic centre, b_xac + stn[ST_XAC, i] ahead of the
    feathering axis along the chord (a swept tip's quarter chord lies aft): the station's
    velocity includes the blade's rotation about the feathering axis at that offset, and its
    lift and drag there add a moment about the axis.

    Returns (force, moment about the hinge, thrust along the shaft up, its sin/cos first
    moments) in N and N m; stores each station's angle of attack and speed for the
    dynamic-stall update; sv[b] is scratch (3 NST) for the stations' lead and normal velocities
    (m/s) and non-dimensional feathering rates, then their normal and lead forces (N) and
    pitching moments (N m), station i's three at sv[b, 3 i:3 i + 3] (one pointer for the
    three, and indices the compiler knows are not negative). The section velocities are affine
    in the span coordinate, so the station loop works on scalars projected once per blade onto
    the lead (et1) and normal (n) directions.

    Elastic blades (``el`` has NE > 0 rows, rtsim/aircraft/elastic.py; modal coordinates at
    x[xo:xo + NE], rates after them): each station adds its elastic velocity (flap and lead
    displacement rates), the slope of the deflected span (which turns the local normal and lead
    directions by w' and v' against the radial velocity) and its elastic twist in the angle of
    attack; the station loads (lift, drag, pitching moment about the feathering axis) are
    projected on the mode shapes into gq[b, 0:NE]. Load directions and moment arms stay those of
    the undeformed blade (linear structural theory).
    """
    nst = int(p[L.P_N_ST])
    ne = el.shape[0]
    radius = p[L.P_RADIUS]
    om_r = p[L.P_OMEGA] * radius
    chord = p[L.P_CHORD]
    e = p[L.P_HINGE]
    xac = p[L.P_B_XAC]
    ds_on = p[L.P_DS_ON]
    tvl = p[L.P_DS_TVL]
    # section velocity relative to the downwashed air: v0 + s (w_b x d) + nu up_shaft
    v0 = V.add(v_hinge, V.scale(V.cross(w_b, l_chord), xac))
    wd = V.cross(w_b, d)
    ut0, ut1, utn = V.dot(v0, et1), V.dot(wd, et1), V.dot(up_shaft, et1)
    up0, up1, upn = V.dot(v0, n), V.dot(wd, n), V.dot(up_shaft, n)
    nu0 = om_r * lam[0]
    nu1 = p[L.P_OMEGA] * (lam[1] * sps + lam[2] * cps)  # per metre of radius
    half_rho_c = 0.5 * rho_air * chord
    q_hat_num = thetad * chord * 0.5
    inv_a = 1.0 / a_snd
    sum_fn = 0.0  # force along n, along et1, their span moments and radius moments
    sum_ft = 0.0
    sum_sfn = 0.0
    sum_sft = 0.0
    sum_rfn = 0.0
    sum_rft = 0.0
    sum_m = 0.0
    ds_b = ds[b]
    grid = airfoil_grid(afg)
    ur0, urn = V.dot(v0, d), V.dot(up_shaft, d)  # radial velocity (w_b x d is normal to d)
    ct_ch, st_ch = V.dot(l_chord, et1), V.dot(l_chord, n)
    # velocity per metre of extra chordwise offset: w_b x l_chord along et1, n and d
    wl = V.cross(w_b, l_chord)
    wl_t, wl_n, wl_r = V.dot(wl, et1), V.dot(wl, n), V.dot(wl, d)
    sum_xfn = 0.0  # the forces' moments about the feathering axis from the extra offsets
    sum_xft = 0.0
    for k in range(ne):
        gq[b, k] = 0.0
    # passes over the stations: the section velocities, speeds and angles of attack first,
    # then the coefficients and loads, then the loads' sums; each pass's stations overlap in the
    # processor (one station's chain, velocity -> atan2 -> table -> load, is long and the next
    # does not need it)
    for i in range(nst):
        r = stn[ST_R, i]
        sp = r - e
        nu = nu0 + nu1 * r
        dx = stn[ST_XAC, i]
        ut = ut0 + ut1 * sp + utn * nu + dx * wl_t
        upp = up0 + up1 * sp + upn * nu + dx * wl_n
        th_i = theta
        q_hat_i = q_hat_num
        if ne > 0:
            # the modes' twist and its rate, flap and lead displacement rates and slopes at
            # the station (written out here: a call per station would count references to
            # el and x at its entry and exit)
            th_e = thd_e = w_d = v_d = w_s = v_s = 0.0
            for k in range(ne):
                q = x[xo + k]
                qd = x[xo + ne + k]
                ph = el[k, EL_SHAPES + 2 * nst + i]
                th_e += ph * q
                thd_e += ph * qd
                w_d += el[k, EL_SHAPES + i] * qd
                v_d += el[k, EL_SHAPES + nst + i] * qd
                w_s += el[k, EL_SHAPES + 3 * nst + i] * q
                v_s += el[k, EL_SHAPES + 4 * nst + i] * q
            ur = ur0 + urn * nu + dx * wl_r
            upp += w_d - w_s * ur
            ut += v_d - v_s * ur
            th_i = theta + th_e
            q_hat_i = (thetad + thd_e) * chord * 0.5
        u2 = ut * ut + upp * upp
        speed = math.sqrt(u2) + 1e-9
        alpha_out[b, i] = V.wrap_pi(th_i + stn[ST_TWIST, i] - V.atan2_fast(upp, ut))
        speed_out[b, i] = speed
        sv[b, 3 * i] = ut
        sv[b, 3 * i + 1] = upp
        sv[b, 3 * i + 2] = q_hat_i
    for i in range(nst):
        ut = sv[b, 3 * i]
        upp = sv[b, 3 * i + 1]
        speed = speed_out[b, i]
        inv = 1.0 / speed
        cl, cd, cm = section_coefficients_grid(
            alpha_out[b, i],
            speed * inv_a,
            ds_b,
            i,
            ds_on,
            sv[b, 3 * i + 2] * inv,  # non-dimensional feathering rate theta_dot c / (2 U)
            grid,
            af,
            clalpha,
            tvl,
        )
        cl *= stn[ST_TIPW, i]
        qc = half_rho_c * (ut * ut + upp * upp) * stn[ST_DR, i]
        g = qc * inv
        fn = g * (cl * ut - cd * upp)  # lift normal to the wind, drag along it
        ft = -g * (cl * upp + cd * ut)
        # the station's loads into its scratch slots (read above), summed in a third pass: nine
        # running sums kept across this pass's table lookups would live on the stack
        sv[b, 3 * i] = fn
        sv[b, 3 * i + 1] = ft
        sv[b, 3 * i + 2] = qc * chord * cm
        if ne > 0:
            # the offset read here, not before the table lookups: the rigid blade's loads do
            # not need it, and a load the lookups might alias could not be moved in here
            dx = stn[ST_XAC, i]
            m_i = qc * chord * cm + (xac + dx) * (ct_ch * fn - st_ch * ft)
            # normal and lead forces (N) and pitching moment (N m) projected on the modes:
            # generalised forces gq[b, :] (N sqrt(kg))
            for k in range(ne):
                gq[b, k] += (
                    fn * el[k, EL_SHAPES + i]
                    + ft * el[k, EL_SHAPES + nst + i]
                    + m_i * el[k, EL_SHAPES + 2 * nst + i]
                )
    for i in range(nst):
        r = stn[ST_R, i]
        sp = r - e
        dx = stn[ST_XAC, i]
        fn = sv[b, 3 * i]
        ft = sv[b, 3 * i + 1]
        sum_fn += fn
        sum_ft += ft
        sum_sfn += sp * fn
        sum_sft += sp * ft
        sum_rfn += r * fn
        sum_rft += r * ft
        sum_m += sv[b, 3 * i + 2]
        sum_xfn += dx * fn
        sum_xft += dx * ft
    f_sum = V.add(V.scale(n, sum_fn), V.scale(et1, sum_ft))
    m_sum = V.add(
        V.cross(d, V.add(V.scale(n, sum_sfn), V.scale(et1, sum_sft))),
        V.cross(l_chord, V.scale(f_sum, xac)),
    )
    m_sum = V.add(m_sum, V.cross(l_chord, V.add(V.scale(n, sum_xfn), V.scale(et1, sum_xft))))
    m_sum = V.axpy(sum_m, kt, m_sum)
    n_up, t_up = V.dot(n, up_shaft), V.dot(et1, up_shaft)
    thrust = n_up * sum_fn + t_up * sum_ft
    t_r = (n_up * sum_rfn + t_up * sum_rft) / radius
    return f_sum, m_sum, thrust, t_r * sps, t_r * cps
