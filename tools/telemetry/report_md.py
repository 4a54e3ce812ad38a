"""report.md of a landing log: outcome, per-phase table, gates, touchdown, hazard answers, fault bits and
counters of the last FSW_HK, LCM statistics, the plots. The numbers come from the log (SIL_SUMMARY,
SIL_TRUTH, FSW_HK, ...); when report.json is given, its numbers are cross-checked against the log's and
the per-phase end state, which the log carries only at 10 Hz, is taken from it (the table says which)."""
import math

import numpy as np

from .. import fswdefs
from .landing_log import (MAX_EXTRAP_S, US_PER_S, great_circle_m, key_points, request_centre_mcmf, site_points,
                          value_at_phase_end)

# Tolerances of the log-vs-report.json cross-check.
# Exact quantities (SIL_SUMMARY and SIL_TRUTH carry the plant's doubles; report.json prints 10 digits):
REL_EXACT = 1e-9
ABS_EXACT = 1e-9
# Per-phase end state from the 10 Hz SIL_TRUTH, extrapolated from the samples before the phase change
# (at most 0.08 s: quadratic through three samples): altitude [m], speeds [m/s], tilt [deg]. The tilt
# follows the commanded axis at up to the plant's slew limit (10 deg/s, scenario vehicle.slew_rate_dps):
# 0.1 s of it.
# Target and ground points: the log's target is the origin of the site frame recovered from SIL_TRUTH
# (tests: its east/north residual < 1 mm, i.e. < 1e-8 deg): latitude/longitude [deg], distances [m].
TOL_TARGET_DEG = 1e-6
TOL_POINT_DEG = 1e-9
TOL_DISTANCE_M = 0.05
TOL_INTERP = {"end_altitude_m": 0.05, "end_speed_mps": 0.02, "end_horizontal_speed_mps": 0.02,
              "end_vertical_speed_mps": 0.02, "end_tilt_deg": 1.0}

# Per-phase table: (header, report.json phase key, decimals)
PHASE_COLUMNS = [
    ("start_s", "t_start_s", 2),
    ("dur_s", None, 2),
    ("fuel_kg", "fuel_kg", 2),
    ("end_alt_m", "end_altitude_m", 2),
    ("end_v_mps", "end_speed_mps", 3),
    ("end_vh_mps", "end_horizontal_speed_mps", 3),
    ("end_vz_mps", "end_vertical_speed_mps", 3),
    ("end_tilt_deg", "end_tilt_deg", 3),
]
COUNTERS = ("steps", "nav_rejects", "site_rejects", "msg_gaps", "msg_duplicates", "msg_out_of_order", "msg_malformed",
            "msg_late_sites", "safe_commands")


def report_json_problem(rj):
    """None if report.json has what the cross-check reads (the schema of sil/src/monitor.cpp), else why not."""
    num = (int, float)
    for k in ("landed", "all_gates_pass", "end_reason", "fuel_kg", "final_mass_kg", "duration_s", "phases", "gates"):
        if k not in rj:
            return f"no '{k}'"
    if not isinstance(rj["phases"], list) or not isinstance(rj["gates"], list):
        return "'phases' and 'gates' must be lists"
    for p in rj["phases"]:
        for k in ["name", "t_start_s", "t_end_s", "fuel_kg"] + list(TOL_INTERP):
            if not isinstance(p, dict) or k not in p or (k != "name" and not isinstance(p[k], num)):
                return f"a phase without a number '{k}'"
    for g in rj["gates"]:
        for k in ("name", "value", "hi", "pass"):
            if not isinstance(g, dict) or k not in g:
                return f"a gate without '{k}'"
    if not isinstance(rj.get("touchdown", {}), dict):
        return "'touchdown' must be an object"
    return None


def _f(x, d):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{round(x, d) + 0.0:.{d}f}"  # + 0.0: no "-0.0"


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


