// `motionedit render`: PNG filmstrips and GIF animations of one motion or of a
// source and an edit overlaid, decoded back with Cairo and giflib; argument
// and I/O errors.
#include <cairo.h>
#include <gif_lib.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/amass_npz.h"
#include "model/motion/skeleton.h"
#include "tests/formats_test_helpers.h"
#include "tests/cli_test_fixture.h"
#include "tests/test_util.h"

namespace motionedit {
namespace {

using motion::Skeleton;
using ::motionedit::testing::BinaryPath;
using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::RunCommand;
using ::motionedit::testing::WavyMotion;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// The colours of client/cli/motion_render.h (source grey-blue, edited orange)
// and of the ground line, as 8-bit RGB.
struct Rgb8 {
  int r, g, b;
};
constexpr Rgb8 kSource{74, 107, 158};
constexpr Rgb8 kEdited{245, 128, 23};
constexpr Rgb8 kGround{140, 140, 140};

bool Near(uint32_t rgb, const Rgb8& c, int tolerance = 10) {
  const int r = (rgb >> 16) & 0xff, g = (rgb >> 8) & 0xff, b = rgb & 0xff;
  return std::abs(r - c.r) <= tolerance && std::abs(g - c.g) <= tolerance &&
         std::abs(b - c.b) <= tolerance;
}

std::string Sample(const std::string& name) {
  return std::string(MOTIONEDIT_SOURCE_DIR) + "/assets/samples/" + name;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool Exists(const std::string& path) { return std::ifstream(path).good(); }

uint32_t BigEndian32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

int LittleEndian16(const std::string& bytes, size_t at) {
  return static_cast<unsigned char>(bytes[at]) | static_cast<unsigned char>(bytes[at + 1]) << 8;
}

// A decoded picture: 0xRRGGBB pixels, row-major.
struct Image {
  int width = 0, height = 0;
  std::vector<uint32_t> pixels;
  uint32_t At(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
  // Pixels near `colour` in the columns [x0, x1).
  int Count(const Rgb8& colour, int x0, int x1) const {
    int n = 0;
    for (int y = 0; y < height; ++y)
      for (int x = x0; x < x1; ++x) n += Near(At(x, y), colour);
    return n;
  }
  int Count(const Rgb8& colour) const { return Count(colour, 0, width); }
};

Image DecodePng(const std::string& path) {
  Image image;
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  if (cairo_surface_status(s) == CAIRO_STATUS_SUCCESS) {
    image.width = cairo_image_surface_get_width(s);
    image.height = cairo_image_surface_get_height(s);
    const unsigned char* data = cairo_image_surface_get_data(s);
    const int stride = cairo_image_surface_get_stride(s);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        image.pixels.push_back(
            reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride)[x] &
            0xffffff);
  }
  cairo_surface_destroy(s);
  return image;
}

// A decoded GIF: its logical screen, each frame as RGB and its delay.
struct Gif {
  bool ok = false;
  int width = 0, height = 0;
  std::vector<Image> frames;
  std::vector<int> delays_cs;
};

Gif DecodeGif(const std::string& path) {
  Gif gif;
  int error = 0;
  GifFileType* file = DGifOpenFileName(path.c_str(), &error);
  if (file == nullptr) return gif;
  if (DGifSlurp(file) == GIF_OK && file->SColorMap != nullptr) {
    gif.ok = true;
    gif.width = file->SWidth;
    gif.height = file->SHeight;
    for (int i = 0; i < file->ImageCount; ++i) {
      const SavedImage& saved = file->SavedImages[i];
      const ColorMapObject* map =
          saved.ImageDesc.ColorMap != nullptr ? saved.ImageDesc.ColorMap : file->SColorMap;
      Image frame;
      frame.width = saved.ImageDesc.Width;
      frame.height = saved.ImageDesc.Height;
      for (int p = 0; p < frame.width * frame.height; ++p) {
        const GifColorType& c = map->Colors[saved.RasterBits[p]];
        frame.pixels.push_back(static_cast<uint32_t>(c.Red) << 16 | c.Green << 8 | c.Blue);
      }
      gif.frames.push_back(std::move(frame));
      GraphicsControlBlock gcb;
      gif.delays_cs.push_back(DGifSavedExtensionToGCB(file, i, &gcb) == GIF_OK ? gcb.DelayTime
                                                                               : -1);
    }
  }
  DGifCloseFile(file, &error);
  return gif;
}

class RenderTest : public testing::CliFixture {
 protected:
  RenderTest() : CliFixture("render") {}
};

TEST_F(RenderTest, HelpDescribesRender) {
  EXPECT_EQ(RunCommand(BinaryPath("motionedit") + " help", &output_), 0);
  EXPECT_THAT(output_, HasSubstr("render"));
  EXPECT_EQ(RunCommand(BinaryPath("motionedit") + " help render", &output_), 0);
  EXPECT_THAT(output_, HasSubstr("--view"));
  EXPECT_THAT(output_, HasSubstr("--frames"));
  EXPECT_EQ(Run("--help"), 0);
  EXPECT_THAT(output_, HasSubstr(".gif"));
}

TEST_F(RenderTest, PngFilmstripHasKPanelsAndOnlyTheSourceColour) {
  ASSERT_EQ(Run(Sample("walk.npz") + " --out " + Path("walk.png") +
                " --frames 5 --width 120 --height 180"),
            0)
      << output_;
  const std::string bytes = ReadBytes(Path("walk.png"));
  ASSERT_GE(bytes.size(), 24u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(bytes.substr(12, 4), "IHDR");
  EXPECT_EQ(BigEndian32(bytes, 16), 5u * 120);
  EXPECT_EQ(BigEndian32(bytes, 20), 180u);

  const Image image = DecodePng(Path("walk.png"));
  ASSERT_EQ(image.width, 600);
  ASSERT_EQ(image.height, 180);
  for (int k = 0; k < 5; ++k)
    EXPECT_GT(image.Count(kSource, k * 120, (k + 1) * 120), 30) << "panel " << k;
  EXPECT_EQ(image.Count(kEdited), 0);
}

TEST_F(RenderTest, PngDefaultsToEightPanelsOf200x300) {
  ASSERT_EQ(Run(Sample("squat.npz") + " --out " + Path("squat.PNG")), 0) << output_;
  const Image image = DecodePng(Path("squat.PNG"));
  EXPECT_EQ(image.width, 8 * 200);
  EXPECT_EQ(image.height, 300);
  EXPECT_THAT(output_, HasSubstr("8 frames"));
}

TEST_F(RenderTest, PngOverlaysSourceAndEditInTwoColoursInEveryPanel) {
  // Different lengths: the 30-frame motion is sampled by normalised time.
  ASSERT_TRUE(
      motion::WriteAmassNpz(Path("short.npz"), WavyMotion(30, 30, /*seed=*/2), Skeleton::Default())
          .ok());
  ASSERT_EQ(Run(Sample("walk.npz") + " " + Path("short.npz") + " --out " + Path("both.png") +
                " --frames 4 --width 150 --height 200"),
            0)
      << output_;
  const Image image = DecodePng(Path("both.png"));
  ASSERT_EQ(image.width, 600);
  for (int k = 0; k < 4; ++k) {
    EXPECT_GT(image.Count(kSource, k * 150, (k + 1) * 150), 20) << "panel " << k;
    EXPECT_GT(image.Count(kEdited, k * 150, (k + 1) * 150), 20) << "panel " << k;
  }
}

// Every view keeps every figure inside its panel, away from the edges, and a
// fixed camera shows the walk moving: in the side view it walks to the right.
TEST_F(RenderTest, WholeMotionFitsInEachPanelWithAMargin) {
  for (const std::string view : {"side", "front", "top"}) {
    SCOPED_TRACE(view);
    const std::string out = Path(view + ".png");
    ASSERT_EQ(Run(Sample("walk.npz") + " " + Sample("squat.npz") + " --out " + out +
                  " --frames 6 --width 100 --height 160 --view " + view),
              0)
        << output_;
    const Image image = DecodePng(out);
    ASSERT_EQ(image.width, 600);
    std::vector<double> centroid_x(6, 0);
    for (int k = 0; k < 6; ++k) {
      int ink = 0, min_x = 1 << 30, max_x = -1, min_y = 1 << 30, max_y = -1;
      for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < 100; ++x) {
          const uint32_t p = image.At(k * 100 + x, y);
          if (!Near(p, kSource) && !Near(p, kEdited)) continue;
          ++ink, centroid_x[k] += x;
          min_x = std::min(min_x, x), max_x = std::max(max_x, x);
          min_y = std::min(min_y, y), max_y = std::max(max_y, y);
        }
      ASSERT_GT(ink, 10) << "panel " << k;
      centroid_x[k] /= ink;
      EXPECT_GE(min_x, 2) << "panel " << k;
      EXPECT_LE(max_x, 100 - 3) << "panel " << k;
      EXPECT_GE(min_y, 2) << "panel " << k;
      EXPECT_LE(max_y, image.height - 3) << "panel " << k;
    }
    if (view == "side") {
      EXPECT_GT(centroid_x[5], centroid_x[0] + 10);
    }
  }
}

TEST_F(RenderTest, SideAndFrontViewsDrawAGroundLineAndTheTopViewNone) {
  for (const std::string view : {"side", "front", "top"}) {
    SCOPED_TRACE(view);
    const std::string out = Path(view + ".png");
    ASSERT_EQ(Run(Sample("squat.npz") + " --out " + out + " --frames 2 --view " + view), 0)
        << output_;
    const Image image = DecodePng(out);
    ASSERT_EQ(image.width, 400);
    int ground_rows = 0;
    for (int y = 0; y < image.height; ++y) {
      int grey = 0;
      for (int x = 0; x < image.width; ++x) grey += Near(image.At(x, y), kGround, 20);
      ground_rows += grey > image.width / 2;
    }
    if (view == "top") {
      EXPECT_EQ(ground_rows, 0);
    } else {
      EXPECT_GE(ground_rows, 1);
    }
  }
}

TEST_F(RenderTest, ViewsDiffer) {
  ASSERT_EQ(Run(Sample("walk.npz") + " --out " + Path("side.png") + " --view side"), 0);
  ASSERT_EQ(Run(Sample("walk.npz") + " --out " + Path("front.png") + " --view front"), 0);
  const Image side = DecodePng(Path("side.png")), front = DecodePng(Path("front.png"));
  ASSERT_EQ(side.pixels.size(), front.pixels.size());
  ASSERT_FALSE(side.pixels.empty());
  EXPECT_NE(side.pixels, front.pixels);
}

TEST_F(RenderTest, GifHasOneFramePerSubsampledStepAndRealTimeDelays) {
  // walk.npz: 240 frames at 60 fps; at most 15 fps -> every 4th frame.
  ASSERT_EQ(Run(Sample("walk.npz") + " --out " + Path("walk.gif")), 0) << output_;
  const std::string bytes = ReadBytes(Path("walk.gif"));
  ASSERT_GE(bytes.size(), 13u);
  EXPECT_EQ(bytes.substr(0, 6), "GIF89a");
  EXPECT_EQ(LittleEndian16(bytes, 6), 200);
  EXPECT_EQ(LittleEndian16(bytes, 8), 300);
  EXPECT_THAT(bytes, HasSubstr("NETSCAPE2.0"));  // loops
  const Gif gif = DecodeGif(Path("walk.gif"));
  ASSERT_TRUE(gif.ok);
  EXPECT_EQ(gif.width, 200);
  EXPECT_EQ(gif.height, 300);
  ASSERT_EQ(gif.frames.size(), 60u);
  int total_cs = 0;
  for (int d : gif.delays_cs) {
    EXPECT_GE(d, 6);
    EXPECT_LE(d, 7);
    total_cs += d;
  }
  EXPECT_EQ(total_cs, 400);  // 240 frames at 60 fps = 4 s
  EXPECT_GT(gif.frames[0].Count(kSource), 30);
  EXPECT_EQ(gif.frames[0].Count(kEdited), 0);
  EXPECT_NE(gif.frames.front().pixels, gif.frames[30].pixels);  // it moves

  ASSERT_EQ(
      Run(Sample("walk.npz") + " --out " + Path("slow.gif") + " --fps 10 --width 64 --height 96"),
      0)
      << output_;
  const Gif slow = DecodeGif(Path("slow.gif"));
  ASSERT_TRUE(slow.ok);
  EXPECT_EQ(slow.width, 64);
  EXPECT_EQ(slow.height, 96);
  EXPECT_EQ(slow.frames.size(), 40u);  // every 6th frame
  for (int d : slow.delays_cs) EXPECT_EQ(d, 10);
}

TEST_F(RenderTest, GifOfTwoMotionsFollowsTheLongerAndShowsBothColours) {
  ASSERT_TRUE(
      motion::WriteAmassNpz(Path("a.npz"), WavyMotion(30, 30, /*seed=*/4), Skeleton::Default())
          .ok());
  ASSERT_TRUE(
      motion::WriteAmassNpz(Path("b.npz"), WavyMotion(45, 30, /*seed=*/5), Skeleton::Default())
          .ok());
  ASSERT_EQ(Run(Path("a.npz") + " " + Path("b.npz") + " --out " + Path("ab.gif")), 0) << output_;
  const Gif gif = DecodeGif(Path("ab.gif"));
  ASSERT_TRUE(gif.ok);
  // The longer motion (45 frames at 30 fps) sets the time line: every 2nd frame.
  EXPECT_EQ(gif.frames.size(), 23u);
  for (size_t i = 0; i < gif.frames.size(); ++i) {
    EXPECT_GT(gif.frames[i].Count(kSource), 10) << "frame " << i;
    EXPECT_GT(gif.frames[i].Count(kEdited), 10) << "frame " << i;
  }
}

TEST_F(RenderTest, FeaturesAndBvhInputsRender) {
  // Two different motions, so that the second does not hide the first.
  ASSERT_TRUE(
      motion::WriteAmassNpz(Path("a.npz"), WavyMotion(20, 30, /*seed=*/6), Skeleton::Default())
          .ok());
  ASSERT_TRUE(
      motion::WriteAmassNpz(Path("b.npz"), WavyMotion(20, 30, /*seed=*/7), Skeleton::Default())
          .ok());
  ASSERT_EQ(
      RunCommand(BinaryPath("motionedit") + " convert " + Path("a.npz") + " " + Path("in.npy"),
                 &output_),
      0)
      << output_;
  ASSERT_EQ(
      RunCommand(BinaryPath("motionedit") + " convert " + Path("b.npz") + " " + Path("in.bvh"),
                 &output_),
      0)
      << output_;
  ASSERT_EQ(
      Run(Path("in.npy") + " " + Path("in.bvh") + " --out " + Path("both.png") + " --frames 3"), 0)
      << output_;
  const Image image = DecodePng(Path("both.png"));
  EXPECT_EQ(image.width, 600);
  EXPECT_GT(image.Count(kSource), 30);
  EXPECT_GT(image.Count(kEdited), 30);
}

TEST_F(RenderTest, UsageErrorsAreOneLineWithExitCode2) {
  const std::string walk = Sample("walk.npz");
  struct Case {
    std::string args, mentions;
  };
  const std::vector<Case> cases = {
      {"", "input"},
      {"--out " + Path("x.png"), "input"},
      {walk + " " + walk + " " + walk + " --out " + Path("x.png"), "got 3"},
      {walk, "--out"},
      {walk + " --out " + Path("x.jpg"), ".jpg"},
      {walk + " --out " + Path("noext"), "no extension"},
      {walk + " --out " + Path("x.png") + " --frames 0", "--frames"},
      {walk + " --out " + Path("x.png") + " --frames 2.5", "--frames"},
      {walk + " --out " + Path("x.png") + " --frames abc", "--frames"},
      {walk + " --out " + Path("x.png") + " --frames 200 --width 200", "wider"},
      {walk + " --out " + Path("x.png") + " --width 0", "--width"},
      {walk + " --out " + Path("x.png") + " --height 99999", "--height"},
      {walk + " --out " + Path("x.png") + " --view diagonal", "diagonal"},
      {walk + " --out " + Path("x.png") + " --fps 10", "--fps"},
      {walk + " --out " + Path("x.gif") + " --frames 4", "--frames"},
      {walk + " --out " + Path("x.gif") + " --fps 0", "--fps"},
      {walk + " --out " + Path("x.gif") + " --fps 60", "--fps"},
      {walk + " --out " + Path("x.png") + " --bogus 1", "--bogus"},
      {Path("motion.txt") + " --out " + Path("x.png"), ".txt"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    EXPECT_EQ(Run(c.args), 2);
    ExpectOneLineError();
    EXPECT_THAT(output_, HasSubstr(c.mentions));
  }
  EXPECT_FALSE(Exists(Path("x.png")));
  EXPECT_FALSE(Exists(Path("x.gif")));
}

TEST_F(RenderTest, FailuresAreOneLineWithExitCode1) {
  EXPECT_EQ(Run(Path("missing.npz") + " --out " + Path("x.png")), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("missing.npz"));
  EXPECT_EQ(Run(Sample("walk.npz") + " " + Path("missing2.bvh") + " --out " + Path("x.gif")), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("missing2.bvh"));
  std::ofstream(Path("garbage.npz")) << "not a zip";
  EXPECT_EQ(Run(Path("garbage.npz") + " --out " + Path("x.png")), 1);
  ExpectOneLineError();
  EXPECT_FALSE(Exists(Path("x.png")));
  EXPECT_FALSE(Exists(Path("x.gif")));

  EXPECT_EQ(Run(Sample("walk.npz") + " --out /nonexistent/dir/x.png"), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("/nonexistent/dir/x.png"));
  EXPECT_EQ(Run(Sample("walk.npz") + " --out /nonexistent/dir/x.gif"), 1);
  ExpectOneLineError();
  EXPECT_THAT(output_, HasSubstr("/nonexistent/dir/x.gif"));
  EXPECT_EQ(
      Run(Sample("walk.npz") + " --out " + Path("x.png") + " --skeleton " + Path("nope.json")), 1);
  ExpectOneLineError();
}

}  // namespace
}  // namespace motionedit
