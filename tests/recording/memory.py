#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# Peak memory of miketalk-model from-video on 4K takes of three lengths
# (docs/recording.md, "Memory"): the 384x480 synthetic recording scaled to
# 3840x2160 (the face 1728x2160 in the middle), looped 1, 3 and 8 times (the
# transcript read as often), --check-only at the default model height. Peak
# RSS from /usr/bin/time -v (the kernel's high-water mark of the whole
# process). With --baseline TOOL the same runs are made with another build of
# miketalk-model side by side (one after the other, per length), and the
# reports of both must agree in everything but their peak RSS; with --model
# both also build the full model from the 288x360 test recording and the two
# model folders must be byte-identical.
#
# Usage: memory.py TOOLS_BUILD_DIR SOURCE_DIR WORKDIR [--loops 1,3,8] [--baseline TOOL] [--model]
#        [--registration]
# (meson test -C build --benchmark recording-from-video-memory; the baseline from
# $MIKETALK_BASELINE_MODEL_TOOL, e.g. a copy of main's build/tools/model/miketalk-model.)
# Prints the figures; the only failures are runs that fail or outputs that differ from the baseline's.
import argparse
import filecmp
import json
import os
import re
import shutil
import sys
import time

from recording_checks import SCRIPT, X264, check, run, ffmpeg, failed


def timed(cmd):
    """Runs cmd under /usr/bin/time -v: (CompletedProcess, peak RSS in kB, wall seconds)."""
    t0 = time.time()
    r = run(["/usr/bin/time", "-v"] + cmd)
    seconds = time.time() - t0
    m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr)
    return r, int(m.group(1)) if m else 0, seconds


def report_without_memory(path):
    rep = json.load(open(path))
    rep.pop("peak_rss_kb", None)
    return rep