class CrossCheck:
    """Log value vs report.json value, one line each."""

    def __init__(self):
        self.rows = []

    def add(self, what, log_v, json_v, tol=None):
        if log_v is None or json_v is None:
            self.rows.append((what, log_v, json_v, "-", "not in both"))
            return
        if isinstance(log_v, (bool, str)) or isinstance(json_v, (bool, str)):
            ok = log_v == json_v
            self.rows.append((what, log_v, json_v, "equal", "ok" if ok else "DIFFERS"))
            return
        if tol is None:
            ok = math.isclose(log_v, json_v, rel_tol=REL_EXACT, abs_tol=ABS_EXACT)
            tol_s = f"rel {REL_EXACT:g}"
        else:
            ok = abs(log_v - json_v) <= tol
            tol_s = f"{tol:g}"
        self.rows.append((what, log_v, json_v, tol_s, "ok" if ok else "DIFFERS"))

    @property
    def failures(self):
        return [r for r in self.rows if r[4] == "DIFFERS"]


def phase_rows(log, rj):
    """[(name, {json key: value}, source of the end state)] per phase of SIL_SUMMARY (or report.json)."""
    s = log.summary
    rows = []
    if s is None:
        return rows
    t = 0.0
    n = len(s.phase_name)
    for i, (name, dur, fuel) in enumerate(zip(s.phase_name, s.phase_duration_s, s.phase_fuel_kg)):
        v = {"t_start_s": t, "dur_s": dur, "fuel_kg": fuel}
        t_end = t + dur
        if i == n - 1 and s.landed:
            # the last phase ends at the contact: SIL_SUMMARY's touchdown state
            v.update(end_altitude_m=0.0, end_speed_mps=math.hypot(s.td_vertical_mps, s.td_horizontal_mps),
                     end_horizontal_speed_mps=s.td_horizontal_mps, end_vertical_speed_mps=-s.td_vertical_mps,
                     end_tilt_deg=s.td_tilt_deg)
            src = "SIL_SUMMARY touchdown"
        else:
            tr = log.truth
            keys = {"end_altitude_m": "alt_m", "end_speed_mps": "speed_mps", "end_horizontal_speed_mps": "hspeed_mps",
                    "end_vertical_speed_mps": "vz_mps", "end_tilt_deg": "tilt_deg"}
            widths = []
            for k, tk in keys.items():
                val, w = value_at_phase_end(tr, tk, t_end) if tr["t_s"].size else (None, None)
                v[k] = val
                if w is not None:
                    widths.append(w)
            if not widths:
                src = "not in the log"
            elif max(widths) <= MAX_EXTRAP_S:
                src = f"SIL_TRUTH extrapolated at most {MAX_EXTRAP_S:.2f} s"
            else:
                src = "SIL_TRUTH last sample, held (*)"
            v["_extrap_s"] = max(widths) if widths else math.inf
        rows.append((name, v, src))
        t = t_end
    return rows


