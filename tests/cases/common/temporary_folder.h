#pragma once
// A gtest fixture with a fresh, empty folder per test (named after the process and the test),
// removed afterwards.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <unistd.h>

namespace cellmech::testing
{
  class TemporaryFolderTest : public ::testing::Test
  {
  protected:
    explicit TemporaryFolderTest(std::string prefix)
        : prefix(std::move(prefix))
    {
    }

    void
    SetUp() override
    {
      folder = std::filesystem::temp_directory_path() /
               (prefix + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
      std::filesystem::remove_all(folder);
      std::filesystem::create_directories(folder);
    }

    void
    TearDown() override
    {
      std::filesystem::remove_all(folder);
    }

    std::filesystem::path folder;

  private:
    std::string prefix;
  };
} // namespace cellmech::testing
