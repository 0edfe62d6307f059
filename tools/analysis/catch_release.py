#!/usr/bin/env python3
"""Catches and releases of a recorded run as the planner meant them.

    tools/analysis/catch_release.py runs/<run> [--json]      (or the log files themselves)

A run folder holds the robot bus (run.lcmlog: PLANNER_STATUS) and the lab bus (run.lab.lcmlog: SIM_EVENT).

Catches in a row: SIM_EVENT CATCH between breaks, a break being a DROP (the ball on the floor) or the planner
declaring the ball dropped (PLANNER_STATUS last_message "stopped: ball dropped": it fell past the hand, the plan
stopped). A ball that fell past the fingers onto the palm and is thrown again from there is a CATCH for the
simulator but not the catch the planner planned; the run summary's "max in a row" counts it.

Release timing: each SIM_EVENT RELEASE against the release the planner had planned for it. The planned instant is the PLANNER_STATUS next_release_utime nearest the event (within 0.2 s). The simulator
reports a release once the ball has been off a finger for events.release_ms (10 ms in configs/sim.yaml), so a
release exactly on time reads +10 ms here. Prints count, mean, standard deviation, percentiles and extremes in ms.
"""
import json
import os
import struct
import sys

SYNC = 0xEDA1DA01
CATCH, RELEASE, DROP = 1, 2, 3
PLANNER_DROP = "stopped: ball dropped"
MATCH_US = 200000


def events(path):
    with open(path, "rb") as f:
        data = f.read()
    i = 0
    while i + 28 <= len(data):
        sync, _num, _ts, clen, dlen = struct.unpack_from(">IqqII", data, i)
        if sync != SYNC:
            raise SystemExit(f"{path}: bad sync word at byte {i}")
        i += 28
        channel = data[i:i + clen].decode()
        i += clen
        yield channel, data[i:i + dlen]
        i += dlen


def lcm_string(buf, off):
    (n,) = struct.unpack_from(">i", buf, off)
    return off + 4 + n


def planner_status(buf):
    """(utime, next_release_utime, last_message) of a planner_status_t."""
    (utime,) = struct.unpack_from(">q", buf, 8)  # after the fingerprint
    off = lcm_string(buf, 16)  # pattern
    off += 4 + 8 + 8 + 3 * 8  # num_balls, plans, failures, solve_ms x3
    off += 8 + 4 + 3 * 8  # next_catch_utime, next_catch_ball, next_catch_position
    (release,) = struct.unpack_from(">q", buf, off)
    off += 8 + 4 + 3 * 8 + 3 * 8 + 8  # release utime, ball, velocity, margins x3, ball_states_rejected
    (n,) = struct.unpack_from(">i", buf, off)
    return utime, release, buf[off + 4:off + 3 + n].decode(errors="replace")


def sim_event(buf):
    utime, kind = struct.unpack_from(">qb", buf, 8)
    return utime, kind


def percentile(sorted_v, p):
    # the project's rank rule (daemon/common/stats.hpp): round(q (n - 1))
    if not sorted_v:
        return float("nan")
    return sorted_v[min(len(sorted_v) - 1, int(round(p / 100.0 * (len(sorted_v) - 1))))]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        raise SystemExit(__doc__)
    logs = []
    for a in args:
        if os.path.isdir(a):
            logs += [os.path.join(a, f) for f in ("run.lcmlog", "run.lab.lcmlog") if os.path.exists(os.path.join(a, f))]
        else:
            logs.append(a)
    planned, released, timeline = set(), [], []  # timeline: (utime, "catch" | "break")
    for log in logs:
        last = None
        for channel, buf in events(log):
            if channel == "PLANNER_STATUS":
                utime, t, message = planner_status(buf)
                if t > 0:
                    planned.add(t)
                if message != last and message.startswith(PLANNER_DROP):
                    timeline.append((utime, "break"))
                last = message
            elif channel == "SIM_EVENT":
                utime, kind = sim_event(buf)
                if kind == RELEASE:
                    released.append(utime)
                elif kind == CATCH:
                    timeline.append((utime, "catch"))
                elif kind == DROP:
                    timeline.append((utime, "break"))
    run = best = catches = breaks = 0
    for _, what in sorted(timeline):
        if what == "catch":
            catches += 1
            run += 1
            best = max(best, run)
        else:
            breaks += 1
            run = 0
    planned = sorted(planned)
    dts = []
    for r in released:
        near = min(planned, key=lambda p: abs(p - r), default=None)
        if near is not None and abs(near - r) < MATCH_US:
            dts.append((r - near) * 1e-3)
    v = sorted(dts)
    n = len(v)
    mean = sum(v) / n if n else float("nan")
    sd = (sum((x - mean) ** 2 for x in v) / (n - 1)) ** 0.5 if n > 1 else float("nan")
    out = {"catches": catches, "breaks": breaks, "max_in_a_row": best, "releases": len(released), "matched": n, "mean_ms": mean, "sd_ms": sd,
           "p5_ms": percentile(v, 5), "p50_ms": percentile(v, 50), "p95_ms": percentile(v, 95),
           "min_ms": v[0] if v else float("nan"), "max_ms": v[-1] if v else float("nan")}
    if "--json" in sys.argv:
        print(json.dumps(out))
    else:
        print(f"{catches} catches, {breaks} drops or planner drops, max {best} in a row as planned; "
              f"{len(released)} releases, {n} matched to a planned release: release - planned = "
              f"{mean:.1f} ms mean, sd {sd:.1f} ms, p5 {out['p5_ms']:.1f}, p50 {out['p50_ms']:.1f}, "
              f"p95 {out['p95_ms']:.1f}, min {out['min_ms']:.1f}, max {out['max_ms']:.1f}")


if __name__ == "__main__":
    main()
