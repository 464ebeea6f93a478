# SPDX-License-Identifier: LGPL-2.1-or-later
# tests/install: `meson install` into a temporary DESTDIR, checked against
# where GStreamer and the plugin look at run time, then uninstalled (docs/install.md).
install_python = find_program('/usr/bin/python3')
test('install-layout', install_python,
  args : [files('check_install_layout.py'), meson.project_build_root(), meson.project_version(),
          miketalk_package_name, miketalk_package_origin],
  suite : 'install',
  timeout : 300)
