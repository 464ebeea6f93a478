// SPDX-License-Identifier: LGPL-2.1-or-later
#include "model/manifest.h"

#include <glib.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <memory>
#include <algorithm>
#include <set>

#include "common/regular_file.h"
#include "common/error.h"
#include "model/expression_layers.h"

namespace miketalk {
namespace {

// A manifest is a few kilobytes; a huge one is not a manifest.
constexpr uint64_t kManifestMaxBytes = 1u << 20;

constexpr const char* kFormat = "miketalk-face-model";
constexpr const char* kEncoding = "int16-fixed-cropped";

struct KeyFile {
  GKeyFile* kf = g_key_file_new();
  ~KeyFile() { g_key_file_free(kf); }
};

class Reader {
 public:
  Reader(GKeyFile* kf, const std::string& path) : kf_(kf), path_(path) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error("manifest " + what, path_); }

  std::string string(const char* group, const char* key) const {
    GError* error = nullptr;
    gchar* v = g_key_file_get_string(kf_, group, key, &error);
    if (v == nullptr) {
      g_clear_error(&error);
      fail("lacks [" + std::string(group) + "] " + key + "; rebuild the model with miketalk-model build");
    }
    std::string s = v;
    g_free(v);
    return s;
  }

  long long integer(const char* group, const char* key, long long lo, long long hi, const char* rule) const {
    const std::string text = string(group, key);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno != 0 || v < lo || v > hi) {
      fail("[" + std::string(group) + "] " + key + " is '" + text + "'; it must be " + rule);
    }
    return v;
  }

  std::vector<std::string> list(const char* group, const char* key) const {
    GError* error = nullptr;
    gsize n = 0;
    gchar** v = g_key_file_get_string_list(kf_, group, key, &n, &error);
    if (v == nullptr) {
      g_clear_error(&error);
      fail("lacks [" + std::string(group) + "] " + key + "; rebuild the model with miketalk-model build");
    }
    std::vector<std::string> items(v, v + n);
    g_strfreev(v);
    return items;
  }

  bool has(const char* group, const char* key) const { return g_key_file_has_key(kf_, group, key, nullptr); }

 private:
  GKeyFile* kf_;
  std::string path_;
};

bool isSha256(const std::string& s) {
  if (s.size() != 64) return false;
  for (char c : s) {
    if (!g_ascii_isxdigit(c) || g_ascii_isupper(c)) return false;
  }
  return true;
}

std::string rowKey(size_t i) {
  char key[48];
  std::snprintf(key, sizeof key, "max-displacement-%02zu", i);
  return key;
}

std::string formatDouble(double v) {
  char buf[G_ASCII_DTOSTR_BUF_SIZE];
  // Three decimals: displacements steer oversampling, not geometry, and a
  // fixed format keeps the manifest byte-identical across builds.
  g_ascii_formatd(buf, sizeof buf, "%.3f", v);
  return buf;
}

void checkShaList(const Reader& r, const std::vector<std::string>& list, const char* key, size_t n,
                  const char* what) {
  if (list.size() != n) {
    r.fail("[expressions] " + std::string(key) + " has " + std::to_string(list.size()) + " checksums for " +
           std::to_string(n) + " " + what);
  }
  for (const auto& s : list) {
    if (!isSha256(s)) r.fail("[expressions] " + std::string(key) + " has '" + s + "', not a SHA-256 in lower-case hex");
  }
}

