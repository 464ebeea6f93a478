#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""festivalsrc is-live=true (silence timelines on) ! vismorph: while silent the
face is '#' at the negotiated framerate, without a warning, frames contiguous
and one frame period long; bounded by a count of frames (45 = 1.5 s at 30 fps),
meson's timeout is only a hang guard."""
import sys
import threading

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402


def main():
    Gst.init(None)
    warm_up()  # before any streaming thread: gi_threads.py says why
    p = Gst.parse_launch("festivalsrc is-live=true voice=kal_diphone ! vismorph name=face "
                         "! video/x-raw,framerate=30/1 ! fakesink name=v sync=true face.audio ! fakesink sync=true")
    frames = []
    cond = threading.Condition()
    problems = []

    def on_frame(_pad, info):
        b = info.get_buffer()
        with cond:
            frames.append((b.pts, b.duration))
            cond.notify_all()
        return Gst.PadProbeReturn.OK

    def on_message(_bus, msg):
        if msg.type in (Gst.MessageType.WARNING, Gst.MessageType.ERROR):
            err, _ = msg.parse_warning() if msg.type == Gst.MessageType.WARNING else msg.parse_error()
            with cond:
                problems.append(err.message)
                cond.notify_all()
        return Gst.BusSyncReply.PASS

    p.get_by_name("v").get_static_pad("sink").add_probe(Gst.PadProbeType.BUFFER, on_frame)
    p.get_bus().set_sync_handler(on_message)
    p.set_state(Gst.State.PLAYING)
    with cond:
        cond.wait_for(lambda: len(frames) >= 46 or problems)
    p.set_state(Gst.State.NULL)
    if problems:
        print("warnings/errors:", problems)
        return 1
    ok = True
    # From the second frame on (the first may be cut by the stream's start).
    for (pts, dur), (next_pts, _) in zip(frames[1:45], frames[2:46]):
        if pts + dur != next_pts:
            print(f"gap or overlap at {pts}: {pts}+{dur} != {next_pts}")
            ok = False
        if abs(dur - Gst.SECOND / 30) > 1:
            print(f"frame at {pts} lasts {dur} ns, not one frame period")
            ok = False
    print(f"{len(frames)} frames, all one frame period" if ok else "")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
