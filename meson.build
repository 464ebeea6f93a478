project('gst-miketalk', 'cpp',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0',
  default_options : ['cpp_std=c++17', 'warning_level=2', 'buildtype=debugoptimized', 'b_ndebug=if-release'])

cxx = meson.get_compiler('cpp')

glib_dep = dependency('glib-2.0', version : '>= 2.70')
gio_dep = dependency('gio-2.0')
opencv_dep = dependency('opencv4', version : '>= 4.5')
threads_dep = dependency('threads')
soundtouch_dep = dependency('soundtouch', version : '>= 2.1')
gst_dep = dependency('gstreamer-1.0', version : '>= 1.22')
gstbase_dep = dependency('gstreamer-base-1.0', version : '>= 1.22')
gstvideo_dep = dependency('gstreamer-video-1.0', version : '>= 1.22')
gstaudio_dep = dependency('gstreamer-audio-1.0', version : '>= 1.22')
gstcheck_dep = dependency('gstreamer-check-1.0', version : '>= 1.22', required : get_option('tests'))
gstrtspserver_dep = dependency('gstreamer-rtsp-server-1.0', version : '>= 1.22', required : false)
gtest_dep = dependency('gtest', main : true, required : get_option('tests'))

# Where installed data lives; tools and elements fall back to it when
# MIKETALK_DATA_DIR (set by `meson devenv`) is not set.
miketalk_datadir = get_option('prefix') / get_option('datadir') / 'miketalk'
plugins_install_dir = get_option('libdir') / 'gstreamer-1.0'

add_project_arguments('-DMIKETALK_DATADIR="@0@"'.format(miketalk_datadir), language : 'cpp')

subdir('lib')
subdir('data')
subdir('tools')
subdir('data/models/default')
subdir('gst')
subdir('examples')
if get_option('tests').allowed()
  subdir('tests')
endif

devenv = environment()
devenv.prepend('GST_PLUGIN_PATH', meson.current_build_dir() / 'gst')
devenv.prepend('PATH', meson.current_build_dir() / 'tools')
devenv.set('MIKETALK_DATA_DIR', meson.current_build_dir() / 'data')
devenv.set('MIKETALK_FESTIVAL_HELPER', festival_helper.full_path())
meson.add_devenv(devenv)
