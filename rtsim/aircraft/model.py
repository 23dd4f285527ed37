"""The frozen model: an aircraft file turned into the arrays the numba kernels read.

``build_model(spec, airfoil)`` converts locations from aircraft stations to body axes about the
CG, builds the radial stations (equal-area annuli, tip-loss weights, linear twist from the
hinge), resamples the airfoil tables onto a uniform alpha/Mach grid (exact for piecewise-linear
tables whose nodes lie on the grid), derives the fuselage-only mass properties, and packs every
scalar into the parameter vector whose names live in ``rtsim.physics.layout``. All arrays are
made read-only: parameters never change after loading; reset touches only the state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rtsim.aircraft import schema
from rtsim.physics import layout as L

DEG = math.pi / 180.0
KT_TO_MS = 1852.0 / 3600.0  # the international knot
G0 = 9.80665
ALPHA_STEP_DEG = 0.5
MACH_STEP = 0.05


@dataclass(frozen=True)
class AircraftModel:
    """Everything the physics needs about one aircraft, frozen."""

    name: str
    spec: schema.Aircraft
    airfoil: schema.AirfoilTable
    file_sha256: str
    mdl: tuple  # (p, stn, afg, af, clalpha, fus_a, fus_b, fus, st_tab, fin_tab, sched, elastic)
    nb: int
    n_states: int
    frame_rate_hz: int
    substeps: int
    dt_frame_s: float
    dt_sub_s: float
    omega_radps: float
    mass_kg: float
    blades: str = "rigid"  # "rigid" or "elastic" (aircraft file key ``blades``, --blades)
    elastic: object = None  # rtsim.aircraft.elastic.ElasticBlade for elastic blades

    @property
    def n_elastic(self) -> int:
        """Elastic modes per blade (0 for rigid blades)."""
        return 0 if self.elastic is None else self.elastic.n

    @property
    def p(self) -> np.ndarray:
        return self.mdl[0]

    def param(self, name: str) -> float:
        return float(self.mdl[0][L.PARAM[name]])

    @property
    def azimuth_step_deg(self) -> float:
        return math.degrees(self.omega_radps * self.dt_sub_s)


def station_xyz(fs_m: float, wl_m: float, bl_m: float, mass: schema.Mass) -> np.ndarray:
    """Body-axis position (x fwd, y right, z down) about the CG of an aircraft station."""
    return np.array([-(fs_m - mass.cg_fs_m), bl_m - mass.cg_bl_m, -(wl_m - mass.cg_wl_m)])


def shaft_to_body(tilt_fwd_deg: float, tilt_right_deg: float) -> np.ndarray:
    """Rotation from shaft axes (z down the shaft) to body axes: Rx(right) @ Ry(-fwd)."""
    a, b = tilt_fwd_deg * DEG, tilt_right_deg * DEG
    ry = np.array([[math.cos(-a), 0, math.sin(-a)], [0, 1, 0], [-math.sin(-a), 0, math.cos(-a)]])
    rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    return rx @ ry


def blade_stations(mr: schema.MainRotor) -> np.ndarray:
    """Rows r (m), dr (m), tip-loss lift weight, twist (rad), and the aerodynamic centre's
    chordwise offset from the blade's ``aero_center_offset_m`` (m, + ahead: the
    ``quarter_chord_line`` at r, 0 without one); equal-area annuli."""
    n = mr.stations
    r0, r1 = mr.root_cutout_m, mr.radius_m
    edges = np.sqrt(np.linspace(r0 * r0, r1 * r1, n + 1))
    r = np.sqrt(0.5 * (edges[:-1] ** 2 + edges[1:] ** 2))
    dr = np.diff(edges)
    r_tip = mr.tip_loss_factor * r1
    tipw = np.clip((r_tip - edges[:-1]) / dr, 0.0, 1.0)
    twist = mr.twist_deg * DEG * (r - mr.hinge_offset_m) / (r1 - mr.hinge_offset_m)
    line = mr.blade.quarter_chord_line
    xac = np.zeros(n) if line is None else np.interp(r, line.r_m, line.values)
    return np.vstack([r, dr, tipw, twist, xac])


def resample_airfoil(af: schema.AirfoilTable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Airfoil tables on a uniform grid: (afg descriptor, af = [n_mach, n_alpha, 3] raveled,
    clalpha) where
    clalpha[0] is the attached lift-curve slope (1/rad) and clalpha[1] the stall angle (rad)."""
    alpha_src = np.radians(np.asarray(af.alpha_deg))
    mach_src = np.asarray(af.mach)
    alpha = np.radians(np.arange(-180.0, 180.0 + 1e-9, ALPHA_STEP_DEG))
    mach = np.arange(mach_src[0], mach_src[-1] + 1e-9, MACH_STEP)
    if mach.size < 2:
        # a table at one Mach number (or a range narrower than the step): the kernel's cells
        # span two rows, so the grid gets a second, equal one (np.interp holds the end values,
        # as the kernel holds them beyond the grid); without it the row above was read past
        # the table's end
        mach = np.array([mach_src[0], mach_src[0] + MACH_STEP])
    tabs = np.empty((3, mach.size, alpha.size))
    for k, src in enumerate((af.cl, af.cd, af.cm)):
        src = np.asarray(src, dtype=float)
        by_alpha = np.array([np.interp(alpha, alpha_src, row) for row in src])
        tabs[k] = interp_rows(mach, mach_src, by_alpha)
    da = math.radians(2.0)
    i0 = int(round(math.pi / math.radians(ALPHA_STEP_DEG)))
    step = int(round(da / math.radians(ALPHA_STEP_DEG)))
    slope = (tabs[0, :, i0 + step] - tabs[0, :, i0 - step]) / (2 * da)
    afg = np.array(
        [alpha[0], 1.0 / (alpha[1] - alpha[0]), alpha.size, mach[0], 1.0 / MACH_STEP, mach.size]
    )
    # [mach, alpha, coefficient], raveled: a cell's coefficients sit together (airfoil.lookup3)
    flat = np.ascontiguousarray(np.moveaxis(tabs, 0, -1)).ravel()
    return afg, flat, np.vstack([slope, stall_angles(alpha, tabs[0])])


