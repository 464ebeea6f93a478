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

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, miketalk,
                  "MikeTalk: text to a lip-synced talking face (Ezzat & Poggio 1998)", pluginInit,
                  MIKETALK_VERSION, "LGPL", "gst-miketalk", "Unknown package origin")  // no public home yet