// [expressions]: only in version 2, and a version-2 manifest has it.
void parseExpressions(const Reader& r, bool has_group, Manifest& m) {
  if (m.version == kManifestVersionWithoutExpressions) {
    if (has_group)
      r.fail("has an [expressions] group but is version 1; expression layers need version 2: rebuild the "
             "model with this miketalk-model");
    return;
  }
  if (!has_group) r.fail("is version 2 but has no [expressions] group; rebuild the model with miketalk-model build");
  ManifestExpressions& e = m.expressions;
  e.rest = r.string("expressions", "rest");
  if (std::find(m.visemes.begin(), m.visemes.end(), e.rest) == m.visemes.end())
    r.fail("[expressions] rest '" + e.rest + "' is not one of the model's visemes");
  if (r.has("expressions", "names")) e.names = r.list("expressions", "names");
  const auto& known = knownExpressions();
  std::set<std::string> seen;
  size_t last = 0;
  for (const auto& name : e.names) {
    const auto it = std::find(known.begin(), known.end(), name);
    if (it == known.end()) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      r.fail("[expressions] names '" + name + "', which is not an expression this build knows (" + list + ")");
    }
    if (!seen.insert(name).second) r.fail("[expressions] names '" + name + "' twice");
    const size_t at = size_t(it - known.begin());
    if (at < last) r.fail("[expressions] names are not in the order " + std::string("gaze-left;gaze-right;brow;blink"));
    last = at;
  }
  const size_t n = e.names.size();
  if (n > 0) {
    e.images = r.list("expressions", "images");
    if (e.images.size() != n)
      r.fail("[expressions] images names " + std::to_string(e.images.size()) + " files for " + std::to_string(n) +
             " expressions");
    e.masks = r.list("expressions", "masks");
    if (e.masks.size() != n)
      r.fail("[expressions] masks names " + std::to_string(e.masks.size()) + " files for " + std::to_string(n) +
             " expressions; every expression needs its mask");
    e.flow_database = r.string("expressions", "flow-database");
    e.flow_database_size =
        r.integer("expressions", "flow-database-bytes", 1, INT64_MAX, "a positive byte count");
    e.image_sha256 = r.list("expressions", "sha256-images");
    checkShaList(r, e.image_sha256, "sha256-images", n, "images");
    e.mask_sha256 = r.list("expressions", "sha256-masks");
    checkShaList(r, e.mask_sha256, "sha256-masks", n, "masks");
    e.flow_database_sha256 = r.string("expressions", "sha256-flow-database");
    if (!isSha256(e.flow_database_sha256))
      r.fail("[expressions] sha256-flow-database is not a SHA-256 in lower-case hex");
  }
  if (r.has("expressions", "head-mask")) {
    e.head_mask = r.string("expressions", "head-mask");
    e.background = r.string("expressions", "background");
    e.head_mask_sha256 = r.string("expressions", "sha256-head-mask");
    e.background_sha256 = r.string("expressions", "sha256-background");
    if (!isSha256(e.head_mask_sha256) || !isSha256(e.background_sha256))
      r.fail("[expressions] sha256-head-mask or sha256-background is not a SHA-256 in lower-case hex");
  } else if (r.has("expressions", "background")) {
    r.fail("[expressions] has a background but no head-mask; the background is only used with a head mask");
  }
  if (!e.present()) r.fail("[expressions] names no expression and no head mask; leave the group out (version 1)");
}

}  // namespace

Manifest Manifest::read(const std::string& path) {
  std::vector<uint8_t> bytes;
  try {
    bytes = readRegularFile(path, "model manifest", kManifestMaxBytes);
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; point at a directory made by miketalk-model build", e.where());
  }
  return parse(std::string(bytes.begin(), bytes.end()), path);
}

