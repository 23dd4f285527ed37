"""The NACA 0012 table obeys the physics of a symmetric section and matches independent data."""

from __future__ import annotations

import math
from itertools import pairwise

import pytest

from rtsim import aircraft as ac


@pytest.fixture(scope="module")
def naca():
    return ac.load_airfoil("naca0012")


def _at(table, row: list[float], alpha_deg: float) -> float:
    i = table.alpha_deg.index(float(alpha_deg))
    return row[i]


def test_grid_covers_the_circle(naca):
    assert naca.alpha_deg[0] == -180.0 and naca.alpha_deg[-1] == 180.0
    steps = [b - a for a, b in pairwise(naca.alpha_deg)]
    inner = [s for a, s in zip(naca.alpha_deg[:-1], steps, strict=True) if -30.0 <= a < 30.0]
    assert max(inner) <= 1.0 and max(steps) <= 10.0
    assert naca.mach[0] == 0.0 and naca.mach[-1] == 1.0


def test_symmetric_section(naca):
    n = len(naca.alpha_deg)
    assert all(a == -b for a, b in zip(naca.alpha_deg, reversed(naca.alpha_deg), strict=True))
    for cl, cd, cm in zip(naca.cl, naca.cd, naca.cm, strict=True):
        assert _at(naca, cl, 0) == 0.0 and _at(naca, cm, 0) == 0.0
        assert _at(naca, cl, 180) == 0.0 and _at(naca, cl, -180) == 0.0
        for i in range(n):
            assert cl[i] == pytest.approx(-cl[n - 1 - i], abs=1e-9)
            assert cm[i] == pytest.approx(-cm[n - 1 - i], abs=1e-9)
            assert cd[i] == pytest.approx(cd[n - 1 - i], abs=1e-9)
            assert cd[i] > 0.0


@pytest.mark.parametrize("mach", [0.0, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8])
def test_lift_slope_is_prandtl_glauert_below_stall(naca, mach):
    row = naca.cl[naca.mach.index(mach)]
    slope = (_at(naca, row, 1) - _at(naca, row, -1)) / math.radians(2.0)
    assert slope == pytest.approx(2 * math.pi / math.sqrt(1 - mach**2), rel=0.15)


def test_stall_weakens_with_mach(naca):
    """Static cl_max of the NACA 0012 falls as Mach number rises (shock-induced separation)."""
    inner = [i for i, a in enumerate(naca.alpha_deg) if 0.0 <= a <= 20.0]
    cl_max = {m: max(naca.cl[k][i] for i in inner) for k, m in enumerate(naca.mach)}
    assert 1.2 <= cl_max[0.3] <= 1.6  # published low-Mach range for the section
    assert cl_max[0.3] > cl_max[0.4] > cl_max[0.5] > cl_max[0.6] > cl_max[0.7]


def test_drag_divergence(naca):
    cd0 = {m: _at(naca, naca.cd[k], 0) for k, m in enumerate(naca.mach)}
    assert cd0[0.5] == pytest.approx(cd0[0.0], rel=0.05)  # subcritical: no wave drag
    assert cd0[0.7] < 1.2 * cd0[0.0]
    assert cd0[0.8] > 2.0 * cd0[0.0]  # past drag divergence (about M 0.75-0.8 at zero lift)
    assert cd0[0.9] > cd0[0.85] > cd0[0.8]


def test_flat_plate_and_moment_stall(naca):
    for cd, cm in zip(naca.cd, naca.cm, strict=True):
        assert 1.8 <= _at(naca, cd, 90) <= 2.2  # 2-D flat plate normal to the flow
        assert -0.6 <= _at(naca, cm, 90) <= -0.4  # centre of pressure near mid-chord
        for a in (20, 25, 30, 45):
            assert _at(naca, cm, a) < -0.05  # nose-down moment past stall


# Sheldahl & Klimas SAND80-2114 (1981), NACA 0012 post-stall cl, cd (the marek-cel/mscsim-docs
# transcription): an independent data set from the TN-3361 one the table uses.
SHELDAHL = [(40, 1.075, 0.920), (60, 0.875, 1.470), (90, 0.070, 1.800), (120, -0.735, 1.465),
            (135, -0.945, 1.085), (150, -0.850, 0.575), (170, -0.850, 0.140)]  # fmt: skip


@pytest.mark.parametrize("alpha, cl_ref, cd_ref", SHELDAHL)
def test_deep_stall_agrees_with_sheldahl_klimas(naca, alpha, cl_ref, cd_ref):
    k = naca.mach.index(0.3)
    assert _at(naca, naca.cl[k], alpha) == pytest.approx(cl_ref, abs=0.15)
    assert _at(naca, naca.cd[k], alpha) == pytest.approx(cd_ref, abs=0.3)


def _cn(naca, k: int, alpha_deg: float) -> float:
    a = math.radians(alpha_deg)
    cl, cd = _at(naca, naca.cl[k], alpha_deg), _at(naca, naca.cd[k], alpha_deg)
    return cl * math.cos(a) + cd * math.sin(a)


def _aerodynamic_centre(naca, mach: float) -> float:
    """x_ac / c from the moment and normal-force slopes between -1 and +1 deg."""
    k = naca.mach.index(mach)
    dcm = _at(naca, naca.cm[k], 1) - _at(naca, naca.cm[k], -1)
    return 0.25 - dcm / (_cn(naca, k, 1) - _cn(naca, k, -1))


# Leishman & Beddoes (1989), J. AHS 34(3), NACA 0012 table: K0 = 0.25 - x_ac/c by Mach.
LB_K0 = {0.3: 0.0025, 0.4: 0.006, 0.5: 0.02, 0.6: 0.038}


