#include "core/csv_dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "unit/core/test_util.h"

namespace rmx::core {
namespace {

using test::Contains;
using test::IsError;

CsvDataset Parse(const std::string& text) {
  Result<CsvDataset> r = ParseCsvDataset(text);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : CsvDataset{};
}

std::vector<long> ErrorLines(const CsvDataset& c) {
  std::vector<long> lines;
  for (const auto& e : c.errors) lines.push_back(e.line);
  return lines;
}

TEST(CsvDataset, HeaderNamesTheFeaturesInOrder) {
  const CsvDataset c = Parse("r,g,b,label\n0.1,0.2,0.3,red\n1,2,3,blue\n");
  EXPECT_EQ(c.data.features, (std::vector<std::string>{"r", "g", "b"}));
  ASSERT_EQ(c.data.size(), 2);
  ASSERT_EQ(c.data.x.cols(), 3);
  EXPECT_EQ(c.data.x(0, 0), 0.1);  // strtod of the same literal: exact
  EXPECT_EQ(c.data.x(0, 2), 0.3);
  EXPECT_EQ(c.data.x(1, 1), 2.0);
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"red", "blue"}));
  EXPECT_TRUE(c.data.context_ids.empty());
  EXPECT_TRUE(c.errors.empty());
  EXPECT_TRUE(c.data.Validate().ok());
}

TEST(CsvDataset, LabelColumnMayBeAnywhere) {
  const CsvDataset c = Parse("label,h,s\nred,10,0.5\n");
  EXPECT_EQ(c.data.features, (std::vector<std::string>{"h", "s"}));
  ASSERT_EQ(c.data.size(), 1);
  EXPECT_EQ(c.data.x(0, 0), 10.0);
  EXPECT_EQ(c.data.x(0, 1), 0.5);
  EXPECT_EQ(c.data.labels[0], "red");

  const CsvDataset middle = Parse("h,label,s\n10,red,0.5\n");
  EXPECT_EQ(middle.data.features, (std::vector<std::string>{"h", "s"}));
  EXPECT_EQ(middle.data.x(0, 1), 0.5);
  EXPECT_EQ(middle.data.labels[0], "red");
}

TEST(CsvDataset, ContextIdColumnIsNotAFeature) {
  const CsvDataset c = Parse("context_id,x,label\nctx-1,1,a\nctx-2,2,b\n");
  EXPECT_EQ(c.data.features, (std::vector<std::string>{"x"}));
  EXPECT_EQ(c.data.context_ids, (std::vector<std::string>{"ctx-1", "ctx-2"}));
  EXPECT_TRUE(c.data.Validate().ok());
}

TEST(CsvDataset, QuotedCellsMayHoldCommasAndQuotes) {
  const CsvDataset c = Parse("x,label\n1,\"dark, red\"\n2,\"say \"\"hi\"\"\"\n\"3\",plain\n");
  ASSERT_TRUE(c.errors.empty()) << c.errors[0].reason;
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"dark, red", "say \"hi\"", "plain"}));
  EXPECT_EQ(c.data.x(2, 0), 3.0);
}

TEST(CsvDataset, CrlfLineEndingsAndSpacesAroundCellsAreAccepted) {
  const CsvDataset c = Parse("x , y,label\r\n 1 ,2 , red \r\n3,4,blue\r\n");
  EXPECT_EQ(c.data.features, (std::vector<std::string>{"x", "y"}));
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"red", "blue"}));
  EXPECT_EQ(c.data.x(0, 0), 1.0);
  EXPECT_EQ(c.data.x(1, 1), 4.0);
  EXPECT_TRUE(c.errors.empty());
}

TEST(CsvDataset, EmptyAndNanCellsAreMissing) {
  const CsvDataset c = Parse("a,b,c,d,label\n,nan,NaN,NA,x\n");
  ASSERT_EQ(c.data.size(), 1);
  for (long j = 0; j < 4; j++) EXPECT_TRUE(std::isnan(c.data.x(0, j))) << "column " << j;
  EXPECT_TRUE(c.errors.empty());
}

TEST(CsvDataset, MalformedRowsAreReportedByLineAndGoodRowsKept) {
  const std::string text =
      "x,y,label\n"       // 1
      "1,2,a\n"           // 2 good
      "1,2\n"             // 3 too few cells
      "1,2,b,extra\n"     // 4 too many cells
      "1,two,c\n"         // 5 not a number
      "1,2,\n"            // 6 empty label
      "inf,2,d\n"         // 7 not finite
      "1,-inf,e\n"        // 8 not finite
      "\n"                // 9 blank: skipped, still counted
      "1,2x,f\n"          // 10 trailing garbage
      "1,1e400,g\n"       // 11 overflows to inf
      "5,6,h\n";          // 12 good
  const CsvDataset c = Parse(text);
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"a", "h"}));
  ASSERT_EQ(c.data.size(), 2);
  EXPECT_EQ(c.data.x(1, 0), 5.0);
  EXPECT_EQ(c.data.x(1, 1), 6.0);
  ASSERT_EQ(ErrorLines(c), (std::vector<long>{3, 4, 5, 6, 7, 8, 10, 11}));
  EXPECT_EQ(c.errors[0].reason, "expected 3 cells, got 2");
  EXPECT_EQ(c.errors[1].reason, "expected 3 cells, got 4");
  EXPECT_EQ(c.errors[2].reason, "column 'y': 'two' is not a finite number");
  EXPECT_EQ(c.errors[3].reason, "empty label");
  EXPECT_EQ(c.errors[4].reason, "column 'x': 'inf' is not a finite number");
  EXPECT_TRUE(Contains(c.errors[5].reason, "'-inf'"));
  EXPECT_TRUE(Contains(c.errors[6].reason, "'2x'"));
  EXPECT_TRUE(Contains(c.errors[7].reason, "'1e400'"));
}

