# SPDX-License-Identifier: LGPL-2.1-or-later
# Real pipelines, written as in the README and issue 4, run by gst-launch-1.0
# with the build's plugin and data (what `meson devenv` sets), decoded again
# with ffprobe/ffmpeg and checked by check_pipeline (docs/vismorph.md).
gst_launch = find_program('gst-launch-1.0')
ffprobe = find_program('ffprobe')
ffmpeg = find_program('ffmpeg')

check_pipeline = executable('check_pipeline', 'check_pipeline.cc', dependencies : [gst_dep, opencv_dep])

pipeline_depends = [gstmiketalk]
if is_variable('default_model')
  pipeline_depends += default_model
endif

# Lip-sync needs sentences with several open and closed mouths to measure.
pipeline_text = 'Bob bought a big map. Peter picked a peck of pickled peppers in May.'
pipelines = {
  'pipeline-1-mp4': ['festivalsrc text="Hello world" ! vismorph ! x264enc ! mp4mux ! filesink location=@OUT@',
                     'mp4', false],
  'pipeline-2-mp4-aac': ['festivalsrc text="' + pipeline_text + '" ! vismorph name=v ! x264enc ! mp4mux name=m ! ' +
                         'filesink location=@OUT@ v.audio ! audioconvert ! audioresample ! avenc_aac ! m.',
                         'mp4', true],
  'pipeline-3-webm-opus': ['festivalsrc text="' + pipeline_text + '" ! vismorph name=v ! videoconvert ! vp8enc ! ' +
                           'webmmux name=m ! filesink location=@OUT@ v.audio ! audioconvert ! audioresample ! ' +
                           'opusenc ! m.',
                           'webm', true],
  # Three sentences: three utterances, one frame grid (issue 9).
  'pipeline-4-grid-mp4': ['festivalsrc text="Hello there. ' + pipeline_text + '" ! vismorph name=v ! x264enc ! ' +
                          'mp4mux name=m ! filesink location=@OUT@ v.audio ! audioconvert ! audioresample ! ' +
                          'avenc_aac ! m.',
                          'mp4', true],
}

foreach name, p : pipelines
  env = environment()
  env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
  env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
  env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
  env.set('GST_REGISTRY_1_0', meson.current_build_dir() / name + '.registry')
  args = ['--launch', p[0], '--out', meson.current_build_dir() / name + '.' + p[1],
          '--workdir', meson.current_build_dir()]
  if p[2]
    # Festival's sentences: r 0.535-0.576 here, a mismatched voice under 0.4 (check_pipeline.cc).
    args += ['--audio', '--min-correlation', '0.4']
  endif
  test(name, check_pipeline, args : args, env : env, depends : pipeline_depends, suite : 'pipelines',
       timeout : 300, is_parallel : false)
endforeach

# Speed: run on demand with `meson test -C BUILD --benchmark --verbose`.
bench_env = environment()
bench_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
bench_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
bench_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
benchmark('bench-vismorph', find_program('bench-vismorph.sh'), args : ['60', meson.current_build_dir() / 'bench'],
          env : bench_env, depends : pipeline_depends, timeout : 1200)

# speechalign in label mode: festivalsrc's WAV and its exact timeline as a
# TextGrid, read back by speechalign (same timeline, same samples), then
# speechalign ! vismorph through check_pipeline (docs/speechalign.md).
speechalign_env = environment()
speechalign_env.set('GST_PLUGIN_PATH', meson.project_build_root() / 'gst')
speechalign_env.set('MIKETALK_DATA_DIR', meson.project_build_root() / 'data')
speechalign_env.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
speechalign_env.set('GST_REGISTRY_1_0', meson.current_build_dir() / 'speechalign.registry')
test('pipeline-speechalign-labels', find_program('speechalign_labels.py'),
     args : [check_pipeline.full_path(), meson.current_build_dir() / 'speechalign'],
     env : speechalign_env, depends : pipeline_depends + [check_pipeline], suite : 'pipelines',
     timeout : 300, is_parallel : false)

# speechalign in transcript mode on pocketsphinx-testdata's recordings (real
# speech, its transcriptions): each face video through check_pipeline,
# mouth-vs-voice lag included, with each aligner (docs/speechalign.md).
test('pipeline-speechalign-transcripts', find_program('speechalign_transcripts.py'),
     args : [check_pipeline.full_path(), meson.current_build_dir() / 'speechalign-transcripts'],
     env : speechalign_env, depends : pipeline_depends + [check_pipeline], suite : 'pipelines',
     timeout : 1200, is_parallel : false)

# miketalk-timeline from a text (festivalsrc) and from a recording with its
# transcript (speechalign): the same timelines the elements report.
test('tool-timeline-sources', find_program('timeline_tool.py'), args : [miketalk_timeline.full_path()],
     env : speechalign_env, depends : pipeline_depends + [miketalk_timeline], suite : 'pipelines', timeout : 300)
