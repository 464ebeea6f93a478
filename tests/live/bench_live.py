#!/usr/bin/python3
"""Live benchmarks (run on demand, not a test; docs/live.md has the figures):

  latency: from `speak` to the first voiced audio sample rendered by the audio
  sink, and to the first video frame rendered where the mouth leaves '#',
  both on the pipeline clock, for a ten-word sentence, per voice;
  cpu: process CPU time of the live RTP sender (tests/live/rtp_pipelines.py)
  at 30 fps over a run with a sentence every few seconds, as % of one core.

  meson devenv -C <build> /usr/bin/python3 tests/live/bench_live.py [seconds]
"""
import resource
import sys
import threading
import time

import gi

gi.require_version("Gst", "1.0")
from gi.repository import GLib, Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from rtp_pipelines import SENDER  # noqa: E402

TEN_WORDS = "Please tell me the quickest way to the train station."
VOICED = 1000


def latency(voice, with_face):
    face = (" ! vismorph name=face ! video/x-raw,framerate=30/1 ! videoconvert ! video/x-raw,format=I420 "
            "! fakesink name=v sync=true signal-handoffs=true face.audio") if with_face else ""
    p = Gst.parse_launch(f"festivalsrc name=voice is-live=true silence-timeline=false voice={voice}{face} "
                         "! fakesink name=a sync=true signal-handoffs=true")
    clock_at = {}
    state = {"t0": None, "first": None}
    done = threading.Event()

    def now():
        return p.get_clock().get_time()

    def on_audio(_sink, buf, _pad):
        if state["t0"] is None or "audio" in clock_at:
            return
        ok, m = buf.map(Gst.MapFlags.READ)
        loud = any(abs(s) > VOICED for s in memoryview(m.data).cast("h"))
        buf.unmap(m)
        if loud:
            clock_at["audio"] = now()
            if not with_face or "video" in clock_at:
                done.set()

    def on_video(_sink, buf, pad):
        caps = pad.get_current_caps().get_structure(0)
        n = caps.get_value("width") * caps.get_value("height")
        ok, m = buf.map(Gst.MapFlags.READ)
        luma = bytes(m.data[:n])
        buf.unmap(m)
        if state["first"] is None:
            state["first"] = luma
            return
        if state["t0"] is None or "video" in clock_at:
            return
        changed = sum(1 for i in range(0, n, 7) if abs(luma[i] - state["first"][i]) > 40)
        if changed > 0.002 * n / 7:
            clock_at["video"] = now()
            if "audio" in clock_at:
                done.set()

    p.get_by_name("a").connect("handoff", on_audio)
    if with_face:
        p.get_by_name("v").connect("handoff", on_video)
    bus = p.get_bus()
    bus.add_signal_watch()
    bus.connect("message::latency", lambda *_: p.recalculate_latency())

    def on_element(_bus, msg):
        s = msg.get_structure()
        if s.has_name("miketalk/speak-start"):
            clock_at["start_rt"] = s.get_uint64("running-time")[1]
        elif s.has_name("miketalk/utterance") and "pau0" not in clock_at:
            ok, names = s.get_array("phone-names")
            ok, ends = s.get_array("phone-ends")
            import warnings
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                lead = ends.get_nth(0) if names.get_nth(0) == "pau" else 0
            clock_at["pau0"] = lead
    bus.connect("message::element", on_element)
    p.set_state(Gst.State.PLAYING)
    p.get_state(Gst.CLOCK_TIME_NONE)
    time.sleep(1.0)  # let the stream settle (benchmark, not a test)
    state["t0"] = now()
    p.get_by_name("voice").emit("speak", TEN_WORDS)
    done.wait(30)
    base = p.get_base_time()
    p.set_state(Gst.State.NULL)
    t0 = state["t0"]
    out = {k: (v - t0) / 1e6 for k, v in clock_at.items() if k in ("audio", "video")}
    # Where the time goes: speech's first sample (its PTS, a running time)
    # after the speak call, and Festival's own leading pau.
    out["start"] = (clock_at.get("start_rt", 0) + base - t0) / 1e6 if "start_rt" in clock_at else float("nan")
    out["pau"] = clock_at.get("pau0", 0) / 1e6
    return out


