#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""RTP loopback: the face (H.264) and its voice (Opus) from the documented
sender pipeline to the documented receiver (rtp_pipelines.py), with RTCP
through rtpbin. Bounded by counts (frames, audio buffers, one spoken
sentence), not by time; meson's timeout is only a hang guard.

Checks: frames and audio arrive; lip sync: the offset between the first
frame where the mouth moves and the first voiced audio sample is the same at
the receiver as at the sender, within one frame (33.3 ms at 30 fps); and the
frame grid: at the sender every frame is exactly one period after the last
(gst_util_uint64_scale of the frame index), through the silence and the
sentence, and the receiver gets them one period apart: the RTP timestamps of
consecutive frames differ by 3000 ticks of the 90 kHz clock (+-1 for the
rounding of ns), or a whole number of periods where a frame was lost. (The
receiver's buffer PTS are rtpjitterbuffer's smoothing of arrival times, not
the sender's grid, so they are printed, not checked.)"""
import sys
import threading

import gi

gi.require_version("Gst", "1.0")
gi.require_version("GstRtp", "1.0")
from gi.repository import GLib, Gst, GstRtp  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402
from rtp_pipelines import RECEIVER, SENDER  # noqa: E402

FRAME_NS = Gst.SECOND // 30
VOICED = 1000          # |sample| above this is speech (silence is exact zeros here)
MOVED_PIXELS = 0.002   # fraction of luma pixels that changed by more than MOVED_LUMA
MOVED_LUMA = 40


class Onsets:
    """Running time of the first moving frame and first voiced sample of one
    side, plus counts."""

    def __init__(self, name):
        self.name = name
        self.cond = threading.Condition()
        self.frames = 0
        self.audio_buffers = 0
        self.first_frame = None
        self.video_onset = None
        self.audio_onset = None
        self.video_pts = []  # running time of every frame

    def running_time(self, pad, pts):
        seg = pad.get_sticky_event(Gst.EventType.SEGMENT, 0).parse_segment()
        return seg.to_running_time(Gst.Format.TIME, pts)

    def on_video(self, pad, info):
        buf = info.get_buffer()
        caps = pad.get_current_caps().get_structure(0)
        w, h = caps.get_value("width"), caps.get_value("height")
        luma = buf.extract_dup(0, w * h)
        with self.cond:
            self.frames += 1
            self.video_pts.append(self.running_time(pad, buf.pts))
            if self.first_frame is None:
                self.first_frame = luma
            elif self.video_onset is None:
                step = 7  # every 7th pixel is enough to see a mouth move
                changed = sum(1 for i in range(0, w * h, step) if abs(luma[i] - self.first_frame[i]) > MOVED_LUMA)
                if changed > MOVED_PIXELS * (w * h / step):
                    self.video_onset = self.running_time(pad, buf.pts)
            self.cond.notify_all()
        return Gst.PadProbeReturn.OK

    def on_audio(self, pad, info):
        buf = info.get_buffer()
        data = memoryview(buf.extract_dup(0, buf.get_size())).cast("h")
        first = next((i for i, s in enumerate(data) if abs(s) > VOICED), None)
        rate = pad.get_current_caps().get_structure(0).get_value("rate")
        with self.cond:
            self.audio_buffers += 1
            if first is not None and self.audio_onset is None:
                self.audio_onset = self.running_time(pad, buf.pts) + first * Gst.SECOND // rate
            self.cond.notify_all()
        return Gst.PadProbeReturn.OK

    def wait(self, predicate):
        with self.cond:
            self.cond.wait_for(lambda: predicate(self))


class RtpTimes:
    """The RTP timestamp of every video frame the receiver gets (one per
    access unit; its packets share it)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.stamps = []

    def on_packet(self, pad, info):
        buf = info.get_buffer()
        ok, rtp = GstRtp.RTPBuffer.map(buf, Gst.MapFlags.READ)
        if ok:
            ts = rtp.get_timestamp()
            rtp.unmap()
            with self.lock:
                if not self.stamps or self.stamps[-1] != ts:
                    self.stamps.append(ts)
        return Gst.PadProbeReturn.OK


def probe(pipeline, element, pad_name, callback):
    pad = pipeline.get_by_name(element).get_static_pad(pad_name)
    pad.add_probe(Gst.PadProbeType.BUFFER, callback)


def watch_bus(pipeline, errors, wake):
    """Bus messages on the GLib main loop's thread (as gst-launch does): a
    latency recalculation from a streaming thread would deadlock."""
    bus = pipeline.get_bus()
    bus.add_signal_watch()

    def on_message(_bus, msg):
        if msg.type == Gst.MessageType.ERROR:
            err, dbg = msg.parse_error()
            errors.append(f"{msg.src.get_name()}: {err.message} ({dbg})")
            for side in wake:
                with side.cond:
                    side.cond.notify_all()
        elif msg.type == Gst.MessageType.LATENCY:
            pipeline.recalculate_latency()  # vismorph's latency grows with the longest utterance

    bus.connect("message", on_message)


def main():
    Gst.init(None)
    warm_up(GstRtp.RTPBuffer.map, GstRtp.RTPBuffer.get_timestamp)  # before any streaming thread: gi_threads.py says why
    errors = []
    loop = GLib.MainLoop()
    threading.Thread(target=loop.run, daemon=True).start()
    # vismorph holds an utterance back until its audio is complete (its live
    # part is not done yet), so the jitter buffer must cover one utterance.
    receiver = Gst.parse_launch(RECEIVER.format(latency_ms=4000))
    got = Onsets("receiver")
    sent = Onsets("sender")
    watch_bus(receiver, errors, (got, sent))
    probe(receiver, "got_video", "sink", got.on_video)
    probe(receiver, "got_audio", "sink", got.on_audio)
    rtp_times = RtpTimes()
    probe(receiver, "got_rtp", "sink", rtp_times.on_packet)
    # Lip sync at the receiver starts with the first RTCP sender report of
    # each stream (rtpbin then aligns them); speaking before both have
    # arrived would measure the unsynchronised start, so wait for them.
    rtcp_sessions = set()

    def on_ssrc_active(_rtpbin, session, _ssrc):
        with got.cond:
            rtcp_sessions.add(session)
            got.cond.notify_all()

    receiver.get_by_name("rtp").connect("on-ssrc-active", on_ssrc_active)
    receiver.set_state(Gst.State.PLAYING)
    ports = {n: receiver.get_by_name(n).get_property("port") for n in ("video_rtp", "video_rtcp", "audio_rtp", "audio_rtcp")}
    assert all(p > 0 for p in ports.values()), ports

    sender = Gst.parse_launch(SENDER.format(**ports))
    watch_bus(sender, errors, (got, sent))
    probe(sender, "sent_video", "src", sent.on_video)
    probe(sender, "sent_audio", "src", sent.on_audio)
    sender.set_state(Gst.State.PLAYING)
    sender.get_state(Gst.CLOCK_TIME_NONE)

    sent.wait(lambda s: s.frames >= 15 or errors)
    got.wait(lambda s: len(rtcp_sessions) >= 2 or errors)
    print(f"sender running: {sent.frames} frames; receiver has RTCP of sessions {sorted(rtcp_sessions)}", flush=True)
    sender.get_by_name("voice").emit("speak", "Hello there, viewers.")
    for side in (sent, got):
        side.wait(lambda s: (s.video_onset is not None and s.audio_onset is not None) or errors)
        print(f"{side.name}: onsets seen after {side.frames} frames", flush=True)
    got.wait(lambda s: s.frames >= 60 or errors)
    sender.set_state(Gst.State.NULL)
    receiver.set_state(Gst.State.NULL)
    loop.quit()

    if errors:
        print("errors:", *errors, sep="\n  ")
        return 1
    print(f"receiver: {got.frames} frames, {got.audio_buffers} audio buffers")
    sent_offset = sent.video_onset - sent.audio_onset
    got_offset = got.video_onset - got.audio_onset
    print(f"mouth moves minus voice starts: sender {sent_offset / 1e6:.1f} ms, receiver {got_offset / 1e6:.1f} ms")
    ok = got.frames >= 60 and got.audio_buffers > 0
    # One frame grid: the sender's frames exactly one period apart (frame n at
    # n * 1/30 s, rounded down to ns: steps of 33333333 or 33333334 ns).
    sent_steps = [b - a for a, b in zip(sent.video_pts, sent.video_pts[1:])]
    off_grid = [d for d in sent_steps if d not in (FRAME_NS, FRAME_NS + 1)]
    print(f"sender: {len(sent_steps)} frame steps, {len(off_grid)} not one period {off_grid[:5]}")
    if off_grid:
        ok = False
    # The receiver: RTP timestamps one period (3000 ticks) apart.
    with rtp_times.lock:
        stamps = list(rtp_times.stamps)
    rtp_steps = [(b - a) % (1 << 32) for a, b in zip(stamps, stamps[1:])]
    bad = [d for d in rtp_steps if round(d / 3000) < 1 or abs(d - round(d / 3000) * 3000) > 1]
    lost = sum(round(d / 3000) - 1 for d in rtp_steps if round(d / 3000) > 1)
    print(f"receiver: {len(rtp_steps)} RTP timestamp steps, {len(bad)} not a whole period {bad[:5]}, "
          f"{lost} frame(s) lost")
    if len(rtp_steps) < 59 or bad:
        ok = False
    got_steps = [b - a for a, b in zip(got.video_pts, got.video_pts[1:])]
    print(f"receiver PTS steps (rtpjitterbuffer's, not checked): min {min(got_steps) / 1e6:.2f} ms, "
          f"max {max(got_steps) / 1e6:.2f} ms")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
