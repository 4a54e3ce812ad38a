"""The PNG plots of a landing log (matplotlib, Agg). Each plot function takes a LandingLog and the phase
names and returns a figure of the size PLOTS gives; save_all() writes them all."""
import warnings

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402

from .landing_log import (great_circle_m, key_points, local_frame, mcmf_of, nav_errors,  # noqa: E402
                          request_centre_mcmf)

DPI = 100
# name -> (width, height) [px] of each PNG (the tests check the files against this).
PLOTS = {
    "altitude": (1200, 800),
    "speed": (1200, 800),
    "thrust": (1200, 800),
    "mass": (1200, 800),
    "phases": (1200, 640),
    "ground_track": (2400, 640),
    "nav_errors": (1600, 1200),
}
# Ground points of the landing (landing_log.key_points) on the ground track: marker, size, colour.
KEY_STYLE = {
    "target": ("X", 12, "magenta"),
    "aim_point": ("D", 7, "tab:orange"),
    "coarse_image_center": ("+", 13, "k"),
    "coarse_site": ("*", 14, "gold"),
    "fine_site": ("*", 10, "tab:green"),
    "touchdown": ("v", 9, "tab:red"),
}
NEAR_MIN_HALF_M = 25.0  # [m] smallest half-width of the panel around the target and the landing points
PHASE_COLOURS = ["#4e79a7", "#f28e2b", "#59a14f", "#e15759", "#b07aa1", "#9c755f", "#222222", "#ff0000"]
# safety_map_t.cls: 0 safe, 1 slope, 2 roughness, 3 unknown, 4 border
SAFETY_CLASSES = ["safe", "slope", "roughness", "unknown", "border"]
SAFETY_COLOURS = ["#2ca02c", "#ff7f0e", "#d62728", "#7f7f7f", "#000000"]


def _figure(name, rows=1, cols=1, **kw):
    w, h = PLOTS[name]
    return plt.subplots(rows, cols, figsize=(w / DPI, h / DPI), dpi=DPI, **kw)


def phase_segments(log):
    """[(phase, t_start_s, t_end_s)] from the phase changes; the last one ends at the log's last time."""
    ch = log.phase_changes
    if not ch:
        return []
    t_end = max([ch[-1][1]] + [float(a[-1]) for a in (log.hk.get("t_s"), log.truth.get("t_s")) if a is not None and a.size])
    return [(p, t, ch[i + 1][1] if i + 1 < len(ch) else t_end) for i, (_, t, p) in enumerate(ch)]


def _phase_lines(ax, log, names, label=True):
    """Phase boundaries as vertical lines, names at the top."""
    for p, t0, _ in phase_segments(log):
        ax.axvline(t0, color=PHASE_COLOURS[p % len(PHASE_COLOURS)], lw=0.8, ls=":", alpha=0.9)
        if label:
            ax.text(t0, 1.0, " " + names.get(p, str(p)), transform=ax.get_xaxis_transform(), rotation=90,
                    va="top", ha="left", fontsize=7, color=PHASE_COLOURS[p % len(PHASE_COLOURS)])


def _t0_terminal(log):
    """Start of the terminal descent (first phase change after main braking) for zoomed panels."""
    ch = log.phase_changes
    return ch[1][1] - 5.0 if len(ch) > 1 else None


def _empty(ax, what):
    ax.text(0.5, 0.5, f"no {what} in the log", transform=ax.transAxes, ha="center", va="center", color="grey")


def plot_altitude(log, names):
    fig, (a1, a2) = _figure("altitude", 2, 1)
    tr, hk = log.truth, log.hk
    # top: km, linear; bottom: m on a log scale (clipped at 1 mm: the contact is at 0)
    for ax, f in ((a1, lambda h: h / 1e3), (a2, lambda h: np.maximum(h, 1e-3))):
        if tr["t_s"].size:
            ax.plot(tr["t_s"], f(tr["alt_m"]), lw=1.2, label="truth (SIL_TRUTH, above the terrain)")
        if hk["t_s"].size:
            ax.plot(hk["t_s"], f(hk["alt_m"]), lw=0.8, ls="--", label="flight software estimate (FSW_HK)")
        _phase_lines(ax, log, names, label=ax is a1)
        ax.grid(alpha=0.3)
    if not tr["t_s"].size and not hk["t_s"].size:
        _empty(a1, "altitude")
    a1.set_ylabel("altitude [km]")
    a1.set_title("Altitude")
    a1.legend(loc="upper right", fontsize=8)
    a2.set_yscale("log")
    a2.set_ylabel("altitude [m], log scale")
    a2.set_xlabel("simulated time since ignition [s]")
    fig.tight_layout()
    return fig


