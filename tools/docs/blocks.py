"""The renderers of the generated blocks: each takes the Sources and returns (source, body), the
marker's "where it comes from" and the block's text; and render_all, which renders every block of the
docs and says which differ."""
import csv
import json

from . import markers
from .sources import DEFAULT, DOC_FILES, HERE, PERF, DocsError, NoRecord, landing_stamp, same_landing, need, phase_map


# ---------------------------------------------------------------- README

def readme_example(src):
    cmd, out, _ = src.land()
    # Everything the landing prints, except what depends on the machine (wall time) and where the
    # run was written.
    lines = [ln.rstrip() for ln in out.strip("\n").split("\n") if not ln.startswith("wall time")]
    return f"`{cmd}` (its stdout; `make sil` prints the same and its LCM statistics)", \
        "```\n" + "\n".join(lines) + "\n```"


def readme_laws(src):
    cmd, _, report = src.land()
    laws = json.loads((HERE / "laws.json").read_text())
    ph = phase_map(report)
    missing = [n for n in ph if n not in laws["phases"]]
    extra = [n for n in laws["phases"] if n not in ph]
    if missing or extra:
        raise DocsError("tools/docs/laws.json does not match the phases the landing reports: "
                        f"no law for {missing or 'none'}; a law for phases the report lacks: {extra or 'none'} "
                        "(edit tools/docs/laws.json to say which law flies the new phase)")
    keys = src.fsw_keys()
    dt = need(keys, "dt_s", what="land --fsw-keys")[0]
    hover = need(keys, "hover_time_s", what="land --fsw-keys")[0]
    total_steps = report["duration_s"] / dt
    L = ["| # | phase | law flown | reported law | default landing: s / kg |", "|---|---|---|---|---|"]
    for i, (name, p) in enumerate(ph.items(), 1):
        dur = p["t_end_s"] - p["t_start_s"]
        L.append(f"| {i} | {name} | {laws['phases'][name]} | `{p.get('law', '?')}` | {dur:.2f} / {p['fuel_kg']:.2f} |")
    for name, law in laws["terminal"].items():
        L.append(f"| - | {name} | {law} | | |")
    L += ["", _wrap(f"The quintic law flies phases 3-5 by default, and the hover in HOLD mode ({hover:g} s of "
                    f"`hover_time_s`, {_thou(hover / dt)} of the {_thou(total_steps)} steps of the default landing: "
                    f"{100 * hover / report['duration_s']:.1f} %); `--fsw-set descent_law=coast_brake` (or "
                    "`FSW_SET=\"descent_law=coast_brake\"`, the value 1 of parameter 108) selects the coast-brake "
                    "law instead. The reported law is the one that flew most of the phase's steps.")]
    return f"tools/docs/laws.json and `{cmd}` (report.json), `build/bin/land --fsw-keys`", "\n".join(L)


def _thou(x):
    """12345 -> '12 345' (the docs' thousands separator)."""
    return f"{x:,.0f}".replace(",", " ")


def _load(b):
    return "" if b.get("loadavg_1min") is None else f", load {b['loadavg_1min']:.1f} on {b['cpus']} cores"


def _when(rec, src):
    """When and how a record was measured; and, if the code now lands otherwise than when it was
    measured, says so (so the docs stay true until someone measures again)."""
    r = rec["recorded"]
    text = f"{r['date']}, {r['how']}"
    if "landing" in r and not same_landing(r["landing"], landing_stamp(src.land()[2])):
        text += (f"; measured on an earlier flight code (default landing {r['landing']['fuel_kg']:.2f} kg then): "
                 "`make docs-record` measures it again")
    return text