def same_tree(a, b):
    """The same file names in the two folders, every file byte-identical."""
    def files(d):
        return sorted(os.path.relpath(os.path.join(r, f), d) for r, _, fs in os.walk(d) for f in fs)
    return files(a) == files(b) and all(filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False)
                                        for f in files(a))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("build")
    ap.add_argument("source")
    ap.add_argument("work")
    ap.add_argument("--loops", default="1,3,8")
    ap.add_argument("--baseline", default=os.environ.get("MIKETALK_BASELINE_MODEL_TOOL"),
                    help="another miketalk-model to run side by side (default: $MIKETALK_BASELINE_MODEL_TOOL)")
    ap.add_argument("--model", action="store_true", help="also build the 288x360 model with both and compare")
    ap.add_argument("--registration", action="store_true",
                    help="also --check-only on the 288x360 take, rigid and --head-scale, with both; compare the "
                    "reports and contact sheets")
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    tool = os.path.join(a.build, "tools/model/miketalk-model")
    truth_tool = os.path.join(a.build, "tools/recording-truth/miketalk-recording-truth")
    maker = os.path.join(a.source, "tools/recording-truth/make_recording.py")
    tools = [("this build", tool)] + ([("baseline", a.baseline)] if a.baseline else [])
    if not a.baseline and (a.model or a.registration):
        print("no baseline (--baseline or $MIKETALK_BASELINE_MODEL_TOOL): nothing to compare the model and "
              "registration with; only the 4K figures")
        a.model = a.registration = False

    rec = os.path.join(a.work, "rec-288.mp4")
    if a.model or a.registration:
        r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec, "--size", "288x360"])
        check(r.returncode == 0, "the 288x360 recording is made " + r.stderr[-300:])
    if a.registration:
        # The contact sheet shows the 16 registered exemplars: the same bytes, the same warps and gains. With
        # --expressions on a take with blinks, brow raises, glances and scale changes (as expressions.py's): the
        # same expression frames found.
        rec_x = os.path.join(a.work, "rec-288-expressions.mp4")
        r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec_x, "--size", "288x360", "--expressions",
                 "--scale", "0.05"])
        check(r.returncode == 0, "the 288x360 recording with expressions is made " + r.stderr[-300:])
        for take, extra in ((rec, []), (rec, ["--head-scale"]), (rec_x, ["--expressions", "--head-scale"])):
            outs = []
            for name, t in tools:
                prefix = os.path.join(a.work, "check%s-%d" % ("".join(extra), len(outs)))
                r = run([t, "from-video", take, "--transcript", SCRIPT, "--height", "360", "--check-only"] + extra +
                        [prefix])
                check(r.returncode == 0, "%s: --check-only %s %s" % (name, " ".join(extra), r.stderr[-600:]))
                outs.append(prefix + ".report")
            if len(outs) == 2:
                check(report_without_memory(outs[0] + ".json") == report_without_memory(outs[1] + ".json") and
                      filecmp.cmp(outs[0] + ".png", outs[1] + ".png", shallow=False),
                      "--check-only %s on %s: the two reports and contact sheets agree" % (
                          " ".join(extra), os.path.basename(take)))
    if a.model:
        outs = []
        for name, t in tools:
            out = os.path.join(a.work, "model-%d" % len(outs))
            r, rss, seconds = timed([t, "from-video", rec, "--transcript", SCRIPT, "--height", "360", out])
            check(r.returncode == 0, "%s builds the 288x360 model (%.0f s, peak RSS %.0f MB) %s" % (
                name, seconds, rss / 1024, "" if r.returncode == 0 else r.stderr[-600:]))
            outs.append(out)
        if len(outs) == 2:
            check(report_without_memory(outs[0] + ".report.json") == report_without_memory(outs[1] + ".report.json"),
                  "the two reports agree (but for peak_rss_kb)")
            check(same_tree(outs[0], outs[1]), "the two model folders are byte-identical")

    loop_counts = [int(x) for x in a.loops.split(",") if x]
    rec = os.path.join(a.work, "rec.mp4")
    if loop_counts:
        r = run(["/usr/bin/python3", maker, truth_tool, SCRIPT, rec, "--size", "384x480"])
        check(r.returncode == 0, "the 384x480 recording is made " + r.stderr[-300:])
    rows = []
    for loops in loop_counts:
        big = os.path.join(a.work, "4k-x%d.mp4" % loops)
        # X264: one thread, so that both builds, on any machine, read the same take.
        ffmpeg("-stream_loop", str(loops - 1), "-i", rec, "-vf", "scale=1728:2160,pad=3840:2160:1056:0",
               *X264, "-preset", "ultrafast", "-c:a", "aac", big)
        reps = []
        for name, t in tools:
            prefix = big[:-4] + "-%d" % len(reps)
            r, rss, seconds = timed([t, "from-video", big, "--transcript", " ".join([SCRIPT] * loops),
                                     "--check-only", prefix])
            check(r.returncode == 0, "%s: from-video --check-only on the 4K take x%d %s" % (
                name, loops, "" if r.returncode == 0 else r.stderr[-600:]))
            frames = json.load(open(prefix + ".report.json"))["frames"] if r.returncode == 0 else 0
            rows.append((name, loops, frames, seconds, rss))
            print("%-10s 4K x%d: %d frames, %.0f s, peak RSS %.0f MB" % (name, loops, frames, seconds, rss / 1024),
                  flush=True)
            reps.append(prefix + ".report.json")
        if len(reps) == 2 and os.path.exists(reps[0]) and os.path.exists(reps[1]):
            check(report_without_memory(reps[0]) == report_without_memory(reps[1]),
                  "x%d: the two reports agree (but for peak_rss_kb)" % loops)
    print("\n| build | 4K take | frames | wall time | peak RSS |\n|---|---|---|---|---|")
    for name, loops, frames, seconds, rss in rows:
        print("| %s | x%d | %d | %.0f s | %.0f MB |" % (name, loops, frames, seconds, rss / 1024))
    for name, _ in tools:
        mine = [(f, rss) for n, _, f, _, rss in rows if n == name and f > 0]
        if len(mine) >= 2:
            (f0, r0), (f1, r1) = mine[0], mine[-1]
            print("%s: %.3f MB a frame from %d to %d frames" % (name, (r1 - r0) / 1024 / (f1 - f0), f0, f1))
    return 1 if failed() else 0


if __name__ == "__main__":
    sys.exit(main())
