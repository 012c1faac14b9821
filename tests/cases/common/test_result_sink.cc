// CsvTable and ResultSink: files appear in the output folder only when complete.

#include "cases/common/errors.h"
#include "cases/common/result_sink.h"
#include "temporary_folder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace
{
  namespace fs = std::filesystem;

  /// A fresh, empty folder per test, removed afterwards.
  class ResultSinkTest : public cellmech::testing::TemporaryFolderTest
  {
  protected:
    ResultSinkTest()
        : TemporaryFolderTest("cellmech_result_sink_")
    {
    }

    static std::string
    read(const fs::path &path)
    {
      std::ifstream      in(path);
      std::ostringstream text;
      text << in.rdbuf();
      return text.str();
    }
  };


  TEST_F(ResultSinkTest, CsvAppearsOnlyOnClose)
  {
    cellmech::CsvTable table(folder / "series.csv", {"time", "force"});
    table.add_row({0.0, 1.5});
    table.add_row({0.1, -2e-12});
    EXPECT_TRUE(fs::exists(folder / "series.csv.tmp"));
    EXPECT_FALSE(fs::exists(folder / "series.csv"));

    table.close();
    EXPECT_FALSE(fs::exists(folder / "series.csv.tmp"));
    EXPECT_EQ(read(folder / "series.csv"), "time,force\n0,1.5\n0.1,-2e-12\n");
  }


  TEST_F(ResultSinkTest, NonFiniteValuesAreEmptyFieldsNeverNan)
  {
    cellmech::CsvTable table(folder / "series.csv", {"a", "b", "c"});
    table.add_row({std::nan(""), 1.0, std::numeric_limits<double>::infinity()});
    table.add_row({2.0, -std::numeric_limits<double>::infinity(), 3.0});
    table.close();
    EXPECT_EQ(read(folder / "series.csv"), "a,b,c\n,1,\n2,,3\n");
  }


  TEST_F(ResultSinkTest, UnclosedCsvLeavesNothing)
  {
    {
      cellmech::CsvTable table(folder / "series.csv", {"x"});
      table.add_row({1});
    }
    EXPECT_TRUE(fs::is_empty(folder));
  }


  TEST_F(ResultSinkTest, UnclosedCsvLeavesNothingWhenAnExceptionUnwinds)
  {
    try
      {
        cellmech::CsvTable table(folder / "series.csv", {"x"});
        table.add_row({1});
        throw cellmech::RunFailure("bond over-stretched");
      }
    catch (const cellmech::RunFailure &)
      {
      }
    EXPECT_TRUE(fs::is_empty(folder));
  }


  TEST_F(ResultSinkTest, MovedTableKeepsWriting)
  {
    cellmech::CsvTable first(folder / "a.csv", {"x"});
    cellmech::CsvTable second = std::move(first);
    second.add_row({2});
    second.close();
    EXPECT_EQ(read(folder / "a.csv"), "x\n2\n");

    // Assigning over an unclosed table discards that table's partial file.
    cellmech::CsvTable third(folder / "b.csv", {"y"});
    cellmech::CsvTable fourth(folder / "c.csv", {"z"});
    third = std::move(fourth);
    EXPECT_FALSE(fs::exists(folder / "b.csv.tmp"));
    third.close();
    EXPECT_TRUE(fs::exists(folder / "c.csv"));
  }


  TEST_F(ResultSinkTest, RowMustMatchColumns)
  {
    cellmech::CsvTable table(folder / "series.csv", {"a", "b"});
    EXPECT_THROW(table.add_row({1.0}), std::logic_error);
    table.close();
    EXPECT_THROW(table.add_row({1.0, 2.0}), std::logic_error);
  }


  TEST_F(ResultSinkTest, UnwritableFolderIsARunFailure)
  {
    EXPECT_THROW(cellmech::CsvTable(folder / "no_such_folder" / "x.csv", {"x"}),
                 cellmech::RunFailure);
  }


  TEST_F(ResultSinkTest, SinkOpensCsvAndCommitsFiles)
  {
    cellmech::ResultSink sink(folder);
    auto                 table = sink.open_csv("energy.csv", {"step", "energy"});
    table.add_row({1, 0.5});
    table.close();
    EXPECT_TRUE(fs::exists(folder / "energy.csv"));

    std::ofstream(sink.temporary_path("state.h5")) << "payload";
    EXPECT_FALSE(fs::exists(folder / "state.h5"));
    sink.commit_file("state.h5");
    EXPECT_EQ(read(folder / "state.h5"), "payload");
    EXPECT_FALSE(fs::exists(sink.temporary_path("state.h5")));
  }


  TEST_F(ResultSinkTest, ResultsAreNumbersOrTextNeverBoth)
  {
    cellmech::ResultSink sink(folder);
    sink.set_result("modulus_kPa", 1.5);
    sink.set_result("modulus_kPa", "not fitted");
    EXPECT_EQ(sink.numeric_results().count("modulus_kPa"), 0u);
    EXPECT_EQ(sink.text_results().at("modulus_kPa"), "not fitted");
    sink.set_result("modulus_kPa", 2.0);
    EXPECT_EQ(sink.text_results().count("modulus_kPa"), 0u);
    EXPECT_EQ(sink.numeric_results().at("modulus_kPa"), 2.0);
  }


  TEST_F(ResultSinkTest, AtomicWriteReplacesWholeFile)
  {
    cellmech::write_file_atomically(folder / "f.txt", "first version, longer\n");
    cellmech::write_file_atomically(folder / "f.txt", "second\n");
    EXPECT_EQ(read(folder / "f.txt"), "second\n");
    EXPECT_FALSE(fs::exists(folder / "f.txt.tmp"));
  }


  TEST(FormatDouble, ShortestRoundTrip)
  {
    EXPECT_EQ(cellmech::format_double(0.1), "0.1");
    EXPECT_EQ(cellmech::format_double(1e-12), "1e-12");
    EXPECT_EQ(cellmech::format_double(3), "3");
    const double third = 1. / 3.;
    EXPECT_EQ(std::stod(cellmech::format_double(third)), third);
  }
} // namespace
