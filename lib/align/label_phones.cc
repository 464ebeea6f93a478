// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/label_phones.h"

#include <algorithm>
#include <map>

#include "phones/phone_map.h"

namespace miketalk {

namespace {

bool isRadioPhone(const std::string& p) {
  const auto& all = PhoneMap::radioPhones();
  return std::find(all.begin(), all.end(), p) != all.end();
}

// Silences and non-speech marks of the common aligners (MFA, HTK, TIMIT,
// Gentle, Festival).
const std::map<std::string, std::string>& silenceNames() {
  static const std::map<std::string, std::string> names = {
      {"", "pau"},      {"sil", "pau"},   {"sp", "pau"},  {"spn", "pau"},
      {"<sil>", "pau"}, {"<eps>", "pau"}, {"h#", "pau"},  {"pau", "pau"},
      {"#", "pau"},     {"_", "pau"},     {"epi", "pau"}, {"brth", "brth"},
      {"<unk>", "pau"}, {"noise", "pau"}, {"nsn", "pau"}, {"laugh", "pau"},
  };
  return names;
}

// TIMIT's phones that radio lacks.
const std::map<std::string, std::string>& timitNames() {
  static const std::map<std::string, std::string> names = {
      {"bcl", "b"}, {"dcl", "d"}, {"gcl", "g"},  {"pcl", "p"},  {"tcl", "t"}, {"kcl", "k"},
      {"ix", "ih"}, {"ux", "uw"}, {"axh", "ax"}, {"eng", "ng"}, {"q", "t"},
  };
  return names;
}

// IPA as Montreal Forced Aligner's english_us_mfa / english_mfa write it.
const std::map<std::string, std::string>& ipaNames() {
  static const std::map<std::string, std::string> names = {
      {"p", "p"},   {"pʰ", "p"},  {"b", "b"},   {"t", "t"},   {"tʰ", "t"},  {"d", "d"},   {"k", "k"},
      {"kʰ", "k"},  {"c", "k"},   {"cʰ", "k"},  {"ɡ", "g"},   {"g", "g"},   {"ɟ", "g"},   {"ʔ", "t"},
      {"tʃ", "ch"}, {"t͡ʃ", "ch"}, {"dʒ", "jh"}, {"d͡ʒ", "jh"}, {"f", "f"},   {"v", "v"},   {"θ", "th"},
      {"ð", "dh"},  {"s", "s"},   {"z", "z"},   {"ʃ", "sh"},  {"ʒ", "zh"},  {"h", "hh"},  {"ç", "hh"},
      {"m", "m"},   {"m̩", "em"},  {"n", "n"},   {"n̩", "en"},  {"ŋ", "ng"},  {"ɲ", "n"},   {"l", "l"},
      {"ɫ", "l"},   {"ɫ̩", "el"},  {"l̩", "el"},  {"ɹ", "r"},   {"r", "r"},   {"w", "w"},   {"j", "y"},
      {"ɾ", "dx"},  {"ɾ̃", "dx"},  {"i", "iy"},  {"iː", "iy"}, {"ɪ", "ih"},  {"e", "ey"},  {"eː", "ey"},
      {"eɪ", "ey"}, {"ej", "ey"}, {"ɛ", "eh"},  {"ɛː", "eh"}, {"æ", "ae"},  {"a", "aa"},  {"aː", "aa"},
      {"ɑ", "aa"},  {"ɑː", "aa"}, {"ɒ", "aa"},  {"ɒː", "aa"}, {"ɔ", "ao"},  {"ɔː", "ao"}, {"o", "ow"},
      {"oː", "ow"}, {"oʊ", "ow"}, {"ow", "ow"}, {"əʊ", "ow"}, {"ʊ", "uh"},  {"u", "uw"},  {"uː", "uw"},
      {"ʉ", "uw"},  {"ʉː", "uw"}, {"ə", "ax"},  {"ɐ", "ah"},  {"ʌ", "ah"},  {"ɚ", "axr"}, {"ɝ", "er"},
      {"ɜ", "er"},  {"ɜː", "er"}, {"aɪ", "ay"}, {"aj", "ay"}, {"aʊ", "aw"}, {"aw", "aw"}, {"ɔɪ", "oy"},
      {"ɔj", "oy"},
  };
  return names;
}

}  // namespace

std::string radioPhoneForLabel(const std::string& label) {
  auto s = silenceNames().find(label);
  if (s != silenceNames().end()) return s->second;
  auto ipa = ipaNames().find(label);
  if (ipa != ipaNames().end()) return ipa->second;
  // ARPAbet: case-insensitive, lexical stress digits dropped.
  std::string p = label;
  std::transform(p.begin(), p.end(), p.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!p.empty() && p.back() >= '0' && p.back() <= '2' && p.size() > 1) p.pop_back();
  s = silenceNames().find(p);
  if (s != silenceNames().end()) return s->second;
  auto t = timitNames().find(p);
  if (t != timitNames().end()) return t->second;
  if (isRadioPhone(p)) return p;
  return {};
}

std::string radioPhoneForPollyViseme(const std::string& viseme) {
  // Amazon Polly's English viseme set (Developer Guide, phoneme and viseme tables).
  static const std::map<std::string, std::string> names = {
      {"p", "p"},  {"f", "f"},  {"T", "th"}, {"t", "t"},  {"s", "s"},  {"S", "sh"},
      {"r", "r"},  {"k", "k"},  {"l", "l"},  {"i", "iy"}, {"u", "uw"}, {"@", "ax"},
      {"a", "aa"}, {"e", "eh"}, {"E", "er"}, {"o", "ow"}, {"O", "ao"}, {"sil", "pau"},
  };
  auto it = names.find(viseme);
  return it == names.end() ? std::string() : it->second;
}

std::string radioPhoneForAzureViseme(long id) {
  // Azure Speech viseme IDs (the SAPI SPVISEMES classes): each ID's first
  // English phone.
  static const char* const phones[] = {
      "pau",  // 0 silence
      "ah",   // 1 ae ax ah
      "aa",   // 2 aa
      "ao",   // 3 ao
      "eh",   // 4 ey eh uh
      "er",   // 5 er
      "iy",   // 6 y iy ih ix
      "uw",   // 7 w uw
      "ow",   // 8 ow
      "aw",   // 9 aw
      "oy",   // 10 oy
      "ay",   // 11 ay
      "hh",   // 12 h
      "r",    // 13 r
      "l",    // 14 l
      "s",    // 15 s z
      "sh",   // 16 sh ch jh zh
      "th",   // 17 th dh
      "f",    // 18 f v
      "t",    // 19 d t n
      "k",    // 20 k g ng
      "p",    // 21 p b m
  };
  if (id < 0 || id > 21) return {};
  return phones[id];
}

std::string radioPhoneForRhubarbShape(const std::string& shape) {
  // Rhubarb Lip Sync's mouth shapes (its README): A closed (P B M), B
  // slightly open with clenched teeth (most consonants, EE), C open (EH AE),
  // D wide open (AA), E slightly rounded (AO ER), F puckered (UW OW W), G
  // teeth on lip (F V), H tongue raised (long L), X idle.
  static const std::map<std::string, std::string> names = {
      {"A", "p"},  {"B", "t"}, {"C", "eh"}, {"D", "aa"},  {"E", "ao"},
      {"F", "uw"}, {"G", "f"}, {"H", "l"},  {"X", "pau"},
  };
  auto it = names.find(shape);
  return it == names.end() ? std::string() : it->second;
}

}  // namespace miketalk
