# SPDX-License-Identifier: LGPL-2.1-or-later
"""The documented RTP pipelines (docs/live.md), as strings, for the RTP test
and for anyone copying them: H.264 (x264enc tune=zerolatency) and Opus, each
over RTP/UDP, with RTCP sender reports through rtpbin so that the receiver
lip-syncs them."""

SENDER = (
    "rtpbin name=rtp "
    "festivalsrc name=voice is-live=true voice=kal_diphone "
    "! vismorph name=face ! video/x-raw,framerate=30/1 ! queue ! videoconvert ! video/x-raw,format=I420 "
    "! identity name=sent_video ! x264enc tune=zerolatency speed-preset=ultrafast key-int-max=30 "
    "! rtph264pay pt=96 config-interval=-1 ! rtp.send_rtp_sink_0 "
    "rtp.send_rtp_src_0 ! udpsink host=127.0.0.1 port={video_rtp} sync=true async=false "
    "rtp.send_rtcp_src_0 ! udpsink host=127.0.0.1 port={video_rtcp} sync=false async=false "
    "face.audio ! queue ! identity name=sent_audio ! audioconvert ! audioresample ! audio/x-raw,rate=48000 "
    "! opusenc ! rtpopuspay pt=97 ! rtp.send_rtp_sink_1 "
    "rtp.send_rtp_src_1 ! udpsink host=127.0.0.1 port={audio_rtp} sync=true async=false "
    "rtp.send_rtcp_src_1 ! udpsink host=127.0.0.1 port={audio_rtcp} sync=false async=false"
)

RECEIVER = (
    "rtpbin name=rtp latency={latency_ms} "
    "udpsrc name=video_rtp port=0 caps=\"application/x-rtp,media=video,clock-rate=90000,encoding-name=H264,payload=96\" "
    "! rtp.recv_rtp_sink_0 "
    "udpsrc name=video_rtcp port=0 ! rtp.recv_rtcp_sink_0 "
    "udpsrc name=audio_rtp port=0 caps=\"application/x-rtp,media=audio,clock-rate=48000,encoding-name=OPUS,payload=97\" "
    "! rtp.recv_rtp_sink_1 "
    "udpsrc name=audio_rtcp port=0 ! rtp.recv_rtcp_sink_1 "
    "rtp. ! rtph264depay name=got_rtp ! avdec_h264 ! videoconvert ! video/x-raw,format=I420 ! fakesink name=got_video sync=true "
    "rtp. ! rtpopusdepay ! opusdec ! audioconvert ! audio/x-raw,format=S16LE,channels=1 "
    "! fakesink name=got_audio sync=true"
)
