// AMASS-style .npz: column variants, frame-rate keys, errors, write, NumPy fixture.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/motion/amass_npz.h"
#include "model/motion/kinematics.h"
#include "model/io/npz.h"
#include "tests/formats_test_helpers.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

using ::motionedit::testing::HavePythonNumpy;
using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::RunPython;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// poses N x cols where column c of frame f is 0.001 * (f * 1000 + c).
io::NpyArray Poses(int64_t n, int64_t cols) {
  io::NpyArray a{{n, cols}, {}, ""};
  for (int64_t f = 0; f < n; ++f)
    for (int64_t c = 0; c < cols; ++c) a.data.push_back(0.001 * (f * 1000 + c) / 100.0);
  return a;
}

io::NpyArray Trans(int64_t n) {
  io::NpyArray a{{n, 3}, {}, ""};
  for (int64_t i = 0; i < n * 3; ++i) a.data.push_back(0.01 * i);
  return a;
}

io::NpzMember Member(const std::string& key, io::NpyArray a) { return {key, std::move(a)}; }

class AmassTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  absl::StatusOr<Motion> WriteAndRead(const std::vector<io::NpzMember>& members,
                                      const AmassReadOptions& options = {}) {
    const std::string path = dir_ + "/m.npz";
    if (absl::Status s = io::WriteNpz(path, members); !s.ok()) return s;
    return ReadAmassNpz(path, options);
  }
  std::string dir_;
};

TEST_F(AmassTest, ReadsEveryPoseWidthUsingTheFirst66Columns) {
  for (int cols : {66, 72, 156, 165}) {
    auto m = WriteAndRead({Member("poses", Poses(4, cols)), Member("trans", Trans(4)),
                           Member("mocap_framerate", io::NpyArray::Scalar(120))});
    ASSERT_TRUE(m.ok()) << cols << ": " << m.status();
    EXPECT_EQ(m->num_frames, 4);
    EXPECT_EQ(m->fps, 120);
    ASSERT_EQ(m->poses.size(), 4u * 66);
    const io::NpyArray p = Poses(4, cols);
    for (int f = 0; f < 4; ++f)
      for (int c = 0; c < 66; ++c) EXPECT_EQ(m->poses[f * 66 + c], p.data[f * cols + c]);
    EXPECT_EQ(m->trans, Trans(4).data);
  }
}

TEST_F(AmassTest, BothFrameRateKeysZeroDOrOneElement) {
  auto a = WriteAndRead({Member("poses", Poses(2, 66)), Member("trans", Trans(2)),
                         Member("mocap_frame_rate", io::NpyArray{{1}, {59.94}, ""})});
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_DOUBLE_EQ(a->fps, 59.94);
  auto b = WriteAndRead({Member("poses", Poses(2, 66)), Member("trans", Trans(2)),
                         Member("mocap_framerate", io::NpyArray::Scalar(250))});
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_DOUBLE_EQ(b->fps, 250);
}

TEST_F(AmassTest, MissingFrameRateIsAnErrorUnlessDefaulted) {
  const std::vector<io::NpzMember> members = {Member("poses", Poses(2, 66)), Member("trans", Trans(2))};
  auto a = WriteAndRead(members);
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("mocap_framerate"));
  AmassReadOptions options;
  options.default_fps = 30;
  auto b = WriteAndRead(members, options);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->fps, 30);
}

TEST_F(AmassTest, ErrorsNameTheProblem) {
  const io::NpzMember fps = Member("mocap_framerate", io::NpyArray::Scalar(30));
  auto no_trans = WriteAndRead({Member("poses", Poses(2, 66)), fps});
  ASSERT_FALSE(no_trans.ok());
  EXPECT_THAT(no_trans.status().message(), HasSubstr("missing key 'trans'"));
  EXPECT_THAT(no_trans.status().message(), HasSubstr("m.npz"));

  auto no_poses = WriteAndRead({Member("trans", Trans(2)), fps});
  ASSERT_FALSE(no_poses.ok());
  EXPECT_THAT(no_poses.status().message(), HasSubstr("'poses'"));

  auto seventy = WriteAndRead({Member("poses", Poses(2, 70)), Member("trans", Trans(2)), fps});
  ASSERT_FALSE(seventy.ok());
  EXPECT_THAT(seventy.status().message(), HasSubstr("(2, 70)"));
  EXPECT_THAT(seventy.status().message(), HasSubstr("(N, 66)"));

  auto one_d = WriteAndRead({Member("poses", io::NpyArray{{66}, std::vector<double>(66), ""}),
                             Member("trans", Trans(1)), fps});
  EXPECT_FALSE(one_d.ok());

  auto bad_trans = WriteAndRead({Member("poses", Poses(2, 66)),
                                 Member("trans", io::NpyArray{{2, 2}, {0, 0, 0, 0}, ""}), fps});
  ASSERT_FALSE(bad_trans.ok());
  EXPECT_THAT(bad_trans.status().message(), HasSubstr("'trans' has shape (2, 2)"));

  auto mismatch = WriteAndRead({Member("poses", Poses(3, 66)), Member("trans", Trans(2)), fps});
  ASSERT_FALSE(mismatch.ok());
  EXPECT_THAT(mismatch.status().message(), HasSubstr("3 frames"));
  EXPECT_THAT(mismatch.status().message(), HasSubstr("has 2"));

  auto zero = WriteAndRead({Member("poses", io::NpyArray{{0, 66}, {}, ""}),
                            Member("trans", io::NpyArray{{0, 3}, {}, ""}), fps});
  ASSERT_FALSE(zero.ok());
  EXPECT_THAT(zero.status().message(), HasSubstr("zero frames"));

  io::NpyArray nan_poses = Poses(3, 66);
  nan_poses.data[66 + 5] = std::numeric_limits<double>::quiet_NaN();
  auto nan = WriteAndRead({Member("poses", nan_poses), Member("trans", Trans(3)), fps});
  ASSERT_FALSE(nan.ok());
  EXPECT_THAT(nan.status().message(), HasSubstr("non-finite"));
  EXPECT_THAT(nan.status().message(), HasSubstr("frame 1"));

  io::NpyArray inf_trans = Trans(3);
  inf_trans.data[4] = INFINITY;
  auto inf = WriteAndRead({Member("poses", Poses(3, 66)), Member("trans", inf_trans), fps});
  ASSERT_FALSE(inf.ok());
  EXPECT_THAT(inf.status().message(), HasSubstr("trans"));

  auto bad_fps = WriteAndRead({Member("poses", Poses(2, 66)), Member("trans", Trans(2)),
                               Member("mocap_framerate", io::NpyArray::Scalar(-1))});
  EXPECT_FALSE(bad_fps.ok());
  auto two_fps = WriteAndRead({Member("poses", Poses(2, 66)), Member("trans", Trans(2)),
                               Member("mocap_framerate", io::NpyArray{{2}, {30, 60}, ""})});
  EXPECT_FALSE(two_fps.ok());
}