def readme_performance(src):
    perf = src.record()
    _, _, rep = src.land()
    dt = src.fsw_keys()["dt_s"][0]
    lw, sil, hz, bf = perf["land_wall"], perf["bench_sil"], perf["bench_hazard"], perf["bench_fsw"]
    arm, cov, mc, mt = perf["arm"], perf["coverage"], perf["montecarlo"], perf["make_test"]
    land = sil["landing"]
    logg = sil["with_logger"]
    c1, c2 = hz["cases"][0], hz["cases"][1]
    rows = [
        ("what", "measured", "target"),
        ("---", "---", "---"),
        (f"in-process landing, default ({rep['duration_s']:.0f} s simulated, {_thou(rep['duration_s'] / dt)} steps)",
         f"{lw['default_wall_s']:.2f} s wall; craters with both hazard maps {lw['craters_wall_s']:.2f} s "
         f"(`./build/bin/land`, median of {lw['runs']}; {_when(lw, src)})", ""),
        ("LCM landing alone (fsw + plant, lockstep)",
         f"{land['realtime_factor_median']:.0f}x real time, {_thou(land['round_trips_per_s_median'])} round trips/s "
         f"(`make bench-sil`, median of {land['runs']}{_load(land)}; {_when(sil, src)})",
         f">= {land['target_realtime_factor']:.0f}x"),
        ("LCM landing as `make sil` runs it (+ sil-logger)",
         f"{logg['realtime_factor_median']:.0f}x real time, {_thou(logg['round_trips_per_s_median'])} round trips/s "
         f"(`make bench-sil`, median of {logg['runs']}{_load(logg)})", ""),
        (f"safety map {c1['rows']} x {c1['cols']} at {c1['res_m_per_px']:g} m / {c2['rows']} x {c2['cols']} at "
         f"{c2['res_m_per_px']:g} m, one core",
         f"{c1['safety_map_ms']['cpu']:.1f} ms CPU ({c1['ns_per_px_cpu']:.1f} ns/px, "
         f"{c1['ratio_to_boxfilter_cpu']:.1f} boxFilter passes) / {c2['safety_map_ms']['cpu']:.1f} ms CPU "
         f"(`make bench-hazard`, median of {hz['runs']}; {_when(hz, src)})",
         f"<= {c1['target_ms']:.0f} / {c2['target_ms']:.0f} ms"),
        ("instructions per `fsw_step` over a landing",
         f"mean {_thou(bf['mean'])}, worst {_thou(bf['worst'])} (`make bench-fsw`, callgrind; {_when(bf, src)})",
         "<= 30 000 / 100 000"),
        ("Cortex-M4F image",
         f".text {arm['text_B'] / 1024:.1f} KiB, .data+.bss {arm['ram_B'] / 1024:.1f} KiB, worst stack "
         f"{arm['stack_B'] / 1024:.1f} KiB (`make arm`; {_when(arm, src)})", "<= 80 KiB (goal 64 KiB) / 16 KiB"),
        ("fsw coverage by the unit tests",
         f"{cov['lines_pct']:.1f} % lines, {cov['branches_pct']:.1f} % branches (`make coverage`; {_when(cov, src)})",
         ">= 95 / 90 %"),
        (f"Monte Carlo, {mc['n']} dispersed crater landings",
         f"{100 * mc['success'] / mc['n']:.1f} % every criterion, {mc['touchdown_ok']} / {mc['n']} touchdowns "
         f"within limits on safe sites, {mc['wall']} (`{mc['command']}`; {_when(mc, src)})", "100 %"),
        ("`make test`", f"{mt['text']} ({_when(mt, src)})", "a few minutes"),
    ]
    return (f"{PERF} (refresh: `make docs-record`; the landing's duration from `build/bin/land --scenario {DEFAULT}`)",
            "\n".join("| " + " | ".join(r) + " |" for r in rows))


# ---------------------------------------------------------------- docs/results.md

