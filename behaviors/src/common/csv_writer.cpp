#include "robosched/common/csv_writer.hpp"

#include <algorithm>
#include <stdexcept>

namespace robosched {

void AppendCsvField(std::string& out, std::string_view field) {
  if (field.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(field);
    return;
  }
  out += '"';
  for (const char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

std::string CsvField(std::string_view field) {
  std::string out;
  AppendCsvField(out, field);
  return out;
}

CsvWriter& CsvWriter::Row(const std::vector<std::string>& fields) {
  for (const auto& f : fields) Field(f);
  return EndRow();
}

std::string CsvWriter::Take() {
  std::string out = std::move(out_);
  out_.clear();
  row_started_ = false;
  return out;
}

std::vector<std::string> SplitCsvRecord(std::string_view record) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (true) {
    std::string field;
    if (i < record.size() && record[i] == '"') {
      ++i;
      while (true) {
        if (i >= record.size()) {
          throw std::invalid_argument(
              fmt::format("column {}: the quoted field is not closed", out.size() + 1));
        }
        if (record[i] == '"') {
          if (i + 1 < record.size() && record[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        field += record[i++];
      }
      if (i < record.size() && record[i] != ',') {
        throw std::invalid_argument(fmt::format(
            "column {}: text after the closing quote of a quoted field", out.size() + 1));
      }
    } else {
      const std::size_t c = std::min(record.find(',', i), record.size());
      field.assign(record.substr(i, c - i));
      i = c;
    }
    out.push_back(std::move(field));
    if (i >= record.size()) break;
    ++i;  // the comma
  }
  return out;
}

bool ReadCsvRecord(std::istream& in, std::string& record, bool* complete) {
  record.clear();
  std::string line;
  bool any = false;
  std::size_t quotes = 0;
  while (std::getline(in, line)) {
    if (any) record += '\n';
    any = true;
    record += line;
    quotes += static_cast<std::size_t>(std::count(line.begin(), line.end(), '"'));
    if (in.eof()) break;    // no line end after it
    if (quotes % 2 == 0) {  // outside a quoted field: the record ends here
      if (complete) *complete = true;
      return true;
    }
  }
  if (complete) *complete = false;
  return any;
}

}  // namespace robosched
