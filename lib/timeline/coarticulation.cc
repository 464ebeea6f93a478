// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/coarticulation.h"

#include <glib.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "common/data_dir.h"
#include "common/error.h"

namespace miketalk {

namespace {

constexpr int kVersion = 1;
constexpr char kClassPrefix[] = "class:";
constexpr char kPhonePrefix[] = "phone:";
// Beyond these a value is a typo, not a choice: a dominance 100 times the
// strongest class, or falling to 1/e within a millisecond.
constexpr double kMaxMagnitude = 100.0, kMaxRate = 1000.0, kMaxExponent = 4.0;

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

std::vector<std::string> splitList(const std::string& value) {
  std::vector<std::string> items;
  StrvPtr parts(g_strsplit(value.c_str(), ";", -1));
  for (gchar** p = parts.get(); *p != nullptr; ++p) {
    std::string item = g_strstrip(*p);
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

// Reads and checks the numeric fields of one group over `p` (fields absent
// from the group are required when `required`, else kept).
void readParams(GKeyFile* kf, const std::string& group, const std::string& where, bool required,
                DominanceParams& p) {
  struct Field {
    const char* key;
    double* value;
    double lo;
    bool loOpen;
    double hi;
    const char* rule;
  };
  const Field fields[] = {
      {"magnitude", &p.magnitude, 0.0, true, kMaxMagnitude, "above 0 and at most 100"},
      {"anticipation", &p.anticipation, 0.0, false, kMaxRate, "a rate in 1/s from 0 to 1000"},
      {"carryover", &p.carryover, 0.0, false, kMaxRate, "a rate in 1/s from 0 to 1000"},
      {"exponent", &p.exponent, 0.0, true, kMaxExponent, "above 0 and at most 4"},
  };
  for (const Field& f : fields) {
    if (!g_key_file_has_key(kf, group.c_str(), f.key, nullptr)) {
      if (required)
        throw Error("The dominance data lacks field '" + std::string(f.key) + "'; give it " + f.rule + ".",
                    where + " field " + f.key);
      continue;
    }
    GError* error = nullptr;
    const double v = g_key_file_get_double(kf, group.c_str(), f.key, &error);
    if (error)
      throw Error(
          "The dominance field '" + std::string(f.key) + "' is not a number (" + takeError(error) + ").",
          where + " field " + f.key);
    const bool ok = std::isfinite(v) && (f.loOpen ? v > f.lo : v >= f.lo) && v <= f.hi;
    if (!ok)
      throw Error("The dominance field '" + std::string(f.key) + "' is " + std::to_string(v) +
                      "; it must be " + f.rule + ".",
                  where + " field " + f.key);
    *f.value = v;
  }
  for (const char* key : {"must-reach", "hold"}) {
    if (!g_key_file_has_key(kf, group.c_str(), key, nullptr)) continue;
    GError* error = nullptr;
    const gboolean b = g_key_file_get_boolean(kf, group.c_str(), key, &error);
    if (error)
      throw Error("The dominance field '" + std::string(key) + "' must be true or false (" + takeError(error) +
                      ").",
                  where + " field " + key);
    (std::string(key) == "hold" ? p.hold : p.must_reach) = b;
  }
  StrvPtr keys(g_key_file_get_keys(kf, group.c_str(), nullptr, nullptr));
  static const std::set<std::string> known{"phones",   "magnitude",  "anticipation", "carryover",
                                           "exponent", "must-reach", "hold"};
  for (gchar** k = keys.get(); k && *k; ++k)
    if (!known.count(*k))
      throw Error("Unknown dominance field '" + std::string(*k) +
                      "'; the fields are phones, magnitude, anticipation, carryover, exponent, must-reach, hold.",
                  where + " field " + *k);
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void addTarget(std::vector<CoarticulationTarget>& out, int viseme, int phone, int64_t a, int64_t b,
               const DominanceParams& p) {
  CoarticulationTarget t;
  t.viseme = viseme;
  t.phone = phone;
  t.start_ns = a;
  t.end_ns = b;
  t.centre_ns = a + (b - a) / 2;
  t.params = p;
  out.push_back(t);
}

std::vector<WeightedViseme> normalised(std::vector<WeightedViseme> w, size_t limit) {
  return normaliseBlend(std::move(w), limit);
}

void addWeight(std::vector<WeightedViseme>& w, int viseme, double weight) { addToBlend(w, viseme, weight); }

}  // namespace

double DominanceParams::dominance(int64_t tau_ns) const {
  const double rate = tau_ns < 0 ? anticipation : carryover;
  const double x = rate * std::fabs(double(tau_ns)) * 1e-9;
  return magnitude * std::exp(-std::pow(x, exponent));
}

DominanceTable DominanceTable::load(const std::string& path, const PhoneMap& map) {
  gchar* contents = nullptr;
  gsize length = 0;
  GError* error = nullptr;
  if (!g_file_get_contents(path.c_str(), &contents, &length, &error))
    throw Error("Cannot read the dominance data (" + takeError(error) + "); check the path.", path);
  const std::string text(contents, length);
  g_free(contents);
  return parse(text, path, map);
}

DominanceTable DominanceTable::parse(const std::string& text, const std::string& source,
                                     const PhoneMap& map) {
  KeyFilePtr kf(g_key_file_new());
  GError* error = nullptr;
  if (!g_key_file_load_from_data(kf.get(), text.data(), text.size(), G_KEY_FILE_NONE, &error))
    throw Error("The dominance data is not a key file (" + takeError(error) + ").", source);
  DominanceTable table;
  table.source_ = source;
  {
    error = nullptr;
    const int version = g_key_file_get_integer(kf.get(), "dominance", "version", &error);
    if (error)
      throw Error("The dominance data needs [dominance] version=" + std::to_string(kVersion) + " (" +
                      takeError(error) + ").",
                  source + ": [dominance] field version");
    if (version != kVersion)
      throw Error("Unknown dominance data version " + std::to_string(version) +
                      "; this build reads version " + std::to_string(kVersion) + ".",
                  source + ": [dominance] field version");
    gchar* set = g_key_file_get_string(kf.get(), "dominance", "phone-set", nullptr);
    const std::string phoneSet = set ? set : "";
    g_free(set);
    if (phoneSet != map.phoneSet())
      throw Error("The dominance data is for phone set '" + phoneSet + "' but the phone map is for '" +
                      map.phoneSet() + "'; use the dominance file beside the map.",
                  source + ": [dominance] field phone-set");
  }
  bool haveDefault = false;
  std::map<std::string, std::string> classOf;  // phone -> class, for duplicates
  StrvPtr groups(g_key_file_get_groups(kf.get(), nullptr));
  // Classes first, then phone overrides (which start from their class).
  for (int pass = 0; pass < 2; ++pass) {
    for (gchar** g = groups.get(); *g; ++g) {
      const std::string group = *g;
      if (group == "dominance") continue;
      if (pass == 0 && startsWith(group, kClassPrefix)) {
        DominanceParams p;
        p.name = group.substr(sizeof(kClassPrefix) - 1);
        if (p.name == "default") {
          readParams(kf.get(), group, source + ": [" + group + "]", true, p);
          if (p.must_reach)
            throw Error("The default class cannot be must-reach.",
                        source + ": [" + group + "] field must-reach");
          table.fallback_ = p;
          haveDefault = true;
          continue;
        }
        gchar* list = g_key_file_get_string(kf.get(), group.c_str(), "phones", nullptr);
        const std::vector<std::string> phones = splitList(list ? list : "");
        g_free(list);
        if (phones.empty())
          throw Error("A dominance class needs its phones (phones=a;b;...).",
                      source + ": [" + group + "] field phones");
        readParams(kf.get(), group, source + ": [" + group + "] (phones " + joined(phones) + ")", true, p);
        for (const std::string& ph : phones) {
          if (!map.targets(ph))
            throw Error("The dominance data names phone '" + ph + "', which the phone map for '" +
                            map.phoneSet() + "' lacks; remove it or add it to the map.",
                        source + ": [" + group + "] phone " + ph + " field phones");
          const auto [it, fresh] = classOf.emplace(ph, p.name);
          if (!fresh)
            throw Error("Phone '" + ph + "' is in two dominance classes ('" + it->second + "' and '" +
                            p.name + "'); keep it in one.",
                        source + ": [" + group + "] phone " + ph + " field phones");
          table.phones_[ph] = p;
        }
      } else if (pass == 1 && startsWith(group, kPhonePrefix)) {
        const std::string ph = group.substr(sizeof(kPhonePrefix) - 1);
        if (!map.targets(ph))
          throw Error("The dominance data overrides phone '" + ph + "', which the phone map lacks.",
                      source + ": [" + group + "]");
        if (g_key_file_has_key(kf.get(), group.c_str(), "phones", nullptr))
          throw Error("A phone override takes no phones field.",
                      source + ": [" + group + "] phone " + ph + " field phones");
        auto it = table.phones_.find(ph);
        DominanceParams p = it != table.phones_.end() ? it->second : table.fallback_;
        p.name = "phone " + ph;
        readParams(kf.get(), group, source + ": [" + group + "] phone " + ph, false, p);
        table.phones_[ph] = p;
      } else if (pass == 0 && !startsWith(group, kClassPrefix) && !startsWith(group, kPhonePrefix)) {
        throw Error("Unknown section [" + group +
                        "]; the dominance data has [dominance], [class:NAME] and [phone:NAME].",
                    source + ": [" + group + "]");
      }
    }
    if (pass == 0 && !haveDefault)
      throw Error("The dominance data needs a [class:default] for phones in no class.",
                  source + ": [class:default]");
  }
  return table;
}

const DominanceParams* DominanceTable::find(const std::string& phone) const {
  const auto it = phones_.find(phone);
  return it == phones_.end() ? nullptr : &it->second;
}

std::string dominancePath(const std::string& name) { return dataDir() + "/phonemaps/" + name + ".dominance"; }

Coarticulation::Coarticulation(const UtteranceTimeline& u, const PhoneMap& map, const DominanceTable& table) {
  std::set<std::string> warned;
  for (size_t i = 0; i < u.phones.size(); ++i) {
    const TimedPhone& ph = u.phones[i];
    const std::vector<int>* visemes = map.targets(ph.name);
    if (!visemes)
      throw Error("Phone '" + ph.name + "' is not in the phone map for '" + map.phoneSet() +
                      "'; check the timeline (checkTimeline()) first.",
                  "phone " + std::to_string(i));
    const DominanceParams* p = table.find(ph.name);
    if (!p) {
      p = &table.fallback();
      if (warned.insert(ph.name).second)
        warnings_.push_back("phone '" + ph.name + "' has no dominance entry in " + table.source() +
                            "; it takes [class:default]");
    }
    if (visemes->size() == 1) {
      addTarget(targets_, (*visemes)[0], int(i), ph.start_ns, ph.end_ns, *p);
    } else {
      // A diphthong: each nucleus is the target of its half (as viseme_targets.cc).
      const int64_t mid = ph.start_ns + (ph.end_ns - ph.start_ns) / 2;
      addTarget(targets_, (*visemes)[0], int(i), ph.start_ns, mid, *p);
      addTarget(targets_, (*visemes)[1], int(i), mid, ph.end_ns, *p);
    }
  }
}

std::vector<WeightedViseme> Coarticulation::at(int64_t t) const {
  // A must-reach target whose phone holds t silences the others, by how near
  // t is to its centre: 1 at the centre, 0 at its phone's edges.
  const CoarticulationTarget* reach = nullptr;
  double silence = 0;
  for (const CoarticulationTarget& c : targets_) {
    if (!c.params.must_reach || t < c.start_ns || t > c.end_ns) continue;
    const int64_t half = t < c.centre_ns ? c.centre_ns - c.start_ns : c.end_ns - c.centre_ns;
    const double s = t == c.centre_ns ? 1.0
                     : half > 0       ? 1.0 - double(std::llabs(t - c.centre_ns)) / double(half)
                                      : 0.0;
    if (!reach || s > silence) {
      reach = &c;
      silence = s;
    }
  }
  std::vector<WeightedViseme> w;
  for (const CoarticulationTarget& c : targets_) {
    // A held target (silence) is at its peak throughout its phone and decays
    // from the phone's edges; the others from their centre.
    const int64_t tau = !c.params.hold        ? t - c.centre_ns
                        : t < c.start_ns      ? t - c.start_ns
                        : t > c.end_ns        ? t - c.end_ns
                                              : 0;
    double d = c.params.dominance(tau);
    if (reach && &c != reach) d *= 1.0 - silence;
    if (d > 0) addWeight(w, c.viseme, d);
  }
  if (w.empty()) {
    // Every dominance underflowed (far from all targets): the nearest one.
    const CoarticulationTarget* near = &targets_.front();
    for (const CoarticulationTarget& c : targets_)
      if (std::llabs(t - c.centre_ns) < std::llabs(t - near->centre_ns)) near = &c;
    return {{near->viseme, 1.0}};
  }
  return normalised(std::move(w), kMaxVisemes);
}

std::vector<WeightedViseme> Coarticulation::atFrame(int64_t t, int64_t half) const {
  const CoarticulationTarget* best = nullptr;
  for (const CoarticulationTarget& c : targets_) {
    if (!c.params.must_reach || c.centre_ns < t - half || c.centre_ns >= t + half) continue;
    if (!best || std::llabs(c.centre_ns - t) < std::llabs(best->centre_ns - t)) best = &c;
  }
  return at(best ? best->centre_ns : t);
}

std::vector<WeightedViseme> Coarticulation::pairwiseAt(int64_t t) const {
  if (t <= targets_.front().centre_ns) return {{targets_.front().viseme, 1.0}};
  if (t >= targets_.back().centre_ns) return {{targets_.back().viseme, 1.0}};
  size_t i = 0;
  while (i + 1 < targets_.size() && targets_[i + 1].centre_ns <= t) ++i;
  const CoarticulationTarget &a = targets_[i], &b = targets_[i + 1];
  const double alpha = double(t - a.centre_ns) / double(b.centre_ns - a.centre_ns);
  std::vector<WeightedViseme> w;
  addWeight(w, a.viseme, 1.0 - alpha);
  addWeight(w, b.viseme, alpha);
  return normalised(std::move(w), kMaxVisemes);
}

std::vector<int64_t> Coarticulation::mustReachTimes() const {
  std::vector<int64_t> out;
  for (const CoarticulationTarget& c : targets_)
    if (c.params.must_reach) out.push_back(c.centre_ns);
  return out;
}

}  // namespace miketalk
