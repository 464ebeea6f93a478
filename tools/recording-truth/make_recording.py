#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
# A hard synthetic recording for miketalk-model from-video (docs/recording.md,
# "Measured on ground truth"): Festival (festivalsrc, kal_diphone) reads TEXT;
# its exact phone timeline drives the synthetic subject (coarticulated mouth
# shapes, head motion, brightness drift, sensor noise:
# miketalk-recording-truth render); x264 at crf 23 with the voice as AAC,
# muxed into MP4. x264 runs on one thread: its output depends on the number
# of threads (measured here: two threads=auto encodes of the same frames,
# one under load, decoded differently), and the tests' figures must come from
# the same recording on every machine.
#
# Usage: make_recording.py TRUTH_TOOL "TEXT" OUT.mp4 [--size WxH] [--fps N] [--seed N] [--ideal]
#        [--expressions] [--scale F] [--still-camera]
# Writes OUT.mp4, OUT.timeline (the phones), OUT.truth.tsv (every frame's pose and articulation), OUT.wav;
# with --still-camera (the camera still, the head moving over the unmoved backdrop) also OUT.empty.png, the
# empty scene for from-video --background.
# Needs GST_PLUGIN_PATH (the plugin), MIKETALK_FESTIVAL_HELPER, MIKETALK_DATA_DIR, and ffmpeg.
import argparse
import os
import subprocess
import sys
import warnings

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

warnings.filterwarnings("ignore", category=DeprecationWarning)


def speak(text, wav):
    """festivalsrc speaks `text` into `wav`; returns (phones [(name, start_ns, end_ns)], rate, samples)."""
    quoted = text.replace("\\", "\\\\").replace('"', '\\"')
    pipeline = Gst.parse_launch(
        'festivalsrc voice=kal_diphone text="%s" ! audio/x-raw,format=S16LE,channels=1 ! tee name=t ! queue ! '
        "wavenc ! filesink location=%s t. ! queue ! appsink name=out sync=false emit-signals=true" % (quoted, wav))
    data = bytearray()

    def on_sample(sink):
        buf = sink.emit("pull-sample").get_buffer()
        data.extend(buf.extract_dup(0, buf.get_size()))
        return Gst.FlowReturn.OK

    pipeline.get_by_name("out").connect("new-sample", on_sample)
    bus = pipeline.get_bus()
    pipeline.set_state(Gst.State.PLAYING)
    timelines = []
    while True:
        msg = bus.timed_pop_filtered(Gst.CLOCK_TIME_NONE, Gst.MessageType.ANY)
        if msg.type == Gst.MessageType.ELEMENT and msg.get_structure().get_name() == "miketalk/utterance":
            timelines.append(msg.get_structure().copy())
        elif msg.type == Gst.MessageType.ERROR:
            pipeline.set_state(Gst.State.NULL)
            raise SystemExit("festivalsrc failed: " + msg.parse_error()[0].message)
        elif msg.type == Gst.MessageType.EOS:
            break
    pipeline.set_state(Gst.State.NULL)
    if not timelines:
        raise SystemExit("festivalsrc reported no timeline")

    def values(s, name):
        ok, v = s.get_array(name)
        return [v.get_nth(i) for i in range(v.n_values)]

    phones = []
    for s in timelines:
        ok, start = s.get_uint64("stream-start")
        for n, b, e in zip(values(s, "phone-names"), values(s, "phone-starts"), values(s, "phone-ends")):
            if phones and phones[-1][0] == "pau" and n == "pau":
                phones[-1][2] = start + e
            elif phones and phones[-1][2] < start + b:  # a gap between utterances: a pause
                phones.append(["pau", phones[-1][2], start + b])
                phones.append([n, start + b, start + e])
            else:
                phones.append([n, start + b, start + e])
    ok, rate = timelines[0].get_int("sample-rate")
    samples = len(data) // 2
    end = samples * 1000000000 // rate
    if phones[-1][2] < end:
        if phones[-1][0] == "pau":
            phones[-1][2] = end
        else:
            phones.append(["pau", phones[-1][2], end])
    return phones, rate, samples


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("tool")
    ap.add_argument("text")
    ap.add_argument("out")
    ap.add_argument("--size", default="384x480")
    ap.add_argument("--fps", default="25")
    ap.add_argument("--seed", default="1")
    ap.add_argument("--ideal", action="store_true", help="no coarticulation: the frame plan's linear weights")
    ap.add_argument("--expressions", action="store_true", help="blinks, a brow raise and glances at known times")
    ap.add_argument("--scale", default=None, help="the head toward and away from the camera by up to F (0.05)")
    ap.add_argument("--still-camera", action="store_true",
                    help="the head moves over a still backdrop; OUT.empty.png is the empty scene")
    a = ap.parse_args()
    Gst.init(None)
    base = a.out[:-4] if a.out.endswith(".mp4") else a.out
    wav, timeline, truth = base + ".wav", base + ".timeline", base + ".truth.tsv"
    phones, rate, samples = speak(a.text, wav)
    with open(timeline, "w") as f:
        f.write("# festivalsrc kal_diphone: %s\nrate %d\nphone-set radio\nsamples %d\n" % (a.text, rate, samples))
        for n, b, e in phones:
            f.write("%s %d %d\n" % (n, b, e))
    w, h = a.size.split("x")
    render = [a.tool, "render", timeline, truth, "--size", a.size, "--fps", a.fps, "--seed", a.seed]
    if a.ideal:
        render.append("--ideal")
    if a.expressions:
        render.append("--expressions")
    if a.scale:
        render += ["--scale", a.scale]
    if a.still_camera:
        render += ["--still-camera", base + ".empty.png"]
    frames = subprocess.Popen(render, stdout=subprocess.PIPE)
    # Without MALLOC_PERTURB_, which meson test sets to a new value on every
    # run: ffmpeg's x264 encode of the same frames decodes differently with it
    # (measured: unset and 37 give other streams), so each run of a test had
    # another recording, and its figures moved by up to 1 dB.
    quiet_env = {k: v for k, v in os.environ.items() if k != "MALLOC_PERTURB_"}
    enc = subprocess.run(["nice", "-n", "10", "ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo",
                          "-pix_fmt", "bgr24", "-s", "%sx%s" % (w, h), "-r", a.fps, "-i", "-", "-i", wav,
                          "-c:v", "libx264", "-crf", "23", "-preset", "medium", "-threads", "1", "-pix_fmt", "yuv420p",
                          "-c:a", "aac", "-b:a", "96k", a.out], stdin=frames.stdout, env=quiet_env)
    frames.stdout.close()
    if frames.wait() != 0 or enc.returncode != 0:
        raise SystemExit("rendering or encoding failed")
    print("%s: %.2f s, %d phones" % (a.out, samples / rate, len(phones)))


if __name__ == "__main__":
    sys.exit(main())