def sender_cpu(seconds):
    p = Gst.parse_launch(SENDER.format(video_rtp=5600, video_rtcp=5601, audio_rtp=5602, audio_rtcp=5603))
    bus = p.get_bus()
    bus.add_signal_watch()
    bus.connect("message::latency", lambda *_: p.recalculate_latency())
    before = resource.getrusage(resource.RUSAGE_SELF)
    start = time.monotonic()
    p.set_state(Gst.State.PLAYING)
    voice = p.get_by_name("voice")
    while time.monotonic() - start < seconds:
        voice.emit("speak", TEN_WORDS)
        time.sleep(4)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_SELF)
    p.set_state(Gst.State.NULL)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return 100.0 * cpu / wall, wall


def drift(seconds):
    """festivalsrc ! vismorph live with a sentence every 4 s: at the end, the
    end of the last video frame and of the last audio buffer out of vismorph,
    against the running time (ms; positive = ahead of the clock)."""
    p = Gst.parse_launch("festivalsrc name=voice is-live=true voice=kal_diphone ! vismorph name=face "
                         "! video/x-raw,framerate=30/1 ! fakesink name=v sync=true face.audio ! fakesink name=a sync=true")
    last = {}

    def probe(name):
        def cb(_pad, info):
            b = info.get_buffer()
            last[name] = b.pts + b.duration
            return Gst.PadProbeReturn.OK
        return cb

    for n in ("v", "a"):
        p.get_by_name(n).get_static_pad("sink").add_probe(Gst.PadProbeType.BUFFER, probe(n))
    bus = p.get_bus()
    bus.add_signal_watch()
    bus.connect("message::latency", lambda *_: p.recalculate_latency())
    p.set_state(Gst.State.PLAYING)
    start = time.monotonic()
    voice = p.get_by_name("voice")
    while time.monotonic() - start < seconds:
        voice.emit("speak", TEN_WORDS)
        time.sleep(4)
    now = p.get_clock().get_time() - p.get_base_time()
    q = Gst.Query.new_latency()
    p.query(q)
    lat = q.parse_latency()[1]
    p.set_state(Gst.State.NULL)
    return (last["v"] - now) / 1e6, (last["a"] - now) / 1e6, lat / 1e6


def main(argv):
    Gst.init(None)
    loop = GLib.MainLoop()
    threading.Thread(target=loop.run, daemon=True).start()
    seconds = float(argv[1]) if len(argv) > 1 else 30
    print(f"speak -> rendered at the sink, pipeline clock, ten words: \"{TEN_WORDS}\"")
    for voice in ("kal_diphone", "cmu_us_slt_arctic_hts"):
        audio_only = latency(voice, False)
        both = latency(voice, True)
        print(f"{voice:24s} audio only: speech PTS {audio_only['start']:6.1f} ms after speak, leading pau "
              f"{audio_only['pau']:5.1f} ms, first voiced sample rendered {audio_only.get('audio', float('nan')):7.1f} ms | "
              f"with vismorph: first voiced sample {both.get('audio', float('nan')):7.1f} ms, "
              f"mouth leaves '#' {both.get('video', float('nan')):7.1f} ms")
    cpu, wall = sender_cpu(seconds)
    print(f"live RTP sender, 30 fps, a sentence every 4 s: {cpu:.0f}% of one core over {wall:.0f} s")
    v, a, lat = drift(seconds)
    print(f"drift after {seconds:.0f} s live, a sentence every 4 s: last video end {v:+.1f} ms, last audio end "
          f"{a:+.1f} ms from the running time (pipeline latency {lat:.1f} ms)")
    loop.quit()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