def interp_rows(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(x, xp, fp[:, j])`` for every column j at once (xp ascending), with
    np.interp's own arithmetic so the values are the same to the bit: slope (fp[j+1] - fp[j]) /
    (xp[j+1] - xp[j]) times (x - xp[j]) plus fp[j]; fp[j] itself where x is a breakpoint, and
    the end values held beyond the ends. One call instead of a call per column."""
    j = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, xp.size - 1)
    out = fp[j].copy()
    inside = (j < xp.size - 1) & (xp[j] != x) & (x >= xp[0])
    ji = j[inside]
    slope = (fp[ji + 1] - fp[ji]) / (xp[ji + 1] - xp[ji])[:, None]
    out[inside] = slope * (x[inside] - xp[ji])[:, None] + fp[ji]
    return out


def stall_angles(alpha: np.ndarray, cl: np.ndarray) -> np.ndarray:
    """Static stall angle (rad) per Mach row: the first lift maximum above zero lift, searched
    in 0..30 deg (30 deg if the lift keeps rising, as in supersonic rows)."""
    window = (alpha >= 0.0) & (alpha <= math.radians(30.0))
    a, rows = alpha[window], cl[:, window]
    out = np.empty(cl.shape[0])
    for k, row in enumerate(rows):
        falls = np.nonzero(np.diff(row) < 0.0)[0]
        out[k] = a[falls[0]] if falls.size else a[-1]
    return out


def fuselage_tables(f: schema.Fuselage) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = f.tables
    fus = np.array([t.drag_m2, t.lift_m2, t.side_m2, t.roll_m3, t.pitch_m3, t.yaw_m3], float)
    return np.radians(t.alpha_deg), np.radians(t.beta_deg), fus


def surface_table(s: schema.Surface) -> np.ndarray:
    return np.vstack([np.radians(s.alpha_deg), np.asarray(s.cl), np.asarray(s.cd)])


def blade_inertia_about_cg(spec: schema.Aircraft, t_sb: np.ndarray, hub: np.ndarray) -> tuple:
    """Mass, first moment and inertia about the aircraft CG of all blades at rest (no flap,
    lag or pitch), summed over the blade azimuths (axisymmetric for three or more blades)."""
    mr, bl = spec.main_rotor, spec.main_rotor.blade
    nb, e = mr.blades, mr.hinge_offset_m
    xcg = bl.first_moment_kgm / bl.mass_kg
    i_total = np.zeros((3, 3))
    for k in range(nb):
        psi = 2 * math.pi * k / nb
        er = t_sb @ np.array([-math.cos(psi), math.sin(psi), 0.0])
        et = t_sb @ np.array([math.sin(psi), math.cos(psi), 0.0])
        up = t_sb @ np.array([0.0, 0.0, -1.0])
        axes = np.column_stack([er, et, up])  # span, chord, normal
        j = np.diag([bl.feather_inertia_kgm2, bl.flap_inertia_kgm2, bl.lag_inertia_kgm2])
        ih = axes @ j @ axes.T
        rho = xcg * er
        i_cg = ih - bl.mass_kg * (rho @ rho * np.eye(3) - np.outer(rho, rho))
        r = hub + e * er + rho
        i_total += i_cg + bl.mass_kg * (r @ r * np.eye(3) - np.outer(r, r))
    return nb * bl.mass_kg, i_total


def check_blade(bl: schema.Blade) -> None:
    """The rigid blade's inertias must satisfy the thin-body relation lag = flap + feather."""
    expected = bl.flap_inertia_kgm2 + bl.feather_inertia_kgm2
    if abs(bl.lag_inertia_kgm2 - expected) > 0.01 * expected:
        raise ValueError(
            f"main_rotor.blade.lag_inertia_kgm2 = {bl.lag_inertia_kgm2} is not flap + feather "
            f"inertia ({expected:.1f}) within 1 %: a thin rigid blade has "
            "I_lag = I_flap + I_feather"
        )


def elastic_modes(spec: schema.Aircraft, structure: schema.BladeStructure | None):
    """The elastic blade of the aircraft (fixed-interface modes at 100 % rotor speed)."""
    from rtsim.aircraft.elastic import elastic_blade
    from rtsim.aircraft.structure import blade_model

    if structure is None:
        raise ValueError(
            f"aircraft {spec.name!r}: elastic blades need main_rotor.blade.structure "
            "(spanwise blade data); this aircraft has rigid blades only"
        )
    bl = spec.main_rotor.blade
    return elastic_blade(
        blade_model(spec, structure),
        blade_stations(spec.main_rotor)[0],
        bl.elastic_modes,
        bl.elastic_damping_ratio,
    )


def put_lag_damper(put, bl: schema.Blade) -> None:
    """The geometric lag damper's parameters (rotor.lag_damper): the hub-side point in the
    hub frame of the unlagged blade (x radial, y lead, z up; m), the blade-side point, the
    pitch reference (rad) and the force table; ld_on 0 with the equivalent damper."""
    ld = bl.lag_damper
    put("ld_on", 1.0 if bl.lag_damper_model == "geometry" else 0.0)
    if ld is None:
        return
    # the file's point is given with the blade at its reference lag (+ lagging): turn it back
    # by that angle into the unlagged frame (a lagging blade turns from +y toward -y)
    z0 = ld.reference_lag_deg * DEG
    c, s = math.cos(z0), math.sin(z0)
    hx, hy, hz = -ld.hub_radial_m, -ld.hub_aft_m, -ld.hub_below_m
    put("ld_hub_x", c * hx + s * hy)
    put("ld_hub_y", -s * hx + c * hy)
    put("ld_hub_z", hz)
    put("ld_span", ld.span_offset_m)
    put("ld_arm", ld.arm_m)
    put("ld_th_ref", ld.pitch_reference_deg * DEG)
    put("ld_n", len(ld.rate_m_per_s))
    for i, (v, f) in enumerate(zip(ld.rate_m_per_s, ld.force_n, strict=True)):
        put(f"ld_v{i}", v)
        put(f"ld_f{i}", f)


def build_model(
    spec: schema.Aircraft,
    airfoil: schema.AirfoilTable,
    sha256: str,
    blades: str | None = None,
    structure: schema.BladeStructure | None = None,
) -> AircraftModel:
    """The frozen model; ``blades`` ("rigid" | "elastic") overrides the file's ``blades``, and
    elastic blades need the blade's ``structure`` table."""
    mr, bl, tr, ms = spec.main_rotor, spec.main_rotor.blade, spec.tail_rotor, spec.mass
    check_blade(bl)
    blades = blades or spec.blades
    if blades not in ("rigid", "elastic"):
        raise ValueError(f"blades must be 'rigid' or 'elastic', not {blades!r}")
    elastic = elastic_modes(spec, structure) if blades == "elastic" else None
    p = np.zeros(L.N_PARAMS)

    def put(name: str, value: float) -> None:
        p[L.PARAM[name]] = value

    omega = mr.rpm * 2 * math.pi / 60.0
    t_sb = shaft_to_body(mr.shaft_tilt_fwd_deg, mr.shaft_tilt_right_deg)
    hub = station_xyz(mr.hub_fs_m, mr.hub_wl_m, mr.hub_bl_m, ms)
    for name, value in [
        ("nb", mr.blades),
        ("radius", mr.radius_m),
        ("omega", omega),
        ("sgn", 1.0 if mr.rotation == "ccw" else -1.0),
        ("chord", mr.chord_m),
        ("twist", mr.twist_deg * DEG),
        ("hinge", mr.hinge_offset_m),
        ("root_cut", mr.root_cutout_m),
        ("tip_loss", mr.tip_loss_factor),
        ("n_st", mr.stations),
        ("hub_x", hub[0]),
        ("hub_y", hub[1]),
        ("hub_z", hub[2]),
        ("swash_phase", mr.swashplate_phase_deg * DEG),
        ("b_mass", bl.mass_kg),
        ("b_s", bl.first_moment_kgm),
        ("b_iflap", bl.flap_inertia_kgm2),
        # thin blade, perpendicular-axis theorem: I_lag = I_flap + I_feather exactly, so the
        # propeller moment (I_lag - I_flap) Omega^2 sin(theta) cos(theta) about the feathering
        # axis is right; the file's lag inertia is checked against it in check_blade()
        ("b_ilag", bl.flap_inertia_kgm2 + bl.feather_inertia_kgm2),
        ("b_ifeather", bl.feather_inertia_kgm2),
        ("b_xc", bl.cg_chord_offset_m),
        ("b_xac", bl.aero_center_offset_m),
        ("b_cz", 0.0 if bl.lag_damper_model == "geometry" else bl.lag_damper_nms_per_rad),
        ("b_kz", bl.lag_spring_nm_per_rad),
        ("b_z0", bl.lag_spring_zero_deg * DEG),
        ("b_kb", bl.flap_spring_nm_per_rad),
        ("pl_k", bl.link_stiffness_n_per_m(elastic is not None)),
        ("pl_arm", bl.pitch_horn_arm_m),
    ]:
        put(name, value)
    for i in range(3):
        for j in range(3):
            put(f"t{i}{j}", t_sb[i, j])
    k_phi = bl.link_stiffness_n_per_m(elastic is not None) * bl.pitch_horn_arm_m**2
    put("b_kphi", k_phi)
    # critical damping of the torsion mode includes the propeller-moment stiffness I Omega^2
    w_phi = math.sqrt(k_phi / bl.feather_inertia_kgm2 + omega * omega)
    put("b_cphi", 2.0 * bl.torsion_damping_ratio * bl.feather_inertia_kgm2 * w_phi)
    put_lag_damper(put, bl)
    cl = mr.component_loads
    put("shaft_station", cl.shaft_bending_station_m)
    put("scissors_arm", cl.stationary_scissors_arm_m)
    put("sp_bearing_r", cl.swashplate_bearing_radius_m)
    put("sp_bearing_mu", cl.swashplate_bearing_friction)
    dyn = mr.dynamic_stall
    put("ds_on", 0.0 if dyn.model == "off" else 1.0)
    put("ds_tp", dyn.pressure_lag_semichords)
    put("ds_tf", dyn.separation_lag_semichords)
    put("ds_tm", dyn.moment_lag_semichords)
    put("ds_tv", dyn.vortex_decay_semichords)
    put("ds_tvl", dyn.vortex_travel_semichords)
    m_blades, i_blades = blade_inertia_about_cg(spec, t_sb, hub)
    m_f = ms.gross_mass_kg - m_blades
    r_f = -m_blades * hub / m_f
    put("m_f", m_f)
    put("rf_x", r_f[0])
    put("rf_y", r_f[1])
    put("rf_z", r_f[2])
    # airframe inertia about the aircraft CG, moved to O is itself (O is the CG)
    put("if_xx", ms.ixx_kgm2)
    put("if_yy", ms.iyy_kgm2)
    put("if_zz", ms.izz_kgm2)
    put("if_xz", ms.ixz_kgm2)
    tr_pos = station_xyz(tr.fs_m, tr.wl_m, tr.bl_m, ms)
    for name, value in [
        ("tr_nb", tr.blades),
        ("tr_radius", tr.radius_m),
        ("tr_chord", tr.chord_m),
        ("tr_omega", tr.rpm * 2 * math.pi / 60.0),
        ("tr_twist", tr.twist_deg * DEG),
        ("tr_cant", tr.cant_deg * DEG),
        ("tr_x", tr_pos[0]),
        ("tr_y", tr_pos[1]),
        ("tr_z", tr_pos[2]),
        ("tr_dir", 1.0 if tr.thrust_to_right else -1.0),
        ("tr_a", tr.lift_slope_per_rad),
        ("tr_d0", tr.drag_d0),
        ("tr_d1", tr.drag_d1),
        ("tr_d2", tr.drag_d2),
        ("tr_tip", tr.tip_loss_factor),
        ("tr_tan_d3", math.tan(tr.delta3_deg * DEG)),
        ("tr_ib", tr.blade_flap_inertia_kgm2),
        ("tr_block", tr.blockage_factor),
        ("tr_block_v", tr.blockage_ramp_kt * KT_TO_MS),
        ("tr_th_min", tr.pitch_min_deg * DEG),
        ("tr_th_max", tr.pitch_max_deg * DEG),
    ]:
        put(name, value)
    fus_pos = station_xyz(
        spec.fuselage.ref_fs_m, spec.fuselage.ref_wl_m, spec.fuselage.ref_bl_m, ms
    )
    put("fus_x", fus_pos[0])
    put("fus_y", fus_pos[1])
    put("fus_z", fus_pos[2])
    st = spec.stabilator.surface
    st_pos = station_xyz(st.fs_m, st.wl_m, st.bl_m, ms)
    put("st_area", st.area_m2)
    put("st_x", st_pos[0])
    put("st_y", st_pos[1])
    put("st_z", st_pos[2])
    put("st_cant", st.cant_deg * DEG)
    stab = spec.stabilator
    put("st_kq", stab.pitch_rate_gain_deg_per_degps)  # deg per deg/s: rad per rad/s alike
    put("st_kay", stab.lateral_accel_gain_deg_per_kt_g * DEG)  # rad per (kt g)
    put("st_ay_lim", stab.lateral_accel_limit_g)
    put("st_ay_v0", stab.lateral_accel_speed_kt)
    put("st_ay_dv", stab.lateral_accel_speed_span_kt)
    # the collective stick (percent) from the main-rotor collective pitch, the mixer inverted
    # (thesis eq. 2.1: theta_MR = k1 + k2 X_col, X_col = pct / 100 travel_col)
    mix = spec.mixing
    put("st_col_th0", mix.k1_deg * DEG)
    put("st_col_per_rad", 100.0 / (mix.k2_deg_per_in * DEG * mix.travel_col_in))
    put("st_min", (stab.incidence_min_deg + st.incidence_deg) * DEG)
    put("st_max", (stab.incidence_max_deg + st.incidence_deg) * DEG)
    fin = spec.fin
    fin_pos = station_xyz(fin.fs_m, fin.wl_m, fin.bl_m, ms)
    put("fin_area", fin.area_m2)
    put("fin_x", fin_pos[0])
    put("fin_y", fin_pos[1])
    put("fin_z", fin_pos[2])
    put("fin_cant", fin.cant_deg * DEG)
    put("fin_inc", fin.incidence_deg * DEG)
    itf = spec.interference
    if itf.tables is None:
        put("k_fus_dw", itf.fuselage_downwash_factor)
        put("k_tail_dw", itf.tail_downwash_factor)
        put("tail_skew_lim", itf.tail_wake_skew_limit_deg * DEG)
    else:
        chi, a1f = itf.tables.wake_skew_deg, itf.tables.flapping_a1f_deg
        put("itf_on", 1.0)
        put("itf_chi0", chi[0] * DEG)
        put("itf_dchi", (chi[1] - chi[0]) * DEG)
        put("itf_a1f0", a1f[0] * DEG)
        put("itf_da1f", (a1f[1] - a1f[0]) * DEG)
    put("g0", G0)
    put("n_el", 0 if elastic is None else elastic.n)
    afg, af, clalpha = resample_airfoil(airfoil)
    fus_a, fus_b, fus = fuselage_tables(spec.fuselage)
    st_tab = surface_table(st)
    sched = stabilator_schedule(spec.stabilator)
    mdl = tuple(
        np.ascontiguousarray(a, dtype=np.float64)
        for a in (
            p,
            blade_stations(mr),
            afg,
            af,
            clalpha,
            fus_a,
            fus_b,
            fus,
            st_tab,
            surface_table(fin),
            sched,
            elastic_array(elastic, mr.stations),
            interference_tables(itf),
            stabilator_flow_table(itf),
            tail_flow_table(itf),
        )
    )
    for a in mdl:
        a.setflags(write=False)
    frame = spec.frame
    dt = 1.0 / frame.frame_rate_hz
    return AircraftModel(
        name=spec.name,
        spec=spec,
        airfoil=airfoil,
        file_sha256=sha256,
        mdl=mdl,
        nb=mr.blades,
        n_states=L.n_states(mr.blades, 0 if elastic is None else elastic.n),
        frame_rate_hz=frame.frame_rate_hz,
        substeps=frame.substeps,
        dt_frame_s=dt,
        dt_sub_s=dt / frame.substeps,
        omega_radps=omega,
        mass_kg=ms.gross_mass_kg,
        blades=blades,
        elastic=elastic,
    )


def stabilator_schedule(stab: schema.Stabilator) -> np.ndarray:
    """The stabilator's incidence schedule as one array: row 0 from column 1 on the collective
    stick breakpoints (percent; one column, value unused, for a 1-D schedule), column 0 from row 1
    on the equivalent-airspeed breakpoints (kt), the rest the incidence (rad) with the surface's
    own incidence added (rtsim.physics.assembly.stabilator_incidence)."""
    v = np.asarray(stab.schedule_airspeed_kt, float)
    if stab.schedule_collective_pct is None:
        cols = np.array([50.0])
        inc = np.asarray(stab.schedule_incidence_deg, float)[:, None]
    else:
        cols = np.asarray(stab.schedule_collective_pct, float)
        inc = np.asarray(stab.schedule_incidence_by_collective_deg, float)
    sched = np.zeros((v.size + 1, cols.size + 1))
    sched[0, 1:] = cols
    sched[1:, 0] = v
    sched[1:, 1:] = np.radians(inc + stab.surface.incidence_deg)
    return sched


def interference_tables(itf) -> np.ndarray:
    """GENHEL's interference factors as [table][A1F][chi]: fuselage x, z, tail x, z (layout
    ITF_*); one zero cell per table when the aircraft gives constant factors instead."""
    if itf.tables is None:
        return np.zeros((4, 2, 2))
    t = itf.tables
    return np.array([t.fuselage_x, t.fuselage_z, t.tail_x, t.tail_z], dtype=np.float64)


def stabilator_flow_table(itf) -> np.ndarray:
    """Rows: fuselage alpha (rad), the stabilator's dynamic-pressure ratio, its downwash angle
    (rad), on the union of the two tables' breakpoints (exact: both are piecewise linear);
    ratio 1 and no downwash without tables."""
    if itf.tables is None:
        return np.array([[-math.pi, math.pi], [1.0, 1.0], [0.0, 0.0]])
    t = itf.tables
    alpha = np.union1d(t.stabilator_q_alpha_deg, t.stabilator_downwash_alpha_deg)
    q = np.interp(alpha, t.stabilator_q_alpha_deg, t.stabilator_q_ratio)
    eps = np.interp(alpha, t.stabilator_downwash_alpha_deg, t.stabilator_downwash_deg)
    return np.vstack([np.radians(alpha), q, np.radians(eps)])


def tail_flow_table(itf) -> np.ndarray:
    """Rows: sideslip psi = -beta (rad), the fin's and tail rotor's dynamic-pressure ratio, the
    fuselage's sidewash angle (rad), on the union of the two tables' breakpoints (exact: both are
    piecewise linear); ratio 1 and no sidewash where a table is not given."""
    t = itf.tables
    q_axis = None if t is None else t.fin_q_sideslip_deg
    s_axis = None if t is None else t.sidewash_sideslip_deg
    psi = np.union1d(q_axis or [-180.0, 180.0], s_axis or [-180.0, 180.0])
    q = np.ones_like(psi) if q_axis is None else np.interp(psi, q_axis, t.fin_q_ratio)
    sw = np.zeros_like(psi) if s_axis is None else np.interp(psi, s_axis, t.sidewash_deg)
    return np.vstack([np.radians(psi), q, np.radians(sw)])


def elastic_array(elastic, stations: int) -> np.ndarray:
    """The packed modes the kernels read; no rows for rigid blades."""
    from rtsim.aircraft.elastic import EL_SHAPES, SHAPE_ROWS

    if elastic is None:
        return np.zeros((0, EL_SHAPES + SHAPE_ROWS * stations))
    return elastic.packed()


def load_model(
    name_or_path: str | Path = "utility",
    blades: str | None = None,
    gross_mass_kg: float | None = None,
) -> AircraftModel:
    """Load and validate an aircraft file and its airfoil, and build the frozen model.

    ``blades`` ("rigid" | "elastic", None: the file's ``blades`` key) selects the blade model;
    ``gross_mass_kg`` (None: the file's) flies another loading (``with_gross_mass``).
    """
    from rtsim.aircraft import (
        aircraft_file_bytes,
        aircraft_path,
        load_aircraft,
        load_airfoil,
        load_blade_structure,
        with_gross_mass,
    )

    spec = load_aircraft(name_or_path)
    if gross_mass_kg is not None:
        spec = with_gross_mass(spec, gross_mass_kg)
    _, sha = aircraft_file_bytes(name_or_path)
    structure = None
    if (blades or spec.blades) == "elastic" and spec.main_rotor.blade.structure is not None:
        structure = load_blade_structure(
            spec.main_rotor.blade.structure, aircraft_path(name_or_path)
        )
    return build_model(spec, load_airfoil(spec.main_rotor.airfoil), sha, blades, structure)
