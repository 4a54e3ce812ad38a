"""The plotter and report (tools.telemetry.plot_log) on the log of a real LCM landing: every plot
written at its size and not blank, report.md's numbers equal report.json's (with report.json and from
the log alone), fault counters and LCM statistics from the log, maps drawn when the log has them, and
bad logs refused with a clear message."""
import json
import re

import matplotlib.image
import numpy as np
import pytest

from telemetry_util import (PLOT_LOG, PY, assert_printed_equal, icd_channels, md_tables, png_size,
                            read_events, run, with_maps, write_events)

from tools import fswdefs
from tools.telemetry import landing_log, plot_log, plots, report_md


@pytest.fixture(scope="module")
def rj(landing):
    return json.loads((landing["dir"] / "report.json").read_text())


@pytest.fixture(scope="module")
def log(landing):
    return landing_log.LandingLog.read(landing["dir"] / "landing.lcmlog")


@pytest.fixture(scope="module")
def cut_log(landing, tmp_path_factory):
    """The landing's log without SIL_SENSORS and FSW_COMMAND (a third of the events: quicker to plot)."""
    events = [e for e in read_events(landing["dir"] / "landing.lcmlog") if e[1] not in ("SIL_SENSORS", "FSW_COMMAND")]
    p = tmp_path_factory.mktemp("cut") / "cut.lcmlog"
    write_events(p, events)
    return p, events


def test_channel_table_is_the_icd():
    assert landing_log.CHANNEL_TYPES == icd_channels()


def test_sil_run_hook_plots_every_landing_quickly(landing):
    """tools/sil_run.sh ran the plotter on the landing's log; it agreed with report.json and took a few
    seconds for the ~33 000-step log."""
    out = (landing["dir"] / "plot.out").read_text()
    assert "sil_run: plots and report:" in landing["sil_stdout"]
    assert re.search(r"cross-check with .*report\.json: \d+ quantities agree", out), out
    m = re.search(r"plot_log: (\d+) events .* \((\d+\.\d+) s\)", out)
    assert m, out
    n_events, wall = int(m.group(1)), float(m.group(2))
    assert n_events > 60000
    print(f"plot_log: {n_events} events, {wall:.2f} s")
    assert wall < 20.0, f"plotting a landing took {wall} s"


def test_every_plot_written_right_size_not_blank(landing):
    d = landing["dir"] / "plots"
    text = (d / "report.md").read_text()
    for name, (w, h) in plots.PLOTS.items():
        p = d / f"{name}.png"
        assert p.exists() and p.stat().st_size > 10000, p
        assert png_size(p) == (w, h), (name, png_size(p))
        rgb = (matplotlib.image.imread(p)[..., :3] * 255).astype(np.uint32)
        ink = np.mean(np.any(rgb < 217, axis=2))  # share of pixels that are not (near) white
        colours = np.unique((rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]).size
        assert ink > 0.02 and colours > 50, (name, ink, colours)
        assert f"]({name}.png)" in text, name


