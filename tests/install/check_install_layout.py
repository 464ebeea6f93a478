#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Installs the build into a temporary DESTDIR and checks the layout against
what GStreamer and the plugin look up at run time, then uninstalls it and
checks that nothing is left.

Usage: check_install_layout.py BUILD_DIR VERSION PACKAGE_NAME PACKAGE_ORIGIN

- the plugin lies in the directory GStreamer scans (pkg-config's pluginsdir),
  and gst-inspect-1.0 reads the expected version, licence, source module,
  binary package and origin from the installed file;
- the data directory compiled into the plugin and the tools
  (MIKETALK_DATADIR, <prefix>/<datadir>/miketalk) holds the phone map and the
  default model, and the installed miketalk-model verifies that model;
- every file lies under the prefix, no installed ELF file has an RPATH or
  RUNPATH, and the docs and examples are there;
- meson's uninstall removes every file and directory it installed.

meson-logs/install-log.txt (what `ninja uninstall` removes) is kept as it was
before the test, so a real install in this build directory can still be
uninstalled afterwards.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

GST_PLUGIN_FILE = "libgstmiketalk.so"


class LayoutError(Exception):
    pass


def run(cmd, **kwargs):
    result = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kwargs)
    if result.returncode != 0:
        raise LayoutError(f"`{' '.join(cmd)}` exited {result.returncode}:\n{result.stdout}")
    return result.stdout


def build_options(build_dir):
    options = json.loads(run(["meson", "introspect", "--buildoptions", build_dir]))
    return {o["name"]: o["value"] for o in options}


def inspect_fields(plugin_path, env):
    """The 'Plugin Details' block of gst-inspect-1.0 on one plugin file."""
    out = run(["gst-inspect-1.0", plugin_path], env=env)
    # gst-inspect-1.0 prints each detail as "  %-25s%s".
    fields = {}
    for line in out.split("\n\n")[0].splitlines():
        match = re.match(r"^  (\S.{24})(.*)$", line)
        if match:
            fields[match.group(1).strip()] = match.group(2).strip()
    return fields, out


def is_elf(path):
    with open(path, "rb") as f:
        return f.read(4) == b"\x7fELF"


