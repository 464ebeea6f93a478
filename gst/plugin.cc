// SPDX-License-Identifier: LGPL-2.1-or-later
// The `miketalk` plugin: one registration line per element.
#include <gst/gst.h>

#include "festivalsrc.h"
#include "speechalign.h"
#include "vismorph.h"

static gboolean pluginInit(GstPlugin* plugin) {
  gboolean registered = FALSE;
  registered |= GST_ELEMENT_REGISTER(festivalsrc, plugin);
  registered |= GST_ELEMENT_REGISTER(vismorph, plugin);
  registered |= GST_ELEMENT_REGISTER(speechalign, plugin);
  return registered;
}

// Version from meson.build; "LGPL" is GStreamer's one licence name for every LGPL
// version (ours is LGPL-2.1-or-later, LICENSE); PACKAGE is the source module;
// the binary package and origin are meson options (docs/install.md).
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, miketalk,
                  "MikeTalk: text to a lip-synced talking face (Ezzat & Poggio 1998)", pluginInit,
                  MIKETALK_VERSION, "LGPL", MIKETALK_PACKAGE_NAME, MIKETALK_PACKAGE_ORIGIN)
