#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Live benchmarks (run on demand, not a test; docs/live.md has the figures):

  latency: from `speak` to the first voiced audio sample rendered by the audio
  sink, and to the first video frame rendered where the mouth leaves '#',
  both on the pipeline clock, for a ten-word sentence, per voice;
  cpu: process CPU time of the live RTP sender (tests/live/rtp_pipelines.py)
  at 30 fps over a run with a sentence every few seconds, as % of one core.

  drift: tests/live/live_drift.py for drift-seconds (600 for the 10-minute
  figure), a ten-word sentence every `every` seconds (default 8), then
  silence and EOS.

  meson devenv -C <build> /usr/bin/python3 tests/live/bench_live.py [seconds [drift-seconds [every]]]
"""
import resource
import sys
import threading
import time

import gi

gi.require_version("Gst", "1.0")
from gi.repository import GLib, Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402
from live_drift import DriftRun  # noqa: E402
from rtp_pipelines import SENDER  # noqa: E402

TEN_WORDS = "Please tell me the quickest way to the train station."
VOICED = 1000


def latency(voice, with_face):
    """Clock times (ms after `speak`) at which the sinks render: the first
    voiced sample (|s| > VOICED, to the sample: the handoff comes when the
    buffer's first sample is due), the first frame that is not the silence
    frame byte for byte, and the first where the mouth visibly moved (luma
    changed by > 40 on 0.2% of the face)."""
    face = (" ! vismorph name=face ! video/x-raw,framerate=30/1 ! videoconvert ! video/x-raw,format=I420 "
            "! fakesink name=v sync=true signal-handoffs=true face.audio") if with_face else ""
    p = Gst.parse_launch(f"festivalsrc name=voice is-live=true silence-timeline=false voice={voice}{face} "
                         "! fakesink name=a sync=true signal-handoffs=true")
    clock_at = {}
    state = {"t0": None, "first": None, "rate": None}
    done = threading.Event()

    def now():
        return p.get_clock().get_time()

    def on_audio(_sink, buf, pad):
        if state["t0"] is None or "audio" in clock_at:
            return
        t = now()
        rate = pad.get_current_caps().get_structure(0).get_value("rate")
        samples = memoryview(buf.extract_dup(0, buf.get_size())).cast("h")
        first = next((i for i, s in enumerate(samples) if abs(s) > VOICED), None)
        if first is not None:
            clock_at["audio"] = t + first * Gst.SECOND // rate
            if not with_face or "visible" in clock_at:
                done.set()

    def on_video(_sink, buf, pad):
        caps = pad.get_current_caps().get_structure(0)
        n = caps.get_value("width") * caps.get_value("height")
        luma = buf.extract_dup(0, n)
        if state["first"] is None:
            state["first"] = luma
            return
        if state["t0"] is None or "visible" in clock_at:
            return
        if "video" not in clock_at and luma != state["first"]:
            clock_at["video"] = now()
        changed = sum(1 for i in range(0, n, 7) if abs(luma[i] - state["first"][i]) > 40)
        if changed > 0.002 * n / 7:
            clock_at["visible"] = now()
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
    q = Gst.Query.new_latency()
    p.query(q)
    lat = q.parse_latency()[1]
    p.set_state(Gst.State.NULL)
    t0 = state["t0"]
    out = {k: (v - t0) / 1e6 for k, v in clock_at.items() if k in ("audio", "video", "visible")}
    # Where the time goes: speech's first sample (its PTS, a running time)
    # after the speak call, the pipeline's latency, Festival's leading pau.
    out["start"] = (clock_at.get("start_rt", 0) + base - t0) / 1e6 if "start_rt" in clock_at else float("nan")
    out["latency"] = lat / 1e6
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


def drift(seconds, every_s):
    """tests/live/live_drift.py for `seconds`, a sentence every `every_s`."""
    run = DriftRun(TEN_WORDS, every_s)
    running = run.run(seconds)
    e = run.ends
    added = [out - inp for inp, out in run.plans]
    return {
        "spoken": run.spoken,
        "planned": len(run.plans),
        "added_ms": sum(added) / len(added) / 1e6 if added else float("nan"),
        "audio_vs_input_ms": (e["audio"] - e["in"]) / 1e6,
        "video_vs_audio_ms": (e["video"] - e["audio"]) / 1e6,
        # festivalsrc decides each buffer `latency` after its PTS: the input's
        # end trails the running time by about that.
        "input_vs_running_ms": (e["in"] - running) / 1e6,
        "latency_ms": run.latency / 1e6,
        "queued": run.queued_at_end,
        "slack_ms": {k: (v / 1e6 if v is not None else float("nan")) for k, v in run.least_slack.items()},
        "in_out_s": (sum(i for i, _ in run.plans) / 1e9, sum(o for _, o in run.plans) / 1e9),
        "problems": run.problems,
    }


def main(argv):
    Gst.init(None)
    warm_up()  # before any streaming thread: gi_threads.py says why
    loop = GLib.MainLoop()
    threading.Thread(target=loop.run, daemon=True).start()
    seconds = float(argv[1]) if len(argv) > 1 else 30
    drift_seconds = float(argv[2]) if len(argv) > 2 else seconds
    every = float(argv[3]) if len(argv) > 3 else 8.0
    print(f"speak -> rendered at the sink, pipeline clock, ten words: \"{TEN_WORDS}\"")
    for voice in ("kal_diphone", "cmu_us_slt_arctic_hts"):
        a = latency(voice, False)
        b = latency(voice, True)
        nan = float("nan")
        print(f"{voice}:\n"
              f"  audio only:    speech PTS {a['start']:6.1f} ms after speak, leading pau {a['pau']:5.1f} ms, "
              f"pipeline latency {a['latency']:6.1f} ms, first voiced sample {a.get('audio', nan):6.1f} ms\n"
              f"  with vismorph: speech PTS {b['start']:6.1f} ms, pipeline latency {b['latency']:6.1f} ms, "
              f"first voiced sample {b.get('audio', nan):6.1f} ms, first frame off '#' {b.get('video', nan):6.1f} ms, "
              f"mouth visibly moved {b.get('visible', nan):6.1f} ms")
    cpu, wall = sender_cpu(seconds)
    print(f"live RTP sender, 30 fps, a sentence every 4 s: {cpu:.0f}% of one core over {wall:.0f} s")
    d = drift(drift_seconds, every)
    print(f"drift, {drift_seconds:.0f} s live, a sentence every {every:g} s ({d['spoken']} spoken, {d['planned']} planned, "
          f"{d['in_out_s'][0]:.1f} s of speech in, {d['in_out_s'][1]:.1f} s out, stretch added {d['added_ms']:.1f} ms "
          f"each; {d['queued']} texts still queued at the end), then silence and EOS: vismorph's audio ends "
          f"{d['audio_vs_input_ms']:+.3f} ms from its input, video {d['video_vs_audio_ms']:+.3f} ms from the audio; "
          f"input end {d['input_vs_running_ms']:+.1f} ms from the running time (pipeline latency "
          f"{d['latency_ms']:.1f} ms); least slack of a buffer reaching a sink: audio {d['slack_ms']['a']:+.1f} ms, "
          f"video {d['slack_ms']['v']:+.1f} ms; warnings {d['problems']}")
    loop.quit()


if __name__ == "__main__":
    sys.exit(main(sys.argv))
