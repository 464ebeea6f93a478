# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the recording tests share (from_video.py, expressions.py, background.py,
memory.py): the test script's text, checks printed and counted, and running
the tools and ffmpeg."""
import subprocess

SCRIPT = "Bob, how will you go? Her bird thought five cheap shoes looked red, but hot tea is up now."
failures = 0


def check(ok, what):
    """Prints the check's outcome; a failed one is counted in `failures`."""
    global failures
    print(("ok: " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        failures += 1


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def ffmpeg(*args):
    r = run(["nice", "-n", "10", "ffmpeg", "-y", "-loglevel", "error"] + list(args))
    if r.returncode != 0:
        raise SystemExit("ffmpeg failed: " + r.stderr)