def plot_speed(log, names):
    fig, (a1, a2) = _figure("speed", 2, 1, sharex=True)
    tr, hk = log.truth, log.hk
    if tr["t_s"].size:
        a1.plot(tr["t_s"], np.maximum(tr["hspeed_mps"], 1e-4), lw=1.2, label="horizontal, truth")
        a2.plot(tr["t_s"], tr["vz_mps"], lw=1.2, label="vertical rate (up +), truth")
    if hk["t_s"].size:
        a1.plot(hk["t_s"], np.maximum(hk["hspeed_mps"], 1e-4), lw=0.8, ls="--", label="horizontal, estimate (FSW_HK)")
        a2.plot(hk["t_s"], hk["vz_mps"], lw=0.8, ls="--", label="vertical rate, estimate (FSW_HK)")
    if not tr["t_s"].size and not hk["t_s"].size:
        _empty(a1, "speeds")
    a1.set_yscale("log")
    a1.set_ylabel("horizontal speed [m/s], log")
    a1.set_title("Horizontal speed and vertical rate")
    a2.set_yscale("symlog", linthresh=1.0)
    a2.set_ylabel("vertical rate [m/s], symlog")
    a2.set_xlabel("simulated time since ignition [s]")
    for ax in (a1, a2):
        _phase_lines(ax, log, names, label=ax is a1)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_thrust(log, names):
    fig, (a1, a2) = _figure("thrust", 2, 1, sharex=True)
    tr, hk = log.truth, log.hk
    if hk["t_s"].size:
        a1.plot(hk["t_s"], hk["thrust_N"], lw=0.8, label="commanded (FSW_HK)")
        a2.plot(hk["t_s"], hk["pitch_deg"], lw=0.8, label="commanded thrust angle above the horizontal (FSW_HK)")
    if tr["t_s"].size:
        a1.plot(tr["t_s"], tr["thrust_N"], lw=1.2, ls="--", label="applied after limits (SIL_TRUTH)")
        a2.plot(tr["t_s"], 90.0 - tr["tilt_deg"], lw=1.2, ls="--",
                label="thrust axis above the horizontal (SIL_TRUTH)")
    if not tr["t_s"].size and not hk["t_s"].size:
        _empty(a1, "thrust")
    a1.set_ylabel("thrust [N]")
    a1.set_title("Thrust magnitude and thrust angle")
    a2.set_ylabel("angle [deg]")
    a2.set_xlabel("simulated time since ignition [s]")
    for ax, where in ((a1, "lower left"), (a2, "upper left")):
        _phase_lines(ax, log, names, label=ax is a1)
        ax.grid(alpha=0.3)
        ax.legend(loc=where, fontsize=8)
    fig.tight_layout()
    return fig


def plot_mass(log, names):
    fig, (a1, a2) = _figure("mass", 2, 1, sharex=True)
    tr, hk = log.truth, log.hk
    if tr["t_s"].size:
        a1.plot(tr["t_s"], tr["mass_kg"], lw=1.2, label="mass, truth (SIL_TRUTH)")
        a2.plot(tr["t_s"], tr["fuel_used_kg"], lw=1.2, label="fuel used, truth (SIL_TRUTH)")
    if hk["t_s"].size:
        a1.plot(hk["t_s"], hk["mass_est_kg"], lw=0.8, ls="--", label="mass estimate (FSW_HK)")
    if not tr["t_s"].size and not hk["t_s"].size:
        _empty(a1, "mass")
    s = log.summary
    if s is not None:
        lines = [f"{name:<17s} {fuel:8.2f} kg" for name, fuel in zip(s.phase_name, s.phase_fuel_kg)]
        lines.append(f"{'total':<17s} {s.fuel_used_kg:8.2f} kg")
        a2.text(0.98, 0.04, "fuel per phase (SIL_SUMMARY)\n" + "\n".join(lines), transform=a2.transAxes,
                ha="right", va="bottom", fontsize=8, family="monospace",
                bbox={"boxstyle": "round", "fc": "white", "ec": "0.7"})
    a1.set_ylabel("mass [kg]")
    a1.set_title("Mass and fuel")
    a2.set_ylabel("fuel used [kg]")
    a2.set_xlabel("simulated time since ignition [s]")
    for ax in (a1, a2):
        _phase_lines(ax, log, names, label=ax is a1)
        ax.grid(alpha=0.3)
        ax.legend(loc="center left", fontsize=8)
    fig.tight_layout()
    return fig