def results_fuel(src):
    cmd, _, rep = src.land()
    cmd30, _, rep30 = src.land(fsw_set=("hover_time_s=30",))
    orel, opt = src.optimum()
    h30 = src.record()["optimum_hover30"]
    ph = phase_map(rep)
    mf = ph["main_braking"]["fuel_kg"] + ph["fast_adjustment"]["fuel_kg"]
    bf, lb = opt["braking_fast"]["fuel_kg"], opt["landing"]["fuel_kg"]
    co, fo = opt["inputs"]["coarse_offset_en_m"], opt["inputs"]["fine_offset_en_m"]
    L = ["| | flown | optimum | ratio | required |", "|---|---|---|---|---|",
         f"| main braking + fast adjustment [kg] | {mf:.2f} | {bf:.2f} (those two phases alone, vertical rate at "
         f"2.4 km free) | **{mf / bf:.5f}** | <= 1.005 |",
         f"| whole landing [kg] | {rep['fuel_kg']:.2f} | {lb:.2f} (hover {opt['inputs']['hover_time_s']:g} s, the "
         f"scripted divert {_en(co)}, {_en(fo)}) | **{rep['fuel_kg'] / lb:.4f}** | <= 1.025 with the quintic descent "
         f"law (issue 13; issue 5's 1.01 holds for the coast-brake law, below) |",
         f"| whole landing, 30 s hover [kg] | {rep30['fuel_kg']:.2f} | {h30['fuel_kg']:.2f} | "
         f"{rep30['fuel_kg'] / h30['fuel_kg']:.5f} | |"]
    return (f"`{cmd}`, `{cmd30}` (report.json), {orel} (`make optimum`), {PERF} optimum_hover30 "
            f"({h30['recorded']['how']}, {h30['recorded']['date']})"), "\n".join(L)


def _en(en):
    e, n = en
    return f"{abs(e):g} m {'E' if e >= 0 else 'W'} / {abs(n):g} m {'N' if n >= 0 else 'S'}"


def _opt_phases(opt):
    return {p["name"]: p for p in opt["landing"]["phases"]}


def results_phases(src):
    cmd, _, rep = src.land()
    orel, opt = src.optimum()
    hover = src.fsw_keys()["hover_time_s"][0]
    ph, op = phase_map(rep), _opt_phases(opt)
    pairs = [("main braking", "main_braking", ["braking"]), ("fast adjustment", "fast_adjustment", ["fast"]),
             ("coarse avoidance", "coarse_avoidance", ["coarse"]),
             ("fine avoidance (with the hover)", "fine_avoidance", ["hover", "fine"]),
             ("slow descent", "slow_descent", ["slow"]), ("free fall", "free_fall", [])]
    L = ["| phase | flown: duration s / fuel kg | optimum: s / kg |", "|---|---|---|"]
    for label, name, onames in pairs:
        p = ph[name]
        o = [op[n] for n in onames if n in op]
        od = sum(x["duration_s"] for x in o)
        of = sum(x.get("fuel_kg", 0.0) for x in o)
        L.append(f"| {label} | {p['t_end_s'] - p['t_start_s']:.2f} / {p['fuel_kg']:.2f} | "
                 f"{od:.2f} / {of:.2f} |" if o else f"| {label} | {p['t_end_s'] - p['t_start_s']:.2f} / "
                 f"{p['fuel_kg']:.2f} | |")
    L.append(f"| total | {rep['duration_s']:.2f} / {rep['fuel_kg']:.2f} | {opt['landing']['duration_s']:.2f} (to the "
             f"cut-off) / {opt['landing']['fuel_kg']:.2f} |")
    if "hover" in op:
        L += ["", _wrap(f"The optimum's hover: {op['hover']['duration_s']:.2f} s / {op['hover']['fuel_kg']:.2f} kg; "
                        f"the flown one is {hover:g} s of `hover_time_s` plus the wait for the fine site, inside "
                        "fine avoidance.")]
    return f"`{cmd}` (report.json) and {orel} (`make optimum`)", "\n".join(L)