def check_layout(destdir, build_dir, version, package_name, origin):
    options = build_options(build_dir)
    prefix = options["prefix"]
    root = lambda path: destdir + path  # noqa: E731 (a path as installed under DESTDIR)

    # 1. GStreamer's plugin directory, from GStreamer's own pkg-config file.
    pluginsdir = run(["pkg-config", "--variable=pluginsdir", "gstreamer-1.0"]).strip()
    libdir_plugins = os.path.join(prefix, options["libdir"], "gstreamer-1.0")
    if os.path.normpath(libdir_plugins) != os.path.normpath(pluginsdir):
        raise LayoutError(
            f"the plugin installs into {libdir_plugins} but GStreamer scans {pluginsdir}: "
            f"set up the build with --prefix matching GStreamer's (docs/install.md)")
    plugin = root(os.path.join(pluginsdir, GST_PLUGIN_FILE))
    if not os.path.isfile(plugin):
        raise LayoutError(f"{GST_PLUGIN_FILE} is not installed into GStreamer's plugin directory "
                          f"{pluginsdir} (looked for {plugin})")

    # 2. What gst-inspect-1.0 says about the installed file (fresh registry).
    env = {k: v for k, v in os.environ.items() if not k.startswith("GST_")}
    env["GST_REGISTRY_1_0"] = os.path.join(destdir + ".registry", "registry.bin")
    env["GST_PLUGIN_SYSTEM_PATH_1_0"] = ""
    fields, out = inspect_fields(plugin, env)
    expected = {"Name": "miketalk", "Version": version, "License": "LGPL",
                "Source module": "gst-miketalk", "Binary package": package_name,
                "Origin URL": origin}
    for key, want in expected.items():
        if fields.get(key) != want:
            raise LayoutError(f"gst-inspect-1.0 {plugin}: {key} is {fields.get(key)!r}, expected "
                              f"{want!r}\n{out}")

    # 3. The data directory compiled into the plugin and the tools, and what it holds.
    datadir = os.path.join(prefix, options["datadir"], "miketalk")
    model_tool = root(os.path.join(prefix, options["bindir"], "miketalk-model"))
    for binary in (plugin, model_tool):
        with open(binary, "rb") as f:
            if (datadir.encode() + b"\0") not in f.read():
                raise LayoutError(f"{binary} was not built to read {datadir} (MIKETALK_DATADIR)")
    for rel in ("phonemaps/radio.phonemap", "models/default/manifest.ini",
                "models/default/flows.mtfdb", "models/default/radio.phonemap",
                "models/default/expressions.mtfdb", "models/default/head-mask.png"):
        if not os.path.isfile(root(os.path.join(datadir, rel))):
            raise LayoutError(f"{os.path.join(datadir, rel)} is not installed")
    tool_env = {k: v for k, v in os.environ.items() if k != "MIKETALK_DATA_DIR"}
    run([model_tool, "verify", root(os.path.join(datadir, "models/default"))], env=tool_env)
    # The tool's own default lookup, pointed at the DESTDIR copy of the data dir.
    tool_env["MIKETALK_DATA_DIR"] = root(datadir)
    run([model_tool, "verify"], env=tool_env)

    # 4. Everything under the prefix; no RPATH/RUNPATH into the build tree.
    for dirpath, _, files in os.walk(destdir):
        for name in files:
            path = os.path.join(dirpath, name)
            installed = path[len(destdir):]
            if not installed.startswith(prefix.rstrip("/") + "/"):
                raise LayoutError(f"{installed} is installed outside the prefix {prefix}")
            if is_elf(path):
                dyn = run(["readelf", "-d", path])
                if "RPATH" in dyn or "RUNPATH" in dyn:
                    raise LayoutError(f"{installed} has an RPATH/RUNPATH:\n{dyn}")
    docdir = os.path.join(prefix, options["datadir"], "doc", "gst-miketalk")
    for rel in ("README.md", "LICENSE", "docs/install.md", "examples/subtitles.c",
                "examples/subtitles.py"):
        if not os.path.isfile(root(os.path.join(docdir, rel))):
            raise LayoutError(f"{os.path.join(docdir, rel)} is not installed")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    build_dir, version, package_name, origin = sys.argv[1:]
    log = os.path.join(build_dir, "meson-logs", "install-log.txt")
    saved_log = log + ".before-install-layout-test"
    # Moved aside rather than copied: renaming needs only the directory to be
    # writable, so a log left root-owned by `sudo meson install` survives too.
    had_log = os.path.exists(log)
    if had_log:
        os.replace(log, saved_log)
    destdir = tempfile.mkdtemp(prefix="miketalk-destdir-")
    try:
        run(["meson", "install", "-C", build_dir, "--no-rebuild", "--quiet", "--destdir", destdir])
        check_layout(destdir, build_dir, version, package_name, origin)
        # What `ninja uninstall` runs: it must remove every file and directory
        # the install created, leaving DESTDIR empty.
        run(["meson", "--internal", "uninstall"], cwd=build_dir)
        left = sorted(os.path.join(d, n)[len(destdir):] for d, dirs, files in os.walk(destdir)
                      for n in dirs + files)
        if left:
            raise LayoutError("uninstall left behind:\n  " + "\n  ".join(left))
        print(f"install layout OK ({destdir}), uninstall left nothing")
    except LayoutError as e:
        print(f"install layout: {e}", file=sys.stderr)
        return 1
    finally:
        if had_log:
            os.replace(saved_log, log)
        elif os.path.exists(log):
            os.remove(log)
        shutil.rmtree(destdir, ignore_errors=True)
        shutil.rmtree(destdir + ".registry", ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
