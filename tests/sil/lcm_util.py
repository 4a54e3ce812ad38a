"""Helpers of the LCM tests: the generated Python types, LCM logs, and a driver that plays the plant
against a real build/bin/fsw process (to inject boundary faults the real plant never makes).
Every test using these runs inside a private network namespace (make system-test runs pytest under
tools/netns.sh; tests check it and refuse to run on a shared network)."""
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "build" / "lcmtypes" / "python"))

import lcm  # noqa: E402

from lander import (command_t, hazard_site_t, housekeeping_t, param_ack_t, param_upload_t,  # noqa: E402
                    sensors_t)

URL = "udpm://239.255.76.67:7667?ttl=0"
FSW = ROOT / "build" / "bin" / "fsw"
FSW_FAULT = ROOT / "build" / "bin" / "fsw-fault"  # the test build with the fault hooks
SIL = ROOT / "build" / "bin" / "sil"
RUN = ROOT / "tools" / "sil_run.sh"


def in_private_netns():
    """True when the only network interface is loopback (tools/netns.sh)."""
    import socket
    return [name for _, name in socket.if_nameindex()] == ["lo"]


def processes_in_session(sid):
    """[(pid, command name)] of the live processes whose session id is `sid`, from /proc (no procps)."""
    found = []
    for d in pathlib.Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:  # gone meanwhile
            continue
        # "pid (comm) state ppid pgrp session ...": comm may hold spaces and parentheses.
        comm = stat[stat.index("(") + 1:stat.rindex(")")]
        state, _ppid, _pgrp, session = stat[stat.rindex(")") + 2:].split()[:4]
        if int(session) == sid and state != "Z":
            found.append((int(d.name), comm))
    return found


def read_log(path, channels=None):
    """[(channel, timestamp_us, bytes)] of an LCM log, in order."""
    out = []
    log = lcm.EventLog(str(path), "r")
    for ev in log:
        if channels is None or ev.channel in channels:
            out.append((ev.channel, ev.timestamp, ev.data))
    log.close()
    return out


def report_without_wall(path):
    r = json.loads(pathlib.Path(path).read_text())
    r.pop("wall_time_s", None)
    return r


