#include "voxmatch/io/option_schema.hpp"

#include <string>

#include "test_util.hpp"
#include "voxmatch/core/error.hpp"

namespace voxmatch::io {
namespace {

using test::TempDir;

struct Inner {
  int count = 3;
};

struct Toy {
  double size_m = 0.5;
  bool enabled = true;
  Inner inner;
};

OptionSchema<Toy> toySchema() {
  OptionSchema<Toy> s;
  s.push_back(fieldSpec("size_m", "size", "m", "a size", {0.0, 1.0, true, false}, &Toy::size_m));
  s.push_back(fieldSpec("enabled", "enabled", "", "a switch", {}, &Toy::enabled));
  OptionSchema<Inner> inner;
  inner.push_back(fieldSpec("count", "count", "", "a count", {1.0, 10.0}, &Inner::count));
  for (auto& spec : nestedSchema(inner, &Toy::inner)) s.push_back(std::move(spec));
  return s;
}

// Throws OptionError(key, message, value) so that tests can read what set() reported.
OptionTable::ErrorFn thrower(const std::string& key) {
  return [key](const std::string& message, const std::string& value) {
    throw OptionError(key, message, value);
  };
}

TEST(OptionRange, SaysWhatItRequires) {
  EXPECT_EQ((OptionRange{0.0, 1.0, true, false}).requirement(), "must be in (0, 1]");
  EXPECT_EQ((OptionRange{8.0, 1024.0}).requirement(), "must be in [8, 1024]");
  EXPECT_EQ((OptionRange{0.0}).requirement(), "must be >= 0");
  EXPECT_EQ((OptionRange{0.0, std::numeric_limits<double>::infinity(), true}).requirement(),
            "must be positive");
  EXPECT_EQ(OptionRange{}.requirement(), "must be finite");
  const OptionRange half_open{0.0, 0.5, true, true};
  EXPECT_FALSE(half_open.contains(0.0));
  EXPECT_TRUE(half_open.contains(0.25));
  EXPECT_FALSE(half_open.contains(0.5));
  EXPECT_FALSE(OptionRange{}.contains(std::nan("")));
  EXPECT_FALSE(OptionRange{}.contains(std::numeric_limits<double>::infinity()));
}

TEST(OptionSchema, ChecksRangesInSchemaOrder) {
  Toy toy;
  EXPECT_NO_THROW(checkRanges(toySchema(), toy));
  toy.size_m = 0.0;
  toy.inner.count = 0;
  try {
    checkRanges(toySchema(), toy);
    ADD_FAILURE() << "expected an OptionError";
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "option size_m: must be in (0, 1] (0)");
  }
  toy.size_m = 0.5;
  try {
    checkRanges(toySchema(), toy);
    ADD_FAILURE() << "expected an OptionError";
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "option count: must be in [1, 10] (0)");
  }
}

TEST(OptionTable, SetsFromTextAndRejectsBadValues) {
  Toy toy;
  OptionTable table;
  table.add("toy", toySchema(), toy);
  ASSERT_EQ(table.entries().size(), 3u);
  EXPECT_EQ(table.find("size_m")->default_text, "0.5");
  EXPECT_EQ(table.find("enabled")->default_text, "true");
  table.set("size_m", "0.25", thrower("size_m"));
  table.set("enabled", "false", thrower("enabled"));
  table.set("count", "7", thrower("count"));
  EXPECT_EQ(toy.size_m, 0.25);
  EXPECT_FALSE(toy.enabled);
  EXPECT_EQ(toy.inner.count, 7);
  const auto rejects = [&](const std::string& key, const std::string& text,
                           const std::string& what) {
    try {
      table.set(key, text, thrower(key));
      ADD_FAILURE() << key << " = " << text << " was accepted";
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()), what);
    }
  };
  rejects("size_m", "2", "option size_m: must be in (0, 1] (2)");
  rejects("size_m", "nan", "option size_m: not finite (nan)");
  rejects("size_m", "0.1.2", "option size_m: malformed number (0.1.2)");
  rejects("enabled", "yes", "option enabled: expected true or false (yes)");
  rejects("count", "2.5", "option count: malformed integer (2.5)");
  rejects("count", "99999999999",
          "option count: must be in [1, 10], and an integer option holds at most ±2147483647 "
          "(99999999999)");
  rejects("colour", "red", "option colour: unknown option (red)");
  // A rejected value leaves the option as it was.
  EXPECT_EQ(toy.size_m, 0.25);
  EXPECT_EQ(toy.inner.count, 7);
}

