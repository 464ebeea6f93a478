# SPDX-License-Identifier: LGPL-2.1-or-later
# tools/align-bench: forced-alignment accuracy (align_bench.py, through
# festivalsrc and speechalign) and speed (miketalk-align-speed: PocketSphinx, or --dtw), on demand.
executable('miketalk-align-speed', files('align_speed.cc'), dependencies : [libmiketalk_dtw_dep])
executable('miketalk-near-miss', files('near_miss.cc'), dependencies : [libmiketalk_dep])
