// .npy and .npz: round trips, hand-made headers, NumPy cross-checks, errors.
#include <cstring>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "model/io/npy.h"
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

// A v1 .npy buffer with the given header dict text and raw data bytes.
std::string HandMadeNpy(const std::string& dict, const std::string& data, int version = 1) {
  std::string header = dict;
  const size_t prefix = version == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64 != 0) header.push_back(' ');
  header.push_back('\n');
  std::string out("\x93NUMPY", 6);
  out.push_back(static_cast<char>(version));
  out.push_back('\0');
  const size_t n = header.size();
  out.push_back(static_cast<char>(n & 0xFF));
  out.push_back(static_cast<char>((n >> 8) & 0xFF));
  if (version != 1) out.append(2, '\0');
  return out + header + data;
}

template <typename T>
std::string RawBytes(const std::vector<T>& v) {
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

TEST(NpyTest, Float64RoundTripIsExact) {
  io::NpyArray a{{2, 3}, {1.0, -2.5, 3.25, 1e-300, 1e300, -0.0}, ""};
  auto bytes = io::SerializeNpy(a, io::NpyDtype::kFloat64);
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(std::memcmp(bytes->data(), "\x93NUMPY\x01\x00", 8), 0);
  auto h = io::ParseNpyHeader(*bytes);
  ASSERT_TRUE(h.ok());
  EXPECT_EQ(h->data_offset % 64, 0u);
  auto b = io::ParseNpy(*bytes);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_THAT(b->shape, ElementsAre(2, 3));
  EXPECT_EQ(b->dtype, "<f8");
  EXPECT_EQ(b->data, a.data);
}

TEST(NpyTest, Float32RoundTripKeepsFloatPrecision) {
  io::NpyArray a{{4}, {0.1, 1.0 / 3.0, -7.0, 123456.789}, ""};
  auto bytes = io::SerializeNpy(a, io::NpyDtype::kFloat32);
  ASSERT_TRUE(bytes.ok());
  auto b = io::ParseNpy(*bytes);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->dtype, "<f4");
  EXPECT_THAT(b->shape, ElementsAre(4));
  for (size_t i = 0; i < a.data.size(); ++i)
    EXPECT_EQ(b->data[i], static_cast<double>(static_cast<float>(a.data[i])));
}

TEST(NpyTest, ZeroDimensionalArrayHasOneElement) {
  auto bytes = io::SerializeNpy(io::NpyArray::Scalar(59.94));
  ASSERT_TRUE(bytes.ok());
  EXPECT_THAT(*bytes, HasSubstr("'shape': ()"));
  auto b = io::ParseNpy(*bytes);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_TRUE(b->shape.empty());
  EXPECT_EQ(b->NumElements(), 1);
  EXPECT_THAT(b->data, ElementsAre(59.94));
}

TEST(NpyTest, EmptyArrayRoundTrips) {
  auto bytes = io::SerializeNpy(io::NpyArray{{0, 5}, {}, ""});
  ASSERT_TRUE(bytes.ok());
  auto b = io::ParseNpy(*bytes);
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_THAT(b->shape, ElementsAre(0, 5));
  EXPECT_TRUE(b->data.empty());
}

TEST(NpyTest, SerializeRejectsWrongDataSize) {
  auto bytes = io::SerializeNpy(io::NpyArray{{2, 2}, {1, 2, 3}, ""});
  ASSERT_FALSE(bytes.ok());
  EXPECT_THAT(bytes.status().message(), HasSubstr("(2, 2)"));
}

TEST(NpyTest, ReadsIntegerBoolAndHalfDtypes) {
  auto i4 = io::ParseNpy(HandMadeNpy("{'descr': '<i4', 'fortran_order': False, 'shape': (3,), }",
                                 RawBytes(std::vector<int32_t>{-1, 0, 70000})));
  ASSERT_TRUE(i4.ok()) << i4.status();
  EXPECT_THAT(i4->data, ElementsAre(-1, 0, 70000));
  auto i8 = io::ParseNpy(HandMadeNpy("{'descr': '<i8', 'fortran_order': False, 'shape': (1,), }",
                                 RawBytes(std::vector<int64_t>{-5000000000LL})));
  ASSERT_TRUE(i8.ok());
  EXPECT_THAT(i8->data, ElementsAre(-5e9));
  for (const char* d : {"<u1", "|u1"}) {
    auto u1 = io::ParseNpy(HandMadeNpy(std::string("{'descr': '") + d +
                                       "', 'fortran_order': False, 'shape': (2,), }",
                                   std::string("\x00\xff", 2)));
    ASSERT_TRUE(u1.ok()) << d << u1.status();
    EXPECT_THAT(u1->data, ElementsAre(0, 255));
  }
  auto b1 = io::ParseNpy(HandMadeNpy("{'descr': '|b1', 'fortran_order': False, 'shape': (3,), }",
                                 std::string("\x01\x00\x01", 3)));
  ASSERT_TRUE(b1.ok());
  EXPECT_THAT(b1->data, ElementsAre(1, 0, 1));
  // 1.0, -2.0, 65504 (largest half), 2^-24 (smallest subnormal).
  auto f2 = io::ParseNpy(HandMadeNpy("{'descr': '<f2', 'fortran_order': False, 'shape': (4,), }",
                                 RawBytes(std::vector<uint16_t>{0x3C00, 0xC000, 0x7BFF, 0x0001})));
  ASSERT_TRUE(f2.ok());
  EXPECT_THAT(f2->data, ElementsAre(1.0, -2.0, 65504.0, std::ldexp(1.0, -24)));
}