TEST_F(AmassTest, WriteThenReadCarriesJointsAndExtras) {
  const Motion m = ::motionedit::testing::WavyMotion(12, 60);
  AmassWriteOptions options;
  options.extra.push_back(Member("betas", io::NpyArray{{10}, std::vector<double>(10, 0.1), ""}));
  const std::string path = dir_ + "/out.npz";
  ASSERT_TRUE(WriteAmassNpz(path, m, Skeleton::Default(), options).ok());
  auto back = ReadAmassNpz(path);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->poses, m.poses);
  EXPECT_EQ(back->trans, m.trans);
  EXPECT_EQ(back->fps, 60);
  auto npz = io::NpzReader::Open(path);
  ASSERT_TRUE(npz.ok());
  EXPECT_THAT(npz->keys(), ElementsAre("poses", "trans", "mocap_framerate", "joints", "betas"));
  auto rate = npz->Read("mocap_framerate");
  ASSERT_TRUE(rate.ok());
  EXPECT_TRUE(rate->shape.empty());
  EXPECT_EQ(rate->dtype, "<f8");
  auto joints = npz->Read("joints");
  ASSERT_TRUE(joints.ok());
  EXPECT_THAT(joints->shape, ElementsAre(12, 22, 3));
  EXPECT_EQ(joints->data, *ForwardKinematics(Skeleton::Default(), m));

  AmassWriteOptions clash;
  clash.extra.push_back(Member("joints", io::NpyArray::Scalar(1)));
  auto s = WriteAmassNpz(dir_ + "/clash.npz", m, Skeleton::Default(), clash);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("joints"));
  Motion bad = m;
  bad.poses[3] = NAN;
  EXPECT_FALSE(WriteAmassNpz(dir_ + "/bad.npz", bad, Skeleton::Default()).ok());
}

TEST_F(AmassTest, ReadsARealNumpyAmassFile) {
  if (!HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
  const std::string script = R"PY(
import numpy as np
d = ')PY" + dir_ + R"PY('
n = 7
poses = (np.arange(n * 156, dtype=np.float64).reshape(n, 156) % 17) * 0.01
trans = np.arange(n * 3, dtype=np.float64).reshape(n, 3) * 0.1
np.savez(d + '/amass.npz', poses=poses, trans=trans, mocap_framerate=np.array(120.0),
         gender=np.array('female'), betas=np.zeros(16), dmpls=np.zeros((n, 8)))
np.savez_compressed(d + '/amass_c.npz', poses=poses.astype(np.float32), trans=trans,
                    mocap_frame_rate=np.array([59.94]), gender=np.array('male'))
)PY";
  std::string out;
  ASSERT_EQ(RunPython(dir_, "amass", script, &out), 0) << out;
  auto m = ReadAmassNpz(dir_ + "/amass.npz");
  ASSERT_TRUE(m.ok()) << m.status();
  EXPECT_EQ(m->num_frames, 7);
  EXPECT_EQ(m->fps, 120);
  for (int f = 0; f < 7; ++f)
    for (int c = 0; c < 66; ++c)
      EXPECT_DOUBLE_EQ(m->poses[f * 66 + c], ((f * 156 + c) % 17) * 0.01);
  EXPECT_DOUBLE_EQ(m->trans[20], 2.0);
  auto c = ReadAmassNpz(dir_ + "/amass_c.npz");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_DOUBLE_EQ(c->fps, 59.94);
  EXPECT_NEAR(c->poses[67], (157 % 17) * 0.01, 1e-6);

  // And NumPy reads what we write.
  ASSERT_TRUE(WriteAmassNpz(dir_ + "/ours.npz", *m, Skeleton::Default()).ok());
  const std::string check = R"PY(
import numpy as np
z = np.load(')PY" + dir_ + R"PY(/ours.npz')
assert z['poses'].shape == (7, 66) and z['trans'].shape == (7, 3)
assert z['joints'].shape == (7, 22, 3)
assert z['mocap_framerate'].shape == () and float(z['mocap_framerate']) == 120.0
)PY";
  ASSERT_EQ(RunPython(dir_, "check", check, &out), 0) << out;
}

}  // namespace
}  // namespace motionedit::motion
