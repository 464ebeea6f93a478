// SPDX-License-Identifier: LGPL-2.1-or-later
#include "align/dtw_features.h"

#include <sphinxbase/cmd_ln.h>
#include <sphinxbase/ckd_alloc.h>
#include <sphinxbase/err.h>
#include <sphinxbase/fe.h>

#include <algorithm>
#include <string>
#include <vector>

#include "common/error.h"

namespace miketalk {

namespace {

constexpr int kCepstra = 13;
// c0 is the frame's log energy: loudness differs between a recording and a
// rendering far more than the spectral shape does, so it counts a quarter.
constexpr float kEnergyWeight = 0.25f;

int fftSize(int rate, double window_seconds) {
  int n = 256;
  while (n < rate * window_seconds) n *= 2;
  return n;
}

}  // namespace

double dtwUpperHz(int rate_a, int rate_b) { return std::min(6855.4976, 0.45 * std::min(rate_a, rate_b)); }

FeatureFrames dtwFeatures(const int16_t* samples, int64_t count, int sample_rate, double upper_hz,
                          const DtwFeatureGeometry& geometry) {
  err_set_logfp(nullptr);
  const std::string rate = std::to_string(sample_rate), frate = std::to_string(geometry.frame_rate),
                    nfft = std::to_string(fftSize(sample_rate, geometry.window_seconds)),
                    upper = std::to_string(upper_hz), wlen = std::to_string(geometry.window_seconds);
  cmd_ln_t* config = cmd_ln_init(nullptr, fe_get_args(), TRUE, "-samprate", rate.c_str(), "-frate",
                                 frate.c_str(), "-wlen", wlen.c_str(), "-nfft", nfft.c_str(), "-upperf",
                                 upper.c_str(), "-ncep", std::to_string(kCepstra).c_str(),
                                 // No spectral subtraction and no VAD: the
                                 // VAD drops frames (every later time moves).
                                 "-remove_noise", "no", "-remove_silence", "no", "-dither", "no", nullptr);
  if (config == nullptr) throw Error("PocketSphinx's front end refused its settings at " + rate + " Hz");
  fe_t* fe = fe_init_auto_r(config);
  if (fe == nullptr) {
    cmd_ln_free_r(config);
    throw Error("PocketSphinx's front end could not start at " + rate + " Hz");
  }
  const int dims = fe_get_output_size(fe);
  int32 frames = 0;
  const int16* p = samples;
  size_t left = static_cast<size_t>(count);
  fe_start_utt(fe);
  fe_process_frames(fe, nullptr, &left, nullptr, &frames, nullptr);  // how many frames this gives
  mfcc_t** cep = static_cast<mfcc_t**>(ckd_calloc_2d(static_cast<size_t>(frames) + 1, dims, sizeof(mfcc_t)));
  int32 got = frames;
  left = static_cast<size_t>(count);
  fe_process_frames(fe, &p, &left, cep, &got, nullptr);
  int32 tail = 0;
  fe_end_utt(fe, cep[got], &tail);
  got += tail;
  std::vector<float> raw(static_cast<size_t>(got) * dims);
  for (int32 f = 0; f < got; ++f)
    for (int d = 0; d < dims; ++d) raw[static_cast<size_t>(f) * dims + d] = MFCC2FLOAT(cep[f][d]);
  ckd_free_2d(cep);
  fe_free(fe);
  cmd_ln_free_r(config);

  // Mean normalisation, the energy's weight, then first differences.
  std::vector<double> mean(static_cast<size_t>(dims), 0.0);
  for (int32 f = 0; f < got; ++f)
    for (int d = 0; d < dims; ++d) mean[d] += raw[static_cast<size_t>(f) * dims + d];
  for (auto& m : mean) m /= std::max<int32>(got, 1);
  for (int32 f = 0; f < got; ++f)
    for (int d = 0; d < dims; ++d) {
      float& v = raw[static_cast<size_t>(f) * dims + d];
      v = static_cast<float>(v - mean[d]) * (d == 0 ? kEnergyWeight : 1.0f);
    }
  FeatureFrames out;
  out.dims = 2 * dims;
  out.values.resize(static_cast<size_t>(got) * out.dims);
  for (int32 f = 0; f < got; ++f) {
    const int32 before = std::max(0, f - 1), after = std::min(got - 1, f + 1);
    for (int d = 0; d < dims; ++d) {
      out.values[static_cast<size_t>(f) * out.dims + d] = raw[static_cast<size_t>(f) * dims + d];
      out.values[static_cast<size_t>(f) * out.dims + dims + d] =
          raw[static_cast<size_t>(after) * dims + d] - raw[static_cast<size_t>(before) * dims + d];
    }
  }
  return out;
}

}  // namespace miketalk
