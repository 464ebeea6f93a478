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
#include <set>

#include "common/regular_file.h"
#include "common/error.h"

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
  if (m.version != kManifestVersion) {
    r.fail("version " + std::to_string(m.version) + " is not supported (this build reads version " +
           std::to_string(kManifestVersion) + "); rebuild the model with this miketalk-model");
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
  g_key_file_set_integer(kf, "model", "version", version);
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
