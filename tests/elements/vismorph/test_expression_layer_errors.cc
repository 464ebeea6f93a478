// SPDX-License-Identifier: LGPL-2.1-or-later
// vismorph with a model whose expression layers cannot be prepared. The
// living face's compositor is made on a thread of its own while the element
// starts (a std::shared_future, gst/vismorph.cc's loadModel), after the
// loader has checked every file's checksum and PNG header: a layer whose
// pixels do not decode fails there, and the face's render thread meets the
// failure at its first frame not at rest. vismorph must say so on the bus,
// naming the layer and what to do, and stop, with neither a hang nor a
// crash, naming the model's folder, once (expectOnly below; docs/vismorph.md,
// "Errors").
// (Part of test_vismorph.)
#include <glib/gstdio.h>
#include <gst/gst.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string>
#include <utility>
#include <vector>

#include "model/face_model.h"
#include "model/model_builder.h"
#include "model/model_files.h"
#include "test_face_model.h"
#include "vismorph_harness.h"

namespace miketalk::test {
namespace {

std::string readBytes(const std::string& path) {
  gchar* data = nullptr;
  gsize size = 0;
  if (!g_file_get_contents(path.c_str(), &data, &size, nullptr)) return {};
  std::string bytes(data, size);
  g_free(data);
  return bytes;
}

bool writeBytes(const std::string& path, const std::string& bytes) {
  return g_file_set_contents(path.c_str(), bytes.data(), static_cast<gssize>(bytes.size()), nullptr);
}

// TestFaceModel's visemes built into a model with one expression layer,
// `blink` (the rest face with a dark bar over the eyes, its mask a box in
// the upper half, away from the mouth), through miketalk-model build's
// builder, in a new temporary folder `root` (the model in root/model).
struct ModelWithABlink {
  ModelWithABlink() {
    gchar* tmp = g_dir_make_tmp("vismorph-expressions-XXXXXX", nullptr);
    root = tmp != nullptr ? tmp : "";
    g_free(tmp);
    const TestFaceModel face(radioMap());
    std::vector<VisemeImage> images;
    for (size_t v = 0; v < face.visemes().size(); ++v) {
      const std::string path = root + "/viseme-" + std::to_string(v) + ".png";
      cv::imwrite(path, face.image(static_cast<int>(v)));
      images.push_back({face.visemes()[v], path});
    }
    const std::string expressions = root + "/expressions";
    g_mkdir(expressions.c_str(), 0755);
    cv::Mat blink = face.image(face.visemeIndex("#")).clone();
    cv::rectangle(blink, cv::Rect(22, 8, 20, 4), cv::Scalar(40, 40, 40), cv::FILLED);
    cv::imwrite(expressions + "/blink.png", blink);
    cv::Mat mask(blink.size(), CV_8U, cv::Scalar(0));
    mask(cv::Rect(20, 6, 24, 8)).setTo(255);
    cv::imwrite(expressions + "/blink-mask.png", mask);
    BuildSettings s;
    s.threads = 1;
    s.expressions_dir = expressions;
    s.warning = [](const std::string&) {};
    dir = root + "/model";
    buildModel(images, MIKETALK_TEST_PHONEMAP, {}, s, dir);
  }
  ~ModelWithABlink() {
    removeModelDirectory(dir);
    removeModelDirectory(root + "/expressions");
    removeModelDirectory(root);
  }
  // Eight bytes of the model's `file` from `at` (negative: from its end)
  // overwritten, and the manifest's checksum of the file made to match: the
  // loader's checks pass (checksums, PNG headers, the flow database's
  // index), what is damaged shows when it is decoded.
  bool damage(const std::string& file, long at) {
    const std::string path = dir + "/" + file;
    std::string bytes = readBytes(path);
    const size_t from = at >= 0 ? static_cast<size_t>(at) : bytes.size() - static_cast<size_t>(-at);
    if (bytes.size() < 16 || from + 8 > bytes.size()) return false;
    const std::string before = sha256Hex(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    for (size_t k = from; k < from + 8; ++k) bytes[k] = static_cast<char>(bytes[k] ^ 0x5a);
    const std::string after = sha256Hex(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    std::string manifest = readBytes(dir + "/" + kManifestName);
    const size_t sum = manifest.find(before);
    if (sum == std::string::npos) return false;
    manifest.replace(sum, before.size(), after);
    return writeBytes(path, bytes) && writeBytes(dir + "/" + kManifestName, manifest);
  }
  // Where the mask's compressed pixels start: past its IDAT chunk's type and
  // the zlib header. Damaged there, libpng fails either inflating them (the
  // block type or lengths no longer make sense) or, if they still inflate,
  // at the chunk's CRC: an error either way, whatever zlib wrote the file.
  long maskPixels() const {
    const size_t idat = readBytes(dir + "/expr-blink-mask.png").find("IDAT");
    return idat == std::string::npos ? -1 : static_cast<long>(idat) + 6;
  }
  std::string root, dir;
};

// The first error vismorph posts, waiting for it (the test's timeout bounds a
// vismorph that never posts one).
std::string firstError(GstElement* element, std::string* debug) {
  GstBus* bus = gst_element_get_bus(element);
  GstMessage* m = gst_bus_timed_pop_filtered(bus, GST_CLOCK_TIME_NONE, GST_MESSAGE_ERROR);
  gst_object_unref(bus);
  GError* e = nullptr;
  gchar* d = nullptr;
  gst_message_parse_error(m, &e, &d);
  const std::string text = e->message;
  *debug = d != nullptr ? d : "";
  g_error_free(e);
  g_free(d);
  gst_message_unref(m);
  return text;
}

// What vismorph posts with the damaged model: every error (text, debug), in
// order, once it has posted the first (the pushes, EOS and NULL must not hang).
std::vector<std::pair<std::string, std::string>> errorsWith(const std::string& dir) {
  // The loader checks the files, not the pixels: the model loads.
  const std::shared_ptr<const FaceModel> model = FaceModel::load(dir);
  EXPECT_NE(model, nullptr);
  if (model == nullptr) return {};
  // head-motion: the face is not at rest from the first frames on, so the
  // face's render thread needs the compositor at once.
  VisMorphHarness h(model, "video/x-raw, format=BGR", true, {{"head-motion", "1.0"}, {"seed", "3"}});
  EXPECT_TRUE(h.play());
  EXPECT_TRUE(h.pushStreamHeader());
  GstClockTime at = 0;
  // Once the error is posted the pushes may return an error: not the point here.
  h.speak(helloWorld(1), at);
  h.speak(helloWorld(2), at);
  h.pushEos();
  std::string debug;
  std::vector<std::pair<std::string, std::string>> errors;
  errors.emplace_back(firstError(h.element(), &debug), debug);
  const BusMessages more = h.messages();
  for (size_t k = 0; k < more.errors.size(); ++k) errors.emplace_back(more.errors[k], more.error_debug[k]);
  return errors;
}

// vismorph's error is posted once, first, from the face's render thread,
// `expected` from `prefix` to `suffix`; the only other error allowed is the
// pad task's when the failed render stopped it (GStreamer's "Internal data
// stream error."). Before the error was posted once, every frame in flight
// posted its own: 1 to 6 in 60 runs (--gtest_repeat=30 --gtest_shuffle).
void expectOnly(const std::vector<std::pair<std::string, std::string>>& errors, const std::string& prefix,
                const std::string& suffix) {
  ASSERT_FALSE(errors.empty());
  for (size_t k = 0; k < errors.size(); ++k) {
    const std::string& e = errors[k].first;
    const std::string& debug = errors[k].second;
    if (k > 0) {
      EXPECT_EQ(e, "Internal data stream error.")
          << "error " << k << " (vismorph's must be posted once): " << debug;
      EXPECT_NE(debug.find("streaming stopped, reason error"), std::string::npos) << debug;
      continue;
    }
    EXPECT_NE(debug.find("the expression compositor"), std::string::npos) << debug;
    EXPECT_EQ(e.substr(0, prefix.size()), prefix);
    EXPECT_GE(e.size(), prefix.size() + suffix.size()) << e;
    if (e.size() >= suffix.size()) EXPECT_EQ(e.substr(e.size() - suffix.size()), suffix) << e;
  }
}

// What vismorph says first, naming the model's folder.
std::string prefixFor(const std::string& dir) {
  return "vismorph could not prepare the living face's layers of the face model in " + dir + ": ";
}

}  // namespace

// The mask's pixels do not decode. libpng's own words for the damage depend
// on the zlib and libpng that wrote and read the file, so they are not
// pinned: what is is the layer, the file's kind and what to do.
TEST(ExpressionLayerErrors, AMaskThatDoesNotDecodeStopsTheStreamSayingWhichAndWhatToDo) {
  ModelWithABlink m;
  const long pixels = m.maskPixels();
  ASSERT_GT(pixels, 0);
  ASSERT_TRUE(m.damage("expr-blink-mask.png", pixels));
  expectOnly(errorsWith(m.dir),
             prefixFor(m.dir) + "expression mask of 'blink' cannot be decoded as a PNG (libpng: ",
             "); rebuild the model");
}

// A flow of the layer's whose bytes changed (the database's own checksum of
// each flow): the last flow stored, the blink's back to the rest face.
TEST(ExpressionLayerErrors, AFlowThatFailsItsChecksumStopsTheStreamSayingWhichAndWhatToDo) {
  ModelWithABlink m;
  ASSERT_TRUE(m.damage("expressions.mtfdb", -16));
  const std::string expected =
      prefixFor(m.dir) +
      "flow database is corrupt: the flow from 'blink' to '#' fails its SHA-256 check; "
      "rebuild the model with miketalk-model build";
  expectOnly(errorsWith(m.dir), expected, "");
}

}  // namespace miketalk::test
