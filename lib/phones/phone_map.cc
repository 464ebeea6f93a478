// SPDX-License-Identifier: LGPL-2.1-or-later
#include "phones/phone_map.h"

#include <glib.h>

#include <algorithm>
#include <memory>
#include <set>

#include "common/error.h"
#include "common/regular_file.h"

namespace miketalk {
namespace {

constexpr int kMapVersion = 1;
// A viseme set larger than this is not a phone map but a mistake; the limit
// keeps a malformed file from making us build huge tables.
constexpr size_t kMaxVisemes = 64;

struct KeyFileDeleter {
  void operator()(GKeyFile* k) const { g_key_file_free(k); }
};
struct StrvDeleter {
  void operator()(gchar** v) const { g_strfreev(v); }
};
using KeyFilePtr = std::unique_ptr<GKeyFile, KeyFileDeleter>;
using StrvPtr = std::unique_ptr<gchar*, StrvDeleter>;

std::string takeError(GError* error) {
  std::string message = error ? error->message : "unknown error";
  g_clear_error(&error);
  return message;
}

std::string requireString(GKeyFile* kf, const char* group, const char* key, const std::string& source) {
  GError* error = nullptr;
  gchar* value = g_key_file_get_string(kf, group, key, &error);
  if (value == nullptr) {
    throw Error("phone map lacks [" + std::string(group) + "] " + key + " (" + takeError(error) + "); add it",
                source);
  }
  std::string result = value;
  g_free(value);
  return result;
}

std::vector<std::string> splitList(const std::string& value) {
  std::vector<std::string> items;
  StrvPtr parts(g_strsplit(value.c_str(), ";", -1));
  for (gchar** p = parts.get(); *p != nullptr; ++p) {
    std::string item = g_strstrip(*p);
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

}  // namespace

PhoneMap PhoneMap::load(const std::string& path) {
  // A regular file of at most 1 MiB (a map is a few kilobytes): a FIFO or a
  // link to a device is refused, not read forever.
  const std::vector<uint8_t> bytes = readRegularFile(path, "phone map", uint64_t(1) << 20);
  return parse(std::string(bytes.begin(), bytes.end()), path);
}

PhoneMap PhoneMap::parse(const std::string& text, const std::string& source) {
  if (text.find('\0') != std::string::npos) {
    throw Error("phone map contains a NUL byte; it must be a UTF-8 key file", source);
  }
  KeyFilePtr kf(g_key_file_new());
  GError* error = nullptr;
  if (!g_key_file_load_from_data(kf.get(), text.data(), text.size(), G_KEY_FILE_NONE, &error)) {
    throw Error("phone map is not a valid key file: " + takeError(error), source);
  }

  const std::string version = requireString(kf.get(), "map", "version", source);
  if (version != std::to_string(kMapVersion)) {
    throw Error("phone map version " + version + " is not supported (this build reads version " +
                    std::to_string(kMapVersion) + ")",
                source);
  }

  PhoneMap map;
  map.phone_set_ = requireString(kf.get(), "map", "phone-set", source);
  map.visemes_ = splitList(requireString(kf.get(), "map", "visemes", source));
  if (map.visemes_.empty()) throw Error("phone map names no visemes in [map] visemes", source);
  if (map.visemes_.size() > kMaxVisemes) {
    throw Error("phone map names " + std::to_string(map.visemes_.size()) + " visemes; at most " +
                    std::to_string(kMaxVisemes) + " are supported",
                source);
  }
  std::set<std::string> seen;
  for (const auto& v : map.visemes_) {
    if (!seen.insert(v).second) throw Error("viseme '" + v + "' is listed twice in [map] visemes", source);
  }

  const std::string silence = requireString(kf.get(), "map", "silence-viseme", source);
  map.silence_ = map.visemeIndex(silence);
  if (map.silence_ < 0) {
    throw Error("silence-viseme '" + silence + "' is not one of the visemes in [map] visemes", source);
  }

  if (!g_key_file_has_group(kf.get(), "phones")) throw Error("phone map has no [phones] group", source);
  gsize n_keys = 0;
  StrvPtr keys(g_key_file_get_keys(kf.get(), "phones", &n_keys, nullptr));
  if (n_keys == 0) throw Error("phone map's [phones] group maps no phones", source);
  for (gsize i = 0; i < n_keys; ++i) {
    const std::string phone = keys.get()[i];
    const std::vector<std::string> names =
        splitList(requireString(kf.get(), "phones", phone.c_str(), source));
    if (names.empty() || names.size() > 2) {
      throw Error("phone '" + phone + "' must map to one viseme, or two for a diphthong (got " +
                      std::to_string(names.size()) + ")",
                  source);
    }
    std::vector<int> targets;
    for (const auto& name : names) {
      const int index = map.visemeIndex(name);
      if (index < 0) {
        throw Error(
            "phone '" + phone + "' maps to '" + name + "', which is not one of the visemes in [map] visemes",
            source);
      }
      targets.push_back(index);
    }
    map.phones_[phone] = std::move(targets);
  }
  return map;
}

int PhoneMap::visemeIndex(const std::string& name) const {
  auto it = std::find(visemes_.begin(), visemes_.end(), name);
  return it == visemes_.end() ? -1 : static_cast<int>(it - visemes_.begin());
}

const std::vector<int>* PhoneMap::targets(const std::string& phone) const {
  auto it = phones_.find(phone);
  return it == phones_.end() ? nullptr : &it->second;
}

std::vector<std::string> PhoneMap::unmappedPhones(const std::vector<std::string>& phone_set) const {
  std::vector<std::string> missing;
  for (const auto& p : phone_set) {
    if (phones_.count(p) == 0) missing.push_back(p);
  }
  return missing;
}

std::vector<std::string> PhoneMap::missingVisemes(const std::vector<std::string>& available) const {
  std::set<int> used;
  for (const auto& entry : phones_) used.insert(entry.second.begin(), entry.second.end());
  used.insert(silence_);
  std::vector<std::string> missing;
  for (int v : used) {
    if (std::find(available.begin(), available.end(), visemes_[v]) == available.end()) {
      missing.push_back(visemes_[v]);
    }
  }
  return missing;
}

const std::vector<std::string>& PhoneMap::radioPhones() {
  // Festival 2.5, lib/radio_phones.scm, in its order.
  static const std::vector<std::string> phones = {
      "aa", "ae", "ah", "ao", "aw", "ax", "axr", "ay", "b",  "ch", "d", "dh", "dx", "eh",  "el", "em",  "en",
      "er", "ey", "f",  "g",  "hh", "hv", "ih",  "iy", "jh", "k",  "l", "m",  "n",  "nx",  "ng", "ow",  "oy",
      "p",  "r",  "s",  "sh", "t",  "th", "uh",  "uw", "v",  "w",  "y", "z",  "zh", "pau", "h#", "brth"};
  return phones;
}

}  // namespace miketalk
