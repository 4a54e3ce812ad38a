"""An LCM log of a landing, read and decoded the way lcm-spy decodes: each event's type is looked up by
the 8-byte fingerprint that starts it, among the generated Python types of `fsw/lcmtypes` (package
`lander`, built into build/lcmtypes/python by `make lcmtypes`). The channels the tools use and their
types are those of docs/icd.md (tests/telemetry checks CHANNEL_TYPES against it).

    log = LandingLog.read("build/sil/landing.lcmlog")
    log.hk["alt_m"], log.truth["east_m"], log.summary.fuel_used_kg, log.stats["FSW_HK"].count ...

Everything here is derived from the log alone; report.json is only used by the report, to cross-check.
Bad input raises LogError with a message that says what is wrong and where."""
import math
import pathlib
import sys
import zlib
from dataclasses import dataclass, field

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
LCMTYPES_PY = ROOT / "build" / "lcmtypes" / "python"
sys.path.insert(0, str(LCMTYPES_PY))

import lcm  # noqa: E402

try:
    import lander  # noqa: E402  (generated)
except ImportError as e:  # pragma: no cover - depends on the build
    raise SystemExit(f"landing_log: the generated LCM types are missing ({LCMTYPES_PY}): run `make lcmtypes` ({e})")

# Channel -> type name of docs/icd.md (the channels these tools read; a log may hold more).
CHANNEL_TYPES = {
    "SIL_FSW_PARAMS": "param_upload_t",
    "FSW_PARAM_ACK": "param_ack_t",
    "SIL_SENSORS": "sensors_t",
    "FSW_COMMAND": "command_t",
    "FSW_HK": "housekeeping_t",
    "FSW_IMAGE_REQUEST": "image_request_t",
    "SIL_ELEVATION_MAP": "elevation_map_t",
    "HAZARD_MAP_ACK": "map_ack_t",
    "HAZARD_SITE": "hazard_site_t",
    "HAZARD_SAFETY_MAP": "safety_map_t",
    "SIL_TRUTH": "plant_truth_t",
    "SIL_SUMMARY": "landing_summary_t",
}
# Channels LCM itself uses (the udpm provider's start-up self test): not ours, not an error.
LCM_INTERNAL = ("LCM_SELF_TEST",)

# Time of a message: every lander type starts with utime [us] of simulated time.
US_PER_S = 1e6
# The flight parameter that carries the Moon's rotation rate (fsw/include/fsw/param_table.h, id 107,
# "moon_rotation_radps"); the harness uploads the scenario's rate on SIL_FSW_PARAMS and refuses a flight
# rate other than the plant's, so the log's upload gives the rate the plant flew.
MOON_RATE_PARAM_ID = 107
PARAM_TABLE_H = ROOT / "fsw" / "include" / "fsw" / "param_table.h"


def default_moon_rate_radps(path=PARAM_TABLE_H):
    """[rad/s] the flight software's default moon_rotation_radps (param_table.h), for a log without the upload."""
    import re
    m = re.search(r'X\(\s*%d\s*,\s*"moon_rotation_radps"\s*,[^,]*,\s*\(([^)]*)\)' % MOON_RATE_PARAM_ID,
                  pathlib.Path(path).read_text())
    if m is None:
        raise LogError(f"{path}: no moon_rotation_radps (id {MOON_RATE_PARAM_ID}) in the parameter table")
    return float(m.group(1))


def moon_rate_from_uploads(uploads):
    """([rad/s] Moon rotation rate, source) from the last SIL_FSW_PARAMS that carries id 107."""
    for u in reversed(uploads):
        for i in range(max(0, min(int(u.count), len(u.id)))):
            if int(u.id[i]) == MOON_RATE_PARAM_ID:
                return float(u.value[i]), "SIL_FSW_PARAMS moon_rotation_radps"
    return default_moon_rate_radps(), "flight default (no SIL_FSW_PARAMS moon_rotation_radps in the log)"