def _check_md_against_json(text, rj, end_state_tol=None):
    """Every number of report.md's outcome, phase, gate and touchdown tables equals report.json's to the
    printed decimals; end_state_tol: {column: tolerance} where the log gives the end state itself."""
    t = md_tables(text)
    out = {r["quantity"]: r["value"] for r in t["quantity"] if "value" in r}
    assert out["landed"] == str(rj["landed"]) and out["all gates pass"] == str(rj["all_gates_pass"])
    assert out["end reason"] == rj["end_reason"]
    for k in ("duration_s", "fuel_kg", "final_mass_kg"):
        assert_printed_equal(out[k], rj[k], k)
    phases = t["phase"]
    assert [r["phase"] for r in phases] == [p["name"] for p in rj["phases"]]
    cols = {"start_s": "t_start_s", "fuel_kg": "fuel_kg", "end_alt_m": "end_altitude_m", "end_v_mps": "end_speed_mps",
            "end_vh_mps": "end_horizontal_speed_mps", "end_vz_mps": "end_vertical_speed_mps",
            "end_tilt_deg": "end_tilt_deg"}
    for row, p in zip(phases, rj["phases"]):
        assert_printed_equal(row["dur_s"], p["t_end_s"] - p["t_start_s"], f"{p['name']}.dur_s", slack=1e-7)
        for col, key in cols.items():
            if end_state_tol and col in end_state_tol and p["name"] != rj["phases"][-1]["name"]:
                if row[col].endswith("*"):
                    continue  # marked rough: the logger lost the truth samples before this phase end
                assert abs(float(row[col]) - p[key]) <= end_state_tol[col], (p["name"], col, row[col], p[key])
            else:
                assert_printed_equal(row[col], p[key], f"{p['name']}.{col}")
    gates = t["result"]
    assert [g["gate"] for g in gates] == [g["name"] for g in rj["gates"]]
    for row, g in zip(gates, rj["gates"]):
        assert row["result"] == ("ok" if g["pass"] else "**FAIL**")
        assert_printed_equal(row["value"], g["value"], g["name"])
        assert_printed_equal(row["hi"], g["hi"], g["name"] + ".hi")
        if row["lo"] != "-":
            assert_printed_equal(row["lo"], g["lo"], g["name"] + ".lo")
    td = rj["touchdown"]
    for k in ("vertical_speed_mps", "horizontal_speed_mps", "tilt_deg", "lat_deg", "lon_deg", "distance_to_chosen_site_m",
              "t_s"):
        assert_printed_equal(out[k], td[k], "touchdown." + k)
    # From the log alone the datum radius is the touchdown point's (flat ground: the datum itself).
    assert abs(float(out["distance_to_target_m"]) - td["distance_to_target_m"]) <= 0.006
    where = {r["point"]: r for r in t["point"]}
    for label, key in (("aim point (end of fast adjustment)", "aim_point"),
                       ("coarse image centre (requested)", "coarse_image_center")):
        for col in ("lat_deg", "lon_deg"):
            assert_printed_equal(where[label][col], rj[key][col], f"{key}.{col}")
        assert abs(float(where[label]["distance_to_target_m"]) - rj[key]["distance_to_target_m"]) <= 0.006
    assert float(where["target (scenario site)"]["distance_to_target_m"]) == 0.0
    assert abs(float(where["target (scenario site)"]["lat_deg"]) - rj["target"]["lat_deg"]) < 1e-6
    assert abs(float(where["touchdown"]["distance_to_target_m"]) - td["distance_to_target_m"]) <= 0.006
    for site in ("chosen site (coarse)", "chosen site (fine)"):
        assert where[site]["from"] == "HAZARD_SITE" and float(where[site]["distance_to_target_m"]) >= 0.0


def test_report_md_numbers_equal_report_json(landing, rj):
    text = (landing["dir"] / "plots" / "report.md").read_text()
    _check_md_against_json(text, rj)
    assert "all agree" in text


def test_report_from_the_log_alone(log, rj):
    """Without report.json: the numbers SIL_SUMMARY/SIL_TRUTH carry are report.json's to the printed
    decimals; the per-phase end states, from the 10 Hz truth, within the stated tolerances."""
    text, cc = report_md.build(log, {}, {"elevation_maps": 0, "safety_maps": 0})
    assert cc is None and "No report.json given." in text
    tol = {"end_alt_m": report_md.TOL_INTERP["end_altitude_m"], "end_v_mps": report_md.TOL_INTERP["end_speed_mps"],
           "end_vh_mps": 0.02, "end_vz_mps": 0.02, "end_tilt_deg": report_md.TOL_INTERP["end_tilt_deg"]}
    _check_md_against_json(text, rj, end_state_tol=tol)
    assert "lower limit and unit from SIL_SUMMARY" in text
    # Lower limits and units now travel in SIL_SUMMARY: the log alone gives report.json's.
    lo_json = {g["name"]: g["lo"] for g in rj["gates"]}
    assert all(float(r["lo"]) == pytest.approx(lo_json[r["gate"]], abs=1e-4) for r in md_tables(text)["result"])


