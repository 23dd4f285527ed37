"""Aircraft definitions as data: load and validate aircraft files and airfoil tables.

``load_aircraft("utility")`` reads ``rtsim/aircraft/utility.toml`` (or any path) into the frozen
:class:`rtsim.aircraft.schema.Aircraft`; ``load_airfoil("naca0012")`` reads
``rtsim/aircraft/airfoils/naca0012.toml``. A bad file raises :class:`AircraftFileError` naming
the file and the offending key (``main_rotor.radius_m``). Besides what the schema checks (types,
ranges, unknown and missing keys) the loader checks what msgspec cannot express: table shapes,
ascending breakpoints, airfoil angle coverage, the rotor azimuth step per physics substep, tip
Mach numbers and physically possible mass properties.

This module is light on purpose (standard library and msgspec only, no numba, no numpy), so
tools that only read aircraft files stay fast to import.
"""

from __future__ import annotations

import functools
import hashlib
import math
import re
import tomllib
from pathlib import Path

import msgspec

from rtsim.aircraft import schema
from rtsim.physics import layout as L

__all__ = [
    "AIRCRAFT_DIR",
    "AIRFOIL_DIR",
    "AircraftFileError",
    "aircraft_file_bytes",
    "aircraft_path",
    "BLADE_DIR",
    "builtin_aircraft",
    "load_aircraft",
    "load_airfoil",
    "load_blade_structure",
    "validate_aircraft",
    "validate_airfoil",
]

AIRCRAFT_DIR = Path(__file__).resolve().parent
AIRFOIL_DIR = AIRCRAFT_DIR / "airfoils"
BLADE_DIR = AIRCRAFT_DIR / "blades"

MAX_AZIMUTH_STEP_DEG = 5.0  # blade azimuth per physics substep, at most (the utility: 3.87 deg)
SEA_LEVEL_SOUND_SPEED_MPS = 340.294  # ISA sea level
_TABLE_TOLERANCE_DEG = 1e-9


class AircraftFileError(ValueError):
    """A malformed aircraft or airfoil file; ``path`` and ``key`` say where."""

    def __init__(self, path: Path | str, key: str | None, problem: str):
        self.path = Path(path)
        self.key = key
        self.problem = problem
        where = f"{self.path}: {key}: " if key else f"{self.path}: "
        super().__init__(where + problem)


def builtin_aircraft() -> list[str]:
    """Names of the aircraft files shipped in ``rtsim/aircraft/``."""
    return sorted(p.stem for p in AIRCRAFT_DIR.glob("*.toml"))


def _resolve(name_or_path: str | Path, directory: Path) -> Path:
    """A built-in name (``utility``) or a path to a ``.toml`` file."""
    text = str(name_or_path)
    looks_like_path = isinstance(name_or_path, Path) or "/" in text or text.endswith(".toml")
    if looks_like_path:
        return Path(name_or_path)
    if not re.fullmatch(r"[A-Za-z0-9_\-]+", text):
        raise AircraftFileError(text, None, "not a built-in name or a path to a .toml file")
    return directory / f"{text}.toml"