def mcmf_of(omega_radps, t_s, v_mci):
    """Moon-fixed (MCMF) components at time(s) t_s of MCI vector(s) v (..., 3): Rz(-omega t) v
    (sil/include/sil/moon_frame.hpp; MCMF = MCI at t = 0)."""
    v = np.asarray(v_mci, dtype=float)
    a = -omega_radps * np.asarray(t_s, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.array(v, dtype=float, copy=True)
    out[..., 0] = c * v[..., 0] - s * v[..., 1]
    out[..., 1] = s * v[..., 0] + c * v[..., 1]
    return out


def ground_velocity_mci(omega_radps, r_mci_m, v_mci_mps):
    """[m/s] velocity relative to the rotating ground, MCI axes: v - omega z x r."""
    r, v = np.asarray(r_mci_m, dtype=float), np.asarray(v_mci_mps, dtype=float)
    out = np.array(v, dtype=float, copy=True)
    out[..., 0] += omega_radps * r[..., 1]
    out[..., 1] -= omega_radps * r[..., 0]
    return out


class LogError(Exception):
    """A log that cannot be used: missing, not an LCM log, corrupt, or not a landing."""


def lander_types():
    """{packed fingerprint (8 bytes): class} of every generated lander type."""
    out = {}
    for name in dir(lander):
        cls = getattr(lander, name)
        if isinstance(cls, type) and hasattr(cls, "_get_packed_fingerprint"):
            out[cls._get_packed_fingerprint()] = cls
    return out


@dataclass
class ChannelStats:
    """What the log holds on one channel."""
    name: str
    count: int = 0
    bytes: int = 0
    type_name: str = ""            # lander type found by fingerprint ("" if none)
    first_log_us: int = 0          # logger timestamps (wall clock of the recording)
    last_log_us: int = 0
    first_utime: int | None = None  # simulated time of the first and last message
    last_utime: int | None = None
    seqs: list = field(default_factory=list)

    @property
    def distinct_seqs(self):
        return len(set(self.seqs))

    @property
    def missing(self):
        """Sequence numbers absent between 1 and the largest seen (messages the logger did not record)."""
        return max(self.seqs) - self.distinct_seqs if self.seqs else 0

    @property
    def repeats(self):
        return len(self.seqs) - self.distinct_seqs


def _arrays(msgs, fields):
    """{field: np.array} over messages; vector fields become (N, k) arrays."""
    out = {}
    for f in fields:
        out[f] = np.array([getattr(m, f) for m in msgs], dtype=float)
    return out


def _by_step(msgs):
    """The last message of each step, in step order (a repeat of a step replaces the earlier one)."""
    last = {}
    for m in msgs:
        last[m.step] = m
    return [last[k] for k in sorted(last)]


HK_FIELDS = ("utime", "step", "phase", "phase_time_s", "engine_on", "thrust_N", "dir_mci", "pitch_deg", "alt_m",
             "vz_mps", "hspeed_mps", "speed_mps", "mass_est_kg", "tgo_s", "target_mci_m", "status", "faults",
             "faults_latched", "app_faults", "app_faults_latched", "image_request_id", "image_kind",
             "nav_running", "nav_t_s", "nav_r_mci_m", "nav_v_mci_mps", "nav_p_pos_m2", "nav_p_vel_m2ps2")
CMD_FIELDS = ("utime", "step", "engine_on", "thrust_N", "phase", "safe", "image_request_id")
TRUTH_FIELDS = ("utime", "step", "r_mci_m", "v_mci_mps", "mass_kg", "fuel_used_kg", "axis_mci", "engine_on",
                "thrust_N", "alt_m", "vz_mps", "hspeed_mps", "lat_deg", "lon_deg", "east_m", "north_m",
                "touched_down")


@dataclass
class ElevationMap:
    """One SIL_ELEVATION_MAP, assembled from its chunks."""
    request_id: int
    kind: int
    utime: int
    rows: int
    cols: int
    res_m: float
    center_mci_m: np.ndarray
    east_mci: np.ndarray
    north_mci: np.ndarray
    heights_m: np.ndarray | None  # (rows, cols) float32, NaN = no data; None when incomplete or corrupt
    chunks_seen: int
    chunk_count: int
    crc_ok: bool
    problem: str = ""


def assemble_maps(chunks):
    """{request_id: ElevationMap} from elevation_map_t chunks (any order, repeats allowed)."""
    by_req = {}
    for c in chunks:
        by_req.setdefault(c.request_id, []).append(c)
    maps = {}
    for rid, cs in sorted(by_req.items()):
        c0 = cs[0]
        m = ElevationMap(rid, c0.kind, c0.utime, c0.rows, c0.cols, c0.res_m, np.array(c0.center_mci_m),
                         np.array(c0.east_mci), np.array(c0.north_mci), None, 0, c0.chunk_count, False)
        if not (0 < c0.rows <= 20000 and 0 < c0.cols <= 20000 and c0.res_m > 0 and 0 < c0.chunk_count <= c0.rows):
            m.problem = f"implausible header (rows {c0.rows}, cols {c0.cols}, res {c0.res_m} m, chunks {c0.chunk_count})"
            maps[rid] = m
            continue
        grid = np.full((c0.rows, c0.cols), np.nan, dtype="<f4")
        seen = set()
        for c in cs:
            if (c.rows, c.cols, c.chunk_count, c.map_crc32) != (c0.rows, c0.cols, c0.chunk_count, c0.map_crc32):
                m.problem = f"chunk {c.chunk_index} disagrees with the map header"
                break
            if not (0 <= c.row0 and c.nrows > 0 and c.row0 + c.nrows <= c0.rows and c.nbytes == c.nrows * c0.cols * 4
                    and len(c.data) == c.nbytes):
                m.problem = f"chunk {c.chunk_index} has inconsistent rows/bytes"
                break
            grid[c.row0:c.row0 + c.nrows, :] = np.frombuffer(c.data, dtype="<f4").reshape(c.nrows, c0.cols)
            seen.add(c.chunk_index)
        m.chunks_seen = len(seen)
        if not m.problem and m.chunks_seen < c0.chunk_count:
            m.problem = f"incomplete: {m.chunks_seen} of {c0.chunk_count} chunks in the log"
        if not m.problem:
            m.crc_ok = (zlib.crc32(grid.tobytes()) & 0xFFFFFFFF) == (c0.map_crc32 & 0xFFFFFFFF)
            if m.crc_ok:
                m.heights_m = grid
            else:
                m.problem = "CRC-32 mismatch (corrupt)"
        maps[rid] = m
    return maps


@dataclass
class SiteFrame:
    """The landing site's local tangent frame of SIL_TRUTH.east_m/north_m (recovered from the truth's
    Moon-fixed positions): its axes are MCMF, fixed to the ground."""
    lat_deg: float
    lon_deg: float
    east: np.ndarray   # unit vectors, MCMF
    north: np.ndarray
    up: np.ndarray
    residual_m: float  # worst |r.east - east_m|, |r.north - north_m| over every truth sample (r: MCMF)

    def project(self, p_mcmf_m):
        """(east_m, north_m) of Moon-fixed (MCMF) points (..., 3)."""
        p = np.asarray(p_mcmf_m, dtype=float)
        return p @ self.east, p @ self.north


def local_frame(up):
    """east, north of the plant's convention at a surface direction up (sil/app: east = z x up)."""
    up = np.asarray(up, dtype=float) / np.linalg.norm(up)
    east = np.cross([0.0, 0.0, 1.0], up)
    east /= np.linalg.norm(east)
    return east, np.cross(up, east)


def site_frame_from_truth(truth):
    """Solve for the site (lat, lon) whose frame gives SIL_TRUTH's east/north, from the sample nearest to
    the site, and check it on every sample. east = z x up / |z x up|, north = up x east (the plant's), of
    the Moon-fixed positions (the plant's site frame is fixed to the ground)."""
    r, e, n = truth["r_mcmf_m"], truth["east_m"], truth["north_m"]
    i = int(np.argmin(np.hypot(e, n)))
    rx, ry, rz = r[i]
    rho, alpha = math.hypot(rx, ry), math.atan2(ry, rx)
    if not (rho > abs(e[i])):
        return None
    lon = alpha - math.asin(e[i] / rho)          # r.east = rho sin(alpha - lon)
    a = rx * math.cos(lon) + ry * math.sin(lon)   # r along the site meridian's horizontal
    u2 = a * a + rz * rz - n[i] * n[i]
    if u2 <= 0:
        return None
    lat = math.atan2(rz, a) - math.atan2(n[i], math.sqrt(u2))
    up = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    east, north = local_frame(up)
    res = float(max(np.max(np.abs(r @ east - e)), np.max(np.abs(r @ north - n))))
    return SiteFrame(math.degrees(lat), math.degrees(lon), east, north, up, res)


@dataclass
class LandingLog:
    path: pathlib.Path
    size_bytes: int
    n_events: int
    stats: dict                 # channel -> ChannelStats (every channel of the log)
    hk: dict                    # FSW_HK fields as arrays, one row per step
    hk_last: object             # the FSW_HK message of the highest step (None if none)
    cmd: dict                   # FSW_COMMAND fields, one row per step
    truth: dict                 # SIL_TRUTH fields, one row per sample
    truth_last: object
    requests: list              # image_request_t, in order
    sites: list                 # hazard_site_t, in order
    maps: dict                  # request_id -> ElevationMap
    safety_maps: list           # safety_map_t
    summary: object             # landing_summary_t or None
    param_acks: list
    unknown_events: int         # events whose fingerprint is no lander type (LCM internal excluded)
    frame: SiteFrame | None
    moon_rate_radps: float      # [rad/s] the Moon's rotation rate (SIL_FSW_PARAMS), for MCI -> MCMF
    moon_rate_source: str
    phase_changes: list         # [(step, t_s, phase)] from FSW_HK and FSW_COMMAND, in step order
    site_release_t_s: dict      # HAZARD_SITE seq -> time of the first SIL_SENSORS releasing it (hazard_seq >= seq)

    @staticmethod
    def read(path):
        return read_log(path)

    @property
    def log_wall_s(self):
        """Span of the logger's timestamps (wall clock of the recording)."""
        firsts = [s.first_log_us for s in self.stats.values()]
        lasts = [s.last_log_us for s in self.stats.values()]
        return (max(lasts) - min(firsts)) / US_PER_S if firsts else 0.0


def read_log(path):
    path = pathlib.Path(path)
    if not path.exists():
        raise LogError(f"{path}: no such file")
    if not path.is_file():
        raise LogError(f"{path}: not a regular file")
    size = path.stat().st_size
    if size == 0:
        raise LogError(f"{path}: empty file (0 bytes): not an LCM log")
    types = lander_types()
    want = {ch: getattr(lander, t) for ch, t in CHANNEL_TYPES.items()}
    stats, by_channel = {}, {ch: [] for ch in CHANNEL_TYPES}
    unknown = 0
    n = 0
    try:
        log = lcm.EventLog(str(path), "r")
    except (OSError, ValueError) as e:
        raise LogError(f"{path}: cannot open as an LCM log: {e}") from e
    try:
        for ev in log:
            n += 1
            ch, data = ev.channel, ev.data
            st = stats.get(ch)
            if st is None:
                st = stats[ch] = ChannelStats(ch, first_log_us=ev.timestamp)
            st.count += 1
            st.bytes += len(data)
            st.last_log_us = ev.timestamp
            if ch in LCM_INTERNAL:
                continue
            cls = types.get(bytes(data[:8]))
            if cls is None:
                if ch in want:
                    raise LogError(f"{path}: event {ev.eventnum} on {ch}: fingerprint {bytes(data[:8]).hex()} is "
                                   f"not {CHANNEL_TYPES[ch]} (nor any lander type): corrupt, or built from other "
                                   f"message definitions")
                unknown += 1
                continue
            if ch in want and cls is not want[ch]:
                raise LogError(f"{path}: event {ev.eventnum} on {ch} is a {cls.__name__}, docs/icd.md says "
                               f"{CHANNEL_TYPES[ch]}")
            try:
                msg = cls.decode(data)
            except Exception as e:  # the generated decoder raises struct.error, ValueError, ...
                raise LogError(f"{path}: event {ev.eventnum} on {ch} ({cls.__name__}) does not decode: "
                               f"{type(e).__name__}: {e}") from e
            st.type_name = cls.__name__
            st.seqs.append(msg.seq)
            if st.first_utime is None:
                st.first_utime = msg.utime
            st.last_utime = msg.utime
            if ch in by_channel:
                by_channel[ch].append(msg)
        end = log.tell()
    finally:
        log.close()
    if n == 0:
        raise LogError(f"{path}: no LCM event could be read ({size} bytes): not an LCM log, or corrupt from the start")
    if end < size:
        raise LogError(f"{path}: corrupt at byte {end} of {size} (after {n} good events): the rest cannot be read")
    return _derive(path, size, n, stats, by_channel, unknown)


def _derive(path, size, n, stats, ch, unknown):
    hk_msgs = _by_step(ch["FSW_HK"])
    cmd_msgs = _by_step(ch["FSW_COMMAND"])
    tr_msgs = _by_step(ch["SIL_TRUTH"])
    if not hk_msgs and not tr_msgs:
        names = ", ".join(sorted(stats)) or "none"
        raise LogError(f"{path}: neither FSW_HK nor SIL_TRUTH in the log (channels: {names}): not a landing log")
    hk = _arrays(hk_msgs, HK_FIELDS)
    cmd = _arrays(cmd_msgs, CMD_FIELDS)
    truth = _arrays(tr_msgs, TRUTH_FIELDS)
    for d in (hk, cmd, truth):
        d["t_s"] = d["utime"] / US_PER_S
    omega, omega_src = moon_rate_from_uploads(ch["SIL_FSW_PARAMS"])
    if tr_msgs:
        # Moon-fixed position and the velocity relative to the ground, each at its own sample's time.
        truth["r_mcmf_m"] = mcmf_of(omega, truth["t_s"], truth["r_mci_m"])
        truth["v_ground_mci_mps"] = ground_velocity_mci(omega, truth["r_mci_m"], truth["v_mci_mps"])
        ax, up = truth["axis_mci"], truth["r_mci_m"] / np.linalg.norm(truth["r_mci_m"], axis=1)[:, None]
        # thrust axis angle from the local vertical (radial up) [deg]
        truth["tilt_deg"] = np.degrees(np.arctan2(np.linalg.norm(np.cross(ax, up), axis=1), np.sum(ax * up, axis=1)))
        truth["speed_mps"] = np.linalg.norm(truth["v_ground_mci_mps"], axis=1)  # relative to the ground
    frame = site_frame_from_truth(truth) if tr_msgs else None
    if frame is not None and frame.residual_m > 1.0:
        frame = None  # the truth's east/north are not the frame we assume: draw nothing in it
    summary = ch["SIL_SUMMARY"][-1] if ch["SIL_SUMMARY"] else None
    return LandingLog(path=path, size_bytes=size, n_events=n, stats=stats, hk=hk,
                      hk_last=hk_msgs[-1] if hk_msgs else None, cmd=cmd, truth=truth,
                      truth_last=tr_msgs[-1] if tr_msgs else None, requests=ch["FSW_IMAGE_REQUEST"],
                      sites=ch["HAZARD_SITE"], maps=assemble_maps(ch["SIL_ELEVATION_MAP"]),
                      safety_maps=ch["HAZARD_SAFETY_MAP"], summary=summary, param_acks=ch["FSW_PARAM_ACK"],
                      unknown_events=unknown, frame=frame, moon_rate_radps=omega, moon_rate_source=omega_src,
                      phase_changes=phase_changes(hk, cmd),
                      site_release_t_s=site_releases(ch["SIL_SENSORS"], ch["HAZARD_SITE"]))


def site_releases(sensors, sites):
    """{site seq: t_s of the first SIL_SENSORS whose hazard_seq covers it} (the step the flight app hands
    the site to the flight software, docs/icd.md)."""
    out = {}
    pending = sorted({s.seq for s in sites})
    for m in sorted(sensors, key=lambda m: m.step):
        while pending and m.hazard_seq >= pending[0]:
            out[pending.pop(0)] = m.utime / US_PER_S
        if not pending:
            break
    return out


def phase_changes(hk, cmd):
    """[(step, t_s, phase)] at every step where the flight phase changes, from FSW_HK and FSW_COMMAND
    together (either may have gaps in a lossy log: the change is then known to within the gap)."""
    steps = np.concatenate([hk["step"], cmd["step"]]) if len(hk["step"]) or len(cmd["step"]) else np.array([])
    if steps.size == 0:
        return []
    phases = np.concatenate([hk["phase"], cmd["phase"]])
    times = np.concatenate([hk["t_s"], cmd["t_s"]])
    order = np.argsort(steps, kind="stable")
    out, last = [], None
    for i in order:
        p = int(phases[i])
        if p != last:
            out.append((int(steps[i]), float(times[i]), p))
            last = p
    return out


def request_centre_mcmf(log, r):
    """[m] Moon-fixed (MCMF) centre of an image request: its MCI centre turned at the request's time."""
    return mcmf_of(log.moon_rate_radps, r.utime / US_PER_S, np.array(r.center_mci_m))


def site_points(log):
    """For each HAZARD_SITE: (site message, request, chosen site MCMF or None). The site is the map
    centre moved by (east_m, north_m) along the map's east/north (SIL_ELEVATION_MAP when present, else the
    plant's east/north at the request centre), back onto the centre's sphere (sil/app/harness.cpp). Moon-
    fixed: the map's centre and axes are MCMF already (sil/include/sil/camera.hpp), the request's centre
    is MCI at the request's time and is turned into MCMF at that time."""
    reqs = {r.request_id: r for r in log.requests}
    out = []
    for s in log.sites:
        r = reqs.get(s.request_id)
        m = log.maps.get(s.request_id)
        if m is not None:
            c, east, north = m.center_mci_m, m.east_mci, m.north_mci
        elif r is not None:
            c = request_centre_mcmf(log, r)
            east, north = local_frame(c)
        else:
            out.append((s, None, None))
            continue
        p = c + s.east_m * east + s.north_m * north
        out.append((s, r, p / np.linalg.norm(p) * np.linalg.norm(c)))
    return out


# [s] farthest a SIL_TRUTH sample (10 Hz) is from a phase end when the logger lost none: 4 steps of 0.02 s
MAX_EXTRAP_S = 0.081


def value_at_phase_end(arrays, key, t_s):
    """arrays[key] at the first step of a new phase, t_s, from samples at or before it only: the state
    at that step results from the old phase's commands alone (the new command acts from that step on),
    so a quadratic through the last three samples up to t_s extrapolates it without mixing in the new
    phase's acceleration. Farther than MAX_EXTRAP_S from the last sample (samples lost), the last
    sample's value is held instead. Returns (value or None, time from the last sample used [s])."""
    t = arrays["t_s"]
    # Samples at or before t_s; times compared to 1 us (the utime resolution: t_s and utime/1e6
    # may differ in the last bits). The plant publishes a sample at every phase change, so with a
    # complete log the value is exact.
    j = int(np.searchsorted(t, t_s + 1e-6, side="right"))  # samples [0, j) are at or before t_s
    if j == 0 or t_s > t[-1] + 1.0:
        return None, None
    if abs(t[j - 1] - t_s) <= 1e-6:
        return float(arrays[key][j - 1]), 0.0
    if t_s - t[j - 1] > MAX_EXTRAP_S:
        return float(arrays[key][j - 1]), float(t_s - t[j - 1])
    k = max(0, j - 3)
    x, y = t[k:j] - t[j - 1], arrays[key][k:j]
    c = np.polyfit(x, y, min(2, len(x) - 1))
    return float(np.polyval(c, t_s - t[j - 1])), float(t_s - t[j - 1])


def great_circle_m(a_m, b_m, radius_m):
    """[m] great circle on a sphere of radius_m between the points radially below a and b (one frame:
    Moon-fixed for ground points)."""
    a, b = np.asarray(a_m, dtype=float), np.asarray(b_m, dtype=float)
    ua, ub = a / np.linalg.norm(a), b / np.linalg.norm(b)
    return float(radius_m * math.atan2(np.linalg.norm(np.cross(ua, ub)), float(ua @ ub)))


@dataclass
class KeyPoint:
    """A ground point of the landing: Moon-fixed (MCMF) position (None when the log lacks it) and where it
    comes from."""
    name: str
    label: str
    mcmf_m: np.ndarray | None
    source: str


def _truth_at(log, t_s):
    """(SIL_TRUTH Moon-fixed position at time t_s, gap [s] to the sample used): the sample at t_s, else the last one
    before it (the plant publishes one at every phase change: a complete log has it exactly)."""
    t = log.truth["t_s"]
    j = int(np.searchsorted(t, t_s + 1e-6, side="right"))
    if j == 0:
        return None, None
    return np.array(log.truth["r_mcmf_m"][j - 1]), float(t_s - t[j - 1])


def key_points(log, names, radius_m=None):
    """{name: KeyPoint} for target, aim_point, coarse_image_center, coarse_site, fine_site, touchdown, all
    Moon-fixed (MCMF: each MCI position turned at its own time) and from the log: the target is the origin of the site frame recovered from SIL_TRUTH (the scenario's
    site), the aim point the truth at the end of fast adjustment, the image centre the first coarse
    FSW_IMAGE_REQUEST, the sites the last HAZARD_SITE of each kind, the touchdown the last SIL_TRUTH
    in contact. radius_m (the datum sphere; report.json target.datum_radius_m) places the target."""
    pts = {}
    fr = log.frame
    r_td = log.truth["r_mcmf_m"][-1] if log.truth_last is not None and log.truth_last.touched_down else None
    rad = radius_m if radius_m is not None else (float(np.linalg.norm(r_td)) if r_td is not None else None)
    pts["target"] = KeyPoint("target", "target (scenario site)", fr.up * rad if fr is not None and rad else None,
                             "SIL_TRUTH site frame" + ("" if radius_m is not None else " (radius: the touchdown's)"))
    num = {n: k for k, n in names.items()}
    ch = [(t, p) for _, t, p in log.phase_changes]
    aim, src = None, "not in the log"
    for (t0, p0), (t1, p1) in zip(ch, ch[1:]):
        if p0 == num.get("fast_adjustment") and log.truth["t_s"].size:
            aim, gap = _truth_at(log, t1)
            src = "SIL_TRUTH at the end of fast adjustment" + ("" if gap is not None and gap < 1e-6 else
                                                               f" (nearest earlier sample, {gap:.2f} s before)")
            break
    pts["aim_point"] = KeyPoint("aim_point", "aim point (end of fast adjustment)", aim, src)
    coarse = [r for r in log.requests if r.kind == 1]
    pts["coarse_image_center"] = KeyPoint("coarse_image_center", "coarse image centre (requested)",
                                          request_centre_mcmf(log, coarse[0]) if coarse else None,
                                          "FSW_IMAGE_REQUEST (MCI at the request, turned to MCMF)")
    for kind, name in ((1, "coarse_site"), (2, "fine_site")):
        sel = [p for s, r, p in site_points(log) if r is not None and r.kind == kind and p is not None]
        pts[name] = KeyPoint(name, f"chosen site ({name.split('_')[0]})", sel[-1] if sel else None, "HAZARD_SITE")
    pts["touchdown"] = KeyPoint("touchdown", "touchdown", np.array(r_td) if r_td is not None else None,
                                "SIL_TRUTH (last, in contact)")
    return pts


def nav_errors(log):
    """The navigation's errors, estimate minus truth, at every SIL_TRUTH sample (10 Hz) whose step has an
    FSW_HK with the filter running and the estimate valid at the sample's time (nav_t_s), as
    sil/src/nav_accuracy.cpp computes them for report.json, with the filter's 3-sigma bounds from the
    covariance diagonal of FSW_HK:

    t_s; pos_err_m = |r_est - r_true| against pos_3sigma_m = 3 sqrt(trace P_pos); radial_err_m =
    (r_est - r_true) . up against radial_3sigma_m = 3 sqrt(sum_i up_i^2 P_pos,ii) (the diagonal only:
    FSW_HK carries no correlations); alt_err_m = FSW_HK.alt_m (the height guidance uses) - SIL_TRUTH.alt_m
    (the true height above the true terrain), drawn against the same radial bound; vel_err_mps,
    vel_3sigma_mps; vz_err_mps = (v_est - v_true) . up against vz_3sigma_mps. up: the true radial unit
    vector. Per MCI axis (N x 3): dr_mci_m, dv_mci_mps against pos_axis_3sigma_m, vel_axis_3sigma_mps =
    3 sqrt(P_ii) (the components report.json's outside_3sigma_fraction counts). Empty arrays when the
    log has no such pair."""
    hk, tr = log.hk, log.truth
    keys = ("t_s", "pos_err_m", "pos_3sigma_m", "radial_err_m", "radial_3sigma_m", "alt_err_m", "vel_err_mps",
            "vel_3sigma_mps", "vz_err_mps", "vz_3sigma_mps")
    out = {k: np.zeros(0) for k in keys}
    out.update({k: np.zeros((0, 3)) for k in ("dr_mci_m", "dv_mci_mps", "pos_axis_3sigma_m", "vel_axis_3sigma_mps")})
    if not hk.get("step", np.zeros(0)).size or not tr.get("step", np.zeros(0)).size:
        return out
    row_of = {int(s): i for i, s in enumerate(hk["step"])}
    pairs = [(row_of[int(s)], j) for j, s in enumerate(tr["step"]) if int(s) in row_of]
    if not pairs:
        return out
    hi = np.array([i for i, _ in pairs])
    tj = np.array([j for _, j in pairs])
    ok = (hk["nav_running"][hi] > 0) & (np.abs(hk["nav_t_s"][hi] - tr["t_s"][tj]) < 0.5e-6)
    ok &= np.all(hk["nav_p_pos_m2"][hi] > 0, axis=1) & np.all(hk["nav_p_vel_m2ps2"][hi] > 0, axis=1)
    ok &= tr["touched_down"][tj] == 0  # after contact the estimate is not the vehicle's (as report.json)
    hi, tj = hi[ok], tj[ok]
    r_t = tr["r_mci_m"][tj]
    up = r_t / np.linalg.norm(r_t, axis=1)[:, None]
    dr = hk["nav_r_mci_m"][hi] - r_t
    dv = hk["nav_v_mci_mps"][hi] - tr["v_mci_mps"][tj]
    pp, pv = hk["nav_p_pos_m2"][hi], hk["nav_p_vel_m2ps2"][hi]
    out.update({
        "t_s": tr["t_s"][tj],
        "pos_err_m": np.linalg.norm(dr, axis=1), "pos_3sigma_m": 3.0 * np.sqrt(pp.sum(axis=1)),
        "radial_err_m": np.sum(dr * up, axis=1), "radial_3sigma_m": 3.0 * np.sqrt(np.sum(up * up * pp, axis=1)),
        "alt_err_m": hk["alt_m"][hi] - tr["alt_m"][tj],
        "vel_err_mps": np.linalg.norm(dv, axis=1), "vel_3sigma_mps": 3.0 * np.sqrt(pv.sum(axis=1)),
        "vz_err_mps": np.sum(dv * up, axis=1), "vz_3sigma_mps": 3.0 * np.sqrt(np.sum(up * up * pv, axis=1)),
        "dr_mci_m": dr, "dv_mci_mps": dv, "pos_axis_3sigma_m": 3.0 * np.sqrt(pp), "vel_axis_3sigma_mps": 3.0 * np.sqrt(pv),
    })
    return out