def test_counters_and_lcm_statistics_come_from_the_log(landing, log):
    text = (landing["dir"] / "plots" / "report.md").read_text()
    t = md_tables(text)
    items = {r["item"]: r["value"] for r in t["item"]}
    hk = log.hk_last
    for c in report_md.COUNTERS:
        assert items[c] == str(getattr(hk, c)), c
    assert int(items["steps"]) == log.stats["FSW_HK"].count + log.stats["FSW_HK"].missing  # every step counted
    assert items["faults_latched"] == "0x0 (none)" and items["app_faults_latched"] == "0x0 (none)"
    assert fswdefs.bit_names(hk.status, fswdefs.status_bits()) in items["status"]
    events = read_events(landing["dir"] / "landing.lcmlog")
    counts = {}
    for _, ch, _ in events:
        counts[ch] = counts.get(ch, 0) + 1
    stats = {r["channel"]: r for r in t["channel"]}
    assert set(stats) == set(counts)
    for ch, n in counts.items():
        assert int(stats[ch]["messages"]) == n, ch
    run_json = json.loads((landing["dir"] / "run.json").read_text())
    rt = {r["run.json"]: r["value"] for r in t["run.json"]}
    assert int(rt["round_trips (commands applied)"]) == run_json["round_trips"]
    assert int(rt["FSW_COMMAND in the log"]) == counts["FSW_COMMAND"]
    # the logger misses some at full speed: what it has plus the gaps in its sequence numbers is at most
    # every command (the last ones, if lost, leave no gap)
    seen = counts["FSW_COMMAND"] + int(stats["FSW_COMMAND"]["missing_seq"])
    assert 0.5 * run_json["round_trips"] < seen <= run_json["round_trips"]


def test_site_frame_and_hazard_table(log, rj):
    """The site frame recovered from SIL_TRUTH reproduces its east/north, and the chosen fine site is
    where the lander touched down (report.json: distance to the site)."""
    assert log.frame is not None and log.frame.residual_m < 1e-3
    sites = landing_log.site_points(log)
    assert len(sites) == 2
    fine = [p for s, r, p in sites if r is not None and r.kind == 2][0]
    td = log.truth["r_mcmf_m"][-1]  # Moon-fixed, as the sites
    # The log's site is where the flight software placed it (its image centre + the offsets), the
    # report's where the camera saw it: since issue 12 they differ by the navigation's horizontal error
    # at the image (the flight software lands on the true site, 0.6 m in the default landing).
    nav_err = rj["navigation"]["coarse_avoidance"]["horizontal_pos_err_m"]
    assert abs(np.linalg.norm(fine - td) - nav_err) < 5.0
    assert rj["touchdown"]["distance_to_chosen_site_m"] < 2.0


def test_truth_is_relative_to_the_rotating_ground(log, rj):
    """SIL_TRUTH's speeds are those of the velocity relative to the ground and its lat/lon/east/north
    those of the Moon-fixed position, with the rate the log's SIL_FSW_PARAMS uploaded (the plant's)."""
    assert log.moon_rate_source.startswith("SIL_FSW_PARAMS")
    assert log.moon_rate_radps == pytest.approx(2.6617e-6, rel=1e-12)  # the scenario's (the IAU rate)
    tr = log.truth
    up = tr["r_mci_m"] / np.linalg.norm(tr["r_mci_m"], axis=1)[:, None]
    vg = tr["v_ground_mci_mps"]
    vz = np.sum(vg * up, axis=1)
    np.testing.assert_allclose(tr["vz_mps"], vz, rtol=0, atol=1e-6)
    np.testing.assert_allclose(tr["hspeed_mps"], np.linalg.norm(vg - vz[:, None] * up, axis=1), rtol=0, atol=1e-6)
    # the inertial speed differs by the surface's ~4.6 m/s at the site: not what the truth carries
    inertial_h = np.linalg.norm(tr["v_mci_mps"] - np.sum(tr["v_mci_mps"] * up, axis=1)[:, None] * up, axis=1)
    assert np.max(np.abs(inertial_h - tr["hspeed_mps"])) > 1.0
    r = tr["r_mcmf_m"]
    lat = np.degrees(np.arctan2(r[:, 2], np.hypot(r[:, 0], r[:, 1])))
    lon = np.degrees(np.arctan2(r[:, 1], r[:, 0]))
    np.testing.assert_allclose(tr["lat_deg"], lat, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr["lon_deg"], lon, rtol=0, atol=1e-9)
    assert tr["lat_deg"][-1] == pytest.approx(rj["touchdown"]["lat_deg"], abs=1e-6)
    assert tr["lon_deg"][-1] == pytest.approx(rj["touchdown"]["lon_deg"], abs=1e-6)


