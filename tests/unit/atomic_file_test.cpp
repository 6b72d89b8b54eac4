// write_file_atomically, which every result goes through (--json, --out, --summary, -o, policy
// files, bag metadata): a new name or a regular file is replaced whole; a symbolic link, a FIFO or
// a directory is refused naming the path and left as it was, and no temporary is left behind.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sim/base/atomic_file.hpp"

namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("corvus_atomic_file_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

TEST_F(AtomicFile, ANewNameOrARegularFileIsWrittenWhole) {
  const fs::path p = dir_ / "out.json";
  corvus::write_file_atomically(p.string(), "first\n");
  EXPECT_EQ(read_text(p), "first\n");
  corvus::write_file_atomically(p.string(), "second\n");
  EXPECT_EQ(read_text(p), "second\n");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.json"});
}

TEST_F(AtomicFile, WhatIsNotARegularFileIsRefusedAndLeftAsItWas) {
  const fs::path real = dir_ / "real.txt";
  corvus::write_file_atomically(real.string(), "keep\n");
  const fs::path link = dir_ / "link.json";
  fs::create_symlink(real, link);
  const fs::path fifo = dir_ / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  const fs::path sub = dir_ / "sub";
  fs::create_directories(sub);
  for (const auto& [path, kind] : std::vector<std::pair<fs::path, std::string>>{
           {link, "a symbolic link"}, {fifo, "a FIFO"}, {sub, "a directory"}}) {
    try {
      corvus::write_file_atomically(path.string(), "overwrite\n");
      ADD_FAILURE() << path << " was replaced";
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": is " + kind, 0), 0u) << e.what();
    }
  }
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_text(real), "keep\n");
  EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo);
  EXPECT_TRUE(fs::is_directory(sub));
  EXPECT_EQ(entries(), (std::vector<std::string>{"fifo.json", "link.json", "real.txt", "sub"}));
}

}  // namespace
