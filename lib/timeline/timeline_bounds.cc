// SPDX-License-Identifier: LGPL-2.1-or-later
#include "timeline/timeline_bounds.h"

namespace miketalk {

std::string timelineDemandProblem(const UtteranceTimeline& u) {
  if (u.sample_rate <= 0) return "its sample rate " + std::to_string(u.sample_rate) + " is not positive";
  const int64_t max_samples = kMaxUtteranceSeconds * u.sample_rate;
  if (u.samples > max_samples) {
    return "it claims " + std::to_string(u.samples) + " samples at " + std::to_string(u.sample_rate) +
           " Hz, more than the " + std::to_string(kMaxUtteranceSeconds) + " s (" +
           std::to_string(max_samples) +
           " samples) an utterance may last; split the speech into shorter utterances";
  }
  // phones <= 50 per second of audio (rounded up) + slack, in integers.
  const int64_t max_phones =
      (u.samples * kMaxPhonesPerSecond + u.sample_rate - 1) / u.sample_rate + kPhoneSlack;
  const int64_t phones = static_cast<int64_t>(u.phones.size());
  if (phones > max_phones) {
    return "it has " + std::to_string(phones) + " phones over " + std::to_string(u.samples) + " samples at " +
           std::to_string(u.sample_rate) + " Hz, more than the " + std::to_string(max_phones) +
           " (50 per second + " + std::to_string(kPhoneSlack) + ") that audio can carry";
  }
  const int64_t words = static_cast<int64_t>(u.words.size());
  if (words > max_phones) {
    return "it has " + std::to_string(words) + " words over " + std::to_string(u.samples) +
           " samples, more than the " + std::to_string(max_phones) + " that audio can carry";
  }
  return {};
}

std::string planDemandProblem(const FramePlan& plan, const UtteranceTimeline& u) {
  const int64_t max_out = kMaxOutputPerInput * u.samples + u.sample_rate;
  if (plan.output_samples > max_out) {
    return "its frame plan would lengthen " + std::to_string(u.samples) + " samples to " +
           std::to_string(plan.output_samples) + ", more than " + std::to_string(kMaxOutputPerInput) +
           " times the input plus one second";
  }
  return {};
}

}  // namespace miketalk