@pytest.mark.parametrize("mach, k0", LB_K0.items())
def test_attached_aerodynamic_centre_is_leishman_beddoes(naca, mach, k0):
    """Below M 0.6 separation at 1 deg is negligible, so the small-angle a.c. is theirs (within
    0.008 c: the trailing-edge separation term adds up to 0.006 c at M 0.6)."""
    assert _aerodynamic_centre(naca, mach) == pytest.approx(0.25 - k0, abs=0.008)


def test_aerodynamic_centre_moves_forward_then_aft_with_mach(naca):
    """Subcritical compressibility moves the a.c. ahead of the quarter chord (to about 0.21 c at
    M 0.6 in Leishman & Beddoes' fit); past drag divergence (M 0.75) shock-induced separation
    moves it behind, so the advancing tip feels a nose-down moment (Mach tuck)."""
    x = {m: _aerodynamic_centre(naca, m) for m in (0.3, 0.6, 0.75, 0.8, 0.85)}
    assert x[0.6] < x[0.3] < 0.25
    for m in (0.75, 0.8, 0.85):
        assert 0.25 < x[m] < 0.30
        assert _at(naca, naca.cm[naca.mach.index(m)], 2) < -0.005  # nose-down
    for m in (0.5, 0.6):
        assert _at(naca, naca.cm[naca.mach.index(m)], 2) > 0.003  # nose-up: a.c. ahead


# Sheldahl & Klimas, SAND80-2114 (1981), NACA 0012 quarter-chord cm at Re 1.76e6 (transcribed
# at www.cyberiad.net/library/airfoils/foildata/n0012cm.htm): independent low-speed data.
SHELDAHL_CM = [(2, 0.000), (4, 0.003), (6, 0.004), (8, 0.000)]


@pytest.mark.parametrize("alpha, cm_ref", SHELDAHL_CM)
def test_low_speed_moment_agrees_with_sheldahl_klimas(naca, alpha, cm_ref):
    """Within 0.006, about the spread of their values between Re 0.86e6 and 1.76e6."""
    for mach in (0.0, 0.3):
        k = naca.mach.index(mach)
        assert _at(naca, naca.cm[k], alpha) == pytest.approx(cm_ref, abs=0.006)
        assert _at(naca, naca.cm[k], -alpha) == pytest.approx(-cm_ref, abs=0.006)


def test_a_table_at_one_mach_number_holds_at_every_mach(naca, tmp_path):
    """An airfoil measured at one Mach number only (incompressible data) flies its one row at
    every Mach number: the resampled grid keeps two equal rows, so the kernel's Mach cells never
    read past the table (they did before: an out-of-bounds read)."""
    import numpy as np

    from rtsim.aircraft.model import resample_airfoil
    from rtsim.physics.airfoil import section_coefficients

    i = naca.mach.index(0.3)
    rows = {k: getattr(naca, k)[i] for k in ("cl", "cd", "cm")}
    lines = ['name = "one-mach"', 'source = "naca0012 at M 0.3"', "mach = [0.3]"]
    lines.append(f"alpha_deg = {naca.alpha_deg}")
    lines += [f"{k} = [{v}]" for k, v in rows.items()]
    text = "\n".join(lines) + "\n"
    path = tmp_path / "one_mach.toml"
    path.write_text(text)
    afg, af, clalpha = resample_airfoil(ac.load_airfoil(path))
    n_mach = int(afg[5])
    assert n_mach == 2 and af.size == n_mach * int(afg[2]) * 3
    assert np.array_equal(clalpha[:, 0], clalpha[:, 1])  # one slope and stall angle
    no_stall = np.zeros((1, 5))
    for alpha_deg in (-170.0, -10.0, 0.0, 4.0, 12.0, 90.0):
        expected = [np.interp(alpha_deg, naca.alpha_deg, rows[k]) for k in ("cl", "cd", "cm")]
        for mach in (0.0, 0.3, 0.32, 0.6, 0.95):  # below, in and above the one cell
            got = section_coefficients(
                math.radians(alpha_deg), mach, no_stall, 0, 0.0, 0.0, afg, af, clalpha, 7.0
            )  # static tables, no pitch rate
            assert got == pytest.approx(expected, abs=2e-3), (alpha_deg, mach)


def test_resampling_interpolates_as_numpy_does_to_the_bit():
    """interp_rows (every Mach column in one call) keeps np.interp's arithmetic: the kernels'
    tables, and so every trajectory, stay the same bits as with a call per column."""
    import numpy as np

    from rtsim.aircraft.model import interp_rows

    rng = np.random.default_rng(7)
    for _ in range(100):
        xp = np.unique(rng.uniform(0.0, 1.0, rng.integers(2, 12)))
        if xp.size < 2:
            continue
        fp = rng.normal(size=(xp.size, 40))
        # breakpoints, the ends, and beyond them (held at the end values)
        x = np.concatenate([np.linspace(xp[0] - 0.1, xp[-1] + 0.1, 23), xp])
        ref = np.array([np.interp(x, xp, fp[:, j]) for j in range(fp.shape[1])]).T
        assert interp_rows(x, xp, fp).tobytes() == ref.tobytes()


def test_a_loaded_table_is_the_callers_own(naca):
    """Files are parsed once per process (aircraft._parse_toml); a table one caller changes
    must not leak into the next load of the same file."""
    mine = ac.load_airfoil("naca0012")
    mine.cl[0][0] = 99.0
    again = ac.load_airfoil("naca0012")
    assert again.cl[0][0] == naca.cl[0][0] != 99.0
    assert again.cl is not mine.cl