def results_laws(src):
    """Both descent laws on the default landing: time, fuel and throttle margin of phases 3-5."""
    keys = src.fsw_keys()
    f_min = need(keys, "thrust_min_N", what="land --fsw-keys")[0]
    f_max = need(keys, "thrust_max_N", what="land --fsw-keys")[0]
    orel, opt = src.optimum()
    o_fuel = opt["landing"]["fuel_kg"]
    runs = [("quintic (default)", ()), ("coast_brake", ("descent_law=coast_brake",))]
    names = [("coarse avoidance", "coarse_avoidance"), ("fine avoidance (with the hover)", "fine_avoidance"),
             ("slow descent", "slow_descent")]
    L = ["| law | phase | s | kg | thrust N (min .. max) | throttle margin lo / hi |", "|---|---|---|---|---|---|"]
    cmds = []
    for label, sets in runs:
        cmd, _, rep = src.land(fsw_set=sets)
        cmds.append(f"`{cmd}`")
        ph = phase_map(rep)
        for pl, name in names:
            p = ph[name]
            lo, hi = p.get("thrust_min_N"), p.get("thrust_max_N")
            if lo is None or hi is None:
                raise DocsError(f"report.json of `{cmd}`: phase {name} has no thrust_min_N/thrust_max_N")
            L.append(f"| {label} | {pl} (`{p['law']}`) | {p['t_end_s'] - p['t_start_s']:.2f} | {p['fuel_kg']:.2f} | "
                     f"{lo:.0f} .. {hi:.0f} | {100 * (lo - f_min) / f_max:.1f} % / {100 * (f_max - hi) / f_max:.1f} % |")
        gates = "every gate met" if rep.get("all_gates_pass") else "a gate missed"
        L.append(f"| {label} | whole landing ({gates}) | {rep['duration_s']:.2f} | {rep['fuel_kg']:.2f} "
                 f"(**{rep['fuel_kg'] / o_fuel:.4f}** x the optimum) | | |")
    L += ["", _wrap(f"Throttle margin: the commanded thrust's distance from the engine's minimum ({f_min:g} N) and "
                    f"maximum ({f_max:g} N) over the phase, in % of the maximum (the hover's thrust is inside fine "
                    "avoidance). Required (issue 13): the quintic landing <= 1.025 x the optimum, the coast-brake one "
                    "<= 1.005 x.")]
    return " and ".join(cmds) + f" (report.json), `build/bin/land --fsw-keys`, {orel}", "\n".join(L)


def results_end_states(src):
    cmd, _, rep = src.land()
    orel, opt = src.optimum()
    ph, op = phase_map(rep), _opt_phases(opt)
    mb, fa, co, fi, sl = (ph[n] for n in ("main_braking", "fast_adjustment", "coarse_avoidance", "fine_avoidance",
                                          "slow_descent"))
    g = {x["name"]: x for x in rep["gates"]}
    td = rep["touchdown"]
    ob, of, ofi = op["braking"]["end"], op["fast"]["end"], op["fine"]["end"]
    text = (f"End states (flown): main braking {mb['end_altitude_m']:.2f} m at {mb['end_speed_mps']:.3f} m/s "
            f"(vh {mb['end_horizontal_speed_mps']:.2f}, vz {mb['end_vertical_speed_mps']:.2f}; optimum vh "
            f"{ob['vh_mps']:.2f}, vz {ob['vz_mps']:.2f}); 2.4 km with vh {fa['end_horizontal_speed_mps']:.3f} m/s, "
            f"thrust tilt {g['fast_adjustment.thrust_tilt_at_2.4km']['value']:.3f} deg, vz "
            f"{fa['end_vertical_speed_mps']:.2f} (optimum {of['vz_mps']:.2f}); hover "
            f"{g['coarse_avoidance.hover_altitude']['value']:.2f} m at "
            f"{g['coarse_avoidance.hover_speed']['value']:.3f} "
            f"m/s; 30 m crossed at {fi['end_altitude_m']:.2f} m with vh {fi['end_horizontal_speed_mps']:.3f}, vz "
            f"{fi['end_vertical_speed_mps']:.2f} (optimum {ofi['vz_mps']:.2f}); cut-off at "
            f"{sl['end_altitude_m']:.2f} m "
            f"at {sl['end_speed_mps']:.3f} m/s; touchdown {td['vertical_speed_mps']:.3f} m/s vertical, "
            f"{td['horizontal_speed_mps']:.3f} m/s horizontal, tilt {td['tilt_deg']:.1f} deg, "
            f"{td['distance_to_chosen_site_m']:.2f} m from the chosen site, "
            f"{td['distance_to_target_m']:.0f} m from the target (the scenario's site; aim point at the end of fast "
            f"adjustment {rep['aim_point']['distance_to_target_m']:.0f} m from it).")
    return f"`{cmd}` (report.json) and {orel}", _wrap(text)