Manifest Manifest::parse(const std::string& text, const std::string& path) {
  // A manifest is a few kilobytes; a huge one is not a manifest.
  if (text.size() > kManifestMaxBytes)
    throw Error("manifest is larger than 1 MiB; it is not a model manifest", path);
  if (text.find('\0') != std::string::npos)
    throw Error("manifest contains a NUL byte; it must be a UTF-8 key file", path);
  KeyFile k;
  GError* error = nullptr;
  if (!g_key_file_load_from_data(k.kf, text.data(), text.size(), G_KEY_FILE_NONE, &error)) {
    std::string reason = error ? error->message : "unknown error";
    g_clear_error(&error);
    throw Error("manifest is not a valid key file: " + reason, path);
  }
  Reader r(k.kf, path);
  Manifest m;
  if (r.string("model", "format") != kFormat) r.fail("[model] format is not " + std::string(kFormat));
  m.version = int(r.integer("model", "version", 0, INT32_MAX, "a whole number"));
  if (m.version != kManifestVersion && m.version != kManifestVersionWithoutExpressions) {
    r.fail("version " + std::to_string(m.version) + " is not supported (this build reads versions " +
           std::to_string(kManifestVersionWithoutExpressions) + " and " + std::to_string(kManifestVersion) +
           "); rebuild the model with this miketalk-model");
  }
  const std::string side_rule = "an even number from 2 to " + std::to_string(kMaxModelSide);
  m.size.width = int(r.integer("model", "width", 2, kMaxModelSide, side_rule.c_str()));
  m.size.height = int(r.integer("model", "height", 2, kMaxModelSide, side_rule.c_str()));
  if (m.size.width % 2 != 0 || m.size.height % 2 != 0) {
    r.fail("image size " + std::to_string(m.size.width) + "x" + std::to_string(m.size.height) +
           " is odd; it must be " + side_rule);
  }

  m.visemes = r.list("model", "visemes");
  const size_t n = m.visemes.size();
  if (n < 2 || n > size_t(kMaxModelVisemes)) {
    r.fail("names " + std::to_string(n) + " visemes; a model has from 2 to " +
           std::to_string(kMaxModelVisemes));
  }
  std::set<std::string> seen;
  for (const auto& v : m.visemes) {
    if (v.empty()) r.fail("[model] visemes has an empty name");
    if (!seen.insert(v).second) r.fail("[model] visemes names '" + v + "' twice");
  }
  m.images = r.list("model", "images");
  if (m.images.size() != n) {
    r.fail("[model] images names " + std::to_string(m.images.size()) + " files for " + std::to_string(n) +
           " visemes");
  }
  m.phone_map = r.string("model", "phone-map");
  m.flow_database = r.string("model", "flow-database");

  if (r.string("flows", "encoding") != kEncoding) {
    r.fail("[flows] encoding '" + r.string("flows", "encoding") + "' is unknown (this build reads " +
           kEncoding + ")");
  }
  m.flow_encoding = kEncoding;
  m.flow_scale = int(r.integer("flows", "scale", 1, 8, "1, 2, 4 or 8"));
  if ((m.flow_scale & (m.flow_scale - 1)) != 0 || m.size.width % m.flow_scale != 0 ||
      m.size.height % m.flow_scale != 0) {
    r.fail("[flows] scale " + std::to_string(m.flow_scale) +
           " must be 1, 2, 4 or 8 and divide the image size");
  }
  m.flow_database_size = r.integer("flows", "database-bytes", 1, INT64_MAX, "a positive byte count");
  m.flow_method = r.has("flows", "method") ? r.string("flows", "method") : "";
  m.flow_method_parameters =
      r.has("flows", "method-parameters") ? r.string("flows", "method-parameters") : "";
  if (r.has("flows", "concatenated")) m.concatenated = r.list("flows", "concatenated");
  m.max_displacement.assign(n * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    const std::string key = rowKey(i);
    const auto row = r.list("flows", key.c_str());
    if (row.size() != n) {
      r.fail("[flows] " + key + " has " + std::to_string(row.size()) + " values for " + std::to_string(n) +
             " visemes");
    }
    for (size_t j = 0; j < n; ++j) {
      char* end = nullptr;
      const double v = g_ascii_strtod(row[j].c_str(), &end);
      if (row[j].empty() || *end != '\0' || !std::isfinite(v) || v < 0 || v > 2.0 * kMaxModelSide ||
          (i == j && v != 0)) {
        r.fail("[flows] " + key + " value '" + row[j] + "' is not a displacement in pixels");
      }
      m.max_displacement[i * n + j] = v;
    }
  }

  m.image_sha256 = r.list("sha256", "images");
  if (m.image_sha256.size() != n) {
    r.fail("[sha256] images has " + std::to_string(m.image_sha256.size()) + " checksums for " +
           std::to_string(n) + " images");
  }
  m.phone_map_sha256 = r.string("sha256", "phone-map");
  m.flow_database_sha256 = r.string("sha256", "flow-database");
  for (const auto& s : m.image_sha256) {
    if (!isSha256(s)) r.fail("[sha256] images has '" + s + "', not a SHA-256 in lower-case hex");
  }
  if (!isSha256(m.phone_map_sha256)) r.fail("[sha256] phone-map is not a SHA-256 in lower-case hex");
  if (!isSha256(m.flow_database_sha256)) r.fail("[sha256] flow-database is not a SHA-256 in lower-case hex");
  parseExpressions(r, g_key_file_has_group(k.kf, "expressions"), m);
  return m;
}