TEST(NpyTest, ReadsBigEndian) {
  // >f8 1.5 and >i4 258.
  const std::string f8("\x3f\xf8\x00\x00\x00\x00\x00\x00", 8);
  auto a = io::ParseNpy(HandMadeNpy("{'descr': '>f8', 'fortran_order': False, 'shape': (), }", f8));
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_THAT(a->data, ElementsAre(1.5));
  auto b = io::ParseNpy(HandMadeNpy("{'descr': '>i4', 'fortran_order': False, 'shape': (1,), }",
                                std::string("\x00\x00\x01\x02", 4)));
  ASSERT_TRUE(b.ok());
  EXPECT_THAT(b->data, ElementsAre(258));
}

TEST(NpyTest, FortranOrderIsTransposedToCOrder) {
  // The 2x3 matrix [[1,2,3],[4,5,6]] in column-major order.
  auto a = io::ParseNpy(HandMadeNpy("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3), }",
                                RawBytes(std::vector<double>{1, 4, 2, 5, 3, 6})));
  ASSERT_TRUE(a.ok()) << a.status();
  EXPECT_THAT(a->data, ElementsAre(1, 2, 3, 4, 5, 6));
  // 3-d: element (i, j, k) = 100 i + 10 j + k, shape (2, 3, 2).
  std::vector<double> want;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) want.push_back(100 * i + 10 * j + k);
  // Stored by column-major index: i fastest.
  std::vector<double> stored(12);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) stored[i + 2 * (j + 3 * k)] = 100 * i + 10 * j + k;
  auto b = io::ParseNpy(HandMadeNpy("{'descr': '<f8', 'fortran_order': True, 'shape': (2, 3, 2), }",
                                RawBytes(stored)));
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->data, want);
}

TEST(NpyTest, Version2And3HeadersAreRead) {
  for (int version : {2, 3}) {
    auto a = io::ParseNpy(HandMadeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }",
                                  RawBytes(std::vector<float>{1.5f, -3.0f}), version));
    ASSERT_TRUE(a.ok()) << version << ": " << a.status();
    EXPECT_THAT(a->data, ElementsAre(1.5, -3.0));
  }
}

TEST(NpyTest, StringsAndObjectsAreUnsupportedDtypes) {
  const std::string u6 = HandMadeNpy("{'descr': '<U6', 'fortran_order': False, 'shape': (), }",
                                     RawBytes(std::vector<uint32_t>{'f', 'e', 'm', 'a', 'l', 'e'}));
  auto a = io::ParseNpy(u6, "gender");
  ASSERT_FALSE(a.ok());
  EXPECT_THAT(a.status().message(), HasSubstr("unsupported dtype '<U6'"));
  EXPECT_THAT(a.status().message(), HasSubstr("gender"));
  auto s = io::ParseNpyStringScalar(u6);
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(*s, "female");
  auto o = io::ParseNpy(HandMadeNpy("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }",
                                std::string(8, '\0')));
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.status().message(), HasSubstr("unsupported dtype '|O'"));
  auto structured = io::ParseNpy(HandMadeNpy(
      "{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (1,), }", std::string(4, '\0')));
  ASSERT_FALSE(structured.ok());
  EXPECT_THAT(structured.status().message(), HasSubstr("unsupported dtype"));
}