def results_orbit(src):
    o = src.make("orbit", "build/orbit/orbit.json", "make orbit")
    orel, opt = src.optimum()
    op = _opt_phases(opt)
    pe, ap = o["perilune"], o["apolune"]
    mb_deg = op["braking"]["end"]["downrange_deg"]

    def lat(x):
        return f"{abs(x):.4f} {'N' if x >= 0 else 'S'}"

    def lon(x):
        return f"{abs(x):.4f} {'E' if x >= 0 else 'W'}"
    L = ["| | ours (from the designed trajectory) |", "|---|---|",
         f"| perilune | {lat(pe['lat_deg'])}, {lon(pe['lon_deg'])}, {pe['altitude_m'] / 1000:g} km (r = "
         f"{pe['radius_m'] / 1000:.3f} km), {pe['speed_mps']:.3f} m/s, {pe['direction']} |",
         f"| apolune | {lat(ap['lat_deg'])}, {lon(ap['lon_deg'])}, {ap['altitude_m'] / 1000:g} km (r = "
         f"{ap['radius_m'] / 1000:.3f} km), {ap['speed_mps']:.3f} m/s, {ap['direction']} |",
         f"| descent range, perilune to landing | {o['descent_range_deg']:.3f} deg = {o['descent_range_km']:.1f} km |",
         f"| orbit | a = {o['semi_major_axis_m'] / 1000:.3f} km, e = {o['eccentricity']:.6f}, period "
         f"{o['period_s'] / 60:.2f} min |", "",
         _wrap(f"The perilune is the designed descent's range (main braking {mb_deg:.3f} "
               f"deg + fast adjustment {op['fast']['end']['downrange_deg'] - mb_deg:.3f} "
               f"deg) south of the site on its meridian (the non-rotating Moon). On the rotating Moon "
               f"({o['rotating']['rotation_radps']:.4e} rad/s) the site moves "
               f"{o['rotating']['non_rotating_answer_flown']['site_cross_track_at_end_of_in_plane_m']:.0f} m east "
               f"by the end of the in-plane descent ({o['rotating']['t_end_of_in_plane_s']:.0f} s): the perilune "
               f"for it is {lon(o['rotating']['perilune']['lon_deg'])} (same latitude), and relative to the ground "
               f"the perilune velocity is {o['rotating']['perilune']['ground']['speed_mps']:.3f} m/s heading "
               f"{o['rotating']['perilune']['ground']['heading_deg']:.3f} deg "
               f"({-o['rotating']['perilune']['ground']['east_mps']:.2f} m/s west).")]
    return f"`make orbit` (build/orbit/orbit.json, from {orel})", "\n".join(L)


ANALYSIS = "docs/data/analysis.csv"