TEST(OptionTable, OneKeyInTwoSectionsSetsBoth) {
  Toy a;
  Toy b;
  OptionTable table;
  table.add("a", toySchema(), a);
  table.add("b", toySchema(), b);
  ASSERT_EQ(table.entries().size(), 3u);
  table.set("size_m", "0.125", thrower("size_m"));
  EXPECT_EQ(a.size_m, 0.125);
  EXPECT_EQ(b.size_m, 0.125);
  table.set("size_m", "0.75", thrower("size_m"), "b");
  EXPECT_EQ(a.size_m, 0.125);
  EXPECT_EQ(b.size_m, 0.75);
  EXPECT_EQ(table.manifest("a"), "size_m: 0.125\nenabled: true\ncount: 3\n");
  EXPECT_EQ(table.manifest("b"), "size_m: 0.75\nenabled: true\ncount: 3\n");
}

TEST(OptionTable, ReadsYamlWithSectionsAndNamesTheLineOfAnError) {
  TempDir dir;
  Toy a;
  Toy b;
  OptionTable table;
  table.add("a", toySchema(), a);
  table.add("b", toySchema(), b);
  test::writeText(dir / "ok.yaml", "size_m: 0.3\nb:\n  count: 9\n  enabled: false\n");
  table.readYaml(dir / "ok.yaml");
  EXPECT_EQ(a.size_m, 0.3);
  EXPECT_EQ(b.size_m, 0.3);
  EXPECT_EQ(a.inner.count, 3);
  EXPECT_EQ(b.inner.count, 9);
  EXPECT_TRUE(a.enabled);
  EXPECT_FALSE(b.enabled);
  const auto rejects = [&](const std::string& text, const std::string& where,
                           const std::string& what) {
    test::writeText(dir / "bad.yaml", text);
    EXPECT_DATA_ERROR(table.readYaml(dir / "bad.yaml"), where, what);
  };
  rejects("size_m: 0.3\ncolour: red\n", "bad.yaml:2",
          "unknown option (size_m, enabled, count) (colour)");
  rejects("size_m: [1, 2]\n", "bad.yaml:1", "size_m: expected a value");
  rejects("a: 3\n", "bad.yaml:1", "a: expected a map");
  rejects("enabled: on\n", "bad.yaml:1", "enabled: expected true or false (on)");
  rejects("b:\n  size_m: -1\n", "bad.yaml:2", "size_m: must be in (0, 1] (-1)");
  rejects("[1, 2]\n", "bad.yaml:1", "expected a YAML map of options");
  rejects("size_m: {\n", "bad.yaml", "malformed YAML");
  // Deep nesting is refused before yaml-cpp's recursive parser sees it.
  rejects("x: " + std::string(50000, '['), "bad.yaml", "nested more than 64 levels deep");
  std::filesystem::create_directory(dir / "folder.yaml");
  EXPECT_DATA_ERROR(table.readYaml(dir / "folder.yaml"), "folder.yaml", "not a regular file");
  rejects(std::string(2 << 20, '#'), "bad.yaml", "at most 1 MiB");
  // A key given twice is refused (yaml-cpp would apply both, the last winning).
  rejects("size_m: 0.3\nsize_m: 0.4\n", "bad.yaml:2", "option given twice (size_m)");
  rejects("b:\n  count: 2\n  count: 4\n", "bad.yaml:3", "option given twice (count)");
}

TEST(OptionTable, CrossFieldErrorsNameTheFileAndLineTheValueCameFrom) {
  TempDir dir;
  Toy toy;
  OptionTable table;
  table.add("a", toySchema(), toy);
  test::writeText(dir / "o.yaml", "size_m: 0.3\n\ncount: 7\n");
  table.readYaml(dir / "o.yaml");
  const auto check = [&] {
    if (toy.inner.count > 5) throw OptionError("count", "must be at most 5 here", "7");
  };
  EXPECT_DATA_ERROR(table.validateNamingTheFile(check), "o.yaml:3",
                    "option count: must be at most 5 here (7)");
  // Set again from elsewhere (a flag), the value is no longer the file's.
  table.set("count", "7",
            [](const std::string& m, const std::string& v) { throw OptionError("--count", m, v); });
  EXPECT_THROW(table.validateNamingTheFile(check), OptionError);
}

TEST(OptionTable, ManifestReadsBackToTheSameOptions) {
  TempDir dir;
  Toy toy;
  toy.size_m = 1.0 / 3.0;
  toy.enabled = false;
  toy.inner.count = 10;
  OptionTable table;
  table.add("toy", toySchema(), toy);
  test::writeText(dir / "m.yaml", table.manifest("toy"));
  Toy back;
  OptionTable reader;
  reader.add("toy", toySchema(), back);
  reader.readYaml(dir / "m.yaml");
  EXPECT_EQ(back.size_m, toy.size_m);
  EXPECT_EQ(back.enabled, toy.enabled);
  EXPECT_EQ(back.inner.count, toy.inner.count);
}

}  // namespace
}  // namespace voxmatch::io