def build(log, plot_paths, drawn, report_json=None, run_json=None, report_json_path=None):
    """(markdown text, CrossCheck or None)."""
    names = fswdefs.phase_names()
    s, hk, tr = log.summary, log.hk_last, log.truth_last
    rj = report_json
    cc = CrossCheck() if rj is not None else None
    md = [f"# Landing report: `{log.path.name}`", ""]
    md.append(f"From the LCM log `{log.path}` ({log.size_bytes / 1e6:.1f} MB, {log.n_events} events), decoded by "
              "fingerprint with the `lander` types. " +
              (f"Cross-checked against `{report_json_path}`." if rj is not None else "No report.json given."))
    md.append("")

    # ---- outcome
    md += ["## Outcome", ""]
    if s is None:
        md += ["**No SIL_SUMMARY in the log: the run did not end normally (interrupted, or the plant failed).** "
               "The plots show what the log holds.", ""]
    else:
        # the plant's final state: the last SIL_TRUTH when the log has the one of the last step
        end_tr = tr if tr is not None and tr.utime == s.utime else None
        final_mass, fm_src = _log_or_json(end_tr.mass_kg if end_tr else None, rj, ("final_mass_kg",), "SIL_TRUTH (last)")
        md += _table(["quantity", "value", "from"], [
            ("landed", s.landed, "SIL_SUMMARY"), ("all gates pass", s.all_gates_pass, "SIL_SUMMARY"),
            ("end reason", s.end_reason, "SIL_SUMMARY"), ("duration_s", _f(s.duration_s, 2), "SIL_SUMMARY"),
            ("fuel_kg", _f(s.fuel_used_kg, 2), "SIL_SUMMARY"), ("final_mass_kg", _f(final_mass, 2), fm_src)])
        md.append("")
        if cc:
            cc.add("landed", bool(s.landed), rj.get("landed"))
            cc.add("all_gates_pass", bool(s.all_gates_pass), rj.get("all_gates_pass"))
            cc.add("end_reason", s.end_reason, rj.get("end_reason"))
            cc.add("duration_s", s.duration_s, rj.get("duration_s"))
            cc.add("fuel_kg", s.fuel_used_kg, rj.get("fuel_kg"))
            cc.add("final_mass_kg", end_tr.mass_kg if end_tr else None, rj.get("final_mass_kg"))

    # ---- phases
    md += ["## Phases", ""]
    prow = phase_rows(log, rj)
    rj_ph = {p["name"]: p for p in rj.get("phases", [])} if rj else {}
    if not prow:
        md += ["No per-phase record (SIL_SUMMARY missing).", ""]
    else:
        rows, sources, lossy = [], set(), False
        for name, v, src in prow:
            jp = rj_ph.get(name)
            if cc:
                if jp is None:
                    cc.add(f"phase {name}", "in the log", "missing")
                else:
                    cc.add(f"{name}.t_start_s", v["t_start_s"], jp["t_start_s"])
                    # a difference of two 10-digit numbers: absolute tolerance on the scale of t_end
                    cc.add(f"{name}.duration_s", v["dur_s"], jp["t_end_s"] - jp["t_start_s"],
                           2 * REL_EXACT * (abs(jp["t_end_s"]) + 1.0))
                    cc.add(f"{name}.fuel_kg", v["fuel_kg"], jp["fuel_kg"])
                    for k, tol in TOL_INTERP.items():
                        if v.get("_extrap_s", 0.0) > MAX_EXTRAP_S:
                            cc.add(f"{name}.{k} (truth samples lost: not compared)", None, jp.get(k))
                        else:
                            cc.add(f"{name}.{k} ({src})", v.get(k), jp.get(k), None if src.startswith("SIL_SUMMARY") else tol)
            shown = dict(v)
            if jp is not None:  # report.json holds the exact end state of the plant's monitor
                for k in TOL_INTERP:
                    shown[k] = jp[k]
                src = "report.json"
            sources.add(src)
            cells = [_f(shown["dur_s" if h == "dur_s" else k], d) for h, k, d in PHASE_COLUMNS]
            if jp is None and v.get("_extrap_s", 0.0) > MAX_EXTRAP_S:
                cells = [c + ("*" if k in TOL_INTERP and c != "-" else "") for c, (_, k, _) in zip(cells, PHASE_COLUMNS)]
                lossy = True
            rows.append([name] + cells)
        md += _table(["phase"] + [h for h, _, _ in PHASE_COLUMNS], rows)
        md += ["", "start, duration and fuel: SIL_SUMMARY; end state: " + "; ".join(sorted(sources)) +
               " (end = the first step of the next phase; speeds relative to the local vertical, vz positive up)." +
               (f" *: the last SIL_TRUTH sample before the phase end is more than {MAX_EXTRAP_S:.2f} s earlier "
                "(samples lost by the logger): the last sample's value." if lossy else ""), ""]

    # ---- gates
    md += ["## Gates", ""]
    if s is None:
        md += ["No gates (SIL_SUMMARY missing).", ""]
    else:
        rj_g = {g["name"]: g for g in rj.get("gates", [])} if rj else {}
        rows = []
        oks = list(s.gate_ok)  # (the generated Python decoder gives booleans as a map object)
        los = list(getattr(s, "gate_lower", [])) or [None] * len(oks)
        units = list(getattr(s, "gate_unit", [])) or [None] * len(oks)
        for name, ok, val, hi, lo, unit in zip(s.gate_name, oks, s.gate_value, s.gate_limit, los, units):
            jg = rj_g.get(name, {})
            lo = lo if lo is not None else jg.get("lo")
            unit = unit if unit is not None else jg.get("unit", "-")
            rows.append(["ok" if ok else "**FAIL**", name, _f(val, 4), _f(lo, 4), _f(hi, 4), unit])
            if cc:
                cc.add(f"gate {name}.value", val, jg.get("value"))
                cc.add(f"gate {name}.hi", hi, jg.get("hi"))
                cc.add(f"gate {name}.lo", lo, jg.get("lo"))
                cc.add(f"gate {name}.pass", bool(ok), jg.get("pass"))
        md += _table(["result", "gate", "value", "lo", "hi", "unit"], rows)
        md += ["", f"{sum(1 for o in oks if o)} of {len(oks)} gates met (value and upper limit from SIL_SUMMARY; "
               "lower limit and unit from SIL_SUMMARY, or report.json for older logs).", ""]

    # ---- touchdown
    md += ["## Touchdown", ""]
    if s is None or not s.landed:
        md += ["No touchdown in the log.", ""]
    else:
        end_tr = tr if tr is not None and tr.touched_down and tr.utime == s.utime else None
        lat, ll_src = _log_or_json(end_tr.lat_deg if end_tr else None, rj, ("touchdown", "lat_deg"), "SIL_TRUTH (last)")
        lon, _ = _log_or_json(end_tr.lon_deg if end_tr else None, rj, ("touchdown", "lon_deg"), "SIL_TRUTH (last)")
        dist = s.td_site_error_m if s.td_site_error_m >= 0 else None
        kp = key_points(log, names, _datum_radius(rj))
        d_tgt = _to_target(kp, "touchdown", _datum_radius(rj))
        md += _table(["quantity", "value", "from"], [
            ("t_s", _f(s.duration_s, 2), "SIL_SUMMARY"), ("vertical_speed_mps", _f(s.td_vertical_mps, 3), "SIL_SUMMARY"),
            ("horizontal_speed_mps", _f(s.td_horizontal_mps, 4), "SIL_SUMMARY"),
            ("tilt_deg", _f(s.td_tilt_deg, 3), "SIL_SUMMARY"), ("lat_deg", _f(lat, 5), ll_src),
            ("lon_deg", _f(lon, 5), ll_src), ("distance_to_chosen_site_m", _f(dist, 2), "SIL_SUMMARY"),
            ("distance_to_target_m", _f(d_tgt, 2), "SIL_TRUTH, great circle on the datum sphere")])
        md.append("")
        if cc:
            td = rj.get("touchdown", {})
            cc.add("touchdown.t_s", s.duration_s, td.get("t_s"))
            cc.add("touchdown.vertical_speed_mps", s.td_vertical_mps, td.get("vertical_speed_mps"))
            cc.add("touchdown.horizontal_speed_mps", s.td_horizontal_mps, td.get("horizontal_speed_mps"))
            cc.add("touchdown.tilt_deg", s.td_tilt_deg, td.get("tilt_deg"))
            cc.add("touchdown.lat_deg", end_tr.lat_deg if end_tr else None, td.get("lat_deg"))
            cc.add("touchdown.lon_deg", end_tr.lon_deg if end_tr else None, td.get("lon_deg"))
            cc.add("touchdown.distance_to_chosen_site_m", s.td_site_error_m if s.td_site_error_m >= 0 else None,
                   td.get("distance_to_chosen_site_m"))
            cc.add("touchdown.distance_to_target_m", d_tgt, td.get("distance_to_target_m"), TOL_DISTANCE_M)

    md += _where_section(log, names, rj, cc)

    md += _hazard_section(log)
    md += _faults_section(log, names)
    md += _lcm_section(log, run_json)

    # ---- cross-check
    if cc:
        md += ["## Cross-check with report.json", ""]
        bad = cc.failures
        md.append(f"{len(cc.rows)} quantities compared, " +
                  (f"**{len(bad)} differ**:" if bad else "all agree (exact ones to a relative 1e-9, the end "
                   "states interpolated from SIL_TRUTH within the tolerances shown)."))
        md.append("")
        md += _table(["quantity", "log", "report.json", "tolerance", "result"],
                     [(w, _num(a), _num(b), t, r) for w, a, b, t, r in cc.rows])
        md.append("")

    # ---- plots
    md += ["## Plots", ""]
    for name, p in plot_paths.items():
        md += [f"### {name.replace('_', ' ')}", "", f"![{name}]({p.name})", ""]
    if "ground_track" in plot_paths:
        md += [f"Ground track: {drawn['elevation_maps']} elevation map(s), {drawn['safety_maps']} safety map(s) drawn.", ""]
    if "nav_errors" in plot_paths:
        md += ["Navigation errors (nav errors): the estimate of FSW_HK (nav_r_mci_m, nav_v_mci_mps, alt_m) minus "
               "SIL_TRUTH at each truth sample, against the filter's 3-sigma bounds from FSW_HK's covariance "
               "diagonal (dashed), per MCI axis, as 3-D norms, in altitude and in vertical rate; the share of "
               "samples outside the bound in each legend.", ""]
    return "\n".join(md) + "\n", cc