def compare_reports(a, b, rel=1e-9, path=""):
    """Differences between two reports, numbers to `rel` relative (strings and bools exactly)."""
    diffs = []
    if isinstance(a, dict):
        if set(a) != set(b):
            return [f"{path}: keys {sorted(set(a) ^ set(b))}"]
        for k in a:
            diffs += compare_reports(a[k], b[k], rel, f"{path}.{k}")
    elif isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        for i, (x, y) in enumerate(zip(a, b)):
            diffs += compare_reports(x, y, rel, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        if not math.isclose(a, b, rel_tol=rel, abs_tol=rel):
            diffs.append(f"{path}: {a!r} != {b!r}")
    elif a != b:
        diffs.append(f"{path}: {a!r} != {b!r}")
    return diffs


def run_sil(out, *extra, timeout=120):
    """tools/sil_run.sh (its own nested private netns) -> (completed process, report or None)."""
    proc = subprocess.run(["bash", str(RUN), "--quiet", "--out", str(out), *extra], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)
    rp = pathlib.Path(out) / "report.json"
    return proc, (json.loads(rp.read_text()) if rp.exists() else None)


class FswDriver:
    """Plays the plant against a real fsw process over LCM (in this process's network namespace)."""

    PERILUNE_R = (1409719.3396675466, -499484.71350256715, 912554.63207062543)  # default scenario, step 0
    PERILUNE_V = (-830.95496867829013, 294.41981306838801, 1444.8137562207112)

    def __init__(self, *fsw_args):
        self.proc = subprocess.Popen([str(FSW), "--url", URL, "--quiet", *fsw_args], cwd=ROOT,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.lc = lcm.LCM(URL)
        self.cmds, self.hks, self.acks = [], [], []
        self.lc.subscribe("FSW_COMMAND", lambda c, d: self.cmds.append(command_t.decode(d)))
        self.lc.subscribe("FSW_HK", lambda c, d: self.hks.append(housekeeping_t.decode(d)))
        self.lc.subscribe("FSW_PARAM_ACK", lambda c, d: self.acks.append(param_ack_t.decode(d)))
        self.upload_seq = 0

    def pump(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.lc.handle_timeout(max(1, int(1000 * (end - time.monotonic()))))

    def wait(self, pred, timeout=5.0):
        end = time.monotonic() + timeout
        while not pred() and time.monotonic() < end:
            self.lc.handle_timeout(20)
        return pred()

    def upload(self, pairs, retries=40):
        """pairs: [(id, value)]; returns the ack."""
        m = param_upload_t()
        self.upload_seq += 1
        m.seq = self.upload_seq
        m.count = len(pairs)
        for i, (pid, v) in enumerate(pairs):
            m.id[i], m.value[i] = pid, v
        for _ in range(retries):  # the fsw process may still be starting
            self.lc.publish("SIL_FSW_PARAMS", m.encode())
            if self.wait(lambda: any(a.upload_seq == m.seq for a in self.acks), 0.25):
                return [a for a in self.acks if a.upload_seq == m.seq][-1]
        raise AssertionError("fsw did not acknowledge the parameter upload")

    def sensors(self, step, dt=0.02, r=None, v=None, hazard_seq=0, seq=None, utime=None, t_s=None):
        m = sensors_t()
        m.step = step
        m.seq = step + 1 if seq is None else seq
        m.t_s = step * dt if t_s is None else t_s
        m.utime = round(m.t_s * 1e6) if utime is None else utime
        # Raw measurements only (issue 12): a coasting IMU, the star tracker's identity attitude, no
        # range or velocimeter; the uplinked initial state is r, v (the filter starts from it).
        m.imu_t_s = m.star_t_s = m.range_t_s = m.vel_t_s = m.t_s
        m.imu_dv_b_mps = [0.0, 0.0, 0.0]
        m.imu_dtheta_b_rad = [0.0, 0.0, 0.0]
        m.imu_valid = True
        m.star_q_mci_b = [1.0, 0.0, 0.0, 0.0]
        m.star_valid = True
        m.range_m = [0.0, 0.0]
        m.range_valid = [False, False]
        m.vel_mps = [0.0] * 4
        m.vel_valid = [False] * 4
        m.uplink_valid = True
        m.uplink_t_s = 0.0
        m.uplink_r0_mci_m = list(r or self.PERILUNE_R)
        m.uplink_v0_mci_mps = list(v or self.PERILUNE_V)
        m.uplink_p0_diag = [900.0] * 3 + [9e-4] * 3
        m.contact = False
        m.hazard_seq = hazard_seq
        return m

    def send(self, msg, channel="SIL_SENSORS"):
        self.lc.publish(channel, msg.encode() if hasattr(msg, "encode") else msg)

    def step(self, msg, timeout=5.0):
        """Send sensors and return the command answering it (or None)."""
        n = len(self.cmds)
        self.send(msg)
        ok = self.wait(lambda: any(c.step == msg.step for c in self.cmds[n:]), timeout)
        return [c for c in self.cmds[n:] if c.step == msg.step][-1] if ok else None

    def stop(self, sig=signal.SIGTERM, timeout=3.0):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            rc = self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
            rc = None
        return rc


def decoded_sensors(data):
    """sensors_t of `data` with its arrays as lists (the generated decoder leaves the boolean arrays as
    map objects, which neither index nor encode again)."""
    m = sensors_t.decode(data)
    for name in m.__slots__:
        if isinstance(getattr(m, name), map):
            setattr(m, name, list(getattr(m, name)))
    return m


def replay_landing(d, log, t_end_s):
    """Plays a recorded landing's inputs of the flight software (SIL_FSW_PARAMS, HAZARD_SITE and
    SIL_SENSORS, raw measurements, in the log's order) to the FswDriver `d`, in lockstep (each
    SIL_SENSORS waits for its command), up to the first SIL_SENSORS later than t_end_s [s].
    Returns (last sensors_t sent, its command)."""
    last = cmd = None
    for ch, _, data in read_log(log, {"SIL_FSW_PARAMS", "HAZARD_SITE", "SIL_SENSORS"}):
        if ch == "SIL_FSW_PARAMS":
            seq = param_upload_t.decode(data).seq
            d.send(data, ch)
            assert d.wait(lambda: any(a.upload_seq == seq for a in d.acks), 5.0), "no parameter ack"
        elif ch == "HAZARD_SITE":
            d.send(data, ch)
        else:
            m = decoded_sensors(data)
            if m.t_s > t_end_s:
                break
            n = len(d.cmds)
            d.send(data)  # the recorded bytes (the decoder's boolean arrays do not encode again)
            assert d.wait(lambda: any(c.step == m.step for c in d.cmds[n:]), 5.0), f"no command for step {m.step}"
            cmd = [c for c in d.cmds[n:] if c.step == m.step][-1]
            last = m
    assert last is not None, "nothing replayed"
    return last, cmd


def withheld(m, step, dt=0.02, contact=False):
    """The sensors message `m` moved on to `step`, every raw measurement withheld (invalid): the
    flight software has nothing to navigate on. `contact` sets the leg switches."""
    w = decoded_sensors(m.encode())
    w.step = step
    w.seq = m.seq + (step - m.step)
    w.t_s = m.t_s + (step - m.step) * dt
    w.utime = round(w.t_s * 1e6)
    w.imu_t_s = w.star_t_s = w.range_t_s = w.vel_t_s = w.t_s
    w.imu_valid = w.star_valid = False
    w.imu_dv_b_mps = [0.0, 0.0, 0.0]
    w.imu_dtheta_b_rad = [0.0, 0.0, 0.0]
    w.range_valid = [False, False]
    w.vel_valid = [False] * 4
    w.contact = contact
    return w
