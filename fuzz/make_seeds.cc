// The seed corpus of the fuzz targets (scripts/fuzz runs it):
//   fuzz_make_seeds REPO_ROOT OUT_DIR
// writes small valid inputs to OUT_DIR/<target>/ for each fuzz_<target>, made
// from the repository's sample motion (assets/samples/walk.npz, its first few
// frames) with the project's own writers, plus hand-made .npy headers of every
// supported dtype, safetensors files of every dtype and v1 protobuf messages.
// The repository's files themselves (samples, checkpoint stats) are copied in
// by scripts/fuzz.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_replace.h"
#include "fuzz/fuzz_util.h"
#include "model/motion/amass_npz.h"
#include "model/motion/bvh.h"
#include "model/motion/features.h"
#include "model/io/npy.h"
#include "model/io/npz.h"
#include "model/io/safetensors.h"
#include "motionedit/v1/motionedit.pb.h"
#include "proto/codec/motion_codec.h"

namespace fs = std::filesystem;
namespace motion = motionedit::motion;
namespace io = motionedit::io;
namespace v1 = motionedit::v1;

namespace {

fs::path g_out;

template <typename T>
T OrDie(absl::StatusOr<T> v, const char* what) {
  if (!v.ok()) {
    std::fprintf(stderr, "fuzz_make_seeds: %s: %s\n", what, std::string(v.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(v);
}
void OrDie(const absl::Status& s, const char* what) {
  if (!s.ok()) {
    std::fprintf(stderr, "fuzz_make_seeds: %s: %s\n", what, std::string(s.message()).c_str());
    std::exit(1);
  }
}

void Seed(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_out / target;
  fs::create_directories(dir);
  OrDie(io::WriteFileBytesAtomic((dir / name).string(), bytes), "write seed");
}

// A .npy file from a header dict and raw data bytes (any dtype, any version).
std::string Npy(const std::string& dict, const std::string& data, int version = 1) {
  std::string header = dict;
  const size_t prefix = version == 1 ? 10 : 12;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string out("\x93NUMPY", 6);
  out.push_back(static_cast<char>(version));
  out.push_back('\0');
  const size_t n = header.size();
  for (size_t i = 0; i < (version == 1 ? 2u : 4u); ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
  return out + header + data;
}

std::string Bytes(std::initializer_list<int> v) {
  std::string s;
  for (int b : v) s.push_back(static_cast<char>(b));
  return s;
}

// Little-endian float32 bytes (x86 and ARM hosts).
std::string FloatBytes(const std::vector<float>& v) {
  std::string s(v.size() * 4, '\0');
  if (!v.empty()) std::memcpy(s.data(), v.data(), s.size());
  return s;
}

// The UTF-32 little-endian code units of an ASCII string, NUL-padded to `chars`.
std::string Utf32(const std::string& text, size_t chars) {
  std::string s;
  for (size_t i = 0; i < chars; ++i) {
    const char c = i < text.size() ? text[i] : '\0';
    s += std::string{c, '\0', '\0', '\0'};
  }
  return s;
}

motion::Motion FirstFrames(const motion::Motion& m, int n) {
  motion::Motion out = motion::Motion::Zeros(n, m.fps);
  std::copy(m.poses.begin(), m.poses.begin() + n * motion::kPoseDims, out.poses.begin());
  std::copy(m.trans.begin(), m.trans.begin() + n * 3, out.trans.begin());
  return out;
}

std::string NpzBytes(const std::vector<io::NpzMember>& members, bool compressed, const std::string& name) {
  const std::string path = (g_out / ("tmp-" + name)).string();
  OrDie(io::WriteNpz(path, members, compressed), "write npz");
  std::string bytes = OrDie(io::ReadFileBytes(path), "read npz");
  fs::remove(path);
  return bytes;
}

std::string AmassBytes(const motion::Motion& m, bool compressed, const std::vector<io::NpzMember>& extra,
                       const std::string& name) {
  const std::string path = (g_out / ("tmp-" + name)).string();
  motion::AmassWriteOptions options;
  options.compressed = compressed;
  options.extra = extra;
  OrDie(motion::WriteAmassNpz(path, m, motion::Skeleton::Default(), options), "write amass npz");
  std::string bytes = OrDie(io::ReadFileBytes(path), "read npz");
  fs::remove(path);
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fuzz_make_seeds REPO_ROOT OUT_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  g_out = argv[2];
  fs::create_directories(g_out);
  const motion::Skeleton& skeleton = motion::Skeleton::Default();
  const motion::Motion walk =
      OrDie(motion::ReadAmassNpz((root / "assets/samples/walk.npz").string()), "read assets/samples/walk.npz");
  const motion::Motion small = FirstFrames(walk, 3);
  const motion::Motion rest = motion::Motion::Zeros(1, 30);
  const motion::Features features = OrDie(motion::EncodeFeatures(small, skeleton), "encode features");

  // --- .npy: the writer's own files, then every dtype, order and version by hand. ---
  io::NpyArray features_array{{features.num_frames, motion::kFeatureDims}, {}, ""};
  features_array.data.assign(features.data.begin(), features.data.end());
  const std::string features_npy = OrDie(io::SerializeNpy(features_array, io::NpyDtype::kFloat32), "npy");
  std::map<std::string, std::string> npy = {
      {"features_f4.npy", features_npy},
      {"f8_3x4.npy", OrDie(io::SerializeNpy({{3, 4}, std::vector<double>(12, 0.25), ""}), "npy")},
      {"scalar.npy", OrDie(io::SerializeNpy(io::NpyArray::Scalar(30.0)), "npy")},
      {"empty.npy", OrDie(io::SerializeNpy({{0}, {}, ""}), "npy")},
      {"i2_be.npy", Npy("{'descr': '>i2', 'fortran_order': False, 'shape': (3,), }", Bytes({0, 1, 0xff, 0xfe, 0x7f, 0}))},
      {"u4.npy", Npy("{'descr': '<u4', 'fortran_order': False, 'shape': (2,), }", Bytes({1, 0, 0, 0, 0xff, 0xff, 0xff, 0xff}))},
      {"i8.npy", Npy("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }", Bytes({0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff}))},
      {"u1.npy", Npy("{'descr': '|u1', 'fortran_order': False, 'shape': (2, 2), }", Bytes({0, 1, 2, 255}))},
      {"b1.npy", Npy("{'descr': '|b1', 'fortran_order': False, 'shape': (3,), }", Bytes({0, 1, 0}))},
      {"f2.npy", Npy("{'descr': '<f2', 'fortran_order': False, 'shape': (2,), }", Bytes({0x00, 0x3c, 0x00, 0x7c}))},
      {"f4_fortran.npy", Npy("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }",
                             FloatBytes({1, 2, 3, 4, 5, 6}))},
      {"f8_be_v2.npy", Npy("{'descr': '>f8', 'fortran_order': False, 'shape': (1, 1), }", Bytes({0x3f, 0xf0, 0, 0, 0, 0, 0, 0}), 2)},
      {"i1_v3.npy", Npy("{\"descr\": \"|i1\", \"fortran_order\": False, \"shape\": (2,)}", Bytes({0x80, 0x7f}), 3)},
      {"gender_U6.npy", Npy("{'descr': '<U6', 'fortran_order': False, 'shape': (), }", Utf32("female", 6))},
      {"gender_S4.npy", Npy("{'descr': '|S4', 'fortran_order': False, 'shape': (1,), }", "male")},
  };
  for (const auto& [name, bytes] : npy) Seed("npy", name, bytes);

  // --- .npz (archive level and AMASS level). ---
  const std::vector<io::NpzMember> amass_extra = {
      io::NpzMember::Raw("gender", npy["gender_U6.npy"]),
      io::NpzMember("betas", io::NpyArray{{16}, std::vector<double>(16, 0.1), ""}, io::NpyDtype::kFloat32)};
  io::NpyArray smplh{{3, 156}, std::vector<double>(3 * 156, 0.0), ""};
  for (int f = 0; f < 3; ++f)
    for (int k = 0; k < motion::kPoseDims; ++k) smplh.data[f * 156 + k] = small.poses[f * motion::kPoseDims + k];
  std::map<std::string, std::string> npz = {
      {"amass_stored.npz", AmassBytes(small, false, {}, "a.npz")},
      {"amass_deflated_extra.npz", AmassBytes(small, true, amass_extra, "b.npz")},
      {"amass_rest.npz", AmassBytes(rest, false, {}, "c.npz")},
      {"smplh_frame_rate.npz",
       NpzBytes({io::NpzMember("poses", smplh, io::NpyDtype::kFloat32),
                 io::NpzMember("trans", io::NpyArray{{3, 3}, small.trans, ""}),
                 io::NpzMember::Raw("mocap_frame_rate", npy["scalar.npy"]),
                 io::NpzMember::Raw("gender", npy["gender_S4.npy"])},
                true, "d.npz")},
      {"dtypes.npz", NpzBytes({io::NpzMember::Raw("i2", npy["i2_be.npy"]), io::NpzMember::Raw("b1", npy["b1.npy"]),
                               io::NpzMember::Raw("fortran", npy["f4_fortran.npy"])},
                              false, "e.npz")},
      {"absent_key_held.npz",
       NpzBytes({io::NpzMember::Raw(std::string(motionedit::fuzz::kAbsentNpzKey), npy["scalar.npy"])}, false, "f.npz")},
  };
  for (const auto& [name, bytes] : npz) {
    Seed("npz", name, bytes);
    Seed("amass_npz", name, bytes);
  }

  // --- safetensors: every dtype, metadata, empty and 0-d tensors. ---
  io::TensorMap tensors;
  tensors["f32"] = io::TensorData::FromFloats({2, 3}, {1, 2, 3, 4, 5, 6});
  tensors["f64"] = io::TensorData::FromDoubles({2}, {0.5, -1e300});
  tensors["i64"] = io::TensorData::FromInt64s({2}, {7, -8});
  tensors["i32"] = io::TensorData::FromInt32s({1, 1}, {-3});
  tensors["u8"] = io::TensorData::FromUint8s({3}, {0, 128, 255});
  tensors["empty"] = io::TensorData::FromFloats({0, 4}, {});
  tensors["scalar"] = io::TensorData::FromFloats({}, {42});
  io::TensorMap raw;
  raw["f16"] = {"F16", {2}, {0x00, 0x3c, 0x00, 0xfc}};
  raw["bf16"] = {"BF16", {2}, {0x80, 0x3f, 0xc0, 0x7f}};
  raw["i16"] = {"I16", {1}, {0xff, 0xff}};
  raw["i8"] = {"I8", {2}, {0x80, 0x01}};
  raw["u16"] = {"U16", {1}, {0x01, 0x02}};
  raw["u32"] = {"U32", {1}, {1, 2, 3, 4}};
  raw["u64"] = {"U64", {1}, {1, 2, 3, 4, 5, 6, 7, 0xff}};
  raw["bool"] = {"BOOL", {2}, {0, 1}};
  Seed("safetensors", "typed.safetensors",
       OrDie(io::SerializeSafeTensors(tensors, {{"format", "pt"}, {"note", "fuzz seed"}}), "safetensors"));
  Seed("safetensors", "raw_dtypes.safetensors", OrDie(io::SerializeSafeTensors(raw), "safetensors"));
  Seed("safetensors", "none.safetensors", OrDie(io::SerializeSafeTensors({}), "safetensors"));

  // --- BVH: the writer's files, and one with other channel orders. ---
  const std::string bvh_small = OrDie(motion::FormatBvh(small, skeleton), "bvh");
  // A bare hierarchy (no CHANNELS, no values): readers must not trust "Frames:".
  std::string bare = OrDie(motion::FormatBvh(rest, skeleton), "bvh");
  bare = absl::StrReplaceAll(bare, {{"CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation", ""},
                                    {"CHANNELS 3 Zrotation Xrotation Yrotation", ""}});
  bare = bare.substr(0, bare.find('\n', bare.find("Frame Time:")) + 1);
  std::map<std::string, std::string> bvh = {
      {"no_channels.bvh", bare},
      {"walk3.bvh", bvh_small},
      {"rest1.bvh", OrDie(motion::FormatBvh(rest, skeleton), "bvh")},
      {"xyz_order.bvh", absl::StrReplaceAll(bvh_small, {{"3 Zrotation Xrotation Yrotation", "3 Xrotation Yrotation Zrotation"}})},
      // Our skeleton under Mixamo's names: the any-rig retargeting reads it.
      {"mixamo3.bvh", absl::StrReplaceAll(bvh_small, {
          {"ROOT pelvis", "ROOT mixamorig:Hips"}, {"JOINT left_hip\n", "JOINT mixamorig:LeftUpLeg\n"},
          {"JOINT right_hip\n", "JOINT mixamorig:RightUpLeg\n"}, {"JOINT spine1\n", "JOINT mixamorig:Spine\n"},
          {"JOINT left_knee\n", "JOINT mixamorig:LeftLeg\n"}, {"JOINT right_knee\n", "JOINT mixamorig:RightLeg\n"},
          {"JOINT spine2\n", "JOINT mixamorig:Spine1\n"}, {"JOINT left_ankle\n", "JOINT mixamorig:LeftFoot\n"},
          {"JOINT right_ankle\n", "JOINT mixamorig:RightFoot\n"}, {"JOINT spine3\n", "JOINT mixamorig:Spine2\n"},
          {"JOINT left_foot\n", "JOINT mixamorig:LeftToeBase\n"}, {"JOINT right_foot\n", "JOINT mixamorig:RightToeBase\n"},
          {"JOINT neck\n", "JOINT mixamorig:Neck\n"}, {"JOINT left_collar\n", "JOINT mixamorig:LeftShoulder\n"},
          {"JOINT right_collar\n", "JOINT mixamorig:RightShoulder\n"}, {"JOINT head\n", "JOINT mixamorig:Head\n"},
          {"JOINT left_shoulder\n", "JOINT mixamorig:LeftArm\n"}, {"JOINT right_shoulder\n", "JOINT mixamorig:RightArm\n"},
          {"JOINT left_elbow\n", "JOINT mixamorig:LeftForeArm\n"}, {"JOINT right_elbow\n", "JOINT mixamorig:RightForeArm\n"},
          {"JOINT left_wrist\n", "JOINT mixamorig:LeftHand\n"}, {"JOINT right_wrist\n", "JOINT mixamorig:RightHand\n"}})},
  };
  for (const auto& [name, bytes] : bvh) {
    Seed("bvh", name, bytes);
    Seed("motion_file", name, bytes);
  }
  Seed("motion_file", "amass_stored.npz", npz["amass_stored.npz"]);
  Seed("motion_file", "amass_deflated_extra.npz", npz["amass_deflated_extra.npz"]);
  Seed("motion_file", "smplh_frame_rate.npz", npz["smplh_frame_rate.npz"]);
  Seed("motion_file", "features_f4.npy", features_npy);

  // --- v1 messages: motions, requests, results. ---
  const v1::Motion poses = motionedit::codec::MotionToProto(small);
  const v1::Motion feats = motionedit::codec::FeaturesToProto(features, 30.0);
  v1::EditRequest request;
  request.set_request_id("fuzz-1");
  *request.mutable_source() = poses;
  request.set_instruction("raise the right arm");
  request.mutable_sampling()->set_sampler("ddim");
  request.mutable_sampling()->set_steps(50);
  request.mutable_sampling()->set_seed(7);
  request.set_target_frames(3);
  request.set_preview_every(10);
  request.mutable_controls()->set_strength(0.5f);
  request.mutable_controls()->add_locked_joints(0);
  request.mutable_controls()->add_locked_frames(2);
  request.set_output_fps(60);
  v1::EditRequest features_request;
  *features_request.mutable_source() = feats;
  features_request.set_instruction("walk faster");
  v1::EditResult result;
  result.set_request_id("fuzz-1");
  *result.mutable_motion() = poses;
  for (int i = 0; i < 3 * 22 * 3; ++i) result.add_joints(0.01f * i);
  *result.mutable_features() = feats.features();
  result.set_steps(50);
  Seed("codec", "motion_poses.pb", poses.SerializeAsString());
  Seed("codec", "motion_features.pb", feats.SerializeAsString());
  Seed("codec", "edit_request.pb", request.SerializeAsString());
  Seed("codec", "edit_request_features.pb", features_request.SerializeAsString());
  Seed("codec", "edit_result.pb", result.SerializeAsString());
  Seed("codec", "empty.pb", "");
  // The request edge: the same requests, one at 60 fps with locks and a target length.
  Seed("request", "edit_request.pb", request.SerializeAsString());
  Seed("request", "edit_request_features.pb", features_request.SerializeAsString());
  v1::EditRequest busy = request;
  busy.mutable_source()->set_fps(60);
  busy.set_target_frames(20);
  busy.set_output_fps(24);
  busy.mutable_controls()->add_locked_joints(18);
  busy.mutable_controls()->add_locked_frames(0);
  busy.mutable_sampling()->set_sampler("dpmpp");
  Seed("request", "edit_request_busy.pb", busy.SerializeAsString());
  Seed("request", "empty.pb", "");
  std::printf("fuzz_make_seeds: seeds in %s\n", g_out.string().c_str());
  return 0;
}