def _datum_radius(rj):
    """[m] the site's datum sphere from report.json's target (None without it)."""
    t = rj.get("target") if rj else None
    return t.get("datum_radius_m") if isinstance(t, dict) else None


def _to_target(kp, name, radius_m):
    """[m] great circle from key point `name` to the target on the datum sphere (None if either is missing)."""
    a, t = kp[name].mcmf_m, kp["target"].mcmf_m
    if a is None or t is None:
        return None
    return great_circle_m(a, t, radius_m if radius_m is not None else np.linalg.norm(t))


def _latlon_deg(p):
    return math.degrees(math.atan2(p[2], math.hypot(p[0], p[1]))), math.degrees(math.atan2(p[1], p[0]))


def _where_section(log, names, rj, cc):
    """Target, aim point, coarse image centre, chosen sites and touchdown: where each is and how far from the
    target (great circle on the datum sphere), from the log; cross-checked against report.json."""
    md = ["## Where it landed", ""]
    radius = _datum_radius(rj)
    kp = key_points(log, names, radius)
    if kp["target"].mcmf_m is None:
        return md + ["The site frame (the target) could not be recovered from SIL_TRUTH.", ""]
    fr = log.frame
    rows = []
    for name, k in kp.items():
        if k.mcmf_m is None:
            rows.append((k.label, "-", "-", "-", "-", "-", "not in the log"))
            continue
        lat, lon = _latlon_deg(k.mcmf_m)
        below = k.mcmf_m / np.linalg.norm(k.mcmf_m) * np.linalg.norm(kp["target"].mcmf_m)
        e, n = fr.project(below)
        rows.append((k.label, _f(lat, 6), _f(lon, 6), _f(e, 1), _f(n, 1), _f(_to_target(kp, name, radius), 2), k.source))
    md += _table(["point", "lat_deg", "lon_deg", "east_m", "north_m", "distance_to_target_m", "from"], rows)
    md += ["", "east/north: of the point radially below on the datum sphere, in the site frame; distances: great "
           "circle on the datum sphere (radius " + (f"{radius:.1f} m from report.json" if radius is not None else
                                                    "of the touchdown point: no report.json") + ").", ""]
    if cc:
        t = rj.get("target") or {}
        tlat, tlon = fr.lat_deg, fr.lon_deg
        cc.add("target.lat_deg", tlat, t.get("lat_deg"), TOL_TARGET_DEG)
        cc.add("target.lon_deg", tlon, t.get("lon_deg"), TOL_TARGET_DEG)
        for name in ("aim_point", "coarse_image_center"):
            j, p = rj.get(name) or {}, kp[name].mcmf_m
            lat, lon = _latlon_deg(p) if p is not None else (None, None)
            cc.add(f"{name}.lat_deg", lat, j.get("lat_deg"), TOL_POINT_DEG)
            cc.add(f"{name}.lon_deg", lon, j.get("lon_deg"), TOL_POINT_DEG)
            cc.add(f"{name}.distance_to_target_m", _to_target(kp, name, radius), j.get("distance_to_target_m"),
                   TOL_DISTANCE_M)
    return md


