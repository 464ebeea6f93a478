# SPDX-License-Identifier: LGPL-2.1-or-later
"""What the Python pipeline tests share (speechalign_labels.py, timeline_tool.py,
speechalign_transcripts.py): checks printed and counted (tests/script_checks.py,
shared with tests/recording), and the arrays of a miketalk/utterance message.
(check_pipeline.cc is the C++ side.)"""
import os
import sys

# tests/script_checks.py is one folder up; Python puts only the script's own
# folder on sys.path. Appended, so that it shadows nothing.
sys.path.append(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from script_checks import check, failed  # noqa: E402,F401 (the scripts import them from here)


def arrays(s, name):
    """The array field `name` of a Gst.Structure as a list (PyGObject gives a GValueArray)."""
    ok, v = s.get_array(name)
    return [v.get_nth(i) for i in range(v.n_values)]
