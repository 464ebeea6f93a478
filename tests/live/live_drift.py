# SPDX-License-Identifier: LGPL-2.1-or-later
"""A live run of festivalsrc ! vismorph with a sentence every few seconds,
ended by EOS once the last sentence's stretch has had the silence to be taken
back. Used by the drift test (short) and by bench_live.py (10 minutes).

Records, per pad, the end (PTS + duration) of the last buffer: festivalsrc's
output (the input to vismorph, on the clock's pace), vismorph's `audio` and
`src`; each utterance's plan (input and output durations); and, per sink,
the least slack a buffer arrived with (base time + PTS + the sink's latency,
minus the clock time it reached the sink's pad: below 0, it came too late for
the latency the pipeline reported)."""
import threading

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstBase", "1.0")
from gi.repository import Gst, GstBase  # noqa: E402,F401  (GstBase: the sinks' get_latency)

# The paper's mode: only oversampling stretches speech, and the drift is what
# live silence must take back (the defaults keep Festival's pace: no drift).
PIPELINE = ("festivalsrc name=voice is-live=true voice=kal_diphone ! "
            "vismorph name=face max-displacement=3 schedule=linear shutter=0 "
            "! video/x-raw,framerate=30/1 ! fakesink name=v sync=true face.audio ! fakesink name=a sync=true")


class DriftRun:
    def __init__(self, sentence, every_s):
        self.sentence = sentence
        self.every_s = every_s
        self.ends = {}
        self.plans = []  # (input ns, output ns) of each spoken utterance
        self.problems = []
        self.lead_at_speech = []  # vismorph's output start minus input start, per utterance (ns)
        self.eos = threading.Event()
        self.least_slack = {"a": None, "v": None}  # ns
        self.cond = threading.Condition()
        self.pipeline = Gst.parse_launch(PIPELINE)
        voice = self.pipeline.get_by_name("voice")
        face = self.pipeline.get_by_name("face")
        self._probe(voice.get_static_pad("src"), "in")
        self._probe(face.get_static_pad("audio"), "audio")
        self._probe(face.get_static_pad("src"), "video")
        for name in ("a", "v"):
            sink = self.pipeline.get_by_name(name)
            sink.get_static_pad("sink").add_probe(Gst.PadProbeType.BUFFER, self._on_arrival, sink, name)
        bus = self.pipeline.get_bus()
        bus.set_sync_handler(self._on_message)

    def _probe(self, pad, name):
        def on_data(_pad, info):
            if info.type & Gst.PadProbeType.BUFFER:
                b = info.get_buffer()
                with self.cond:
                    self.ends[name] = b.pts + b.duration
                    self.cond.notify_all()
            return Gst.PadProbeReturn.OK
        pad.add_probe(Gst.PadProbeType.BUFFER, on_data)

    def _on_arrival(self, _pad, info, sink, name):
        clock = sink.get_clock()
        # Before the pipeline has distributed its latency (the first buffer) the
        # sink has none to wait for. A sink blocks its pad until each buffer's
        # time, so while output is ahead the slack is the previous buffer's
        # duration; below 0 only when a buffer really came late.
        if clock is not None and sink.get_latency() > 0:
            slack = sink.get_base_time() + info.get_buffer().pts + sink.get_latency() - clock.get_time()
            with self.cond:
                if self.least_slack[name] is None or slack < self.least_slack[name]:
                    self.least_slack[name] = slack
        return Gst.PadProbeReturn.OK

    def _on_message(self, _bus, msg):
        if msg.type == Gst.MessageType.EOS:
            self.eos.set()
        elif msg.type in (Gst.MessageType.WARNING, Gst.MessageType.ERROR):
            err, _ = msg.parse_warning() if msg.type == Gst.MessageType.WARNING else msg.parse_error()
            with self.cond:
                self.problems.append(err.message)
            if msg.type == Gst.MessageType.ERROR:
                self.eos.set()
        elif msg.type == Gst.MessageType.LATENCY:
            self.pipeline.call_async(lambda p: p.recalculate_latency())
        elif msg.type == Gst.MessageType.ELEMENT:
            s = msg.get_structure()
            if s.has_name("miketalk/vismorph-plan") and s.get_value("timed"):
                rate = s.get_value("rate")
                with self.cond:
                    self.plans.append((s.get_value("input-samples") * Gst.SECOND // rate, s.get_value("duration")))
                    self.cond.notify_all()
        return Gst.BusSyncReply.PASS

    def _wait_input(self, until_ns):
        """Waits until festivalsrc's output (vismorph's input) has reached
        stream time `until_ns`: pacing by the stream, not by wall time, so a
        loaded machine changes nothing. The timeout only guards a hang."""
        with self.cond:
            self.cond.wait_for(lambda: self.ends.get("in", 0) >= until_ns or self.problems, timeout=120)

    def run(self, seconds):
        """Speaks every `every_s` of stream time for `seconds`, then lets the
        stream run on for the last sentence's added time plus a second of
        silence (enough to take the stretch back) and ends with EOS. Returns
        the running time at EOS (ns)."""
        self.pipeline.set_state(Gst.State.PLAYING)
        voice = self.pipeline.get_by_name("voice")
        self._wait_input(1)
        with self.cond:
            origin = self.ends["in"]
        every = int(self.every_s * Gst.SECOND)
        spoken = 0
        while spoken * every < seconds * Gst.SECOND:
            self._wait_input(origin + spoken * every)
            voice.emit("speak", self.sentence)
            spoken += 1
        self._wait_input(origin + spoken * every)
        with self.cond:
            self.cond.wait_for(lambda: len(self.plans) >= spoken or self.problems, timeout=120)
            added = max(0, self.plans[-1][1] - self.plans[-1][0]) if self.plans else 0
            last_in = self.ends.get("in", 0)  # the last sentence's audio is all in once it is planned
        self._wait_input(last_in + added + Gst.SECOND)
        self.queued_at_end = voice.get_property("queued")
        clock = self.pipeline.get_clock()
        running = clock.get_time() - self.pipeline.get_base_time()
        self.pipeline.send_event(Gst.Event.new_eos())
        self.eos.wait(30)
        q = Gst.Query.new_latency()
        self.pipeline.query(q)
        self.latency = q.parse_latency()[1]
        self.pipeline.set_state(Gst.State.NULL)
        self.spoken = spoken
        return running