def test_ground_track_shows_target_aim_point_sites_and_touchdown(log, rj, tmp_path):
    """The ground track draws the target, the aim point, the coarse image centre, both chosen sites and
    the touchdown together in one panel scaled to them (metres when they are close), each where
    report.json puts it, and labelled with report.json's distance to the target."""
    drawn = {"elevation_maps": 0, "safety_maps": 0}
    fig = plots.plot_ground_track(log, fswdefs.phase_names(), drawn)
    assert drawn["key_points"] == 6
    near = fig.axes[1]
    pts = {ln.get_gid()[4:]: ln for ln in near.get_lines() if (ln.get_gid() or "").startswith("key:")}
    assert set(pts) == set(plots.KEY_STYLE)
    x0, x1 = near.get_xlim()
    y0, y1 = near.get_ylim()
    for name, ln in pts.items():
        e, n = ln.get_xdata()[0], ln.get_ydata()[0]
        assert x0 <= e <= x1 and y0 <= n <= y1, name  # all inside the panel
    es = [ln.get_xdata()[0] for ln in pts.values()]
    ns = [ln.get_ydata()[0] for ln in pts.values()]
    spread = max(max(es) - min(es), max(ns) - min(ns), 2 * plots.NEAR_MIN_HALF_M)
    assert max(x1 - x0, y1 - y0) < 1.5 * spread  # zoomed to them, not to the whole track
    assert (pts["target"].get_xdata()[0], pts["target"].get_ydata()[0]) == pytest.approx((0.0, 0.0), abs=1e-3)
    # the touchdown where report.json's distance puts it, and so labelled
    e, n = pts["touchdown"].get_xdata()[0], pts["touchdown"].get_ydata()[0]
    assert np.hypot(e, n) == pytest.approx(rj["touchdown"]["distance_to_target_m"], rel=1e-3)
    assert f"{rj['touchdown']['distance_to_target_m']:.1f} m from the target" in pts["touchdown"].get_label()
    assert f"{rj['aim_point']['distance_to_target_m']:.1f} m" in pts["aim_point"].get_label()
    fig.savefig(tmp_path / "gt.png", dpi=plots.DPI)
    assert png_size(tmp_path / "gt.png") == plots.PLOTS["ground_track"]
    assert (tmp_path / "gt.png").stat().st_size > 10000


def test_maps_drawn_when_the_log_has_them(cut_log, tmp_path):
    """With SIL_ELEVATION_MAP and HAZARD_SAFETY_MAP in the log (synthetic ones here, until the hazard
    process publishes them): assembled, CRC-checked, drawn on the ground track, listed in the report."""
    p = tmp_path / "maps.lcmlog"
    write_events(p, with_maps(cut_log[1]))
    lg = landing_log.LandingLog.read(p)
    assert sorted(lg.maps) == [1, 2, 99]
    assert lg.maps[1].heights_m is not None and lg.maps[1].heights_m.shape == (460, 460)
    assert lg.maps[2].heights_m is not None and np.isnan(lg.maps[2].heights_m[0, 0])
    assert lg.maps[99].heights_m is None and "CRC" in lg.maps[99].problem
    assert len(lg.safety_maps) == 2
    drawn = {"elevation_maps": 0, "safety_maps": 0}
    fig = plots.plot_ground_track(lg, fswdefs.phase_names(), drawn)
    fig.savefig(tmp_path / "ground_track.png", dpi=plots.DPI)
    assert drawn == {"elevation_maps": 2, "safety_maps": 2, "key_points": 6}
    assert png_size(tmp_path / "ground_track.png") == plots.PLOTS["ground_track"]
    text, _ = report_md.build(lg, {}, drawn)
    t = md_tables(text)
    states = {r["elevation map"]: r["state"] for r in t["elevation map"]}
    assert states["1"] == "ok" and states["2"] == "ok" and "CRC-32 mismatch" in states["99"]
    safety = {r["safety map"]: r for r in t["safety map"]}
    assert set(safety) == {"1", "2"}
    for r in safety.values():
        assert abs(sum(float(r[k]) for k in ("safe_%", "slope_%", "rough_%", "unknown_%", "border_%")) - 100) < 0.5


