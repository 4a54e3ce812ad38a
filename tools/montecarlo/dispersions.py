"""The Monte Carlo dispersions: one table, each entry with its distribution and its source.

A run is defined by its *run seed* and its *base* scenario ("flat": sil/scenarios/default.toml,
"craters": sil/scenarios/craters.toml). `draw(run_seed, base)` returns the scenario overrides
(section.key -> value) and the drawn values, and depends on nothing else: the same run seed and
base give the same scenario on any machine, in any process, in any order.

Random numbers: SplitMix64 (Vigna's constants, as the plant's sil/src/sensors.cpp) and Box-Muller,
in plain integer/float arithmetic (no numpy, whose stream may change between releases). Each
dispersion has its own stream, seeded with hash(run seed, dispersion name), so adding, removing
or reordering a dispersion never changes the draws of the others.

The numbers of each distribution live here only; docs/montecarlo.md explains them (and the test
tests/montecarlo checks that every entry of this table is documented there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence, Tuple

MASK64 = (1 << 64) - 1
TWO_POW_53 = float(1 << 53)


def splitmix64(state: int) -> Tuple[int, int]:
    """One SplitMix64 step: returns (new state, output), both 64-bit."""
    state = (state + 0x9E3779B97F4A7C15) & MASK64
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
    return state, z ^ (z >> 31)


def fnv1a64(text: str) -> int:
    """FNV-1a 64-bit hash of a UTF-8 string (stable across Python versions, unlike hash())."""
    h = 0xCBF29CE484222325
    for b in text.encode("utf-8"):
        h = ((h ^ b) * 0x100000001B3) & MASK64
    return h


class Stream:
    """A seeded stream of uniforms and Gaussians: SplitMix64 + Box-Muller (cosine branch only,
    so every Gaussian costs exactly two outputs and the stream never depends on call history)."""

    def __init__(self, seed: int, label: str = "") -> None:
        _, mixed = splitmix64((seed ^ fnv1a64(label)) & MASK64)
        self._state = mixed

    def u64(self) -> int:
        self._state, out = splitmix64(self._state)
        return out

    def uniform(self) -> float:
        """Uniform in [0, 1) from the top 53 bits."""
        return (self.u64() >> 11) / TWO_POW_53

    def uniform_open(self) -> float:
        """Uniform in (0, 1] (finite logarithm)."""
        return ((self.u64() >> 11) + 1) / TWO_POW_53

    def gauss(self) -> float:
        u1 = self.uniform_open()
        u2 = self.uniform()
        return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)

    def seed32(self) -> int:
        """A seed for one of the plant's generators, in [1, 2^32 - 1]."""
        return (self.u64() >> 32) or 1


def run_seeds(campaign_seed: int, n: int) -> List[int]:
    """The run seeds of a campaign: the first n distinct 32-bit outputs of the campaign's stream.
    Run i of a campaign of N runs is run i of any longer campaign with the same seed."""
    s = Stream(campaign_seed, "campaign")
    seeds: List[int] = []
    seen = set()
    while len(seeds) < n:
        v = s.seed32()
        if v not in seen:
            seen.add(v)
            seeds.append(v)
    return seeds


def base_of_run(index: int, base: str, craters_fraction: float) -> str:
    """The base scenario of run `index` of a campaign: "flat" or "craters", or for "mix" an even
    interleave with the given fraction of crater runs (run i is a crater run iff
    floor((i + 1) f) > floor(i f)); a function of the index only, so prefixes agree."""
    if base in ("flat", "craters"):
        return base
    if base != "mix":
        raise ValueError(f"base {base!r} unknown: must be flat, craters or mix")
    if not 0.0 <= craters_fraction <= 1.0:
        raise ValueError(f"craters fraction {craters_fraction} not in [0, 1]")
    return "craters" if math.floor((index + 1) * craters_fraction) > math.floor(index * craters_fraction) else "flat"


# ----------------------------------------------------------------------------- the table


