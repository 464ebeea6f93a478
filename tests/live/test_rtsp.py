#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""miketalk-rtsp on loopback with two rtspsrc clients. Bounded by counts and
messages, not time (meson's timeout is only a hang guard). Checks: the
server binds 127.0.0.1 and prints its URL; both clients get frames and
audio from the one shared pipeline; a line on standard input is spoken
(voiced audio reaches the client); a client that disconnects mid-stream
leaves the other served; closing standard input keeps the server serving;
SIGTERM stops it with status 0."""
import signal
import subprocess
import sys
import threading

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402

VOICED = 1000


class Client:
    def __init__(self, url):
        self.cond = threading.Condition()
        self.frames = 0
        self.audio = 0
        self.voiced = 0
        self.errors = []
        # Each of rtspsrc's pads is linked by hand to the branch its caps name:
        # gst-launch's delayed links ("s. ! caps ! ...") may pick any pad that
        # can link when a pad appears, and a stream whose pad is left unlinked
        # stops its udpsrc on not-linked, an error rtspsrc does not post.
        # Under load that left a client with no audio, its video sink waiting
        # to preroll, and the test waiting for ever (4 of 6 hangs in 280 runs,
        # three to five at a time; client log: "udpsrc3 ... reason not-linked").
        # Linked by hand, with gi_threads.warm_up(): 0 hangs in 240 runs.
        self.pipeline = Gst.Pipeline.new(None)
        src = Gst.ElementFactory.make("rtspsrc")
        src.set_property("location", url)
        src.set_property("latency", 4000)
        self.branches = {
            "video": Gst.parse_bin_from_description(
                "rtph264depay ! avdec_h264 ! fakesink name=v sync=false", True),
            "audio": Gst.parse_bin_from_description(
                "rtpopusdepay ! opusdec ! audioconvert ! audio/x-raw,format=S16LE ! fakesink name=a sync=false",
                True),
        }
        self.pipeline.add(src)
        for branch in self.branches.values():
            self.pipeline.add(branch)
        src.connect("pad-added", self.on_pad_added)
        self.pipeline.get_by_name("v").get_static_pad("sink").add_probe(Gst.PadProbeType.BUFFER, self.on_video)
        self.pipeline.get_by_name("a").get_static_pad("sink").add_probe(Gst.PadProbeType.BUFFER, self.on_audio)
        bus = self.pipeline.get_bus()
        bus.set_sync_handler(self.on_message)
        self.pipeline.set_state(Gst.State.PLAYING)

    def on_pad_added(self, _src, pad):
        caps = pad.get_current_caps() or pad.query_caps(None)
        media = caps.get_structure(0).get_string("media")
        branch = self.branches.get(media)
        result = None if branch is None else pad.link(branch.get_static_pad("sink"))
        if result != Gst.PadLinkReturn.OK:
            with self.cond:
                self.errors.append(f"rtspsrc pad {pad.get_name()} ({caps.to_string()}) could not be linked: {result}")
                self.cond.notify_all()

    def on_message(self, _bus, msg):
        if msg.type == Gst.MessageType.ERROR:
            err, dbg = msg.parse_error()
            with self.cond:
                self.errors.append(f"{err.message} ({dbg})")
                self.cond.notify_all()
        return Gst.BusSyncReply.PASS

    def on_video(self, _pad, _info):
        with self.cond:
            self.frames += 1
            self.cond.notify_all()
        return Gst.PadProbeReturn.OK

    def on_audio(self, _pad, info):
        buf = info.get_buffer()
        data = buf.extract_dup(0, buf.get_size())
        loud = any(abs(s) > VOICED for s in memoryview(data).cast("h"))
        with self.cond:
            self.audio += 1
            self.voiced += 1 if loud else 0
            self.cond.notify_all()
        return Gst.PadProbeReturn.OK

    def wait(self, predicate):
        with self.cond:
            self.cond.wait_for(lambda: predicate(self) or self.errors)
            if self.errors:
                raise RuntimeError("client error: " + "; ".join(self.errors))

    def stop(self):
        self.pipeline.set_state(Gst.State.NULL)


class ServerOutput(threading.Thread):
    def __init__(self, stream):
        super().__init__(daemon=True)
        self.stream = stream
        self.lines = []
        self.cond = threading.Condition()

    def run(self):
        for line in self.stream:
            with self.cond:
                self.lines.append(line.rstrip("\n"))
                self.cond.notify_all()
        with self.cond:
            self.lines.append(None)  # end of output
            self.cond.notify_all()

    def wait_for(self, text):
        with self.cond:
            self.cond.wait_for(lambda: any(l is None or text in l for l in self.lines))
            return next((l for l in self.lines if l is not None and text in l), None)


def main(argv):
    Gst.init(None)
    warm_up()  # before any streaming thread: gi_threads.py says why
    server = subprocess.Popen([argv[1], "--port", "0", "--path", "/face"], stdin=subprocess.PIPE,
                              stdout=subprocess.PIPE, text=True)
    out = ServerOutput(server.stdout)
    out.start()
    line = out.wait_for("serving rtsp://")
    assert line is not None, "the server printed no URL"
    url = line.split("serving ", 1)[1]
    assert url.startswith("rtsp://127.0.0.1:") and url.endswith("/face"), url

    a = Client(url)
    b = Client(url)
    a.wait(lambda c: c.frames >= 30 and c.audio >= 10)
    b.wait(lambda c: c.frames >= 30 and c.audio >= 10)
    server.stdin.write("Hello from the server.\n")
    server.stdin.flush()
    assert out.wait_for("text 1 queued") is not None
    b.wait(lambda c: c.voiced >= 5)

    a.stop()  # disconnects mid-stream
    seen = b.frames
    b.wait(lambda c: c.frames >= seen + 60)

    server.stdin.close()  # standard input ends: documented, the server goes on
    assert out.wait_for("end of standard input; still serving") is not None
    seen = b.frames
    b.wait(lambda c: c.frames >= seen + 30)
    assert server.poll() is None, "the server exited when standard input closed"
    b.stop()

    server.send_signal(signal.SIGTERM)
    status = server.wait()
    assert status == 0, f"SIGTERM: exit status {status}"
    assert out.wait_for("miketalk-rtsp: stopping") is not None
    print(f"client a: {a.frames} frames; client b: {b.frames} frames, {b.audio} audio buffers ({b.voiced} voiced)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
