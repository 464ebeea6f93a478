# SPDX-License-Identifier: LGPL-2.1-or-later
project('gst-miketalk', 'cpp',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0',
  # prefix=/usr: GStreamer scans <prefix>/<libdir>/gstreamer-1.0 only for its own
  # prefix, so the default /usr/local install was never found (docs/install.md).
  default_options : ['prefix=/usr', 'cpp_std=c++17', 'warning_level=2', 'buildtype=debugoptimized',
                     'b_ndebug=if-release'])

cxx = meson.get_compiler('cpp')

glib_dep = dependency('glib-2.0', version : '>= 2.70')
gio_dep = dependency('gio-2.0')
opencv_dep = dependency('opencv4', version : '>= 4.5')
# The model loader's PNGs (lib/model/png_decode.h: not imgcodecs, which brings GDAL and HDF5).
png_dep = dependency('libpng', version : '>= 1.6')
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

# GStreamer scans only its own plugin directory (and GST_PLUGIN_PATH): say so
# at setup time rather than leave an install that gst-inspect-1.0 cannot find.
gst_pluginsdir = gst_dep.get_variable(pkgconfig : 'pluginsdir', default_value : '')
if gst_pluginsdir != get_option('prefix') / plugins_install_dir
  warning(('The plugin installs into @0@ but GStreamer scans @1@: after `meson install`, ' +
           'set GST_PLUGIN_PATH=@0@, or set up with --prefix=@2@ (docs/install.md).').format(
           get_option('prefix') / plugins_install_dir, gst_pluginsdir,
           gst_dep.get_variable(pkgconfig : 'prefix', default_value : '/usr')))
endif

# What gst-inspect-1.0 prints as the plugin's "Binary package" and "Origin URL".
# The origin defaults to the git remote this tree was cloned from (without any
# user:password@ part), which is where the code came from; a tree without one
# says so instead of GStreamer's "Unknown package origin".
miketalk_package_name = get_option('package-name')
miketalk_package_origin = get_option('package-origin')
if miketalk_package_origin == ''
  miketalk_package_origin = 'unpublished gst-miketalk source tree (no git remote)'
  git = find_program('git', required : false)
  if git.found()
    remote = run_command(git, '-C', meson.project_source_root(), 'remote', 'get-url', 'origin',
                         check : false)
    url = remote.stdout().strip()
    # A local path (a clone of a clone, as CI makes) names no origin anyone can reach.
    if remote.returncode() == 0 and (url.contains('://') or url.contains('@')) and not url.startswith('file:')
      if url.contains('://')
        authority = url.split('://')[1].split('/')[0]
        if authority.contains('@')
          url = url.replace(authority, authority.split('@')[-1])
        endif
      endif
      miketalk_package_origin = url
    endif
  endif
endif
foreach value : [miketalk_package_name, miketalk_package_origin]
  if value.contains('"') or value.contains('\\')
    error('package-name and package-origin may not contain " or \\: @0@'.format(value))
  endif
endforeach

# README, docs/ and examples/ go where Debian and most distributions keep a
# package's documentation; scripts/package ships exactly what this installs.
miketalk_docdir = get_option('datadir') / 'doc' / meson.project_name()
install_data('README.md', 'LICENSE', install_dir : miketalk_docdir)
install_subdir('docs', install_dir : miketalk_docdir)
install_subdir('examples', install_dir : miketalk_docdir, exclude_files : ['meson.build'])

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