def plot_phases(log, names):
    fig, (a1, a2) = _figure("phases", 2, 1)
    segs = phase_segments(log)
    if not segs:
        _empty(a1, "phase (FSW_HK / FSW_COMMAND)")
    t_zoom = _t0_terminal(log)
    for ax, zoom in ((a1, False), (a2, True)):
        for p, t0, t1 in segs:
            c = PHASE_COLOURS[p % len(PHASE_COLOURS)]
            ax.broken_barh([(t0, max(t1 - t0, 1e-3))], (p - 0.4, 0.8), color=c)
            ax.text(t1, p, f" {t1 - t0:.2f} s", va="center", fontsize=7)
        for r in log.requests:
            t = r.utime / 1e6
            ax.axvline(t, color="k", lw=0.8, ls="--")
            ax.text(t, 1.0, f" image {r.request_id} ({'coarse' if r.kind == 1 else 'fine'})",
                    transform=ax.get_xaxis_transform(), va="top", fontsize=7)
        for s in log.sites:
            t = log.site_release_t_s.get(s.seq)
            if t is not None:
                ax.axvline(t, color="g", lw=0.8, ls="-.")
        ps = sorted({p for p, _, _ in segs}) or [0]
        ax.set_yticks(ps)
        ax.set_yticklabels([names.get(p, str(p)) for p in ps], fontsize=8)
        ax.set_ylim(min(ps) - 0.6, max(ps) + 0.6)
        ax.grid(alpha=0.3, axis="x")
        if zoom and t_zoom is not None and segs:
            ax.set_xlim(t_zoom, segs[-1][2] + 0.05 * (segs[-1][2] - t_zoom))
    a1.set_title("Phase timeline (FSW_HK/FSW_COMMAND phase; dashed: image requests, dash-dot: sites released to the fsw)")
    a2.set_title("terminal descent", fontsize=9)
    a2.set_xlabel("simulated time since ignition [s]")
    fig.tight_layout()
    return fig


