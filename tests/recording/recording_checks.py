# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the recording tests share (from_video.py, expressions.py, background.py,
memory.py): the test script's text, checks printed and counted
(tests/script_checks.py, shared with tests/pipelines), and running the tools
and ffmpeg."""
import os
import subprocess
import sys

# tests/script_checks.py is one folder up; Python puts only the script's own
# folder on sys.path. Appended, so that it shadows nothing.
sys.path.append(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from script_checks import check, failed  # noqa: E402,F401 (the scripts import them from here)

SCRIPT = "Bob, how will you go? Her bird thought five cheap shoes looked red, but hot tea is up now."
# The tests' x264 encodes: crf 23 on one thread, as make_recording.py encodes the take. With
# threads=auto, x264's output follows the machine's core count (its slices and lookahead), so the
# frames a test reads, and what the tool finds in them, would differ from machine to machine.
X264 = ["-c:v", "libx264", "-crf", "23", "-threads", "1"]


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def ffmpeg(*args):
    r = run(["nice", "-n", "10", "ffmpeg", "-y", "-loglevel", "error"] + list(args))
    if r.returncode != 0:
        raise SystemExit("ffmpeg failed: " + r.stderr)
