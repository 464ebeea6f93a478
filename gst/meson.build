# gst/: the `miketalk` plugin, thin GStreamer glue over libmiketalk.