@dataclass(frozen=True)
class Dispersion:
    """One dispersed quantity.

    name: the record key (and the label of its random stream); keys: the scenario keys it sets;
    distribution: how it is drawn, in words (docs/montecarlo.md repeats it); unit; source: where
    the numbers come from; bases: the base scenarios it applies to; sample: stream -> {key: value};
    optional: emitted only when the campaign says the plant accepts its keys (draw's `optional`).
    """

    name: str
    keys: Tuple[str, ...]
    distribution: str
    unit: str
    source: str
    sample: Callable[[Stream], Dict[str, object]]
    bases: Tuple[str, ...] = ("flat", "craters")
    optional: bool = False  # its keys are new to the plant: drawn only where the plant accepts them


@dataclass(frozen=True)
class Scale:
    """A multiple of the base scenario's value of the key (factor None: the factor drawn for the
    previous key of the same dispersion)."""

    factor: float | None


# Parameters (one place each). sigma = 1-sigma.
INITIAL_POS_SIGMA_M = 30.0       # Huang et al. 2014: 30 m overlap differences, 100 x 15 km orbit
INITIAL_VEL_SIGMA_MPS = 0.03     # the same orbit error in velocity: v_peri * dr / r = 1692 * 30 / 1.752e6
MASS_HALF_WIDTH_KG = 50.0        # issue 13: a vehicle +-50 kg (uniform)
THRUST_SCALE_HALF_WIDTH = 0.01   # issue 7: thrust magnitude +-1 %
EXHAUST_VEL_HALF_WIDTH = 0.005   # issue 7: effective exhaust velocity +-0.5 %
THRUST_DIR_SIGMA_DEG = 0.1       # project: per transverse axis (0.3 deg 3-sigma engine alignment)
THRUST_DIR_MAX_DEG = 10.0        # the plant's validator bound (never reached: 100 sigma)
ALONG_TRACK_HALF_WIDTH_DEG = 0.1  # issue 13: perilune displaced +-0.1 deg along track (uniform)
CROSS_TRACK_HALF_WIDTH_M = 2000.0  # issue 13: perilune displaced +-2 km across track (uniform)
CAMERA_NOISE_SCALE = (0.5, 1.5)  # project: the map noise x U(0.5, 1.5) of the scenario's value

# Dispersions whose scenario keys a plant may not know yet (issue 13's perilune offsets): emitted
# only when the plant accepts every key (`plant_accepts`, asked once per campaign), or when forced.
OPTIONAL_MODES = ("auto", "on", "off")


def _uniform(s: "Stream", half_width: float) -> float:
    return half_width * (2.0 * s.uniform() - 1.0)


def _vec_gauss(s: Stream, sigma: float) -> List[float]:
    return [sigma * s.gauss() for _ in range(3)]


def _camera_scale(s: Stream) -> float:
    lo, hi = CAMERA_NOISE_SCALE
    return lo + (hi - lo) * s.uniform()


def _thrust_dir(s: Stream) -> Dict[str, object]:
    # Misalignment of the thrust from the body axis: two independent transverse Gaussian
    # components, i.e. a Rayleigh magnitude and a uniform azimuth about the axis.
    a = THRUST_DIR_SIGMA_DEG * s.gauss()
    b = THRUST_DIR_SIGMA_DEG * s.gauss()
    mag = min(math.hypot(a, b), THRUST_DIR_MAX_DEG)
    az = math.degrees(math.atan2(b, a)) % 360.0
    return {"dispersion.thrust_dir_error_deg": mag, "dispersion.thrust_dir_azimuth_deg": az}