TEST(NpyTest, MalformedBuffersGiveClearErrors) {
  EXPECT_THAT(io::ParseNpy("hello world").status().message(), HasSubstr("not a .npy file"));
  const std::string good = *io::SerializeNpy(io::NpyArray{{3}, {1, 2, 3}, ""});
  auto truncated = io::ParseNpy(good.substr(0, good.size() - 4), "x.npy");
  ASSERT_FALSE(truncated.ok());
  EXPECT_THAT(truncated.status().message(), HasSubstr("truncated"));
  EXPECT_THAT(truncated.status().message(), HasSubstr("x.npy"));
  auto bad_header = io::ParseNpy(HandMadeNpy("{'descr': '<f8', 'shape': (3,), }", std::string(24, '\0')));
  ASSERT_FALSE(bad_header.ok());
  EXPECT_THAT(bad_header.status().message(), HasSubstr("malformed"));
  auto bad_shape = io::ParseNpy(
      HandMadeNpy("{'descr': '<f8', 'fortran_order': False, 'shape': (-1,), }", ""));
  EXPECT_FALSE(bad_shape.ok());
  auto huge = io::ParseNpy(HandMadeNpy(
      "{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296), }", ""));
  EXPECT_FALSE(huge.ok());
  EXPECT_FALSE(io::ReadNpyFile("/nonexistent/dir/x.npy").ok());
}

TEST(NpyTest, FileRoundTrip) {
  const std::string dir = MakeTempDir("npy_file");
  io::NpyArray a{{2, 2}, {1, 2, 3, 4}, ""};
  ASSERT_TRUE(io::WriteNpyFile(dir + "/a.npy", a, io::NpyDtype::kFloat32).ok());
  auto b = io::ReadNpyFile(dir + "/a.npy");
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->data, a.data);
  EXPECT_EQ(b->dtype, "<f4");
}

TEST(NpyTest, NumpyCrossCheck) {
  if (!HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
  const std::string dir = MakeTempDir("npy_numpy");
  // Ours -> NumPy.
  ASSERT_TRUE(io::WriteNpyFile(dir + "/ours.npy", io::NpyArray{{2, 3}, {1, 2, 3, 4, 5, 6.5}, ""}).ok());
  ASSERT_TRUE(io::WriteNpyFile(dir + "/scalar.npy", io::NpyArray::Scalar(30.0), io::NpyDtype::kFloat32).ok());
  std::string out;
  const std::string script = R"PY(
import numpy as np
d = ')PY" + dir + R"PY('
a = np.load(d + '/ours.npy')
assert a.dtype == np.float64 and a.shape == (2, 3), (a.dtype, a.shape)
assert (a == np.array([[1, 2, 3], [4, 5, 6.5]])).all()
s = np.load(d + '/scalar.npy')
assert s.dtype == np.float32 and s.shape == () and s == 30.0
# NumPy -> ours.
np.save(d + '/f4.npy', np.arange(6, dtype='<f4').reshape(2, 3))
np.save(d + '/be.npy', np.array([1.5, -2.0], dtype='>f8'))
np.save(d + '/i8.npy', np.array([[-3], [4]], dtype='<i8'))
np.save(d + '/fortran.npy', np.asfortranarray(np.arange(24, dtype='<f8').reshape(2, 3, 4)))
np.save(d + '/zero_d.npy', np.float64(2.5))
np.save(d + '/bool.npy', np.array([True, False]))
np.save(d + '/u1.npy', np.array([7, 200], dtype=np.uint8))
with open(d + '/v2.npy', 'wb') as f:
    np.lib.format.write_array(f, np.array([1.0, 2.0]), version=(2, 0))
np.save(d + '/str.npy', np.array('female'))
print('ok')
)PY";
  ASSERT_EQ(RunPython(dir, "npy", script, &out), 0) << out;
  auto f4 = io::ReadNpyFile(dir + "/f4.npy");
  ASSERT_TRUE(f4.ok()) << f4.status();
  EXPECT_THAT(f4->shape, ElementsAre(2, 3));
  EXPECT_THAT(f4->data, ElementsAre(0, 1, 2, 3, 4, 5));
  auto be = io::ReadNpyFile(dir + "/be.npy");
  ASSERT_TRUE(be.ok()) << be.status();
  EXPECT_THAT(be->data, ElementsAre(1.5, -2.0));
  auto i8 = io::ReadNpyFile(dir + "/i8.npy");
  ASSERT_TRUE(i8.ok());
  EXPECT_THAT(i8->data, ElementsAre(-3, 4));
  auto fortran = io::ReadNpyFile(dir + "/fortran.npy");
  ASSERT_TRUE(fortran.ok()) << fortran.status();
  ASSERT_EQ(fortran->data.size(), 24u);
  for (int i = 0; i < 24; ++i) EXPECT_EQ(fortran->data[i], i);
  auto zero_d = io::ReadNpyFile(dir + "/zero_d.npy");
  ASSERT_TRUE(zero_d.ok());
  EXPECT_TRUE(zero_d->shape.empty());
  EXPECT_THAT(zero_d->data, ElementsAre(2.5));
  auto b = io::ReadNpyFile(dir + "/bool.npy");
  ASSERT_TRUE(b.ok());
  EXPECT_THAT(b->data, ElementsAre(1, 0));
  auto u1 = io::ReadNpyFile(dir + "/u1.npy");
  ASSERT_TRUE(u1.ok());
  EXPECT_THAT(u1->data, ElementsAre(7, 200));
  auto v2 = io::ReadNpyFile(dir + "/v2.npy");
  ASSERT_TRUE(v2.ok()) << v2.status();
  EXPECT_THAT(v2->data, ElementsAre(1, 2));
  auto str = io::ReadNpyFile(dir + "/str.npy");
  ASSERT_FALSE(str.ok());
  EXPECT_THAT(str.status().message(), HasSubstr("unsupported dtype '<U6'"));
}