std::string Manifest::toText() const {
  KeyFile k;
  GKeyFile* kf = k.kf;
  auto setList = [&](const char* group, const char* key, const std::vector<std::string>& items) {
    std::vector<const gchar*> ptrs;
    for (const auto& s : items) ptrs.push_back(s.c_str());
    g_key_file_set_string_list(kf, group, key, ptrs.data(), ptrs.size());
  };
  g_key_file_set_string(kf, "model", "format", kFormat);
  // A model without expressions stays version 1, byte for byte as before.
  const int written_version = expressions.present() ? kManifestVersion : kManifestVersionWithoutExpressions;
  g_key_file_set_integer(kf, "model", "version", written_version);
  g_key_file_set_integer(kf, "model", "width", size.width);
  g_key_file_set_integer(kf, "model", "height", size.height);
  setList("model", "visemes", visemes);
  setList("model", "images", images);
  g_key_file_set_string(kf, "model", "phone-map", phone_map.c_str());
  g_key_file_set_string(kf, "model", "flow-database", flow_database.c_str());

  g_key_file_set_string(kf, "flows", "encoding", flow_encoding.empty() ? kEncoding : flow_encoding.c_str());
  g_key_file_set_integer(kf, "flows", "scale", flow_scale);
  g_key_file_set_int64(kf, "flows", "database-bytes", flow_database_size);
  g_key_file_set_string(kf, "flows", "method", flow_method.c_str());
  g_key_file_set_string(kf, "flows", "method-parameters", flow_method_parameters.c_str());
  setList("flows", "concatenated", concatenated);
  const size_t n = visemes.size();
  for (size_t i = 0; i < n; ++i) {
    std::vector<std::string> row;
    for (size_t j = 0; j < n; ++j) row.push_back(formatDouble(max_displacement[i * n + j]));
    setList("flows", rowKey(i).c_str(), row);
  }

  setList("sha256", "images", image_sha256);
  g_key_file_set_string(kf, "sha256", "phone-map", phone_map_sha256.c_str());
  g_key_file_set_string(kf, "sha256", "flow-database", flow_database_sha256.c_str());

  if (expressions.present()) {
    const ManifestExpressions& e = expressions;
    g_key_file_set_string(kf, "expressions", "rest", e.rest.c_str());
    if (!e.names.empty()) {
      setList("expressions", "names", e.names);
      setList("expressions", "images", e.images);
      setList("expressions", "masks", e.masks);
      g_key_file_set_string(kf, "expressions", "flow-database", e.flow_database.c_str());
      g_key_file_set_int64(kf, "expressions", "flow-database-bytes", e.flow_database_size);
      setList("expressions", "sha256-images", e.image_sha256);
      setList("expressions", "sha256-masks", e.mask_sha256);
      g_key_file_set_string(kf, "expressions", "sha256-flow-database", e.flow_database_sha256.c_str());
    }
    if (!e.head_mask.empty()) {
      g_key_file_set_string(kf, "expressions", "head-mask", e.head_mask.c_str());
      g_key_file_set_string(kf, "expressions", "background", e.background.c_str());
      g_key_file_set_string(kf, "expressions", "sha256-head-mask", e.head_mask_sha256.c_str());
      g_key_file_set_string(kf, "expressions", "sha256-background", e.background_sha256.c_str());
    }
  }

  g_key_file_set_comment(kf, nullptr, nullptr,
                         " gst-miketalk face model; format described in docs/model-format.md.\n"
                         " Written by miketalk-model build; check it with miketalk-model verify.",
                         nullptr);
  gsize length = 0;
  gchar* data = g_key_file_to_data(kf, &length, nullptr);
  std::string text(data, length);
  g_free(data);
  return text;
}

}  // namespace miketalk