def _log_or_json(log_value, rj, keys, log_src):
    """(value, where from): the log's when it has it, else report.json's (keys: path in it), else None."""
    if log_value is not None:
        return log_value, log_src
    v = rj
    for k in keys:
        v = v.get(k) if isinstance(v, dict) else None
    return (v, "report.json (not in the log)") if v is not None else (None, "not in the log")


def _num(x):
    if isinstance(x, float):
        return f"{x:.10g}"
    return str(x)


def _hazard_section(log):
    md = ["## Imaging and hazard avoidance", ""]
    fr = log.frame
    if not log.requests:
        return md + ["No image request in the log.", ""]
    rows = []
    for r in log.requests:
        e, n = fr.project(request_centre_mcmf(log, r)) if fr else (None, None)
        rows.append((r.request_id, {1: "coarse", 2: "fine"}.get(r.kind, r.kind), _f(r.utime / US_PER_S, 2),
                     _f(e, 1), _f(n, 1)))
    md += _table(["request", "kind", "t_s", "centre_east_m", "centre_north_m"], rows)
    md.append("")
    rows = []
    for s, r, p in site_points(log):
        e, n = fr.project(p) if (fr and p is not None) else (None, None)
        method = {0: "safety map", 1: "tile variance", 2: "scripted"}.get(s.method, s.method)
        rows.append((s.seq, s.request_id, _f(log.site_release_t_s.get(s.seq), 2), s.status, s.safe,
                     _f(s.east_m, 1), _f(s.north_m, 1), _f(e, 1), _f(n, 1), method))
    if rows:
        md += _table(["site", "request", "released_t_s", "status", "safe", "offset_east_m", "offset_north_m",
                      "site_east_m", "site_north_m", "method"], rows)
        md.append("")
    else:
        md += ["No HAZARD_SITE in the log.", ""]
    if log.maps:
        rows = [(m.request_id, m.rows, m.cols, _f(m.res_m, 2), f"{m.chunks_seen}/{m.chunk_count}",
                 "ok" if m.heights_m is not None else m.problem) for m in log.maps.values()]
        md += _table(["elevation map", "rows", "cols", "res_m", "chunks", "state"], rows)
        md.append("")
    else:
        md += ["No SIL_ELEVATION_MAP in the log (the camera/hazard process does not publish yet, or was not logged).", ""]
    if log.safety_maps:
        rows = []
        for sm in log.safety_maps:
            cls = np.frombuffer(bytes(sm.cls), dtype=np.uint8)
            frac = [f"{100.0 * np.mean(cls == k):.1f}" for k in range(5)] if cls.size else ["-"] * 5
            rows.append([sm.request_id, sm.rows, sm.cols, _f(sm.res_m, 2)] + frac)
        md += _table(["safety map", "rows", "cols", "res_m", "safe_%", "slope_%", "rough_%", "unknown_%", "border_%"], rows)
        md.append("")
    else:
        md += ["No HAZARD_SAFETY_MAP in the log.", ""]
    return md