// --- npz ---

TEST(NpzTest, WriteThenReadStoredAndCompressed) {
  const std::string dir = MakeTempDir("npz_roundtrip");
  for (bool compressed : {false, true}) {
    const std::string path = dir + (compressed ? "/c.npz" : "/s.npz");
    std::vector<io::NpzMember> members = {
        {"poses", io::NpyArray{{2, 3}, {1, 2, 3, 4, 5, 6}, ""}, io::NpyDtype::kFloat64},
        {"rate", io::NpyArray::Scalar(120.0), io::NpyDtype::kFloat32},
        {"big", io::NpyArray{{1000}, std::vector<double>(1000, 0.5), ""}, io::NpyDtype::kFloat32},
    };
    ASSERT_TRUE(io::WriteNpz(path, members, compressed).ok());
    auto npz = io::NpzReader::Open(path);
    ASSERT_TRUE(npz.ok()) << npz.status();
    EXPECT_THAT(npz->keys(), ElementsAre("poses", "rate", "big"));
    EXPECT_TRUE(npz->Contains("rate"));
    EXPECT_TRUE(npz->Contains("rate.npy"));
    EXPECT_FALSE(npz->Contains("trans"));
    auto poses = npz->Read("poses");
    ASSERT_TRUE(poses.ok()) << poses.status();
    EXPECT_THAT(poses->shape, ElementsAre(2, 3));
    EXPECT_EQ(poses->data, members[0].array.data);
    auto rate = npz->Read("rate");
    ASSERT_TRUE(rate.ok());
    EXPECT_EQ(rate->dtype, "<f4");
    EXPECT_THAT(rate->data, ElementsAre(120.0));
    EXPECT_EQ(npz->Read("big")->data.size(), 1000u);
  }
}

TEST(NpzTest, FromBufferReadsTheSameArchive) {
  const std::string dir = MakeTempDir("npz_buffer");
  ASSERT_TRUE(io::WriteNpz(dir + "/a.npz", {{"x", io::NpyArray{{2}, {3, 4}, ""}, io::NpyDtype::kFloat64}}, true).ok());
  auto bytes = io::ReadFileBytes(dir + "/a.npz");
  ASSERT_TRUE(bytes.ok());
  auto npz = io::NpzReader::FromBuffer(*bytes, "upload");
  ASSERT_TRUE(npz.ok()) << npz.status();
  EXPECT_THAT(npz->Read("x")->data, ElementsAre(3, 4));
  auto bad = io::NpzReader::FromBuffer("not a zip", "upload");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("upload"));
}

TEST(NpzTest, ErrorsNameTheArchiveAndKey) {
  const std::string dir = MakeTempDir("npz_errors");
  ASSERT_TRUE(io::WriteNpz(dir + "/a.npz", {{"poses", io::NpyArray{{1}, {0}, ""}, io::NpyDtype::kFloat64}}).ok());
  auto npz = io::NpzReader::Open(dir + "/a.npz");
  ASSERT_TRUE(npz.ok());
  auto missing = npz->Read("trans");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(missing.status().message(), HasSubstr("'trans'"));
  EXPECT_THAT(missing.status().message(), HasSubstr("poses"));  // lists the keys

  auto absent = io::NpzReader::Open(dir + "/absent.npz");
  ASSERT_FALSE(absent.ok());
  EXPECT_THAT(absent.status().message(), HasSubstr("absent.npz"));
  std::ofstream(dir + "/garbage.npz") << "this is not a zip archive";
  auto garbage = io::NpzReader::Open(dir + "/garbage.npz");
  ASSERT_FALSE(garbage.ok());
  EXPECT_THAT(garbage.status().message(), HasSubstr("garbage.npz"));

  EXPECT_FALSE(io::WriteNpz(dir + "/dup.npz", {{"a", io::NpyArray::Scalar(1), io::NpyDtype::kFloat64},
                                           {"a", io::NpyArray::Scalar(2), io::NpyDtype::kFloat64}})
                   .ok());
  EXPECT_FALSE(io::WriteNpz(dir + "/none.npz", {}).ok());
  EXPECT_FALSE(io::WriteNpz("/nonexistent/dir/x.npz", {{"a", io::NpyArray::Scalar(1), io::NpyDtype::kFloat64}}).ok());
}