TEST(CsvDataset, LineNumbersCountLinesBeforeTheHeader) {
  const CsvDataset c = Parse("\n\r\nx,label\r\n1,a\r\nbad,b\r\n");
  EXPECT_EQ(ErrorLines(c), (std::vector<long>{5}));
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"a"}));
}

TEST(CsvDataset, HeaderOnlyGivesAnEmptyDatasetWithFeatures) {
  const CsvDataset c = Parse("x,y,label\n");
  EXPECT_TRUE(c.data.empty());
  EXPECT_EQ(c.data.features.size(), 2u);
  EXPECT_TRUE(c.data.Validate().ok());
}

TEST(CsvDataset, LastLineNeedsNoNewline) {
  const CsvDataset c = Parse("x,label\n1,a");
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"a"}));
}

TEST(CsvDatasetHeader, ProblemsAreInvalidArgument) {
  EXPECT_TRUE(IsError(ParseCsvDataset(""), Code::kInvalidArgument, "no header"));
  EXPECT_TRUE(IsError(ParseCsvDataset("\n  \n\r\n"), Code::kInvalidArgument, "no header"));
  EXPECT_TRUE(IsError(ParseCsvDataset("x,y\n1,2\n"), Code::kInvalidArgument, "no 'label' column"));
  EXPECT_TRUE(IsError(ParseCsvDataset("x,x,label\n1,2,a\n"), Code::kInvalidArgument, "repeats a column"));
  EXPECT_TRUE(IsError(ParseCsvDataset("x,label,label\n"), Code::kInvalidArgument, "repeats a column"));
  EXPECT_TRUE(IsError(ParseCsvDataset("x,,label\n"), Code::kInvalidArgument, "empty column name"));
  EXPECT_TRUE(IsError(ParseCsvDataset("label\na\n"), Code::kInvalidArgument, "no input dimension"));
}

// Issue 22 repro 11: a label that is not UTF-8 was stored, then `rmxctl --json eval` aborted on it.
TEST(CsvDataset, TextThatIsNotUtf8IsAMalformedRowOrABadHeader) {
  CsvDataset c = Parse("x,label,context_id\n1,red,c1\n2,\xe9t\xe9,c2\n3,blue,\xff\n4,gr\xc3\xbcn,c4\n");
  EXPECT_EQ(c.data.labels, (std::vector<std::string>{"red", "gr\xc3\xbcn"}));
  ASSERT_EQ(ErrorLines(c), (std::vector<long>{3, 4}));
  EXPECT_EQ(c.errors[0].reason, "label is not valid UTF-8");
  EXPECT_EQ(c.errors[1].reason, "context_id is not valid UTF-8");
  EXPECT_TRUE(IsError(ParseCsvDataset("x,\xffy,label\n1,2,a\n"), Code::kInvalidArgument,
                      "column 2's name is not valid UTF-8"));
}

// Issue 22 repro 8: a 1 GB line took rmxctl to 6.3 GB. A line over the limit is skipped unread, a cell
// over the field limit skips its row; both by line number, and the rows around them are kept.
TEST(CsvDataset, ALineOrACellOverItsLimitSkipsTheRowAndTheRestIsKept) {
  CsvLimits limits;
  limits.line_bytes = 24;
  limits.field_bytes = 16;
  const std::string text = "x,label\n1,red\n2," + std::string(30, 'b') + "\n3,blue\r\n4,abcdefghijklmnopq\n" +
                           "123456789012345,abcdefgh\r\n6,green";
  Result<CsvDataset> r = ParseCsvDataset(text, limits);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // Line 6 holds exactly 24 bytes before its CRLF, and cells of 15 and 8: at a limit is not over it.
  EXPECT_EQ(r->data.labels, (std::vector<std::string>{"red", "blue", "abcdefgh", "green"}));
  ASSERT_EQ(ErrorLines(*r), (std::vector<long>{3, 5}));
  EXPECT_EQ(r->errors[0].reason, "line longer than 24 bytes (limits.csv_line_bytes): skipped unread");
  EXPECT_EQ(r->errors[1].reason, "column 'label': a cell of 17 bytes, more than limits.csv_field_bytes (16)");
  EXPECT_EQ(r->data.x(2, 0), 123456789012345.0);
  EXPECT_TRUE(IsError(ParseCsvDataset("x," + std::string(30, 'y') + ",label\n", limits), Code::kInvalidArgument,
                      "CSV header line is longer than 24 bytes (limits.csv_line_bytes)"));
  EXPECT_TRUE(IsError(ParseCsvDataset("label,abcdefghijklmnopq\n", limits), Code::kInvalidArgument,
                      "CSV header: column '2': a cell of 17 bytes"));
}

TEST(CsvDatasetFile, ReadsAFileAndReportsAMissingOneAsIo) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("rmx_csv_test_" + std::to_string(getpid()) + ".csv")).string();
  std::ofstream(path, std::ios::binary) << "x,label\r\n1,a\r\n";
  Result<CsvDataset> c = ReadCsvDataset(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->data.labels, (std::vector<std::string>{"a"}));
  EXPECT_TRUE(IsError(ReadCsvDataset(path), Code::kIo, path));
}

}  // namespace
}  // namespace rmx::core