def test_partial_log_of_an_unfinished_run(landing, tmp_path):
    """A log without SIL_SUMMARY (a run stopped early) is still plotted; the report says so."""
    events = read_events(landing["dir"] / "landing.lcmlog")
    p = tmp_path / "part.lcmlog"
    write_events(p, events[: len(events) // 3])
    out = tmp_path / "plots"
    proc = run([PY, *PLOT_LOG, p, "--out", out])
    assert proc.returncode == 0, proc.stderr
    assert "no SIL_SUMMARY" in proc.stdout
    assert "No SIL_SUMMARY in the log" in (out / "report.md").read_text()
    for name, size in plots.PLOTS.items():
        assert png_size(out / f"{name}.png") == size


def _bad(tmp_path, name, events=None, raw=None):
    p = tmp_path / name
    if events is not None:
        write_events(p, events)
    elif raw is not None:
        p.write_bytes(raw)
    return p


def test_bad_logs_are_refused_clearly(landing, cut_log, tmp_path, capsys):
    good, events = cut_log
    blob = good.read_bytes()
    # an event header whose sync word is broken, after the first few events
    sync = blob.index(b"\xed\xa1\xda\x01", 20000)
    broken = blob[:sync] + b"\x00\x00\x00\x00" + blob[sync + 4:]
    hk_i = next(i for i, e in enumerate(events) if e[1] == "FSW_HK")
    truth = next(e for e in events if e[1] == "SIL_TRUTH")
    ts0 = events[0][0]
    cases = {
        "missing": (tmp_path / "nope.lcmlog", "no such file"),
        "directory": (tmp_path, "not a regular file"),
        "empty": (_bad(tmp_path, "empty.lcmlog", raw=b""), "empty file"),
        "garbage": (_bad(tmp_path, "garbage.lcmlog", raw=bytes(range(256)) * 40), "no LCM event could be read"),
        "corrupt": (_bad(tmp_path, "corrupt.lcmlog", raw=broken), f"of {len(blob)} (after "),
        "foreign": (_bad(tmp_path, "foreign.lcmlog", events=[(ts0, "OTHER", b"hello world, not a lander type")]),
                    "not a landing log"),
        "wrong type": (_bad(tmp_path, "wrongtype.lcmlog", events=events[:hk_i] + [(ts0, "FSW_HK", truth[2])]),
                       "is a plant_truth_t, docs/icd.md says housekeeping_t"),
        "unknown fingerprint": (_bad(tmp_path, "unknown.lcmlog", events=[(ts0, "FSW_HK", b"\x01" * 215)]),
                                "is not housekeeping_t"),
        "short message": (_bad(tmp_path, "short.lcmlog", events=[(ts0, "FSW_HK", events[hk_i][2][:100])]),
                          "does not decode"),
    }
    for what, (path, msg) in cases.items():
        out = tmp_path / f"out_{what.replace(' ', '_')}"
        rc = plot_log.main([str(path), "--out", str(out)])
        err = capsys.readouterr().err
        assert rc == 2, (what, rc, err)
        assert msg in err and "Traceback" not in err, (what, err)
        assert not (out / "report.md").exists(), what
    # bad report.json / run.json: exit 3, nothing written
    for name, content, msg in (("bad.json", "{not json", "not valid JSON"), ("list.json", "[1, 2]", "not a JSON object"),
                               ("other.json", '{"a": 1}', "not a landing report.json")):
        j = tmp_path / name
        j.write_text(content)
        rc = plot_log.main([str(good), "--out", str(tmp_path / "o"), "--report-json", str(j), "--run-json",
                            str(landing["dir"] / "run.json")])
        err = capsys.readouterr().err
        assert rc == 3 and msg in err, (name, rc, err)
    # the command line, end to end: a clear message and a non-zero status
    proc = run([PY, *PLOT_LOG, tmp_path / "nope.lcmlog", "--out", tmp_path / "x"])
    assert proc.returncode == 2 and "plot_log: " in proc.stderr and "no such file" in proc.stderr


def test_strict_cross_check_fails_on_a_different_report(landing, cut_log, tmp_path, capsys):
    """The cross-check is real: report.json with one number changed is caught (exit 4 with --strict)."""
    rj = json.loads((landing["dir"] / "report.json").read_text())
    rj["phases"][1]["fuel_kg"] += 0.01
    j = tmp_path / "report.json"
    j.write_text(json.dumps(rj))
    rc = plot_log.main([str(cut_log[0]), "--out", str(tmp_path / "o"), "--report-json", str(j), "--strict",
                        "--no-plots"])
    err = capsys.readouterr().err
    assert rc == 4 and "DIFFERS fast_adjustment.fuel_kg" in err, err


def _raw_nav_pairs(path):
    """{step: (FSW_HK, SIL_TRUTH)} decoded here with the generated types alone (not landing_log)."""
    import lcm
    from lander import housekeeping_t, plant_truth_t
    hk, tr = {}, {}
    ev_log = lcm.EventLog(str(path), "r")
    for ev in ev_log:
        if ev.channel == "FSW_HK":
            m = housekeeping_t.decode(ev.data)
            hk[m.step] = m
        elif ev.channel == "SIL_TRUTH":
            m = plant_truth_t.decode(ev.data)
            tr[m.step] = m
    ev_log.close()
    return {s: (hk[s], tr[s]) for s in tr if s in hk}


def test_nav_error_plot_is_estimate_minus_truth(landing, log, rj):
    """The navigation error figure draws, at sampled times, exactly FSW_HK's estimate minus SIL_TRUTH
    (decoded here on their own) and the filter's 3-sigma from FSW_HK's covariance diagonal; at
    ignition its numbers are report.json's navigation.ignition."""
    fig = plots.plot_nav_errors(log, fswdefs.phase_names())
    lines = {ln.get_gid(): ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid()}
    for gid in ("err:position x", "err:velocity z", "err:|position|", "err:|velocity|", "err:filter radial",
                "err:guidance altitude", "err:vertical rate", "bound:|position|", "bound:vertical rate"):
        assert gid in lines, gid
    t = np.asarray(lines["err:|position|"].get_xdata())
    assert t.size > 1000 and np.all(np.diff(t) > 0)
    pairs = _raw_nav_pairs(landing["dir"] / "landing.lcmlog")
    by_t = {round(tr.utime / 1e6, 6): (hk, tr) for hk, tr in pairs.values()}
    for k in np.linspace(0, t.size - 1, 7).astype(int):
        hk, tr = by_t[round(float(t[k]), 6)]
        assert hk.nav_running and hk.nav_t_s == pytest.approx(tr.utime / 1e6, abs=1e-9)
        r_t, v_t = np.array(tr.r_mci_m), np.array(tr.v_mci_mps)
        up = r_t / np.linalg.norm(r_t)
        dr, dv = np.array(hk.nav_r_mci_m) - r_t, np.array(hk.nav_v_mci_mps) - v_t
        pp, pv = np.array(hk.nav_p_pos_m2), np.array(hk.nav_p_vel_m2ps2)
        want = {"err:position x": dr[0], "err:velocity z": dv[2], "err:|position|": np.linalg.norm(dr),
                "err:|velocity|": np.linalg.norm(dv), "err:filter radial": dr @ up,
                "err:guidance altitude": hk.alt_m - tr.alt_m, "err:vertical rate": dv @ up,
                "bound:|position|": 3 * np.sqrt(pp.sum()), "bound:vertical rate": 3 * np.sqrt(up ** 2 @ pv),
                "bound:position x": 3 * np.sqrt(pp[0])}
        for gid, v in want.items():
            got = np.asarray(lines[gid].get_ydata())[k]
            assert got == pytest.approx(v, rel=1e-9, abs=1e-9), (gid, float(t[k]))
    ig = rj["navigation"]["ignition"]
    e = landing_log.nav_errors(log)
    assert e["t_s"][0] == ig["t_s"] == 0
    for key, mine in (("pos_err_m", "pos_err_m"), ("alt_err_m", "alt_err_m"), ("vel_err_mps", "vel_err_mps"),
                      ("vertical_vel_err_mps", "vz_err_mps"), ("pos_3sigma_m", "pos_3sigma_m"),
                      ("vel_3sigma_mps", "vel_3sigma_mps")):
        assert e[mine][0] == pytest.approx(ig[key], rel=1e-5, abs=1e-6), key
    text = (landing["dir"] / "plots" / "report.md").read_text()
    assert "](nav_errors.png)" in text and "minus SIL_TRUTH" in text