TEST(NpzTest, UnsupportedMembersAreHarmlessUntilRead) {
  const std::string dir = MakeTempDir("npz_lazy");
  const io::NpzMember gender = io::NpzMember::Raw(
      "gender", HandMadeNpy("{'descr': '<U4', 'fortran_order': False, 'shape': (), }",
                            RawBytes(std::vector<uint32_t>{'m', 'a', 'l', 'e'})));
  ASSERT_TRUE(io::WriteNpz(dir + "/a.npz",
                       {{"trans", io::NpyArray{{1, 3}, {1, 2, 3}, ""}, io::NpyDtype::kFloat64}, gender})
                  .ok());
  auto npz = io::NpzReader::Open(dir + "/a.npz");
  ASSERT_TRUE(npz.ok()) << npz.status();
  EXPECT_THAT(npz->keys(), ElementsAre("trans", "gender"));
  EXPECT_THAT(npz->Read("trans")->data, ElementsAre(1, 2, 3));
  auto g = npz->Read("gender");
  ASSERT_FALSE(g.ok());
  EXPECT_THAT(g.status().message(), HasSubstr("unsupported dtype '<U4'"));
  EXPECT_EQ(*npz->ReadString("gender"), "male");
  auto s = npz->ReadString("trans");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("expected a string"));
}

TEST(NpzTest, NumpyCrossCheck) {
  if (!HavePythonNumpy()) GTEST_SKIP() << "/usr/bin/python3 with numpy not available";
  const std::string dir = MakeTempDir("npz_numpy");
  ASSERT_TRUE(io::WriteNpz(dir + "/ours.npz",
                       {{"a", io::NpyArray{{2, 2}, {1, 2, 3, 4}, ""}, io::NpyDtype::kFloat32},
                        {"b", io::NpyArray::Scalar(7), io::NpyDtype::kFloat64}},
                       /*compressed=*/true)
                  .ok());
  const std::string script = R"PY(
import numpy as np
d = ')PY" + dir + R"PY('
z = np.load(d + '/ours.npz')
assert sorted(z.files) == ['a', 'b'], z.files
assert z['a'].dtype == np.float32 and (z['a'] == [[1, 2], [3, 4]]).all()
assert z['b'].shape == () and z['b'] == 7
np.savez(d + '/theirs.npz', x=np.arange(5.0), gender=np.array('female'),
         names=np.array(['a', 'bc']), obj=np.array([None, 1], dtype=object))
np.savez_compressed(d + '/theirs_c.npz', x=np.arange(5.0), y=np.ones((3, 4), dtype=np.float32))
)PY";
  std::string out;
  ASSERT_EQ(RunPython(dir, "npz", script, &out), 0) << out;
  auto npz = io::NpzReader::Open(dir + "/theirs.npz");
  ASSERT_TRUE(npz.ok()) << npz.status();
  EXPECT_THAT(npz->keys(), ::testing::UnorderedElementsAre("x", "gender", "names", "obj"));
  EXPECT_THAT(npz->Read("x")->data, ElementsAre(0, 1, 2, 3, 4));
  auto gender = npz->Read("gender");
  ASSERT_FALSE(gender.ok());
  EXPECT_THAT(gender.status().message(), HasSubstr("'<U6'"));
  EXPECT_THAT(gender.status().message(), HasSubstr("gender"));
  EXPECT_EQ(*npz->ReadString("gender"), "female");
  EXPECT_FALSE(npz->Read("obj").ok());
  auto c = io::NpzReader::Open(dir + "/theirs_c.npz");
  ASSERT_TRUE(c.ok()) << c.status();
  auto y = c->Read("y");
  ASSERT_TRUE(y.ok()) << y.status();
  EXPECT_THAT(y->shape, ElementsAre(3, 4));
  EXPECT_EQ(y->data, std::vector<double>(12, 1.0));
}

}  // namespace
}  // namespace motionedit::motion