def _read_bytes(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except OSError as exc:
        raise AircraftFileError(path, None, f"cannot read: {exc.strerror or exc}") from exc


def aircraft_path(name_or_path: str | Path) -> Path:
    """The file a built-in name (``utility``) or a path stands for (not checked to exist)."""
    return _resolve(name_or_path, AIRCRAFT_DIR)


def aircraft_file_bytes(name_or_path: str | Path) -> tuple[bytes, str]:
    """The file's exact bytes and their SHA-256 (hex), for run metadata."""
    data = _read_bytes(_resolve(name_or_path, AIRCRAFT_DIR))
    return data, hashlib.sha256(data).hexdigest()


def _key_from_msgspec(message: str) -> tuple[str | None, str]:
    """Turn msgspec's ``... - at `$.a.b[2]``` into (``a.b[2]``, problem text)."""
    problem, _, where = message.rpartition(" - at `")
    if not problem:
        problem, where = message, ""
    path = where.rstrip("`").removeprefix("$").lstrip(".")
    field = re.search(r"(?:unknown|missing required) field `([^`]+)`", problem)
    if field:
        path = f"{path}.{field.group(1)}" if path else field.group(1)
    return (path or None), problem


def _decode(path: Path, data: bytes, kind: type[msgspec.Struct]):
    """TOML bytes -> validated struct, every failure as AircraftFileError."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise AircraftFileError(path, None, f"not UTF-8 text ({exc.reason})") from exc
    try:
        raw = _parse_toml(text)
    except tomllib.TOMLDecodeError as exc:
        raise AircraftFileError(path, None, f"TOML syntax error: {exc}") from exc
    try:
        return msgspec.convert(raw, kind, strict=True)
    except msgspec.ValidationError as exc:
        key, problem = _key_from_msgspec(str(exc))
        value = _lookup(raw, key)
        if value is not _MISSING and not isinstance(value, dict | list):
            problem += f" (got {value!r})"
        raise AircraftFileError(path, key, problem) from exc


@functools.lru_cache(maxsize=16)
def _parse_toml(text: str) -> dict:
    """tomllib's parse, remembered by the text: the airfoil tables take tens of ms to parse in
    pure Python, and a process builds the same model again and again (replays, sweeps, tests).
    Safe to share: msgspec.convert copies every container into the struct, and the raw dict is
    only read (``_lookup``)."""
    return tomllib.loads(text)


_MISSING = object()


def _lookup(raw: object, key: str | None) -> object:
    """The raw TOML value at a dotted key like ``a.b[2][3]``, or _MISSING."""
    if not key:
        return _MISSING
    node = raw
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", key):
        try:
            node = node[int(part[1:-1])] if part.startswith("[") else node[part]
        except (KeyError, IndexError, TypeError, ValueError):
            return _MISSING
    return node


# ---------------------------------------------------------------------------------- checks


def _check(cond: bool, path: Path, key: str, problem: str) -> None:
    if not cond:
        raise AircraftFileError(path, key, problem)


def _check_ascending(values: list[float], path: Path, key: str) -> None:
    _check(len(values) >= 2, path, key, f"needs at least 2 breakpoints, has {len(values)}")
    for i in range(1, len(values)):
        _check(
            values[i] > values[i - 1],
            path,
            f"{key}[{i}]",
            f"breakpoints must be strictly ascending ({values[i - 1]} then {values[i]})",
        )


def _check_finite_table(rows: list[list[float]], path: Path, key: str) -> None:
    for i, row in enumerate(rows):
        if all(map(math.isfinite, row)):  # the common case at C speed; find the culprit else
            continue
        for j, v in enumerate(row):
            _check(math.isfinite(v), path, f"{key}[{i}][{j}]", f"not a finite number ({v})")


def _check_shape(
    rows: list[list[float]], n_rows: int, n_cols: int, path: Path, key: str, what: str
) -> None:
    _check(
        len(rows) == n_rows,
        path,
        key,
        f"{len(rows)} rows, expected {n_rows} (one per {what[0]})",
    )
    for i, row in enumerate(rows):
        _check(
            len(row) == n_cols,
            path,
            f"{key}[{i}]",
            f"{len(row)} columns, expected {n_cols} (one per {what[1]})",
        )
    _check_finite_table(rows, path, key)


def _check_series(values: list[float], n: int, path: Path, key: str, against: str) -> None:
    _check(len(values) == n, path, key, f"{len(values)} values, expected {n} (one per {against})")
    for i, v in enumerate(values):
        _check(math.isfinite(v), path, f"{key}[{i}]", f"not a finite number ({v})")


def _check_surface(surface: schema.Surface, path: Path, key: str) -> None:
    _check_ascending(surface.alpha_deg, path, f"{key}.alpha_deg")
    n = len(surface.alpha_deg)
    _check_series(surface.cl, n, path, f"{key}.cl", f"{key}.alpha_deg")
    _check_series(surface.cd, n, path, f"{key}.cd", f"{key}.alpha_deg")


def _check_uniform(values: list[float], path: Path, key: str) -> None:
    """Ascending in equal steps (the kernel indexes the table by arithmetic, not search)."""
    _check_ascending(values, path, key)
    step = values[1] - values[0]
    for i in range(2, len(values)):
        gap = values[i] - values[i - 1]
        _check(
            abs(gap - step) <= 1e-9 * max(1.0, abs(step)),
            path,
            f"{key}[{i}]",
            f"breakpoints must be equally spaced ({step:g} first, then {gap:g})",
        )


def _check_interference(itf: schema.Interference, path: Path) -> None:
    key = "interference"
    constants = (
        itf.fuselage_downwash_factor,
        itf.tail_downwash_factor,
        itf.tail_wake_skew_limit_deg,
    )
    if itf.tables is None:
        _check(
            None not in constants,
            path,
            key,
            "needs either tables or all of fuselage_downwash_factor, tail_downwash_factor and "
            "tail_wake_skew_limit_deg",
        )
        return
    _check(
        constants == (None, None, None),
        path,
        key,
        "gives tables and constant factors: keep one (the tables replace the constants)",
    )
    tab = itf.tables
    _check_uniform(tab.wake_skew_deg, path, f"{key}.tables.wake_skew_deg")
    _check_uniform(tab.flapping_a1f_deg, path, f"{key}.tables.flapping_a1f_deg")
    shape = (len(tab.flapping_a1f_deg), len(tab.wake_skew_deg))
    for name in ("fuselage_x", "fuselage_z", "tail_x", "tail_z"):
        rows = getattr(tab, name)
        _check_shape(rows, *shape, path, f"{key}.tables.{name}", ("A1F", "wake skew angle"))
    for axis, values in (
        ("stabilator_q_alpha_deg", "stabilator_q_ratio"),
        ("stabilator_downwash_alpha_deg", "stabilator_downwash_deg"),
        ("fin_q_sideslip_deg", "fin_q_ratio"),
        ("sidewash_sideslip_deg", "sidewash_deg"),
    ):
        given = (getattr(tab, axis) is not None, getattr(tab, values) is not None)
        _check(given[0] == given[1], path, f"{key}.tables", f"{axis} and {values} go together")
        if not given[0]:
            continue
        _check_ascending(getattr(tab, axis), path, f"{key}.tables.{axis}")
        _check_series(
            getattr(tab, values), len(getattr(tab, axis)), path, f"{key}.tables.{values}", axis
        )


def _check_fuselage(fuselage: schema.Fuselage, path: Path) -> None:
    tables = fuselage.tables
    key = "fuselage.tables"
    _check_ascending(tables.alpha_deg, path, f"{key}.alpha_deg")
    _check_ascending(tables.beta_deg, path, f"{key}.beta_deg")
    n_a, n_b = len(tables.alpha_deg), len(tables.beta_deg)
    for name in ("drag_m2", "lift_m2", "side_m2", "roll_m3", "pitch_m3", "yaw_m3"):
        rows = getattr(tables, name)
        _check_shape(rows, n_a, n_b, path, f"{key}.{name}", ("alpha_deg", "beta_deg"))


def _rotor_speed_radps(rpm: float) -> float:
    return rpm * 2.0 * math.pi / 60.0


def _check_rotors(aircraft: schema.Aircraft, path: Path) -> None:
    mr, tr, frame = aircraft.main_rotor, aircraft.tail_rotor, aircraft.frame
    dt_s = 1.0 / (frame.frame_rate_hz * frame.substeps)
    step_deg = math.degrees(_rotor_speed_radps(mr.rpm) * dt_s)
    _check(
        step_deg <= MAX_AZIMUTH_STEP_DEG,
        path,
        "frame.substeps",
        f"main-rotor azimuth step {step_deg:.2f} deg per substep exceeds "
        f"{MAX_AZIMUTH_STEP_DEG} deg (raise substeps or frame_rate_hz)",
    )
    for key, rotor in (("main_rotor", mr), ("tail_rotor", tr)):
        mach = _rotor_speed_radps(rotor.rpm) * rotor.radius_m / SEA_LEVEL_SOUND_SPEED_MPS
        _check(mach < 1.0, path, f"{key}.rpm", f"hover tip Mach {mach:.2f} is not below 1")
    _check(
        mr.hinge_offset_m < mr.root_cutout_m < mr.radius_m,
        path,
        "main_rotor.root_cutout_m",
        f"need hinge_offset_m < root_cutout_m < radius_m "
        f"({mr.hinge_offset_m} < {mr.root_cutout_m} < {mr.radius_m})",
    )
    _check(
        tr.pitch_min_deg < tr.pitch_max_deg,
        path,
        "tail_rotor.pitch_max_deg",
        f"must exceed pitch_min_deg ({tr.pitch_min_deg})",
    )


def _check_blade(aircraft: schema.Aircraft, path: Path) -> None:
    mr = aircraft.main_rotor
    blade = mr.blade
    span_m = mr.radius_m - mr.hinge_offset_m
    key = "main_rotor.blade"
    _check(
        blade.first_moment_kgm <= blade.mass_kg * span_m,
        path,
        f"{key}.first_moment_kgm",
        f"puts the blade CG beyond the tip ({blade.first_moment_kgm / blade.mass_kg:.3f} m "
        f"from the hinge, span {span_m:.3f} m)",
    )
    # Cauchy-Schwarz: a real mass distribution has I * m >= S^2
    _check(
        blade.flap_inertia_kgm2 * blade.mass_kg >= blade.first_moment_kgm**2 * (1 - 1e-9),
        path,
        f"{key}.flap_inertia_kgm2",
        "smaller than first_moment^2 / mass: no real blade has it",
    )
    _check(
        blade.lag_inertia_kgm2 * blade.mass_kg >= blade.first_moment_kgm**2 * (1 - 1e-9),
        path,
        f"{key}.lag_inertia_kgm2",
        "smaller than first_moment^2 / mass: no real blade has it",
    )
    _check_quarter_chord_line(blade.quarter_chord_line, path, f"{key}.quarter_chord_line")
    _check_lag_damper(blade, path, key)


def _check_lag_damper(blade: schema.Blade, path: Path, key: str) -> None:
    """The geometric damper needs its table: a real length, rates from 0 ascending (at most
    LD_MAX_POINTS), forces from 0 that never fall (a damper's force grows with its rate)."""
    ld = blade.lag_damper
    if blade.lag_damper_model == "geometry":
        _check(ld is not None, path, f"{key}.lag_damper", 'needed by lag_damper_model = "geometry"')
    if ld is None:
        return
    k = f"{key}.lag_damper"
    for name in ("hub_radial_m", "hub_aft_m", "hub_below_m", "span_offset_m", "arm_m"):
        v = getattr(ld, name)
        ok = math.isfinite(v) and abs(v) < _OFFSET_LIMIT_M
        _check(ok, path, f"{k}.{name}", f"{v} m: no attachment is a metre from the hinge")
    # the damper's length at the reference pose (rotor.lag_damper divides by it)
    length = math.hypot(ld.span_offset_m + ld.hub_radial_m, ld.hub_aft_m - ld.arm_m, ld.hub_below_m)
    _check(length > 0.01, path, k, f"the damper is {length:.4f} m long at its reference pose")
    _check_ascending(ld.rate_m_per_s, path, f"{k}.rate_m_per_s")
    _check_series(ld.force_n, len(ld.rate_m_per_s), path, f"{k}.force_n", f"{k}.rate_m_per_s")
    n = len(ld.rate_m_per_s)
    most = L.LD_MAX_POINTS
    _check(n <= most, path, f"{k}.rate_m_per_s", f"{n} points, at most {most}")
    _check(ld.rate_m_per_s[0] == 0.0, path, f"{k}.rate_m_per_s[0]", "must be 0 (sign-symmetric)")
    _check(ld.force_n[0] == 0.0, path, f"{k}.force_n[0]", "must be 0 (no force at rest)")
    for i in range(1, n):
        _check(
            ld.force_n[i] >= ld.force_n[i - 1],
            path,
            f"{k}.force_n[{i}]",
            f"falls with rate ({ld.force_n[i - 1]} then {ld.force_n[i]}): no damper",
        )


def _check_quarter_chord_line(line: schema.PointTable | None, path: Path, key: str) -> None:
    """Ascending radii, one finite offset per radius, no offset a metre or more."""
    if line is None:
        return
    _check_ascending(line.r_m, path, f"{key}.r_m")
    _check_series(line.values, len(line.r_m), path, f"{key}.values", f"{key}.r_m")
    for i, v in enumerate(line.values):
        _check(abs(v) < _OFFSET_LIMIT_M, path, f"{key}.values[{i}]", f"offset of {v} m is no blade")


def _check_mass(mass: schema.Mass, path: Path) -> None:
    ixx, iyy, izz, ixz = mass.ixx_kgm2, mass.iyy_kgm2, mass.izz_kgm2, mass.ixz_kgm2
    _check(math.isfinite(ixz), path, "mass.ixz_kgm2", "not a finite number")
    _check(
        ixx * izz - ixz * ixz > 0.0,
        path,
        "mass.ixz_kgm2",
        f"inertia tensor not positive definite (Ixx Izz - Ixz^2 = {ixx * izz - ixz * ixz:.1f})",
    )
    # principal moments of a real body obey the triangle inequalities
    mean, half = 0.5 * (ixx + izz), math.hypot(0.5 * (ixx - izz), ixz)
    principal = sorted((iyy, mean - half, mean + half))
    _check(
        principal[0] + principal[1] >= principal[2] * (1 - 1e-9),
        path,
        "mass",
        f"principal moments {[round(p, 1) for p in principal]} violate the triangle "
        "inequality: no real mass distribution has them",
    )


def _check_stabilator(stab: schema.Stabilator, path: Path) -> None:
    """One schedule, 1-D against airspeed or 2-D against airspeed and collective."""
    _check_ascending(stab.schedule_airspeed_kt, path, "stabilator.schedule_airspeed_kt")
    n_v = len(stab.schedule_airspeed_kt)
    one_d = stab.schedule_incidence_deg is not None
    two_d = stab.schedule_collective_pct is not None
    _check(
        one_d != two_d,
        path,
        "stabilator",
        "give schedule_incidence_deg, or schedule_collective_pct with "
        "schedule_incidence_by_collective_deg: keep one",
    )
    if one_d:
        _check(
            stab.schedule_incidence_by_collective_deg is None,
            path,
            "stabilator.schedule_incidence_by_collective_deg",
            "needs schedule_collective_pct (and no schedule_incidence_deg)",
        )
        _check_series(
            stab.schedule_incidence_deg,
            n_v,
            path,
            "stabilator.schedule_incidence_deg",
            "stabilator.schedule_airspeed_kt",
        )
        return
    cols = stab.schedule_collective_pct
    _check_ascending(cols, path, "stabilator.schedule_collective_pct")
    rows = stab.schedule_incidence_by_collective_deg
    key = "stabilator.schedule_incidence_by_collective_deg"
    _check(rows is not None, path, key, "is missing (schedule_collective_pct is given)")
    _check(len(rows) == n_v, path, key, f"has {len(rows)} rows for {n_v} airspeeds")
    for k, row in enumerate(rows):
        _check(
            len(row) == len(cols),
            path,
            f"{key}[{k}]",
            f"has {len(row)} values for {len(cols)} collective positions",
        )


def _check_controls(aircraft: schema.Aircraft, path: Path) -> None:
    _check_stabilator(aircraft.stabilator, path)
    for name in ("k2_deg_per_in", "k4_deg_per_in", "k6_deg_per_in", "k9_deg_per_in"):
        _check(
            getattr(aircraft.mixing, name) != 0.0,
            path,
            f"mixing.{name}",
            "is zero: the mixer (and the stabilator's collective sensing) cannot be inverted",
        )
    dmc = aircraft.dmc
    if len(dmc.roll_rate_speeds_kt) > 1:
        _check_ascending(dmc.roll_rate_speeds_kt, path, "dmc.roll_rate_speeds_kt")
    _check(len(dmc.roll_rate_speeds_kt) >= 1, path, "dmc.roll_rate_speeds_kt", "is empty")
    _check_series(
        dmc.roll_rate_limits_radps,
        len(dmc.roll_rate_speeds_kt),
        path,
        "dmc.roll_rate_limits_radps",
        "dmc.roll_rate_speeds_kt",
    )
    cf = aircraft.command_filters
    _check(
        cf.turn_coordination_low_kt < cf.turn_coordination_high_kt,
        path,
        "command_filters.turn_coordination_high_kt",
        f"must exceed turn_coordination_low_kt ({cf.turn_coordination_low_kt})",
    )


def _check_floats(struct: msgspec.Struct, path: Path, prefix: str = "") -> None:
    """Every scalar float must be finite (TOML allows nan and inf)."""
    for name in struct.__struct_fields__:
        value = getattr(struct, name)
        key = f"{prefix}{name}"
        if isinstance(value, float):
            _check(math.isfinite(value), path, key, f"not a finite number ({value})")
        elif isinstance(value, msgspec.Struct):
            _check_floats(value, path, key + ".")


def validate_aircraft(aircraft: schema.Aircraft, path: Path) -> None:
    """The checks msgspec cannot express; raises AircraftFileError."""
    _check_floats(aircraft, path)
    _check_fuselage(aircraft.fuselage, path)
    _check_interference(aircraft.interference, path)
    if aircraft.fatigue is not None:
        _check(
            aircraft.fatigue.shaft_inner_diameter_m < aircraft.fatigue.shaft_outer_diameter_m,
            path,
            "fatigue.shaft_inner_diameter_m",
            "must be less than shaft_outer_diameter_m",
        )
    _check_surface(aircraft.stabilator.surface, path, "stabilator.surface")
    _check_surface(aircraft.fin, path, "fin")
    _check_rotors(aircraft, path)
    _check_blade(aircraft, path)
    _check_mass(aircraft.mass, path)
    _check_controls(aircraft, path)


def validate_airfoil(table: schema.AirfoilTable, path: Path) -> None:
    """Ascending axes, -180..180 deg coverage, [mach][alpha] shapes; raises AircraftFileError."""
    _check_ascending(table.alpha_deg, path, "alpha_deg")
    first, last = table.alpha_deg[0], table.alpha_deg[-1]
    _check(
        abs(first + 180.0) < _TABLE_TOLERANCE_DEG and abs(last - 180.0) < _TABLE_TOLERANCE_DEG,
        path,
        "alpha_deg",
        f"must cover -180..180 deg exactly (has {first}..{last})",
    )
    if len(table.mach) > 1:
        _check_ascending(table.mach, path, "mach")
    _check(len(table.mach) >= 1, path, "mach", "is empty")
    for name in ("cl", "cd", "cm"):
        _check_shape(
            getattr(table, name),
            len(table.mach),
            len(table.alpha_deg),
            path,
            name,
            ("mach", "alpha_deg"),
        )


_STRUCTURE_STEPS = ("mass_kg_per_m", "gj_nm2", "torsion_inertia_kgm2_per_m")
_STRUCTURE_POINTS = ("flap_ei_nm2", "lag_ei_nm2", "cg_offset_m", "elastic_axis_offset_m",
                     "tension_centre_offset_m")  # fmt: skip
_POSITIVE = ("flap_ei_nm2", "lag_ei_nm2", "gj_nm2")  # a zero stiffness is a free hinge
_OFFSETS = ("cg_offset_m", "elastic_axis_offset_m", "tension_centre_offset_m")
_OFFSET_LIMIT_M = 1.0  # no blade section is a metre deep in chord


def _check_values(values: list[float], path: Path, key: str, name: str) -> None:
    for i, v in enumerate(values):
        _check(math.isfinite(v), path, f"{key}[{i}]", f"not a finite number ({v})")
        if name in _POSITIVE:
            _check(v > 0.0, path, f"{key}[{i}]", f"stiffness must be > 0 (got {v})")
        elif name in _OFFSETS:
            _check(abs(v) < _OFFSET_LIMIT_M, path, f"{key}[{i}]", f"offset of {v} m is no blade")
        else:
            _check(v >= 0.0, path, f"{key}[{i}]", f"must be >= 0 (got {v})")


def validate_blade_structure(structure: schema.BladeStructure, path: Path) -> None:
    """Ascending radii, one value per step or point, finite and physical values."""
    for name in _STRUCTURE_STEPS:
        table = getattr(structure, name)
        _check_ascending(table.edges_m, path, f"{name}.edges_m")
        _check(
            len(table.values) == len(table.edges_m) - 1,
            path,
            f"{name}.values",
            f"{len(table.values)} values, expected {len(table.edges_m) - 1} "
            "(one per interval between edges_m)",
        )
        _check_values(table.values, path, f"{name}.values", name)
    for name in _STRUCTURE_POINTS:
        table = getattr(structure, name)
        _check_ascending(table.r_m, path, f"{name}.r_m")
        _check_series(table.values, len(table.r_m), path, f"{name}.values", f"{name}.r_m")
        _check_values(table.values, path, f"{name}.values", name)
    _check(
        sum(structure.mass_kg_per_m.values) > 0.0, path, "mass_kg_per_m.values", "no mass at all"
    )


def _check_structure_span(structure, path: Path, hinge_m: float, tip_m: float) -> None:
    """Every table covers the blade from the hinge to the tip (to 2 mm)."""
    tolerance_m = 2e-3
    for name in _STRUCTURE_STEPS + _STRUCTURE_POINTS:
        table = getattr(structure, name)
        r = table.edges_m if name in _STRUCTURE_STEPS else table.r_m
        key = f"{name}.{'edges_m' if name in _STRUCTURE_STEPS else 'r_m'}"
        _check(
            r[0] <= hinge_m + tolerance_m and r[-1] >= tip_m - tolerance_m,
            path,
            key,
            f"covers r = {r[0]}..{r[-1]} m, the blade runs from the hinge {hinge_m} m "
            f"to the tip {tip_m} m",
        )


def _structure_path(name_or_path: str | Path, aircraft_path: Path | None) -> Path:
    """A built-in name in BLADE_DIR, or a path (tried relative to the aircraft file too)."""
    path = _resolve(name_or_path, BLADE_DIR)
    if aircraft_path is not None and not path.is_absolute() and not path.is_file():
        path = aircraft_path.parent / path
    return path


def load_blade_structure(
    name_or_path: str | Path, aircraft_path: Path | None = None
) -> schema.BladeStructure:
    """A validated blade structure table: built-in name (``uh60a``), or a path (relative to
    the aircraft file when ``aircraft_path`` is given)."""
    path = _structure_path(name_or_path, aircraft_path)
    structure = _decode(path, _read_bytes(path), schema.BladeStructure)
    validate_blade_structure(structure, path)
    return structure


def _check_structure_reference(aircraft: schema.Aircraft, path: Path) -> None:
    name = aircraft.main_rotor.blade.structure
    if name is None:
        return
    structure = load_blade_structure(name, path)
    mr = aircraft.main_rotor
    where = _structure_path(name, path)
    _check_structure_span(structure, where, mr.hinge_offset_m, mr.radius_m)


# ---------------------------------------------------------------------------------- loaders


def load_airfoil(name_or_path: str | Path) -> schema.AirfoilTable:
    """A validated airfoil table: built-in name (``naca0012``) or a path."""
    path = _resolve(name_or_path, AIRFOIL_DIR)
    table = _decode(path, _read_bytes(path), schema.AirfoilTable)
    validate_airfoil(table, path)
    return table


def load_aircraft(name_or_path: str | Path) -> schema.Aircraft:
    """A validated aircraft: built-in name (``utility``) or a path to a ``.toml`` file.

    The airfoil the main rotor names must exist (built-in name, or a path relative to the
    aircraft file) and be valid too.
    """
    path = _resolve(name_or_path, AIRCRAFT_DIR)
    aircraft = _decode(path, _read_bytes(path), schema.Aircraft)
    validate_aircraft(aircraft, path)
    _check_airfoil_reference(aircraft.main_rotor.airfoil, path)
    _check_structure_reference(aircraft, path)
    return aircraft


def with_gross_mass(aircraft: schema.Aircraft, gross_mass_kg: float) -> schema.Aircraft:
    """The aircraft at another gross mass (kg), the CG and airframe inertias as the file gives.

    A first-order loading change (fuel or cargo near the CG); raises ValueError outside the
    schema's 100-100,000 kg or at or below the main-rotor blades' own mass.
    """
    rotor = aircraft.main_rotor
    blades_kg = rotor.blades * rotor.blade.mass_kg
    if not (math.isfinite(gross_mass_kg) and 100.0 <= gross_mass_kg <= 100000.0):
        raise ValueError(f"gross mass {gross_mass_kg:.0f} kg is outside 100-100,000 kg")
    if gross_mass_kg <= blades_kg:
        raise ValueError(
            f"gross mass {gross_mass_kg:.0f} kg is not above the main-rotor blades' "
            f"{blades_kg:.0f} kg"
        )
    mass = msgspec.structs.replace(aircraft.mass, gross_mass_kg=float(gross_mass_kg))
    return msgspec.structs.replace(aircraft, mass=mass)


def _check_airfoil_reference(airfoil: str, path: Path) -> None:
    candidates = [
        AIRFOIL_DIR / f"{airfoil}.toml",
        path.parent / airfoil,
        path.parent / f"{airfoil}.toml",
    ]
    found = next((c for c in candidates if c.is_file()), None)
    _check(
        found is not None,
        path,
        "main_rotor.airfoil",
        f"no airfoil table {airfoil!r} (looked for {', '.join(str(c) for c in candidates)})",
    )
    load_airfoil(found)
