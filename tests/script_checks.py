# SPDX-License-Identifier: LGPL-2.1-or-later
"""Checks printed and counted: what every Python test script shares. The
scripts import it through their folder's own module (tests/pipelines/
pipeline_checks.py, tests/recording/recording_checks.py), which puts this
folder on sys.path, so that they run the same from meson and by hand."""
_failures = 0


def check(ok, what):
    """Prints the check's outcome; a failed one is counted (failed())."""
    global _failures
    print(("ok: " if ok else "FAIL: ") + what, flush=True)
    if not ok:
        _failures += 1


def failed():
    """How many checks have failed so far."""
    return _failures
