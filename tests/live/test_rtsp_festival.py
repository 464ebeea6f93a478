#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""miketalk-rtsp against the inputs that used to take it down (issue 14, 6.1
and 6.2): a standard-input line "." (Festival's SIGSEGV with kal_diphone:
exit 139), then a 6000-character word (the server then ignored SIGTERM for
over 40 s). The server keeps serving and speaks the next line; SIGTERM stops
it with status 0. Bounded waits only (60 s each: a hang fails the test)."""
import signal
import subprocess
import sys

import gi

gi.require_version("Gst", "1.0")
from gi.repository import Gst  # noqa: E402

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from gi_threads import warm_up  # noqa: E402
from test_rtsp import Client, ServerOutput  # noqa: E402


def main(argv):
    Gst.init(None)
    warm_up()  # before any streaming thread: gi_threads.py says why
    server = subprocess.Popen([argv[1], "--port", "0", "--path", "/face", "--voice", "kal_diphone"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    out = ServerOutput(server.stdout)
    out.start()
    line = out.wait_for("serving rtsp://")
    assert line is not None, "the server printed no URL"
    client = Client(line.split("serving ", 1)[1])
    client.wait(lambda c: c.frames >= 30 and c.audio >= 10)

    for text in (".", "x" * 6000, "Hello after that."):
        server.stdin.write(text + "\n")
        server.stdin.flush()
    assert out.wait_for("text 3 queued") is not None, "the server stopped reading its input"
    client.wait(lambda c: c.voiced >= 5)  # the third line is spoken
    assert server.poll() is None, f"the server died: status {server.poll()}"
    seen = client.frames
    client.wait(lambda c: c.frames >= seen + 30)
    client.stop()

    server.send_signal(signal.SIGTERM)
    try:
        status = server.wait(timeout=60)
    except subprocess.TimeoutExpired:
        server.kill()
        raise AssertionError("miketalk-rtsp did not exit on SIGTERM")
    assert status == 0, f"SIGTERM: exit status {status}"
    print(f"served {client.frames} frames, {client.voiced} voiced audio buffers; SIGTERM: status 0")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