def _faults_section(log, names):
    md = ["## Faults and counters (last FSW_HK)", ""]
    hk = log.hk_last
    if hk is None:
        return md + ["No FSW_HK in the log.", ""]
    last_step = max([s for s in (log.truth["step"][-1] if log.truth["step"].size else None,
                                 log.cmd["step"][-1] if log.cmd["step"].size else None) if s is not None] + [hk.step])
    note = "" if hk.step >= last_step else f" (the log's last step is {int(last_step)}: later housekeeping missing)"
    md.append(f"FSW_HK of step {hk.step} (t = {hk.utime / US_PER_S:.2f} s, phase {names.get(hk.phase, hk.phase)}){note}.")
    md.append("")
    faults = log.hk["faults"].astype(np.int64)
    app = log.hk["app_faults"].astype(np.int64)
    nf, na = int(np.count_nonzero(faults)), int(np.count_nonzero(app))
    first = lambda a: f", first at t = {log.hk['t_s'][np.flatnonzero(a)[0]]:.2f} s" if np.any(a) else ""  # noqa: E731
    md += _table(["item", "value"], [
        ("status", f"0x{hk.status:x} ({fswdefs.bit_names(hk.status, fswdefs.status_bits())})"),
        ("faults_latched", f"0x{hk.faults_latched:x} ({fswdefs.bit_names(hk.faults_latched, fswdefs.fault_bits())})"),
        ("app_faults_latched", f"0x{hk.app_faults_latched:x} "
                               f"({fswdefs.bit_names(hk.app_faults_latched, fswdefs.app_fault_bits())})"),
        ("steps with an FSW_FAULT bit", f"{nf}{first(faults)}"),
        ("steps with an FSW_APP_FAULT bit", f"{na}{first(app)}"),
    ] + [(c, getattr(hk, c)) for c in COUNTERS])
    md.append("")
    return md


