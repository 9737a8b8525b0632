// The MAT and HDF5 writers: byte layout checked by hand here, contents read back
// by scipy, h5py and Octave in python/tests/test_export.py.

#include "supercav/export.hpp"

#include <gtest/gtest.h>

#include <cstring>

namespace supercav {
namespace {

std::uint32_t u32_at(const std::string& bytes, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, bytes.data() + at, sizeof v);
  return v;
}

TEST(ExportFormat, Parses) {
  EXPECT_EQ(parse_export_format("mat"), ExportFormat::mat);
  EXPECT_EQ(parse_export_format("hdf5"), ExportFormat::hdf5);
  EXPECT_THROW(parse_export_format("xlsx"), InputError);
}

TEST(MatFile, HeaderAndOneScalarByHand) {
  ExportNode root;
  root.child("x") = ExportNode{2.5, {}};
  const std::string mat = mat_file(root);
  // Header, then one miMATRIX: its tag and four 16-byte elements (flags, dims, name "x" padded, the double).
  ASSERT_EQ(mat.size(), 128u + 8 + 4 * 16);
  EXPECT_EQ(mat.substr(0, 19), "MATLAB 5.0 MAT-file");
  EXPECT_EQ(mat.substr(126, 2), "IM");
  EXPECT_EQ(u32_at(mat, 128), 14u);   // miMATRIX
  EXPECT_EQ(u32_at(mat, 132), 64u);   // bytes after the tag
  EXPECT_EQ(u32_at(mat, 136), 6u);    // array flags: miUINT32
  EXPECT_EQ(u32_at(mat, 144), 6u);    // mxDOUBLE_CLASS
  double value;
  std::memcpy(&value, mat.data() + mat.size() - 8, sizeof value);
  EXPECT_EQ(value, 2.5);
}

// Columns of flags and of text, as a sweep's results hold them: a logical
// n-by-1 array and an n-by-1 cell array of char rows.
TEST(MatFile, FlagAndTextColumnsByHand) {
  ExportNode flags;
  flags.child("b") = ExportNode{std::vector<bool>{true, false, true}, {}};
  const std::string mat = mat_file(flags);
  ASSERT_EQ(mat.size(), 128u + 8 + 4 * 16);    // flags, dims, name, three bytes padded to 8
  EXPECT_EQ(u32_at(mat, 144), 9u | 0x0200u);   // mxUINT8_CLASS, logical
  EXPECT_EQ(u32_at(mat, 160), 3u);             // rows
  EXPECT_EQ(u32_at(mat, 164), 1u);             // columns
  EXPECT_EQ(mat.substr(192, 3), std::string("\1\0\1", 3));

  ExportNode texts;
  texts.child("s") = ExportNode{std::vector<std::string>{"ab", "c"}, {}};
  const std::string cells = mat_file(texts);
  EXPECT_EQ(u32_at(cells, 144), 1u);           // mxCELL_CLASS
  EXPECT_EQ(u32_at(cells, 160), 2u);           // two rows
  EXPECT_EQ(u32_at(cells, 184), 14u);          // the first cell: a miMATRIX
  EXPECT_EQ(u32_at(cells, 200), 4u);           // of mxCHAR_CLASS
}

TEST(MatFile, RefusesLongFieldNames) {
  ExportNode root;
  root.child("s").child(std::string(32, 'a')) = ExportNode{1.0, {}};
  EXPECT_THROW(mat_file(root), std::invalid_argument);
}

TEST(Hdf5File, HasTheSignature) {
  ExportNode root;
  root.child("x") = ExportNode{std::vector<double>{1, 2, 3}, {}};
  const std::string h5 = hdf5_file(root);
  EXPECT_EQ(h5.substr(0, 8), "\x89HDF\r\n\x1a\n");
}

}  // namespace
}  // namespace supercav
