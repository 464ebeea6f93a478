# SPDX-License-Identifier: LGPL-2.1-or-later
# Copied into the build tree so that MIKETALK_DATA_DIR=<build>/data holds the
# same layout as the installed datadir.
radio_phonemap = import('fs').copyfile('radio.phonemap')
radio_dominance = import('fs').copyfile('radio.dominance')
install_data('radio.phonemap', 'radio.dominance', install_dir : miketalk_datadir / 'phonemaps')
