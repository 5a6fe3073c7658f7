// safetensors: round trips, dtype conversions, corrupted headers, Python cross-check.
#include <cstring>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/io/npy.h"
#include "model/io/safetensors.h"
#include "tests/formats_test_helpers.h"
#include "tests/test_util.h"

namespace motionedit::motion {
namespace {

using ::motionedit::testing::HavePythonNumpy;
using ::motionedit::testing::MakeTempDir;
using ::motionedit::testing::RunPython;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

// A file with the given header JSON (unpadded) and data bytes.
std::string Build(const std::string& header, const std::string& data) {
  std::string out(8, '\0');
  const uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((n >> (8 * i)) & 0xFF);
  return out + header + data;
}

io::TensorMap Sample() {
  io::TensorMap t;
  t["w.f32"] = io::TensorData::FromFloats({2, 3}, {1, 2, 3, 4, 5, 6.5f});
  t["b.f64"] = io::TensorData::FromDoubles({2}, {1e-300, -3.25});
  t["step"] = io::TensorData::FromInt64s({}, {-1234567890123LL});
  t["ids"] = io::TensorData::FromInt32s({3}, {-7, 0, 2147483647});
  t["mask"] = io::TensorData::FromUint8s({2, 2}, {0, 1, 255, 3});
  t["empty"] = io::TensorData::FromFloats({0, 4}, {});
  return t;
}

TEST(SafeTensorsTest, RoundTripInMemoryAndOnDisk) {
  const io::TensorMap tensors = Sample();
  const std::map<std::string, std::string> meta = {{"format", "pt"}, {"config", "{\"d\": 512}"}};
  auto bytes = io::SerializeSafeTensors(tensors, meta);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  uint64_t n = 0;
  std::memcpy(&n, bytes->data(), 8);
  EXPECT_EQ(n % 8, 0u);
  EXPECT_EQ((*bytes)[8], '{');
  // Sorted name order: "b.f64" first at offset 0.
  EXPECT_THAT(*bytes, HasSubstr("\"b.f64\":{\"dtype\":\"F64\",\"shape\":[2],\"data_offsets\":[0,16]}"));

  const std::string dir = MakeTempDir("safetensors_roundtrip");
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/m.safetensors", tensors, meta).ok());
  // Written tensor by tensor, the file is the serialised bytes exactly.
  auto on_disk = io::ReadFileBytes(dir + "/m.safetensors");
  ASSERT_TRUE(on_disk.ok()) << on_disk.status();
  EXPECT_EQ(*on_disk, *bytes);
  for (bool from_file : {false, true}) {
    auto f = from_file ? io::SafeTensorsFile::Load(dir + "/m.safetensors") : io::SafeTensorsFile::Parse(*bytes);
    ASSERT_TRUE(f.ok()) << f.status();
    EXPECT_EQ(f->metadata(), meta);
    EXPECT_THAT(f->names(), ElementsAre("b.f64", "empty", "ids", "mask", "step", "w.f32"));
    for (const auto& [name, t] : tensors) {
      auto got = f->Get(name);
      ASSERT_TRUE(got.ok()) << name;
      EXPECT_EQ((*got)->dtype, t.dtype) << name;
      EXPECT_EQ((*got)->shape, t.shape) << name;
      EXPECT_EQ((*got)->bytes, t.bytes) << name;
    }
    EXPECT_THAT(*(*f->Get("w.f32"))->ToFloats(), ElementsAre(1, 2, 3, 4, 5, 6.5f));
    EXPECT_THAT(*(*f->Get("b.f64"))->ToDoubles(), ElementsAre(1e-300, -3.25));
    EXPECT_THAT(*(*f->Get("step"))->ToInt64s(), ElementsAre(-1234567890123LL));
    EXPECT_THAT(*(*f->Get("ids"))->ToInt64s(), ElementsAre(-7, 0, 2147483647));
    EXPECT_THAT(*(*f->Get("mask"))->ToFloats(), ElementsAre(0, 1, 255, 3));
    EXPECT_EQ((*f->Get("step"))->NumElements(), 1);
    EXPECT_FALSE(f->Contains("nope"));
    auto missing = f->Get("nope");
    ASSERT_FALSE(missing.ok());
    EXPECT_THAT(missing.status().message(), HasSubstr("'nope'"));
  }
}

TEST(SafeTensorsTest, HalfBFloatAndSmallIntegerDtypes) {
  // F16: 1.0, -2.0, 0.5; BF16: 1.0, -3.0; I16: -2; I8: -1, 5; BOOL: 1, 0.
  std::string data;
  for (uint16_t h : {0x3C00, 0xC000, 0x3800}) data.append(reinterpret_cast<const char*>(&h), 2);
  for (uint16_t b : {0x3F80, 0xC040}) data.append(reinterpret_cast<const char*>(&b), 2);
  const int16_t i16 = -2;
  data.append(reinterpret_cast<const char*>(&i16), 2);
  data.append("\xff\x05\x01\x00", 4);
  const std::string header =
      R"({"h":{"dtype":"F16","shape":[3],"data_offsets":[0,6]},)"
      R"("bf":{"dtype":"BF16","shape":[2],"data_offsets":[6,10]},)"
      R"("s":{"dtype":"I16","shape":[1],"data_offsets":[10,12]},)"
      R"("c":{"dtype":"I8","shape":[2],"data_offsets":[12,14]},)"
      R"("m":{"dtype":"BOOL","shape":[2],"data_offsets":[14,16]}})";
  auto f = io::SafeTensorsFile::Parse(Build(header, data));
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_THAT(*(*f->Get("h"))->ToFloats(), ElementsAre(1.0f, -2.0f, 0.5f));
  EXPECT_THAT(*(*f->Get("bf"))->ToDoubles(), ElementsAre(1.0, -3.0));
  EXPECT_THAT(*(*f->Get("s"))->ToInt64s(), ElementsAre(-2));
  EXPECT_THAT(*(*f->Get("c"))->ToInt64s(), ElementsAre(-1, 5));
  EXPECT_THAT(*(*f->Get("m"))->ToInt64s(), ElementsAre(1, 0));
  auto not_int = (*f->Get("h"))->ToInt64s();
  ASSERT_FALSE(not_int.ok());
  EXPECT_THAT(not_int.status().message(), HasSubstr("F16"));
  EXPECT_FLOAT_EQ(io::HalfBitsToFloat(0x7BFF), 65504.0f);
  EXPECT_TRUE(std::isinf(io::HalfBitsToFloat(0x7C00)));
  EXPECT_TRUE(std::isnan(io::HalfBitsToFloat(0x7E00)));
}

TEST(SafeTensorsTest, CorruptedFilesGiveErrorsNamingTheProblem) {
  const std::string t8 = std::string(8, '\0');
  struct Case {
    std::string bytes;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"abc", "too short"},
      {std::string("\xff\x00\x00\x00\x00\x00\x00\x00", 8) + "{}", "runs past the end"},
      {Build("{not json", ""), "not a valid JSON"},
      {Build("[1, 2]", ""), "not a valid JSON object"},
      {Build(R"({"w":{"dtype":"Q8","shape":[1],"data_offsets":[0,1]}})", "x"), "tensor 'w': unknown dtype 'Q8'"},
      {Build(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[0,16]}})", t8), "tensor 'w': data_offsets [0, 16] run past"},
      {Build(R"({"w":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", t8), "tensor 'w': data_offsets [0, 8] span 8 bytes but shape [3] of F32 needs 12"},
      {Build(R"({"w":{"dtype":"F32","shape":[-1],"data_offsets":[0,8]}})", t8), "tensor 'w': shape entries"},
      {Build(R"({"w":{"dtype":"F32","shape":[2],"data_offsets":[8,0]}})", t8), "tensor 'w': data_offsets must"},
      {Build(R"({"w":{"dtype":"F32","shape":[2]}})", t8), "tensor 'w': missing 'data_offsets'"},
      {Build(R"({"w":{"shape":[2],"data_offsets":[0,8]}})", t8), "tensor 'w': missing string 'dtype'"},
      {Build(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", t8), "tensor 'b' data_offsets [4, 8] overlap tensor 'a'"},
      {Build(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", t8), "tensor 'a' starts at 4, leaving a hole"},
      {Build(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]}})", t8), "cover 4 bytes but the data section has 8"},
      {Build(R"({"__metadata__":{"k":1}})", ""), "__metadata__ value of 'k' is not a string"},
      {Build(R"({"w":3})", ""), "tensor 'w': header entry is not an object"},
  };
  for (const Case& c : cases) {
    auto f = io::SafeTensorsFile::Parse(c.bytes, "bad.safetensors");
    ASSERT_FALSE(f.ok()) << c.expect;
    EXPECT_THAT(f.status().message(), HasSubstr(c.expect));
    EXPECT_THAT(f.status().message(), HasSubstr("bad.safetensors"));
  }
  // Load reports the same through the file path.
  const std::string dir = MakeTempDir("safetensors_bad");
  ASSERT_TRUE(io::WriteFileBytesAtomic(dir + "/x.safetensors", cases[1].bytes).ok());
  auto f = io::SafeTensorsFile::Load(dir + "/x.safetensors");
  ASSERT_FALSE(f.ok());
  EXPECT_THAT(f.status().message(), HasSubstr("x.safetensors"));
  EXPECT_FALSE(io::SafeTensorsFile::Load(dir + "/absent.safetensors").ok());
}

TEST(SafeTensorsTest, SerializeRejectsBadTensors) {
  io::TensorMap bad;
  bad["w"] = io::TensorData::FromFloats({3}, {1, 2});
  auto a = io::SerializeSafeTensors(bad);
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("tensor 'w'"));
  io::TensorMap unknown;
  unknown["u"] = io::TensorData{"F8", {1}, {0}};
  EXPECT_FALSE(io::SerializeSafeTensors(unknown).ok());
  io::TensorMap reserved;
  reserved["__metadata__"] = io::TensorData::FromUint8s({1}, {0});
  EXPECT_FALSE(io::SerializeSafeTensors(reserved).ok());
  EXPECT_TRUE(io::SerializeSafeTensors({}).ok());  // an empty file is valid
  // Writing checks the same and leaves no file behind.
  const std::string path = MakeTempDir("safetensors_bad") + "/w.safetensors";
  const absl::Status written = io::WriteSafeTensors(path, bad);
  EXPECT_THAT(written.message(), HasSubstr("tensor 'w'"));
  EXPECT_FALSE(io::ReadFileBytes(path).ok());
}

TEST(SafeTensorsTest, PythonCrossCheck) {
  if (!HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
  const std::string dir = MakeTempDir("safetensors_python");
  ASSERT_TRUE(io::WriteSafeTensors(dir + "/ours.safetensors", Sample(), {{"k", "v"}}).ok());
  // A reader and a writer of the layout, in plain Python + NumPy.
  const std::string script = R"PY(
import json, struct, numpy as np
d = ')PY" + dir + R"PY('
DT = {'F32': '<f4', 'F64': '<f8', 'I64': '<i8', 'I32': '<i4', 'U8': 'u1', 'F16': '<f2'}
raw = open(d + '/ours.safetensors', 'rb').read()
n = struct.unpack('<Q', raw[:8])[0]
assert n % 8 == 0
h = json.loads(raw[8:8 + n])
assert h['__metadata__'] == {'k': 'v'}
data = raw[8 + n:]
def get(name):
    e = h[name]
    b, en = e['data_offsets']
    return np.frombuffer(data[b:en], dtype=DT[e['dtype']]).reshape(e['shape'])
assert (get('w.f32') == np.array([[1, 2, 3], [4, 5, 6.5]], dtype=np.float32)).all()
assert get('step').shape == () and get('step') == -1234567890123
assert (get('mask') == [[0, 1], [255, 3]]).all()
# Write one: a = f16 [2, 2], z = f64 scalar.
tensors = {'a': np.array([[0.5, -1], [2, 4]], dtype='<f2'), 'z': np.array(3.5)}
header, blobs, off = {}, [], 0
for name in sorted(tensors):
    t = tensors[name]
    b = t.tobytes()
    header[name] = {'dtype': {'float16': 'F16', 'float64': 'F64'}[t.dtype.name],
                    'shape': list(t.shape), 'data_offsets': [off, off + len(b)]}
    blobs.append(b); off += len(b)
hj = json.dumps(header, separators=(',', ':')).encode()
hj += b' ' * ((8 - len(hj) % 8) % 8)
open(d + '/theirs.safetensors', 'wb').write(struct.pack('<Q', len(hj)) + hj + b''.join(blobs))
)PY";
  std::string out;
  ASSERT_EQ(RunPython(dir, "st", script, &out), 0) << out;
  auto f = io::SafeTensorsFile::Load(dir + "/theirs.safetensors");
  ASSERT_TRUE(f.ok()) << f.status();
  EXPECT_THAT(*(*f->Get("a"))->ToFloats(), ElementsAre(0.5f, -1.0f, 2.0f, 4.0f));
  EXPECT_THAT((*f->Get("a"))->shape, ElementsAre(2, 2));
  EXPECT_THAT(*(*f->Get("z"))->ToDoubles(), ElementsAre(3.5));
  EXPECT_TRUE((*f->Get("z"))->shape.empty());
}

}  // namespace
}  // namespace motionedit::motion