def _lcm_section(log, run_json):
    md = ["## LCM statistics", ""]
    rows = []
    for name in sorted(log.stats):
        st = log.stats[name]
        span = ((st.last_utime - st.first_utime) / US_PER_S) if st.first_utime is not None else 0.0
        rate = f"{(max(st.seqs) - min(st.seqs)) / span:.3g}" if span > 0 and st.distinct_seqs > 1 else "-"
        rows.append((name, st.type_name or "(not a lander type)", st.count, st.missing if st.seqs else "-",
                     st.repeats if st.seqs else "-", st.bytes, f"{st.bytes / st.count:.0f}", rate,
                     _f(st.first_utime / US_PER_S if st.first_utime is not None else None, 2),
                     _f(st.last_utime / US_PER_S if st.last_utime is not None else None, 2)))
    md += _table(["channel", "type", "messages", "missing_seq", "repeats", "bytes", "mean_B", "rate_hz_sim",
                  "first_t_s", "last_t_s"], rows)
    md.append("")
    wall = log.log_wall_s
    sim = max((st.last_utime or 0) for st in log.stats.values()) / US_PER_S
    md.append(f"Recorded over {wall:.2f} s of wall time for {sim:.2f} s simulated "
              f"({sim / wall:.1f}x real time). missing_seq: sequence numbers absent from the log (lcm-logger listens "
              "outside the lockstep and may drop messages at full speed); rate in simulated time.")
    md.append("")
    if run_json:
        n_cmd = log.stats.get("FSW_COMMAND").count if "FSW_COMMAND" in log.stats else 0
        rt = run_json.get("round_trips")
        md += _table(["run.json", "value"], [
            ("round_trips (commands applied)", rt), ("FSW_COMMAND in the log", n_cmd),
            ("logger completeness", f"{100.0 * n_cmd / rt:.2f} %" if rt else "-"),
            ("resends", run_json.get("resends")), ("wall_s", run_json.get("wall_s")),
            ("realtime_factor", run_json.get("realtime_factor"))])
        md.append("")
    return md