def _block_mean(a, max_side):
    """Downsample a 2-D array by block means (NaN-aware) to at most max_side per side; returns (array, factor)."""
    f = max(1, int(np.ceil(max(a.shape) / max_side)))
    if f == 1:
        return a, 1
    r, c = (a.shape[0] // f) * f, (a.shape[1] // f) * f
    b = a[:r, :c].reshape(r // f, f, c // f, f)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN blocks stay NaN (no data)
        return np.nanmean(b, axis=(1, 3)), f


def _grid_in_site_frame(frame, centre, east, north, rows, cols, res_m):
    """Site-frame (E, N) [m] of the pixel corners of a map (rows to the south, columns to the east, centre
    pixel (rows/2, cols/2) at the centre)."""
    je = (np.arange(cols + 1) - 0.5 - cols / 2) * res_m
    iw = -(np.arange(rows + 1) - 0.5 - rows / 2) * res_m
    ce, cn = frame.project(centre)
    E = ce + np.outer(np.ones_like(iw), je) * (east @ frame.east) + np.outer(iw, np.ones_like(je)) * (north @ frame.east)
    N = cn + np.outer(np.ones_like(iw), je) * (east @ frame.north) + np.outer(iw, np.ones_like(je)) * (north @ frame.north)
    return E, N


def _draw_maps(ax, log, kind, drawn):
    """Elevation map (terrain colours) and safety map (classes) of the given image kind, in the site frame."""
    fr = log.frame
    for rid, m in log.maps.items():
        if m.kind != kind or m.heights_m is None:
            continue
        h, f = _block_mean(m.heights_m, 400)
        E, N = _grid_in_site_frame(fr, m.center_mci_m, m.east_mci, m.north_mci, h.shape[0], h.shape[1], m.res_m * f)
        pc = ax.pcolormesh(E, N, h, cmap="gist_earth", shading="flat", rasterized=True)
        plt.colorbar(pc, ax=ax, fraction=0.04, pad=0.02, label=f"height [m] (map {rid})")
        drawn["elevation_maps"] += 1
    reqs = {r.request_id: r for r in log.requests}
    for s in log.safety_maps:
        r = reqs.get(s.request_id)
        m = log.maps.get(s.request_id)
        if r is None or r.kind != kind or s.rows * s.cols != len(s.cls) or s.rows <= 0:
            continue
        if m is not None:
            centre, east, north = m.center_mci_m, m.east_mci, m.north_mci
        else:
            centre = request_centre_mcmf(log, r)
            east, north = local_frame(centre)
        cls = np.frombuffer(bytes(s.cls), dtype=np.uint8).reshape(s.rows, s.cols).astype(float)
        E, N = _grid_in_site_frame(fr, centre, east, north, s.rows, s.cols, s.res_m)
        cmap = ListedColormap(SAFETY_COLOURS)
        # safe cells left clear (the terrain shows through); the unsafe ones coloured by their class
        shown = np.ma.masked_where(cls == 0, np.clip(cls, 0, 4))
        ax.pcolormesh(E, N, shown, cmap=cmap, norm=BoundaryNorm(np.arange(-0.5, 5.5), cmap.N),
                      alpha=0.55, shading="flat", rasterized=True)
        for k in sorted({int(c) for c in np.unique(cls) if 0 < c <= 4}):
            ax.fill([], [], color=SAFETY_COLOURS[k], alpha=0.55, label=f"unsafe: {SAFETY_CLASSES[k]} (safety map)")
        drawn["safety_maps"] += 1


def ground_points_en(log, names):
    """[(KeyPoint, east_m, north_m, distance to the target m or None)] of the key points in the log, each
    taken radially down to the target's sphere and projected into the site frame."""
    pts = key_points(log, names)
    tgt = pts["target"].mcmf_m
    out = []
    for k in pts.values():
        if k.mcmf_m is None or tgt is None:
            continue
        below = k.mcmf_m / np.linalg.norm(k.mcmf_m) * np.linalg.norm(tgt)
        e, n = log.frame.project(below)
        out.append((k, float(e), float(n), great_circle_m(k.mcmf_m, tgt, np.linalg.norm(tgt))))
    return out


def _draw_key_points(ax, gp, scale=1.0):
    """Target, aim point, coarse image centre, chosen sites and touchdown, labelled with their distance to
    the target; returns how many were drawn."""
    for k, e, n, d in gp:
        mk, ms, c = KEY_STYLE[k.name]
        lab = k.label if k.name == "target" else f"{k.label}: {d:.1f} m from the target"
        ax.plot(e / scale, n / scale, mk, ms=ms, mew=2 if mk in "+x" else 1, color=c,
                mec="k" if mk not in "+x" else c, label=lab, zorder=5, gid=f"key:{k.name}")
    return len(gp)


def _legend(ax, **kw):
    h, lab = ax.get_legend_handles_labels()
    uniq = dict(zip(lab, h))
    ax.legend(uniq.values(), uniq.keys(), **kw)


def _plot_near_target(ax, log, gp):
    """The target and the landing's ground points together, at a scale that shows metres when they are
    close (at least NEAR_MIN_HALF_M either side), kilometres when they are not."""
    e, n = log.truth["east_m"], log.truth["north_m"]
    ax.plot(e, n, lw=1.2, color="tab:blue", label="track")
    _draw_key_points(ax, gp)
    if gp:
        es, ns = np.array([x[1] for x in gp]), np.array([x[2] for x in gp])
        ce, cn = 0.5 * (es.min() + es.max()), 0.5 * (ns.min() + ns.max())
        half = max(NEAR_MIN_HALF_M, 0.6 * max(es.max() - es.min(), ns.max() - ns.min()))
        ax.set_xlim(ce - half, ce + half)
        ax.set_ylim(cn - half, cn + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("east of the site [m]")
    ax.set_ylabel("north of the site [m]")
    ax.set_title("target, aim point, chosen sites, touchdown", fontsize=10)
    _legend(ax, fontsize=7, loc="best")
    ax.grid(alpha=0.3)


def plot_ground_track(log, names, drawn=None):
    """Whole track; the target with the aim point, the coarse image centre, the chosen sites and the
    touchdown together; then the coarse and the fine image areas with the maps (when in the log), the
    image centres, the chosen sites, the flight software's targets and the touchdown point."""
    drawn = {"elevation_maps": 0, "safety_maps": 0} if drawn is None else drawn
    drawn.setdefault("key_points", 0)
    fig, axes = _figure("ground_track", 1, 4)
    tr, fr = log.truth, log.frame
    if not tr["t_s"].size or fr is None:
        for ax in axes:
            _empty(ax, "SIL_TRUTH east/north (or its frame could not be recovered)")
        return fig
    e, n = tr["east_m"], tr["north_m"]
    a0 = axes[0]
    a0.plot(e / 1e3, n / 1e3, lw=1.2)
    for p, t0, _ in phase_segments(log):
        k = min(int(np.searchsorted(tr["t_s"], t0)), e.size - 1)
        a0.plot(e[k] / 1e3, n[k] / 1e3, "o", ms=4, color=PHASE_COLOURS[p % len(PHASE_COLOURS)],
                label=names.get(p, str(p)))
    a0.set_xlabel("east of the site [km]")
    a0.set_ylabel("north of the site [km]")
    gp = ground_points_en(log, names)
    _draw_key_points(a0, [x for x in gp if x[0].name in ("target", "touchdown")], scale=1e3)
    a0.set_title("Ground track (SIL_TRUTH), phase starts")
    a0.legend(fontsize=7, loc="best")
    a0.grid(alpha=0.3)
    _plot_near_target(axes[1], log, gp)
    drawn["key_points"] = len(gp)
    req_en = {r.request_id: fr.project(request_centre_mcmf(log, r)) for r in log.requests}
    tgt = log.hk.get("target_mci_m")  # MCI at each FSW_HK's time: Moon-fixed at that time
    if tgt is not None and tgt.size:
        tgt = mcmf_of(log.moon_rate_radps, log.hk["t_s"], tgt)
    targets = np.unique(np.round(tgt[np.linalg.norm(tgt, axis=1) > 0], 3), axis=0) if tgt is not None and tgt.size else []
    for ax, kind, half_m in ((axes[2], 1, 1600.0), (axes[3], 2, 60.0)):
        reqs = [r for r in log.requests if r.kind == kind]
        if reqs:
            ce, cn = req_en[reqs[-1].request_id]
        else:
            ce, cn = e[-1], n[-1]
        _draw_maps(ax, log, kind, drawn)
        ax.plot(e, n, lw=1.2, color="tab:blue", label="track")
        for r in log.requests:
            if r.kind == 1:
                continue  # the coarse image centre is a key point
            re_, rn = req_en[r.request_id]
            ax.plot(re_, rn, "+", ms=12, mew=2, color="k", label=f"image {r.request_id} centre")
        if len(targets):
            te, tn = fr.project(np.asarray(targets))
            ax.plot(te, tn, "x", ms=6, color="tab:purple", label="fsw targets (FSW_HK)")
        _draw_key_points(ax, gp)
        ax.set_xlim(ce - half_m, ce + half_m)
        ax.set_ylim(cn - half_m, cn + half_m)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("east of the site [m]")
        ax.set_ylabel("north of the site [m]")
        what = "coarse (2.4 km)" if kind == 1 else "fine (100 m)"
        nmaps = sum(1 for m in log.maps.values() if m.kind == kind and m.heights_m is not None)
        ax.set_title(f"{what} image area" + ("" if nmaps else " (no elevation map in the log)"), fontsize=10)
        _legend(ax, fontsize=7, loc="upper left")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


AXIS_COLOURS = ("tab:blue", "tab:orange", "tab:green")


def _bounded(ax, t, err, bound, colour, label, signed=True):
    """An error series and its filter bound (+-bound when signed, else +bound), the share outside in the label."""
    out = float(np.mean(np.abs(err) > bound)) if len(err) else 0.0
    ax.plot(t, err, lw=0.8, color=colour, label=f"{label} ({100 * out:.1f} % outside)", gid=f"err:{label}")
    ax.plot(t, bound, lw=0.8, ls="--", color=colour, alpha=0.8, gid=f"bound:{label}")
    if signed:
        ax.plot(t, -bound, lw=0.8, ls="--", color=colour, alpha=0.8)


def plot_nav_errors(log, names):
    """The navigation's errors (estimate in FSW_HK minus SIL_TRUTH, landing_log.nav_errors) against the
    filter's 3-sigma bounds: per MCI axis (what report.json's outside_3sigma_fraction counts), the 3-D
    norms, the altitude (the filter's radial error and the height guidance uses) and the vertical rate."""
    fig, axs = _figure("nav_errors", 3, 2, sharex=True)
    e = nav_errors(log)
    t = e["t_s"]
    (ap, av), (anp, anv), (aalt, avz) = axs
    if not t.size:
        for ax in axs.flat:
            _empty(ax, "navigation estimate (FSW_HK nav_*) with truth (SIL_TRUTH)")
        fig.tight_layout()
        return fig
    for i, axis in enumerate("xyz"):
        _bounded(ap, t, e["dr_mci_m"][:, i], e["pos_axis_3sigma_m"][:, i], AXIS_COLOURS[i], f"position {axis}")
        _bounded(av, t, e["dv_mci_mps"][:, i], e["vel_axis_3sigma_mps"][:, i], AXIS_COLOURS[i], f"velocity {axis}")
    ap.set_ylabel("position error [m], MCI")
    av.set_ylabel("velocity error [m/s], MCI")
    ap.set_title("Estimate minus truth per MCI axis, +-3 sigma (dashed: the filter's)")
    av.set_title("Velocity per MCI axis, +-3 sigma")
    av.set_yscale("symlog", linthresh=0.01)
    _bounded(anp, t, e["pos_err_m"], e["pos_3sigma_m"], "tab:blue", "|position|", signed=False)
    _bounded(anv, t, e["vel_err_mps"], e["vel_3sigma_mps"], "tab:blue", "|velocity|", signed=False)
    anp.set_ylabel("|r est - r true| [m]")
    anv.set_ylabel("|v est - v true| [m/s]")
    anv.set_yscale("log")
    _bounded(aalt, t, e["radial_err_m"], e["radial_3sigma_m"], "tab:blue", "filter radial")
    aalt.plot(t, e["alt_err_m"], lw=0.5, color="tab:red", alpha=0.45, zorder=1, gid="err:guidance altitude",
              label="height guidance uses (FSW_HK alt_m) - true height above the terrain")
    aalt.set_yscale("symlog", linthresh=1.0)
    aalt.set_ylabel("altitude error [m]")
    aalt.set_title("Altitude (bound from the covariance diagonal: FSW_HK has no correlations)", fontsize=9)
    _bounded(avz, t, e["vz_err_mps"], e["vz_3sigma_mps"], "tab:blue", "vertical rate")
    avz.set_yscale("symlog", linthresh=0.01)
    avz.set_ylabel("vertical rate error [m/s]")
    plain = matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}")  # no mathtext: a second less per figure
    for ax in axs.flat:
        ax.yaxis.set_major_formatter(plain)
        _phase_lines(ax, log, names, label=ax in (ap, av))
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=7)
    for ax in axs[-1]:
        ax.set_xlabel("simulated time since ignition [s]")
    # fixed margins: tight_layout would draw the six symlog panels once more (seconds per landing)
    fig.subplots_adjust(left=0.07, right=0.985, bottom=0.06, top=0.96, wspace=0.18, hspace=0.12)
    return fig


PLOT_FUNCS = {
    "altitude": plot_altitude,
    "speed": plot_speed,
    "thrust": plot_thrust,
    "mass": plot_mass,
    "phases": plot_phases,
    "ground_track": plot_ground_track,
    "nav_errors": plot_nav_errors,
}


def save_all(log, names, out_dir):
    """Write every plot as out_dir/<name>.png; returns ({name: path}, what the ground track drew)."""
    drawn = {"elevation_maps": 0, "safety_maps": 0, "key_points": 0}
    paths = {}
    for name, fn in PLOT_FUNCS.items():
        fig = fn(log, names, drawn) if name == "ground_track" else fn(log, names)
        p = out_dir / f"{name}.png"
        fig.savefig(p, dpi=DPI)
        plt.close(fig)
        paths[name] = p
    return paths, drawn
