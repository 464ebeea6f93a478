#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Live festivalsrc ! vismorph with a sentence every 4 s of stream time: oversampling
lengthens each sentence's audio, and the silence after it gives that time
back, so at the end vismorph's audio ends on the input's last sample (within
one sample) and its video within one frame of its audio. Bounded by the
number of sentences and paced by the stream's own time, not by sleeps; meson's timeout is only a hang guard.
(bench_live.py runs the same for 10 minutes and reports the figures.)"""
import sys

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402
from live_drift import DriftRun  # noqa: E402

SENTENCE = "Speak a few words now."


def main():
    Gst.init(None)
    warm_up()  # before any streaming thread: gi_threads.py says why
    run = DriftRun(SENTENCE, every_s=4.0)
    run.run(seconds=10.0)  # three sentences
    ok = True
    if run.problems:
        print("warnings/errors:", run.problems)
        ok = False
    if len(run.plans) != run.spoken:
        print(f"{run.spoken} sentences spoken, {len(run.plans)} planned")
        ok = False
    added = [out - inp for inp, out in run.plans]
    print(f"{run.spoken} sentences; stretch added per sentence (ms):", [round(a / 1e6, 1) for a in added])
    if not added or min(added) <= 0:
        print("the test needs sentences that oversampling lengthens")
        ok = False
    sample = Gst.SECOND // 16000 + 1
    frame = Gst.SECOND // 30 + 1
    e = run.ends
    print(f"ends (ns): input {e.get('in')}, vismorph audio {e.get('audio')}, video {e.get('video')}")
    if None in (e.get("in"), e.get("audio"), e.get("video")):
        print("a pad carried no buffers")
        return 1
    if abs(e["audio"] - e["in"]) > sample:
        print(f"vismorph's audio ends {(e['audio'] - e['in']) / 1e6:+.3f} ms from its input: the stretch was not "
              "taken back")
        ok = False
    if abs(e["video"] - e["audio"]) > frame:
        print(f"video ends {(e['video'] - e['audio']) / 1e6:+.3f} ms from the audio: more than one frame")
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