DISPERSIONS: Tuple[Dispersion, ...] = (
    Dispersion(
        "initial_position_error", ("dispersion.initial_position_error_m",),
        f"Gaussian, sigma {INITIAL_POS_SIGMA_M:g} m per axis (east, north, up at perilune)", "m",
        "orbit knowledge of the 100 x 15 km landing orbit: 30 m total position overlap differences "
        "(Huang et al. 2014, Chinese Science Bulletin 59, 'Orbit determination of Chang'E-3 and "
        "positioning of the lander and the rover'), taken per axis (conservative)",
        lambda s: {"dispersion.initial_position_error_m": _vec_gauss(s, INITIAL_POS_SIGMA_M)}),
    Dispersion(
        "initial_velocity_error", ("dispersion.initial_velocity_error_mps",),
        f"Gaussian, sigma {INITIAL_VEL_SIGMA_MPS:g} m/s per axis (east, north, up at perilune)", "m/s",
        "the same orbit error in velocity: v dr / r = 1692 m/s x 30 m / 1752 km = 0.029 m/s",
        lambda s: {"dispersion.initial_velocity_error_mps": _vec_gauss(s, INITIAL_VEL_SIGMA_MPS)}),
    Dispersion(
        "mass_offset", ("dispersion.mass_offset_kg",),
        f"uniform in [-{MASS_HALF_WIDTH_KG:g}, {MASS_HALF_WIDTH_KG:g}] kg", "kg",
        "issue 13: a vehicle +-50 kg flown to the same target (the flight software keeps the nominal "
        "mass); about 3.6 x the 14 kg (1 %) propellant bookkeeping error of the 1380 kg burnt between "
        "launch (Chang'e-3 3780 kg) and powered descent (2400 kg, brief)",
        lambda s: {"dispersion.mass_offset_kg": _uniform(s, MASS_HALF_WIDTH_KG)}),
    Dispersion(
        "thrust_scale", ("dispersion.thrust_scale",),
        f"uniform in [{1 - THRUST_SCALE_HALF_WIDTH:g}, {1 + THRUST_SCALE_HALF_WIDTH:g}]", "-",
        "issue 7: thrust magnitude +-1 % (uniform: every value of the tolerance band equally likely)",
        lambda s: {"dispersion.thrust_scale": 1.0 + _uniform(s, THRUST_SCALE_HALF_WIDTH)}),
    Dispersion(
        "thrust_direction", ("dispersion.thrust_dir_error_deg", "dispersion.thrust_dir_azimuth_deg"),
        f"two transverse Gaussians, sigma {THRUST_DIR_SIGMA_DEG:g} deg each: Rayleigh magnitude "
        "(mean 0.125 deg), uniform azimuth", "deg",
        "project: a 0.3 deg (3-sigma per axis) engine alignment tolerance; no published Chang'e-3 figure",
        _thrust_dir),
    Dispersion(
        "exhaust_vel_scale", ("dispersion.exhaust_vel_scale",),
        f"uniform in [{1 - EXHAUST_VEL_HALF_WIDTH:g}, {1 + EXHAUST_VEL_HALF_WIDTH:g}]", "-",
        "issue 7: effective exhaust velocity +-0.5 %",
        lambda s: {"dispersion.exhaust_vel_scale": 1.0 + _uniform(s, EXHAUST_VEL_HALF_WIDTH)}),
    Dispersion(
        "uplink_error", ("uplink.seed",),
        "a new seed of the uplinked initial state's error per run: the plant draws position and velocity "
        "errors from the scenario's covariance (30 m, 0.03 m/s 1-sigma per MCI axis, sil/src/uplink.cpp)", "-",
        "Chang'e-3 ground tracking, 30 m position overlap (Huang et al. 2014); the sigmas are the "
        "scenario's [uplink] values, only the realisation changes",
        lambda s: {"uplink.seed": s.seed32()}),
    Dispersion(
        "imu_errors", ("imu.seed",),
        "a new IMU seed per run: the plant draws the turn-on biases, scale factors and misalignments "
        "of both triads, their random walks and the white noise from it (sigmas: the scenario's [imu])", "-",
        "docs/sensors.md (HG9900-class navigation grade); only the realisation changes",
        lambda s: {"imu.seed": s.seed32()}),
    Dispersion(
        "star_tracker_noise", ("star_tracker.seed",),
        "a new star tracker noise seed per run (10 arcsec 1-sigma per axis, the scenario's)", "-",
        "docs/sensors.md; only the realisation changes",
        lambda s: {"star_tracker.seed": s.seed32()}),
    Dispersion(
        "range_sensor_noise", ("range_sensor.seed",),
        "a new range sensor noise seed per run (0.1 % of range + 0.1 m 1-sigma, the scenario's)", "-",
        "docs/sensors.md; only the realisation changes",
        lambda s: {"range_sensor.seed": s.seed32()}),
    Dispersion(
        "velocimeter_errors", ("velocimeter.seed",),
        "a new velocimeter seed per run: per-beam turn-on scale factor (5e-4 1-sigma) and the white "
        "noise (0.02 m/s + 0.1 %) drawn by the plant from it", "-",
        "docs/sensors.md; only the realisation changes",
        lambda s: {"velocimeter.seed": s.seed32()}),
    Dispersion(
        "perilune_along_track", ("orbit.along_track_offset_deg",),
        f"uniform in [-{ALONG_TRACK_HALF_WIDTH_DEG:g}, {ALONG_TRACK_HALF_WIDTH_DEG:g}] deg", "deg",
        "issue 13: the perilune displaced +-0.1 deg along track, flown to the same target; optional "
        "(emitted only when the plant accepts the key)",
        lambda s: {"orbit.along_track_offset_deg": _uniform(s, ALONG_TRACK_HALF_WIDTH_DEG)}, optional=True),
    Dispersion(
        "perilune_cross_track", ("orbit.cross_track_offset_m",),
        f"uniform in [-{CROSS_TRACK_HALF_WIDTH_M:g}, {CROSS_TRACK_HALF_WIDTH_M:g}] m", "m",
        "issue 13: the perilune displaced +-2 km across track, flown to the same target; optional "
        "(emitted only when the plant accepts the key)",
        lambda s: {"orbit.cross_track_offset_m": _uniform(s, CROSS_TRACK_HALF_WIDTH_M)}, optional=True),
    Dispersion(
        "terrain_seed", ("terrain.seed",),
        "a new crater world per run (uniform 32-bit seed)", "-",
        "docs/terrain.md: the whole crater field follows from the seed",
        lambda s: {"terrain.seed": s.seed32()}, bases=("craters",)),
    Dispersion(
        "camera_noise", ("camera.seed", "camera.coarse_noise_m", "camera.fine_noise_m"),
        f"a new map-noise seed; coarse and fine height noise x U({CAMERA_NOISE_SCALE[0]:g}, "
        f"{CAMERA_NOISE_SCALE[1]:g}) of the base scenario's values (one factor for both)", "m",
        "project: the scenario's map noise (0.1 m coarse, 0.02 m fine) is a project value; +-50 % "
        "covers it being known to a factor 1.5",
        lambda s: {"camera.seed": s.seed32(),
                   "camera.coarse_noise_m": Scale(_camera_scale(s)),
                   "camera.fine_noise_m": Scale(None)},
        bases=("craters",)),
)


