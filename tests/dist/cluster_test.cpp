#include "voxmatch/dist/cluster.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <system_error>

#include "voxmatch/core/error.hpp"

namespace voxmatch::dist {
namespace {

TEST(Cluster, PackedFieldsReadBackInOrder) {
  Packer p;
  p.u64(0);
  p.u64(std::numeric_limits<std::uint64_t>::max());
  p.f64(-0.1);
  p.f64(std::numeric_limits<double>::infinity());
  p.str("");
  p.str(std::string("with\0zero", 9));
  const std::string bytes = p.take();
  Unpacker u(bytes);
  EXPECT_EQ(u.u64(), 0u);
  EXPECT_EQ(u.u64(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_EQ(u.f64(), -0.1);
  EXPECT_TRUE(std::isinf(u.f64()));
  EXPECT_EQ(u.str(), "");
  EXPECT_EQ(u.str(), std::string("with\0zero", 9));
  EXPECT_TRUE(u.done());
  EXPECT_THROW((void)u.u64(), std::runtime_error);
  // A length that runs past the end is an error, not a read out of bounds.
  Packer cut;
  cut.u64(1000);
  const std::string short_bytes = cut.take() + "abc";
  Unpacker v(short_bytes);
  EXPECT_THROW((void)v.str(), std::runtime_error);
}

TEST(Cluster, ErrorsTravelWithTheirOneLine) {
  // A DataError comes back as the same DataError.
  const DataError data("a/detections.csv", 3, "expected 9 fields, found 2", "x,y");
  try {
    rethrowPacked(packError(std::make_exception_ptr(data)));
    FAIL();
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), data.what());
    EXPECT_EQ(e.file(), "a/detections.csv");
    EXPECT_EQ(e.line(), 3u);
    EXPECT_EQ(e.value(), "x,y");
  }
  // An OptionError keeps its line and is not internal; anything else is.
  const OptionError option("--max-depth", "must be in (0, 100]", "-1");
  try {
    rethrowPacked(packError(std::make_exception_ptr(option)));
    FAIL();
  } catch (const ForwardedError& e) {
    EXPECT_STREQ(e.what(), option.what());
    EXPECT_FALSE(e.internal());
  }
  try {
    rethrowPacked(packError(std::make_exception_ptr(std::logic_error("broken"))));
    FAIL();
  } catch (const ForwardedError& e) {
    EXPECT_STREQ(e.what(), "broken");
    EXPECT_TRUE(e.internal());
  }
  // A file system error names its path, as the CLI reports it.
  const std::filesystem::filesystem_error fs_error(
      "open", "out/x", std::make_error_code(std::errc::permission_denied));
  try {
    rethrowPacked(packError(std::make_exception_ptr(fs_error)));
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), "out/x");
    EXPECT_EQ(e.message(), std::make_error_code(std::errc::permission_denied).message());
  }
  EXPECT_THROW(rethrowPacked(""), std::runtime_error);
}

TEST(Cluster, OneProcessIsACluster) {
  // The test runs without an MPI launcher: one rank, and every collective is local.
  Cluster& c = Cluster::world();
  EXPECT_EQ(c.rank(), 0);
  EXPECT_EQ(c.size(), 1);
  EXPECT_TRUE(c.root());
  EXPECT_FALSE(c.distributed());
  EXPECT_EQ(&Cluster::world(), &c);
  EXPECT_EQ(c.broadcast(std::string("bytes")), "bytes");
  EXPECT_EQ(c.broadcast(std::uint64_t{42}), 42u);
  EXPECT_EQ(c.gather("mine"), (std::vector<std::string>{"mine"}));
  EXPECT_THROW(c.send(0, "x"), std::invalid_argument);
  EXPECT_THROW((void)c.receive(1), std::invalid_argument);
  int ran = 0;
  c.agree("step", [&] { ++ran; });
  EXPECT_EQ(ran, 1);
  // In one process an error passes through agree unchanged.
  EXPECT_THROW(c.agree("step", [] { throw DataError("f.csv", 2, "bad"); }), DataError);
  EXPECT_THROW(c.agree("step",
                       [](std::uint64_t& key) {
                         key = 5;
                         throw OptionError("--x", "bad");
                       }),
               OptionError);
}

}  // namespace
}  // namespace voxmatch::dist
