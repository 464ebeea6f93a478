# SPDX-License-Identifier: LGPL-2.1-or-later
"""PyGObject makes a wrapper class (Gst.Buffer, Gst.MapInfo, ...) the first
time it is looked up, and that is not thread-safe: two streaming threads whose
pad probes use a class for the first time at once can get "AttributeError:
'Buffer' object has no attribute 'extract_dup'" or "TypeError: Expected
Gst.MapInfo, but got gi.repository.Gst.MapInfo". The probe then raises, its
count never moves and the test waits for ever: loaded runs of test_rtsp.py hit
each about once in 100. warm_up(), called on the main thread before any
pipeline runs, makes every class and method the live tests' probes use."""
import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402


def warm_up(*more):
    """Looks up, on this thread, what the probes call; `more` are extra
    attributes the caller looked up itself (e.g. GstRtp.RTPBuffer.map)."""
    buf = Gst.Buffer.new_wrapped(bytes(4))
    buf.extract_dup(0, buf.get_size())
    ok, info = buf.map(Gst.MapFlags.READ)
    if ok:
        buf.unmap(info)
    structure = Gst.Caps.from_string("audio/x-raw,rate=48000,media=audio").get_structure(0)
    structure.get_value("rate")
    structure.get_string("media")
    segment = Gst.Segment()
    segment.init(Gst.Format.TIME)
    Gst.Event.new_segment(segment).parse_segment().to_running_time(Gst.Format.TIME, 0)
    for _ in (Gst.PadProbeInfo.get_buffer, Gst.Pad.get_current_caps, Gst.Pad.query_caps, Gst.Pad.link,
              Gst.Pad.get_sticky_event, Gst.Message.parse_error, Gst.PadProbeReturn.OK, Gst.PadLinkReturn.OK,
              Gst.BusSyncReply.PASS, Gst.MessageType.ERROR, Gst.Element.get_static_pad) + more:
        pass
