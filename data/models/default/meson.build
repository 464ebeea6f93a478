# The default face model: rendered from the synthetic subject and built into
# <build>/data/models/default at build time, installed under datadir.