@dataclass
class Draw:
    run_seed: int
    base: str
    overrides: Dict[str, object] = field(default_factory=dict)  # scenario key -> value
    values: Dict[str, float] = field(default_factory=dict)      # flat record of the drawn numbers


def value_name(key: str) -> str:
    """The record name of a scenario key: the key without its section ("thrust_scale"), but
    section_seed for the seeds ("terrain_seed")."""
    section, short = key.split(".", 1)
    return f"{section}_seed" if short == "seed" else short


NAMES = tuple(d.name for d in DISPERSIONS)


def check_names(only: Optional[Sequence[str]]) -> None:
    for name in only or ():
        if name not in NAMES:
            raise ValueError(f"dispersion {name!r} unknown: must be one of {', '.join(NAMES)}")


def draw(run_seed: int, base: str, base_values: Dict[str, float], only: Optional[Sequence[str]] = None,
         optional: Sequence[str] = ()) -> Draw:
    """Every dispersion of one run, from its seed alone. base_values: the numbers of the base
    scenario that a Scale multiplies (read from the base file: one place for each number).
    only: draw just these dispersions (the others keep the base scenario's values); each has its
    own stream, so a dispersion drawn alone takes the value it has in the full run.
    optional: the optional dispersions to emit (those whose keys the plant accepts, `resolve_optional`);
    the others of that kind are left out (the base scenario's value: none)."""
    if base not in ("flat", "craters"):
        raise ValueError(f"base {base!r} unknown: must be flat or craters")
    check_names(only)
    d = Draw(run_seed, base)
    for disp in DISPERSIONS:
        if base not in disp.bases or (only is not None and disp.name not in only):
            continue
        if disp.optional and disp.name not in optional:
            continue
        out = disp.sample(Stream(run_seed, disp.name))
        factor = None
        for key, v in out.items():
            if isinstance(v, Scale):
                factor = v.factor if v.factor is not None else factor
                if factor is None:
                    raise ValueError(f"{disp.name}: {key} scaled before any factor was drawn")
                if key not in base_values:
                    raise ValueError(f"{disp.name}: {key} is not set in the {base} base scenario")
                d.values[f"{disp.name}_scale"] = factor
                v = base_values[key] * factor
            d.overrides[key] = v
            if isinstance(v, list):
                for axis, x in zip(("e", "n", "u"), v):
                    d.values[f"{value_name(key)}_{axis}"] = float(x)
            else:
                d.values[value_name(key)] = v if isinstance(v, int) else float(v)
    # The plant's own draws (its sigmas) stay at 0: every number is drawn here and written out.
    d.overrides["dispersion.seed"] = Stream(run_seed, "dispersion.seed").seed32()
    return d


