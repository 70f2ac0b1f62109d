// SPDX-License-Identifier: Apache-2.0
#include "common/util/output_files.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

namespace caustics {
namespace {

namespace fs = std::filesystem;

class OutputFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "output_files.XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        m_dir = pattern;
    }
    void TearDown() override { fs::remove_all(m_dir); }
    fs::path file(const std::string& name, const std::string& text) const {
        std::ofstream(m_dir / name) << text;
        return m_dir / name;
    }
    static std::string read(const fs::path& p) {
        std::ifstream in(p);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }
    fs::path m_dir;
};

TEST_F(OutputFiles, SameFileByInodeOrCanonicalPath) {
    const fs::path scene = file("scene.json", "{}");
    fs::create_hard_link(scene, m_dir / "link.json");
    fs::create_directory(m_dir / "sub");
    const std::vector<NamedPath> inputs = {{"the scene", scene}};
    auto clash = check_distinct_outputs(inputs, {{"--csv", m_dir / "link.json"}});
    ASSERT_FALSE(clash);
    EXPECT_EQ(clash.error().message, "--csv " + (m_dir / "link.json").string() +
                                         " is the same file as the scene " + scene.string() +
                                         " (an output must not overwrite an input or "
                                         "another output)");
    // Neither exists: the canonical paths are compared.
    EXPECT_FALSE(check_distinct_outputs(
        {}, {{"--out", m_dir / "a.exr"}, {"--preview", m_dir / "sub" / ".." / "a.exr"}}));
    EXPECT_TRUE(check_distinct_outputs(inputs, {{"--out", m_dir / "a.exr"},
                                                {"--preview", m_dir / "a.png"}}));
}

TEST_F(OutputFiles, WritableOutputRefusesSpecialFilesAndMissingFolders) {
    ASSERT_EQ(::mkfifo((m_dir / "fifo.exr").c_str(), 0600), 0);
    auto fifo = check_writable_output({"--out", m_dir / "fifo.exr"});
    ASSERT_FALSE(fifo);
    EXPECT_NE(fifo.error().message.find("it exists and is a FIFO"), std::string::npos);
    auto missing = check_writable_output({"--out", m_dir / "none" / "x.exr"});
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("does not exist"), std::string::npos);
    file("afile", "");
    auto not_folder = check_writable_output({"--out", m_dir / "afile" / "x.exr"});
    ASSERT_FALSE(not_folder);
    EXPECT_NE(not_folder.error().message.find("is not a folder (it is a file)"),
              std::string::npos);
    EXPECT_TRUE(check_writable_output({"--out", m_dir / "x.exr"}));
    for (const auto& e : fs::directory_iterator(m_dir))
        EXPECT_EQ(e.path().filename().string().find(".caustics-write-probe"), std::string::npos);
}

TEST_F(OutputFiles, ReplaceFileReplacesOnlyRegularFiles) {
    ASSERT_EQ(::mkfifo((m_dir / "fifo").c_str(), 0600), 0);
    const fs::path tmp = file("tmp", "new");
    auto refused = replace_file(tmp, m_dir / "fifo");
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.error().message.find("it is a FIFO"), std::string::npos);
    EXPECT_TRUE(fs::is_fifo(m_dir / "fifo"));
    EXPECT_FALSE(fs::exists(tmp));
    const fs::path old = file("old", "old");
    ASSERT_TRUE(replace_file(file("tmp2", "new"), old));
    EXPECT_EQ(read(old), "new");
}

TEST_F(OutputFiles, StagedFilesCommitTogetherOrLeaveNothing) {
    {
        StagedFiles staged;  // destroyed without commit: no output, no temporary
        staged.add(file("a.tmp", "a"), m_dir / "a.exr");
        staged.add(file("b.tmp", "b"), m_dir / "b.png");
    }
    EXPECT_TRUE(fs::is_empty(m_dir));
    fs::create_directory(m_dir / "b.png");  // the second rename fails
    {
        StagedFiles staged;
        staged.add(file("a.tmp", "a"), m_dir / "a.exr");
        staged.add(file("b.tmp", "b"), m_dir / "b.png");
        EXPECT_FALSE(staged.commit());
    }
    EXPECT_FALSE(fs::exists(m_dir / "a.exr"));  // the first one is not left alone
    EXPECT_FALSE(fs::exists(m_dir / "a.tmp"));
    EXPECT_FALSE(fs::exists(m_dir / "b.tmp"));
    fs::remove(m_dir / "b.png");
    StagedFiles staged;
    staged.add(file("a.tmp", "a"), m_dir / "a.exr");
    staged.add(file("b.tmp", "b"), m_dir / "b.png");
    ASSERT_TRUE(staged.commit());
    EXPECT_EQ(read(m_dir / "a.exr"), "a");
    EXPECT_EQ(read(m_dir / "b.png"), "b");
}

}  // namespace
}  // namespace caustics