def results_analysis(src):
    """Question 3 from the record of `make analysis` (63 landings: ~10-30 s, too slow for docs-check)."""
    with open(src.docs / ANALYSIS, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise DocsError(f"{ANALYSIS} is empty")
    entry = src.record()["analysis"]
    rec = entry["recorded"]
    _, _, now = src.land()
    was = rec.get("landing")
    if was is None or not same_landing(was, landing_stamp(now)):
        raise DocsError(f"{ANALYSIS} was recorded on a default landing of "
                        f"{'unknown' if was is None else '%.2f kg / %.2f s' % (was['fuel_kg'], was['duration_s'])}; "
                        f"the code now lands with {now['fuel_kg']:.2f} kg / {now['duration_s']:.2f} s: the record is "
                        "stale, run `make docs-record ITEMS=analysis` (about 30 s), then `make docs`")
    sweeps = {}
    for r in rows:
        sweeps.setdefault((r["group"], r["sweep"], r["parameter"]), []).append(r)
    L = ["| group | sweep | values | fuel kg (flown) | fuel slope | duration s | "
         "touchdown vz m/s | gates |", "|---|---|---|---|---|---|---|---|"]
    for (group, sweep, param), rs in sweeps.items():
        rs.sort(key=lambda r: float(r["value"]))
        v = [float(r["value"]) for r in rs]
        fuel = [float(r["fuel_kg"]) for r in rs if r["fuel_kg"]]
        dur = [float(r["duration_s"]) for r in rs if r["duration_s"]]
        vz = [float(r["td_vz_mps"]) for r in rs if r["td_vz_mps"]]
        unit = param[param.rfind("[") + 1:-1] if param.endswith("]") else ""
        slope = (fuel[-1] - fuel[0]) / (v[-1] - v[0]) if len(fuel) == len(v) and v[-1] != v[0] else float("nan")
        per = f"{slope * 0.01:+.2f} kg per +1 %" if unit == "-" else f"{slope:+.3g} kg per {unit}"
        ok = sum(r["all_gates"] == "True" for r in rs)
        L.append(f"| {group} | {sweep} | {v[0]:g} .. {v[-1]:g}{'' if unit == '-' else ' ' + unit} | "
                 f"{fuel[0]:.2f} .. {fuel[-1]:.2f} | {per} | {dur[0]:.1f} .. {dur[-1]:.1f} | "
                 f"{min(vz):.2f} .. {max(vz):.2f} | {ok} / {len(rs)} |")
    nok = sum(r["all_gates"] == "True" for r in rows)
    L += ["", f"{len(rows)} landings, {nok} of them with every gate met."]
    return (f"{ANALYSIS}, the summary.csv of `make analysis` (refresh: `make docs-record ITEMS=analysis`; "
            f"{rec['date']}, {rec['how']})"), "\n".join(L)


def _wrap(text, width=104):
    out, line = [], ""
    for w in text.split(" "):
        if line and len(line) + 1 + len(w) > width:
            out.append(line)
            line = w
        else:
            line = f"{line} {w}" if line else w
    return "\n".join(out + [line])


# ---------------------------------------------------------------- docs/montecarlo.md

MONTECARLO = "docs/data/montecarlo.json"
# The parts of a campaign's summary.json (tools/montecarlo) that the docs use; the rest (every failure
# and worst case with its reproduction command) stays in build/montecarlo/.
MC_KEEP = ("params", "runs", "runner_errors", "runs_by_base", "success", "criteria", "failure_causes", "fuel",
           "touchdown", "nominal", "landing_wall_s")


def montecarlo_final(src):
    path = src.docs / MONTECARLO
    if not path.exists():
        raise NoRecord(MONTECARLO)
    s = src.json(MONTECARLO, "the recorded Monte Carlo summary", src.docs)
    rec, p = s["recorded"], s["params"]
    n, ok = s["success"]["n"], s["success"]["pass"]
    fu, td = s["fuel"]["used"], s["touchdown"]
    wall = ""
    if "wall_s" in p:
        wall = f", {p['wall_s'] // 60:.0f} min {p['wall_s'] % 60:.0f} s with {p.get('jobs')} workers"
    L = [_wrap(f"`make montecarlo N={p.get('n', n)} SEED={p.get('seed')}` (BASE={p.get('base')}{wall}): runner errors "
               f"{s['runner_errors']}. **Success {ok} / {n} = {100 * ok / n:.1f} %** (95 % lower bound "
               f"{100 * s['success']['rate_95_low']:.1f} %; target 100 %). Fuel mean {fu['mean']:.1f} kg (sd "
               f"{fu['sd']:.1f}, p99 {fu['p99']:.1f}, max {fu['max']:.1f} kg; tank {s['fuel']['tank_kg']:g} kg). "
               f"Touchdown vertical speed {td['vertical_speed_mps']['mean']:.2f} m/s (max "
               f"{td['vertical_speed_mps']['max']:.2f}), horizontal max {td['horizontal_speed_mps']['max']:.3f} m/s. "
               f"Landings {s['landing_wall_s']['mean']:.2f} s of wall time each on average."), "",
         "| criterion | pass |", "|---|---|"]
    full = []
    for k, row in s["criteria"].items():
        a = row["all"]
        if a["pass"] < a["n"]:
            L.append(f"| {k} | {a['pass']} |")
        else:
            full.append(k)
    if full:
        L.append(f"| {'every other' if len(full) < len(s['criteria']) else 'every'} criterion ({len(full)}) | {n} |")
    return f"{MONTECARLO} (refresh: a campaign, then `make docs-record ITEMS=montecarlo`; {rec['date']}, " \
           f"{rec['how']})", "\n".join(L)


# ---------------------------------------------------------------- docs/navigation.md

NAV_CAMPAIGN = "docs/data/nav_campaign.json"


def navigation_campaign(src):
    """issue 12's navigation targets over the dispersed campaign (make nav-campaign), from its record."""
    from ..montecarlo import navigation  # the campaign's own table (pure Python)

    path = src.docs / NAV_CAMPAIGN
    if not path.exists():
        raise NoRecord(NAV_CAMPAIGN)
    s = src.json(NAV_CAMPAIGN, "the recorded navigation campaign summary", src.docs)
    rec, p = s["recorded"], s["params"]
    left = p.get("optional_left_out") or []
    L = [_wrap(f"`{p['command']}` ({s['runs']} runs, base {p['base']}, {p['jobs']} workers, "
               f"{p['wall_s'] / 60:.1f} min): runner errors {s['runner_errors']}, {s['landed']} landed, "
               f"{s['all_gates']} with every gate; "
               + ("every target met." if s["all_targets_pass"] else
                  f"targets missed: {', '.join(t['name'] for t in s['targets'] if not t['pass'])}.")
               + (f" Left out (the plant did not accept their keys): {', '.join(left)}." if left else "")), "",
         navigation.markdown(dict(s, params=dict(p))).split("\n", 4)[4].rstrip("\n")]
    return f"{NAV_CAMPAIGN} (refresh: `make nav-campaign`, then `make docs-record ITEMS=nav-campaign`; " \
           f"{rec['date']}, {rec['how']})", "\n".join(L)


# ---------------------------------------------------------------- registry

# name: (file, renderer). A renderer runs programs (live) or reads records; see the module docstrings.
BLOCKS = {
    "readme-laws": ("README.md", readme_laws),
    "readme-example": ("README.md", readme_example),
    "readme-performance": ("README.md", readme_performance),
    "results-fuel": ("docs/results.md", results_fuel),
    "results-orbit": ("docs/results.md", results_orbit),
    "results-phases": ("docs/results.md", results_phases),
    "results-laws": ("docs/results.md", results_laws),
    "results-end-states": ("docs/results.md", results_end_states),
    "results-analysis": ("docs/results.md", results_analysis),
    "montecarlo-final": ("docs/montecarlo.md", montecarlo_final),
    "navigation-campaign": ("docs/navigation.md", navigation_campaign),
}
# Blocks that stay "recorded" (not checked) until their record exists.
OPTIONAL = {"montecarlo-final"}


def render_all(src, docs_root, only=None):
    """{file: (text as written, text as rendered, [(block, old, new)] changed, [recorded blocks])}."""
    result = {}
    for rel in DOC_FILES:
        path = docs_root / rel
        if only and rel not in only:
            continue
        text = path.read_text()
        blocks = markers.parse(text, rel)
        names = {b.name for b in blocks}
        for name, (f, _) in BLOCKS.items():
            if f == rel and name not in names and name not in OPTIONAL:
                raise DocsError(f"{rel}: the generated block [{name}] is missing (its markers were removed?)")
        rendered, changed = {}, []
        kept = []
        for b in blocks:
            if b.kind == "recorded" and b.name not in BLOCKS:
                kept.append(b)
                continue
            if b.name not in BLOCKS or BLOCKS[b.name][0] != rel:
                raise DocsError(f"{rel}: no renderer for the generated block [{b.name}]")
            try:
                source, body = BLOCKS[b.name][1](src)
            except (KeyError, IndexError, TypeError, ValueError) as e:
                raise DocsError(f"{rel} [{b.name}]: a report, output or record it is rendered from lacks or "
                                f"mangles {e!r} (its format changed? update tools/docs/gendocs.py)") from None
            except NoRecord:
                if b.kind == "generated":
                    raise DocsError(f"{rel}: the record of the generated block [{b.name}] is missing") from None
                kept.append(b)
                continue
            rendered[b.name] = (source, body)
            old = ("<!-- recorded [{}]: {} -->".format(b.name, b.source) if b.kind == "recorded"
                   else markers.begin_line(b.name, b.source)) + "\n" + b.body
            new = markers.begin_line(b.name, source) + "\n" + body
            if old != new:
                changed.append((b.name, old, new))
        result[rel] = (text, markers.replace(text, rendered), changed, kept)
    return result


