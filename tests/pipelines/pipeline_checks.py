# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the Python pipeline tests share (speechalign_labels.py, timeline_tool.py):
checks printed and counted, and the arrays of a miketalk/utterance message.
(check_pipeline.cc is the C++ side; tests/recording/recording_checks.py is the
recording tests' own, with their script.)"""
failures = 0


def check(ok, what):
    """Prints the check's outcome; a failed one is counted in `failures`."""
    global failures
    print(("ok: " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        failures += 1


def arrays(s, name):
    """The array field `name` of a Gst.Structure as a list (PyGObject gives a GValueArray)."""
    ok, v = s.get_array(name)
    return [v.get_nth(i) for i in range(v.n_values)]
