// The one CSV writer and record reader (robosched/common/csv_writer.hpp), RFC 4180.

#include "robosched/common/csv_writer.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace robosched {
namespace {

TEST(CsvWriter, QuotesOnlyTheFieldsThatNeedIt) {
  EXPECT_EQ(CsvField("plain text; (ok) 'x'"), "plain text; (ok) 'x'");
  EXPECT_EQ(CsvField(""), "");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
  EXPECT_EQ(CsvField("cr\r"), "\"cr\r\"");
}

TEST(CsvWriter, WritesRowsWithSeparatorsAndNumbers) {
  CsvWriter csv;
  csv.Row({"name", "n", "x", "fixed"});
  csv.Field("a, \"b\"").Field(42).Field(0.1).Fixed(2.0 / 3.0, 3).EndRow();
  csv.Field("").Field(std::uint64_t{7}).Field(-1.5e-7).Fixed(1.0, 0).EndRow();
  EXPECT_EQ(csv.text(),
            "name,n,x,fixed\n"
            "\"a, \"\"b\"\"\",42,0.1,0.667\n"
            ",7,-1.5e-07,1\n");
  const std::string taken = csv.Take();
  EXPECT_TRUE(csv.text().empty());
  csv.Field("next").EndRow();
  EXPECT_EQ(csv.text(), "next\n");  // no separator left over from the taken text
  EXPECT_EQ(taken.substr(0, 5), "name,");
}

TEST(CsvReader, SplitsAndUnquotes) {
  using V = std::vector<std::string>;
  EXPECT_EQ(SplitCsvRecord("a,b,,c"), (V{"a", "b", "", "c"}));
  EXPECT_EQ(SplitCsvRecord(""), (V{""}));
  EXPECT_EQ(SplitCsvRecord(","), (V{"", ""}));
  EXPECT_EQ(SplitCsvRecord("\"a,b\",\"say \"\"hi\"\"\",\"\""), (V{"a,b", "say \"hi\"", ""}));
  EXPECT_EQ(SplitCsvRecord("\"x\ny\",z"), (V{"x\ny", "z"}));
}

TEST(CsvReader, RefusesMalformedQuotes) {
  try {
    SplitCsvRecord("a,\"open");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("column 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SplitCsvRecord("\"a\"b,c"), std::invalid_argument);
}

TEST(CsvReader, RoundTripsEveryField) {
  const std::vector<std::string> fields = {"pick \"red\", left", "", "a\nb", "\"", ",", "plain",
                                           "trailing\r"};
  CsvWriter csv;
  csv.Row(fields);
  csv.Row({"second", "row"});
  std::istringstream in(csv.text());
  std::string record;
  bool complete = false;
  ASSERT_TRUE(ReadCsvRecord(in, record, &complete));
  EXPECT_TRUE(complete);
  EXPECT_EQ(SplitCsvRecord(record), fields);
  ASSERT_TRUE(ReadCsvRecord(in, record, &complete));
  EXPECT_EQ(SplitCsvRecord(record), (std::vector<std::string>{"second", "row"}));
  EXPECT_FALSE(ReadCsvRecord(in, record, &complete));
}

TEST(CsvReader, ReportsAPartialLastRecord) {
  std::string record;
  bool complete = true;
  std::istringstream cut("a,b\nc,d");
  ASSERT_TRUE(ReadCsvRecord(cut, record, &complete));
  EXPECT_TRUE(complete);
  ASSERT_TRUE(ReadCsvRecord(cut, record, &complete));
  EXPECT_FALSE(complete);
  EXPECT_EQ(record, "c,d");
  std::istringstream open_quote("\"a\nb");  // the input ends inside a quoted field
  ASSERT_TRUE(ReadCsvRecord(open_quote, record, &complete));
  EXPECT_FALSE(complete);
  EXPECT_EQ(record, "\"a\nb");
}

}  // namespace
}  // namespace robosched