OPTIONAL_NAMES = tuple(d.name for d in DISPERSIONS if d.optional)


def plant_accepts(land_bin: str, key: str, timeout_s: float = 30.0) -> bool:
    """Does the plant's scenario loader know `key` ("section.key")? Asked through
    `land --check-config` on a two-line file (a loader refuses an unknown key with 'unknown key')."""
    import os
    import subprocess
    import tempfile

    section, short = key.split(".", 1)
    with tempfile.TemporaryDirectory(prefix="mc-probe-") as d:
        path = os.path.join(d, "probe.toml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(f"[{section}]\n{short} = 0.0\n")
        p = subprocess.run([land_bin, "--check-config", path], capture_output=True, text=True, timeout=timeout_s)
    text = p.stdout + p.stderr
    if "unknown key" in text:
        return False
    if p.returncode != 0:
        raise RuntimeError(f"{land_bin} --check-config: exit {p.returncode}: {text.strip()[-300:]}")
    return True


def resolve_optional(mode: str, land_bin: str) -> Tuple[str, ...]:
    """The optional dispersions a campaign emits: 'off' none, 'on' all (the plant must accept them:
    an error otherwise), 'auto' those whose keys the plant accepts (a plant whose check fails, e.g.
    crashes, accepts none: the campaign then reports its runs' errors)."""
    if mode not in OPTIONAL_MODES:
        raise ValueError(f"optional mode {mode!r} unknown: must be one of {', '.join(OPTIONAL_MODES)}")
    if mode == "off":
        return ()
    import subprocess
    import sys

    out = []
    for d in DISPERSIONS:
        if not d.optional:
            continue
        try:
            ok = all(plant_accepts(land_bin, k) for k in d.keys)
        except (RuntimeError, OSError, subprocess.TimeoutExpired) as e:
            if mode == "on":
                raise ValueError(f"dispersion {d.name}: cannot ask the plant: {e}") from e
            # auto: a plant that cannot say it accepts the keys does not get them; its runs show the rest
            print(f"montecarlo: note: {d.name} left out: {e}", file=sys.stderr)
            ok = False
        if not ok and mode == "on":
            raise ValueError(f"dispersion {d.name}: the plant ({land_bin}) does not accept {', '.join(d.keys)}")
        if ok:
            out.append(d.name)
    return tuple(out)
